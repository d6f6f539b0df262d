"""The machine's load while rows are timed (measure/load.py): what other processes took, and the
line that says the load moved the figures."""

import os

import pytest

from wgpu_lattice.measure.load import Sample, Sampler, loaded_line, read, summary_line


def sampled(*samples, cpus=2) -> dict:
    """A Sampler fed these samples (wall s, load average, machine busy CPU s, own CPU s), described."""
    feed = iter(Sample(*s) for s in samples)
    sampler = Sampler(lambda: next(feed), cpus=cpus)
    for _ in samples:
        sampler()
    return sampler.describe()


def test_other_processes_are_the_machine_s_busy_time_less_this_one_s():
    """Over 10 s the machine was busy 16 CPU seconds, this process 6: the others kept 1.0 of the
    2 CPUs busy, this one 0.6, and the line says both with the load average's rise."""
    load = sampled((0.0, 1.2, 100.0, 50.0), (5.0, 4.0, 108.0, 53.0), (10.0, 9.8, 116.0, 56.0))
    assert load["others_cpus"] == pytest.approx(1.0) and load["own_cpus"] == pytest.approx(0.6)
    assert load["load_average"] == [1.2, 4.0, 9.8] and load["cpus"] == 2
    assert summary_line(load) == (
        "load average 1.2 before the first round, 9.8 after the last; "
        "other processes kept 1.0 of the 2 CPUs busy, this one 0.6"
    )
    assert loaded_line(load) == (
        "warning: the load average rose from 1.2 to 9.8 during the run; other processes kept 1.0 of the 2 CPUs "
        "busy: times are from a loaded machine"
    )


def test_a_quiet_machine_has_no_warning():
    """The renderer's own threads raise the load average to about the CPUs' count; others took 0.2."""
    load = sampled((0.0, 1.6, 0.0, 0.0), (10.0, 1.9, 18.0, 16.0), cpus=2)
    assert load["others_cpus"] == pytest.approx(0.2) and loaded_line(load) is None


def test_a_peak_between_the_ends_is_said():
    load = sampled((0.0, 0.5, None, 0.0), (1.0, 6.0, None, 1.0), (2.0, 0.9, None, 2.0))
    assert load["others_cpus"] is None  # no /proc/stat: the load average alone
    assert summary_line(load) == "load average 0.5 before the first round, 0.9 after the last (at most 6.0)"
    assert (
        loaded_line(load)
        == "warning: the load average rose from 0.5 to 6.0 during the run: times are from a loaded machine"
    )


def test_the_load_is_read_from_this_machine():
    got = read()
    assert got.own >= 0 and got.load_average == pytest.approx(os.getloadavg()[0], abs=5.0)
    if os.path.exists("/proc/stat"):
        assert got.busy > 0
