#!/usr/bin/env bash
# GPU figures in one go: build the project's wheel, install it in a fresh virtual environment,
# and run benchmarks/bench.py at 1080p and 4K (uncapped, per-pass ms) on the first GPU wgpu finds.
#
#   bash benchmarks/gpu.sh                  # writes benchmarks/results/bench-gpu.json
#   WHEELHOUSE=wheels bash benchmarks/gpu.sh   # installs offline from a folder of wheels
#   SIZES="640x360" PRESETS="medium" bash benchmarks/gpu.sh   # a quick dry run (lavapipe too)
#
# A GPU machine that reaches no package index needs the dependencies as wheels beside it:
# `pip download -d wheels dist/wgpu_lattice-*.whl 'flip-evaluator>=1.7,<2'` on a machine that does.
# It takes a few minutes; the JSON names the adapter. Put its table in BENCHMARKS.md.
set -euo pipefail
cd "$(dirname "$0")/.."
SIZES=${SIZES:-"1920x1080 3840x2160"}
PRESETS=${PRESETS:-"seed low medium high"}
OUT=${OUT:-benchmarks/results/bench-gpu.json}
case "$OUT" in /*) ;; *) OUT="$PWD/$OUT" ;; esac   # the bench runs from another folder
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

python3 -m venv "$work/venv"
pip=("$work/venv/bin/python" -m pip install -q)
if [ -n "${WHEELHOUSE:-}" ]; then
    pip+=(--no-index --find-links "$WHEELHOUSE")
fi
"$work/venv/bin/python" -m pip wheel -q --no-deps -w "$work/dist" . 2>/dev/null || {
    # no build backend offline: build without isolation from what the venv has
    "${pip[@]}" "setuptools>=77" wheel
    "$work/venv/bin/python" -m pip wheel -q --no-deps --no-build-isolation -w "$work/dist" .
}
"${pip[@]}" "$work"/dist/wgpu_lattice-*.whl "flip-evaluator>=1.7,<2"
"$work/venv/bin/wgpu-lattice" info
# from outside the checkout, so the installed wheel is what runs
(cd "$work" && "$work/venv/bin/python" "$OLDPWD/benchmarks/bench.py" --sizes $SIZES --presets $PRESETS \
    --frames 60 --out "$OUT")
