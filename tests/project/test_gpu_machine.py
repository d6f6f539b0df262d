"""What the GPU benchmark says of the machine (benchmarks/gpu_machine.py): only the causes of a
missing GPU that hold here, each with what shows it; the clock-limit reasons decoded from
nvidia-smi's mask and counted over the samples."""

import pytest

from benchmarks import gpu_machine as machine


@pytest.fixture
def healthy(monkeypatch, tmp_path):
    """A machine on which none of the usual causes holds: a driver, the loader, an NVIDIA ICD,
    the graphics capability, no MIG."""
    icd = tmp_path / "nvidia_icd.json"
    icd.write_text("{}")
    monkeypatch.setattr(machine, "vulkan_loader", lambda: True)
    monkeypatch.setattr(machine, "nvidia_icds", lambda: [str(icd)])
    monkeypatch.setenv("NVIDIA_DRIVER_CAPABILITIES", "compute,utility,graphics")
    return [{"index": "0", "mig.mode.current": "Disabled"}]


def test_no_cause_is_named_that_does_not_hold(healthy):
    assert machine.causes_seen(healthy) == []
    assert machine.likely_causes(healthy).startswith("none of the usual ones holds")


def test_each_cause_is_named_only_where_it_holds(healthy, monkeypatch):
    monkeypatch.setattr(machine, "vulkan_loader", lambda: False)
    assert machine.causes_seen(healthy) == ["no libvulkan1, the Vulkan loader (libvulkan.so.1 does not load here)"]
    monkeypatch.setattr(machine, "vulkan_loader", lambda: True)
    monkeypatch.setenv("NVIDIA_DRIVER_CAPABILITIES", "compute,utility")
    (cause,) = machine.causes_seen(healthy)
    assert "without the graphics driver capability (NVIDIA_DRIVER_CAPABILITIES=compute,utility)" in cause
    monkeypatch.setenv("NVIDIA_DRIVER_CAPABILITIES", "all")
    assert machine.causes_seen([{"mig.mode.current": "Enabled"}]) == [
        "a MIG slice, on which Vulkan does not run (MIG mode Enabled)"
    ]
    monkeypatch.setattr(machine, "nvidia_icds", lambda: [])
    (cause,) = machine.causes_seen(healthy)
    assert cause.startswith("no NVIDIA Vulkan ICD json (nvidia_icd.json) in /etc/vulkan/icd.d")


def test_no_driver_at_all_is_the_cause_named(healthy, monkeypatch):
    monkeypatch.setattr(machine.glob, "glob", lambda pattern: [])
    (cause,) = machine.causes_seen(None)  # no nvidia-smi: query_gpus() gave None
    assert cause.startswith("no NVIDIA driver here (no nvidia-smi, no /dev/nvidia0)")


def test_clock_reasons_are_decoded_from_the_mask():
    assert machine.reasons("0x0000000000000000") == []
    assert machine.reasons("0x0000000000000001") == ["gpu_idle"]
    assert machine.reasons("0x0000000000000024") == ["sw_power_cap", "sw_thermal_slowdown"]
    assert machine.reasons("0x0000000000001000") == ["unknown bits 0x1000"]
    assert machine.reasons(None) == [] and machine.reasons("zz") == ["unreadable mask 'zz'"]


def test_the_samples_count_each_reason_and_slowdowns_are_told_apart():
    sampler = machine.ClockSampler("clocks_event_reasons.active")
    row = {"index": "0", "clocks.sm": "1980", "clocks.mem": "2619", "utilization.gpu": "99", "power.draw": "690",
           "temperature.gpu": "60"}  # fmt: skip
    sampler.samples = [
        {**row, "clocks_event_reasons.active": "0x0000000000000004"},
        {**row, "clocks.sm": "1755", "clocks_event_reasons.active": "0x0000000000000004"},
        {**row, "clocks_event_reasons.active": "0x0000000000000001"},
    ]
    summary = sampler.summary()
    assert summary["0"]["samples"] == 3 and summary["0"]["clocks.sm"] == {"median": 1980.0, "max": 1980.0}
    assert summary["0"]["clock_reasons"] == {"sw_power_cap": 2, "gpu_idle": 1}
    assert machine.slowed(summary) == ["sw_power_cap"]  # idle is not a slowdown
    assert machine.slowed(None) == []


def test_a_driver_without_a_reasons_field_records_none():
    sampler = machine.ClockSampler(None)
    sampler.samples = [{"index": "0", "clocks.sm": "1980"}]
    assert sampler.summary()["0"]["clock_reasons"] is None


def test_the_cpu_is_named_and_its_use_measured():
    assert machine.cpu_model()
    use = machine.CpuUse().done()
    assert set(use) == {"load_1min_before", "load_1min_after", "wall_s", "process_cpu_s"}
    assert use["wall_s"] >= 0 and use["process_cpu_s"] >= 0
