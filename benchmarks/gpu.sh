#!/usr/bin/env bash
# GPU figures in one go, unattended: build the project's wheel, install it in a fresh virtual
# environment, and run benchmarks/gpu.py from it (outside the checkout) at 1080p and 4K. It refuses
# a software adapter (exit 3, one line saying why Vulkan found no GPU) unless --allow-software.
#
#   bash benchmarks/gpu.sh                              # from the package index
#   bash benchmarks/gpu.sh --download-wheels wheels     # where an index is reached: every wheel it needs
#   WHEELHOUSE=wheels bash benchmarks/gpu.sh            # then offline: nothing reaches any index
#   SIZES=32x18 PRESETS="seed medium" bash benchmarks/gpu.sh --allow-software   # a dry run (lavapipe)
#
# Options: --allow-software (measure a software adapter too), --download-wheels DIR (fill DIR and
# stop) with --for-python X.Y and --for-arch x86_64|aarch64 (wheels for another machine's Python
# and processor; default this one's), --help; anything after `--` goes to gpu.py (its --help).
# Environment: SIZES (default "1920x1080 3840x2160"), PRESETS (default "seed low medium high
# reference"), OUT (the JSON, or a folder to write bench-gpu.json in; default
# benchmarks/results/bench-gpu.json), WHEELHOUSE (install from this folder of wheels alone),
# PYTHON (default python3), VENV (make or reuse the virtual environment there and keep it: reruns
# skip the installing), TIMEOUT (seconds the benchmark may run, default 1800: past it, it is
# stopped, exit 124, and OUT keeps the rows measured so far, its "complete" false), COMMIT (the commit to record where the checkout has no .git; default
# `git rev-parse HEAD`).
#
# The virtual environment: `python -m venv`; where that fails (Debian and Ubuntu without
# python3-venv), virtualenv where it is installed, else `python -m venv --without-pip` and pip from
# its wheel (the wheelhouse's, or one the system's pip downloads). The dependencies are the wheel's
# own less imageio-ffmpeg (68 MB of ffmpeg for MP4 export, which the benchmark never runs), and
# flip-evaluator where pip finds a wheel of it (none for aarch64 Linux: FLIP is then skipped, and
# the table and the JSON say so). The table goes to stdout, the JSON to OUT.
set -euo pipefail

usage() { sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; }
die() { echo "gpu.sh: $*" >&2; exit 1; }

allow=()
download=""
for_python=""
for_arch=""
bench_args=()
while [ $# -gt 0 ]; do
    case "$1" in
        --allow-software) allow=(--allow-software) ;;
        --download-wheels) [ $# -ge 2 ] || die "--download-wheels needs a folder"; download=$2; shift ;;
        --for-python) [ $# -ge 2 ] || die "--for-python needs a version (3.12)"; for_python=$2; shift ;;
        --for-arch) [ $# -ge 2 ] || die "--for-arch needs x86_64 or aarch64"; for_arch=$2; shift ;;
        -h | --help) usage; exit 0 ;;
        --) shift; bench_args=("$@"); break ;;
        *) die "unknown option $1 (see --help)" ;;
    esac
    shift
done

root=$(cd "$(dirname "$0")/.." && pwd)
SIZES=${SIZES:-"1920x1080 3840x2160"}
PRESETS=${PRESETS:-"seed low medium high reference"}
OUT=${OUT:-$root/benchmarks/results/bench-gpu.json}
case "$OUT" in /*) ;; *) OUT="$PWD/$OUT" ;; esac   # the bench runs from another folder
[ -d "$OUT" ] && OUT="$OUT/bench-gpu.json"
PYTHON=${PYTHON:-python3}
TIMEOUT=${TIMEOUT:-1800}
case "$TIMEOUT" in '' | *[!0-9]* | 0) die "TIMEOUT=$TIMEOUT is not a whole number of seconds above 0" ;; esac
command -v "$PYTHON" >/dev/null || die "no $PYTHON: install Python 3.11 or later, or name one with PYTHON="
# wgpu 0.32 needs Python 3.11 (pyproject.toml's requires-python): checked first, with the way out
# (an installed 3.11 or later by name, else how to get one), not after the install has failed.
if ! "$PYTHON" -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null; then
    have=$("$PYTHON" -c 'import sys; print("%d.%d" % sys.version_info[:2])' 2>/dev/null || echo "unknown")
    newer=""
    for v in 3.13 3.12 3.11; do command -v "python$v" >/dev/null && { newer="python$v"; break; }; done
    if [ -n "$newer" ]; then
        die "$PYTHON is Python $have; wgpu-lattice needs 3.11 or later (wgpu 0.32 does): run again with PYTHON=$newer"
    fi
    die "$PYTHON is Python $have; wgpu-lattice needs 3.11 or later (wgpu 0.32 does): install one (Ubuntu 22.04:" \
        "apt-get install python3.11 python3.11-venv; or uv python install 3.11) and run again with PYTHON=python3.11"
fi
start=$SECONDS
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
venv=${VENV:-$work/venv}
py="$venv/bin/python"

if [ -n "${WHEELHOUSE:-}" ]; then
    [ -d "$WHEELHOUSE" ] || die "WHEELHOUSE=$WHEELHOUSE is not a folder"
    WHEELHOUSE=$(cd "$WHEELHOUSE" && pwd)
    # The wheelhouse alone: no index, and no pip configuration that names one.
    export PIP_NO_INDEX=1 PIP_FIND_LINKS="$WHEELHOUSE" PIP_CONFIG_FILE=/dev/null
fi
export PIP_DISABLE_PIP_VERSION_CHECK=1

# pip into a virtual environment made without it, from a pip wheel run as pip itself.
bootstrap_pip() {
    local wheel=""
    if [ -n "${WHEELHOUSE:-}" ]; then
        wheel=$(ls "$WHEELHOUSE"/pip-*.whl 2>/dev/null | tail -n 1 || true)
    elif "$PYTHON" -m pip --version >/dev/null 2>&1; then
        "$PYTHON" -m pip download -q --no-deps -d "$work/pip" pip >/dev/null 2>&1 || true
        wheel=$(ls "$work"/pip/pip-*.whl 2>/dev/null | tail -n 1 || true)
    fi
    [ -n "$wheel" ] && "$py" "$wheel/pip" install -q "$wheel"
}

made=""
make_venv() {
    made="reused"
    [ -x "$py" ] && "$py" -m pip --version >/dev/null 2>&1 && return 0
    rm -rf "$venv"
    made="$PYTHON -m venv"
    "$PYTHON" -m venv "$venv" >"$work/venv.log" 2>&1 && return 0
    rm -rf "$venv"
    made="virtualenv"
    if "$PYTHON" -m virtualenv --version >/dev/null 2>&1; then
        "$PYTHON" -m virtualenv -q "$venv" && return 0
    elif command -v virtualenv >/dev/null; then
        virtualenv -q -p "$PYTHON" "$venv" && return 0
    fi
    rm -rf "$venv"
    made="$PYTHON -m venv --without-pip, and pip from its wheel"
    "$PYTHON" -m venv --without-pip "$venv" >>"$work/venv.log" 2>&1 && bootstrap_pip && return 0
    local said nopip
    said=$(grep -m1 -v '^$' "$work/venv.log" 2>/dev/null || echo "no message")
    nopip="give WHEELHOUSE=, which --download-wheels fills, or install python3-venv or python3-pip"
    [ -n "${WHEELHOUSE:-}" ] && nopip="$WHEELHOUSE holds none: --download-wheels puts one there"
    die "cannot make a virtual environment with pip: $PYTHON -m venv failed ($said), there is no virtualenv," \
        "and no pip wheel for one made --without-pip ($nopip)"
}

make_venv
pip=("$py" -m pip install -q)
echo "gpu.sh: virtual environment $venv ($made; $("$py" --version)), $((SECONDS - start)) s" >&2

# The wheel, built offline from what the venv has: [build-system] requires, then pip wheel
# without build isolation, from a copy of what the wheel is made of (no build/ left in the checkout).
build_reqs=$("$py" -c 'import re, sys; t = open(sys.argv[1]).read()
print(" ".join(re.findall(r"\"([^\"]+)\"", re.search(r"\[build-system\][^\[]*?requires\s*=\s*\[([^\]]*)\]", t).group(1))))' \
    "$root/pyproject.toml")
# shellcheck disable=SC2086  # a list of requirements
"${pip[@]}" $build_reqs wheel || die "cannot install the build requirements ($build_reqs wheel)"
mkdir -p "$work/src" "$work/dist"
cp -R "$root/pyproject.toml" "$root/README.md" "$root/LICENSE" "$root/wgpu_lattice" "$root/wgsl" "$work/src/"
find "$work/src" -name __pycache__ -prune -exec rm -rf {} +
"$py" -m pip wheel -q --no-deps --no-build-isolation -w "$work/dist" "$work/src" >"$work/build.log" 2>&1 \
    || { cat "$work/build.log" >&2; die "the project's wheel did not build"; }
wheel=$(ls "$work"/dist/wgpu_lattice-*.whl)

# What the bench installs: the wheel's requirements less imageio-ffmpeg, and flip-evaluator.
mapfile -t reqs < <("$py" - "$wheel" <<'EOF'
import re, sys, zipfile
from email.parser import HeaderParser
with zipfile.ZipFile(sys.argv[1]) as z:
    meta = HeaderParser().parsestr(z.read(next(n for n in z.namelist() if n.endswith(".dist-info/METADATA"))).decode())
for req in meta.get_all("Requires-Dist") or []:
    spec, _, marker = req.partition(";")
    name = re.match(r"[A-Za-z0-9._-]*", spec.strip()).group().lower().replace("_", "-")
    if name == "imageio-ffmpeg":
        continue
    if "extra ==" not in marker:
        print(req)
    elif name == "flip-evaluator" and 'extra == "accuracy"' in marker:
        print("FLIP " + spec.strip())
EOF
)
flip=""
deps=()
for r in "${reqs[@]}"; do
    case "$r" in "FLIP "*) flip=${r#FLIP } ;; *) deps+=("$r") ;; esac
done

if [ -n "$download" ]; then
    mkdir -p "$download"
    target=()
    if [ -n "$for_python$for_arch" ]; then
        arch=${for_arch:-$(uname -m)}
        target=(--only-binary=:all: --implementation cp --python-version "${for_python:-$("$py" -c 'import sys; print("%d.%d" % sys.version_info[:2])')}")
        for n in $(seq 17 39); do target+=(--platform "manylinux_2_${n}_$arch"); done
        target+=(--platform "manylinux2014_$arch" --platform "manylinux1_$arch" --platform "linux_$arch")
    fi
    # Each requirement whatever its marker: pip would judge a python_version by this Python's.
    all=()
    for r in "${deps[@]}"; do all+=("${r%%;*}"); done
    # shellcheck disable=SC2086  # a list of requirements
    "$py" -m pip download -q -d "$download" ${target[@]+"${target[@]}"} pip $build_reqs wheel "${all[@]}" \
        || die "pip download failed"
    if [ -n "$flip" ] && ! "$py" -m pip download -q -d "$download" ${target[@]+"${target[@]}"} "$flip" \
        >"$work/flip.log" 2>&1; then
        echo "gpu.sh: no wheel of $flip for this target: FLIP will be skipped there" >&2
    fi
    echo "gpu.sh: $(ls "$download"/*.whl | wc -l) wheels in $download ($(du -sh "$download" | cut -f1)); on the GPU machine:" >&2
    echo "gpu.sh:   WHEELHOUSE=$download bash benchmarks/gpu.sh" >&2
    exit 0
fi

# (pip's conflict warning would name the imageio-ffmpeg left out)
"${pip[@]}" --no-warn-conflicts --no-deps --force-reinstall "$wheel" || die "cannot install $wheel"
"${pip[@]}" --no-warn-conflicts "${deps[@]}" || die "cannot install the wheel's requirements${WHEELHOUSE:+ from $WHEELHOUSE (make it with --download-wheels)}"
if [ -n "$flip" ] && ! "${pip[@]}" --no-warn-conflicts "$flip" >"$work/flip.log" 2>&1; then
    echo "gpu.sh: no wheel of $flip for this machine: FLIP skipped ($(grep -m1 ERROR "$work/flip.log" || echo 'pip failed'))" >&2
fi
echo "gpu.sh: installed, $((SECONDS - start)) s" >&2

commit=${COMMIT:-$(git -C "$root" rev-parse HEAD 2>/dev/null || true)}
dirty=()
if [ -z "${COMMIT:-}" ] && [ -n "$commit" ]; then
    changes=$(git -C "$root" status --porcelain --untracked-files=no 2>/dev/null || true)
    dirty=(--dirty "$([ -n "$changes" ] && echo yes || echo no)")
fi
# The NVIDIA driver's Vulkan ICD where a container mounts it outside the loader's search path.
if [ -z "${VK_DRIVER_FILES:-}${VK_ICD_FILENAMES:-}" ] \
    && ! ls /etc/vulkan/icd.d/*nvidia*.json /usr/share/vulkan/icd.d/*nvidia*.json >/dev/null 2>&1; then
    for icd in /usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json /usr/local/nvidia/icd.d/nvidia_icd.json; do
        if [ -f "$icd" ]; then
            export VK_DRIVER_FILES=$icd
            echo "gpu.sh: VK_DRIVER_FILES=$icd (the NVIDIA Vulkan driver, outside the loader's folders)" >&2
            break
        fi
    done
fi
limit=()
if command -v timeout >/dev/null; then
    limit=(timeout --kill-after=15 "$TIMEOUT")
else
    echo "gpu.sh: no timeout command here (coreutils): the benchmark runs without TIMEOUT" >&2
fi
status=0
# shellcheck disable=SC2086  # word splitting of the sizes and presets
(cd "$work" && ${limit[@]+"${limit[@]}"} "$py" "$root/benchmarks/gpu.py" --sizes $SIZES --presets $PRESETS --out "$OUT" \
    ${commit:+--commit "$commit"} ${dirty[@]+"${dirty[@]}"} ${allow[@]+"${allow[@]}"} \
    ${bench_args[@]+"${bench_args[@]}"}) || status=$?
if [ "$status" -eq 124 ] || [ "$status" -eq 137 ]; then
    echo "gpu.sh: the benchmark ran past TIMEOUT=$TIMEOUT s and was stopped; $OUT keeps the rows it finished" >&2
fi
echo "gpu.sh: $((SECONDS - start)) s in all" >&2
exit $status
