"""What the GPU benchmark (gpu.py) records of the machine: nvidia-smi's view of each GPU, its
clocks, load, power and clock-limit reasons sampled while a timed part runs, the CPU and its load,
and, where Vulkan finds no GPU, the causes of that actually seen here (not every cause there is).
"""

from __future__ import annotations

import csv
import ctypes
import glob
import os
import platform
import shutil
import statistics
import subprocess
import time

ICD_DIRS = ("/etc/vulkan/icd.d", "/usr/share/vulkan/icd.d", "/usr/local/share/vulkan/icd.d")
# Where NVIDIA's container toolkit puts the driver's files when it mounts them elsewhere.
NVIDIA_ICD_ELSEWHERE = ("/usr/local/nvidia/share/vulkan/icd.d", "/usr/local/nvidia/icd.d")
GPU_FIELDS = (
    "index", "name", "driver_version", "memory.total", "memory.used", "pstate", "clocks.sm", "clocks.mem",
    "clocks.max.sm", "clocks.max.mem", "power.draw", "power.limit", "temperature.gpu", "mig.mode.current",
    "compute_cap", "pci.bus_id",
)  # fmt: skip
SAMPLED_FIELDS = ("index", "clocks.sm", "clocks.mem", "utilization.gpu", "power.draw", "temperature.gpu")
# Why the clocks are below their maximum, as a bit mask: drivers from 535 name the field
# clocks_event_reasons, older ones clocks_throttle_reasons. The bits are NVML's.
REASON_FIELDS = ("clocks_event_reasons.active", "clocks_throttle_reasons.active")
REASON_BITS = {
    0x1: "gpu_idle", 0x2: "applications_clocks_setting", 0x4: "sw_power_cap", 0x8: "hw_slowdown",
    0x10: "sync_boost", 0x20: "sw_thermal_slowdown", 0x40: "hw_thermal_slowdown",
    0x80: "hw_power_brake_slowdown", 0x100: "display_clock_setting",
}  # fmt: skip
# Reasons that mean the figures were taken below the clocks the GPU can hold: a row sampled with
# one of these is flagged in the table.
SLOWDOWNS = frozenset(REASON_BITS.values()) - {"gpu_idle", "applications_clocks_setting", "display_clock_setting"}


# --- nvidia-smi ------------------------------------------------------------------------------


def nvidia_smi(*args: str) -> tuple[bool, str]:
    """(whether it answered, its output or why not)."""
    exe = shutil.which("nvidia-smi")
    if exe is None:
        return False, "not found"
    try:
        proc = subprocess.run([exe, *args], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired) as e:
        return False, f"failed ({e})"
    if proc.returncode != 0:
        said = (proc.stdout + proc.stderr).strip().splitlines()
        return False, f"exit status {proc.returncode}" + (f": {said[0]}" if said else "")
    return True, proc.stdout.strip()


def smi_value(text: str) -> str | None:
    text = text.strip()
    return None if text in ("", "[N/A]", "N/A", "[Not Supported]", "Not Supported") else text


def query_gpus(fields=GPU_FIELDS) -> list[dict] | None:
    """nvidia-smi's figures of each GPU, None without nvidia-smi; a field the driver does not know
    is None (each is asked alone when the whole query fails)."""
    ok, out = nvidia_smi(f"--query-gpu={','.join(fields)}", "--format=csv,noheader,nounits")
    if ok:
        return [dict(zip(fields, map(smi_value, row), strict=False)) for row in csv.reader(out.splitlines())]
    if out == "not found":
        return None
    columns = {}
    for field in fields:
        ok, out = nvidia_smi(f"--query-gpu={field}", "--format=csv,noheader,nounits")
        columns[field] = [smi_value(line) for line in out.splitlines()] if ok else []
    count = max(map(len, columns.values()), default=0)
    return [{f: (v[i] if i < len(v) else None) for f, v in columns.items()} for i in range(count)]


def reason_field() -> str | None:
    """The clock-reasons field this driver answers (REASON_FIELDS), or None."""
    for field in REASON_FIELDS:
        if nvidia_smi(f"--query-gpu={field}", "--format=csv,noheader")[0]:
            return field
    return None


def reasons(mask: str | None) -> list[str]:
    """The names of the bits set in nvidia-smi's mask ("0x0000000000000004"); [] for none."""
    try:
        bits = int(mask, 16) if mask else 0
    except ValueError:
        return [f"unreadable mask {mask!r}"]
    return [name for bit, name in REASON_BITS.items() if bits & bit] + (
        [f"unknown bits {bits & ~sum(REASON_BITS):#x}"] if bits & ~sum(REASON_BITS) else []
    )


class ClockSampler:
    """nvidia-smi's clocks, load, power and clock-limit reasons every 100 ms while the block
    runs (no samples without nvidia-smi), and the machine's load over the same time."""

    def __init__(self, reason: str | None = None):
        self.fields = SAMPLED_FIELDS + ((reason,) if reason else ())

    def __enter__(self):
        exe = shutil.which("nvidia-smi")
        self.proc = None
        self.cpu = CpuUse()
        if exe is not None:
            cmd = [exe, f"--query-gpu={','.join(self.fields)}", "--format=csv,noheader,nounits", "-lms", "100"]
            self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        return self

    def __exit__(self, *exc):
        self.cpu_during = self.cpu.done()
        self.samples = None
        if self.proc is None:
            return
        self.proc.terminate()
        try:
            out, _ = self.proc.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            out, _ = self.proc.communicate()
        self.samples = [
            dict(zip(self.fields, map(smi_value, row), strict=False)) for row in csv.reader(out.splitlines())
        ]

    def summary(self) -> dict | None:
        """Per GPU index: the number of samples, per field the median and the largest, and the
        clock-limit reasons seen with the samples that had each; None without nvidia-smi."""
        if self.samples is None:
            return None
        out: dict[str, list] = {}
        for s in self.samples:
            out.setdefault(s.get("index") or "0", []).append(s)
        result = {}
        for index, rows in out.items():
            fields = {}
            for f in SAMPLED_FIELDS[1:]:
                values = [float(r[f]) for r in rows if r.get(f) is not None and _is_number(r[f])]
                fields[f] = {"median": statistics.median(values), "max": max(values)} if values else None
            result[index] = {"samples": len(rows), **fields, "clock_reasons": self._reasons(rows)}
        return result

    def _reasons(self, rows) -> dict | None:
        if len(self.fields) == len(SAMPLED_FIELDS):
            return None  # the driver answers neither reasons field
        seen: dict[str, int] = {}
        for r in rows:
            for name in reasons(r.get(self.fields[-1])):
                seen[name] = seen.get(name, 0) + 1
        return seen


def slowed(clocks: dict | None) -> list[str]:
    """The slowdown reasons (SLOWDOWNS) any GPU's samples in a ClockSampler summary saw."""
    return sorted(
        {name for g in (clocks or {}).values() for name in (g.get("clock_reasons") or {}) if name in SLOWDOWNS}
    )


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


# --- the CPU ---------------------------------------------------------------------------------


def cpu_model() -> str:
    """The CPU's model name (/proc/cpuinfo on Linux), else what platform says."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.lower().startswith(("model name", "hardware")):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


class CpuUse:
    """The machine's load and this process's CPU time from now until done()."""

    def __init__(self):
        self.load = os.getloadavg()[0]
        self.wall, self.cpu = time.perf_counter(), time.process_time()

    def done(self) -> dict:
        wall = time.perf_counter() - self.wall
        return {
            "load_1min_before": self.load, "load_1min_after": os.getloadavg()[0], "wall_s": wall,
            "process_cpu_s": time.process_time() - self.cpu,
        }  # fmt: skip


# --- why no GPU ------------------------------------------------------------------------------


def nvidia_icds() -> list[str]:
    dirs = list(ICD_DIRS)
    for base in os.environ.get("XDG_DATA_DIRS", "").split(":"):
        if base:
            dirs.append(os.path.join(base, "vulkan", "icd.d"))
    files = [f for d in dirs for f in glob.glob(os.path.join(d, "*nvidia*.json"))]
    for var in ("VK_DRIVER_FILES", "VK_ICD_FILENAMES"):
        files += [f for f in os.environ.get(var, "").split(":") if "nvidia" in f.lower() and os.path.exists(f)]
    return sorted(set(files))


def vulkan_loader() -> bool:
    try:
        ctypes.CDLL("libvulkan.so.1")
    except OSError:
        return False
    return True


def causes_seen(gpus: list[dict] | None) -> list[str]:
    """The usual reasons Vulkan sees no NVIDIA GPU that hold here, each with what shows it."""
    causes = []
    if gpus is None and not glob.glob("/dev/nvidia[0-9]*"):
        causes.append(
            "no NVIDIA driver here (no nvidia-smi, no /dev/nvidia0): no GPU, or a container started without one"
        )
    if not vulkan_loader():
        causes.append("no libvulkan1, the Vulkan loader (libvulkan.so.1 does not load here)")
    if not nvidia_icds():
        elsewhere = [f for d in NVIDIA_ICD_ELSEWHERE for f in glob.glob(os.path.join(d, "*nvidia*.json"))]
        where = f"; one is at {elsewhere[0]}: VK_DRIVER_FILES={elsewhere[0]}" if elsewhere else ""
        causes.append(f"no NVIDIA Vulkan ICD json (nvidia_icd.json) in {', '.join(ICD_DIRS)}{where}")
    caps = os.environ.get("NVIDIA_DRIVER_CAPABILITIES")
    if caps is not None and not {"graphics", "all"} & set(caps.split(",")):
        causes.append(f"a container started without the graphics driver capability (NVIDIA_DRIVER_CAPABILITIES={caps})")
    mig = [str(g.get("mig.mode.current")) for g in gpus or [] if g.get("mig.mode.current") == "Enabled"]
    if mig:
        causes.append(f"a MIG slice, on which Vulkan does not run (MIG mode {', '.join(mig)})")
    return causes


def likely_causes(gpus: list[dict] | None) -> str:
    """causes_seen() in one line, or that none of them holds."""
    causes = causes_seen(gpus)
    if causes:
        return "; ".join(causes)
    return (
        "none of the usual ones holds (the driver answers, the Vulkan loader loads, an NVIDIA ICD json "
        "is found, the container has the graphics capability, no MIG): see `vulkaninfo --summary`"
    )


def why_no_gpu(adapters: list[str]) -> str:
    """What was seen of the GPU and its driver, and the causes seen, in one line."""
    ok, listed = nvidia_smi("-L")
    listed = "; ".join(listed.splitlines()) if ok else listed
    return (
        f"Vulkan found no GPU. nvidia-smi -L: {listed}. wgpu's adapters: {'; '.join(adapters) or 'none'}. "
        f"Causes seen: {likely_causes(query_gpus() if ok else None)}."
    )
