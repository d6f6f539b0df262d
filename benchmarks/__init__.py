"""Benchmark scripts: each prints a table and writes JSON to benchmarks/results/.

What they share (the arguments, rounds taking turns, the median of least times, the JSON and the
table) is benchmarks/common.py. Run them from the checkout root, as `python -m benchmarks.NAME`:
the ones that use the checkout's harness/ (soak, stability, overstep) need that; the others also
run as `python benchmarks/NAME.py`.
"""
