"""The machine a run or a benchmark ran on, as one line: wall-clock seconds compare only within one machine."""

from __future__ import annotations

import os
import platform

__all__ = ["cpu_name"]


def cpu_name() -> str:
    """The CPU's model name and SIMD flags from ``/proc/cpuinfo`` (Linux), else ``platform.processor()``."""
    try:
        with open("/proc/cpuinfo") as f:
            info = f.read()
    except OSError:
        return platform.processor() or platform.machine()
    name = next((line.split(":", 1)[1].strip() for line in info.splitlines() if line.startswith("model name")), "?")
    flags = next((line.split(":", 1)[1].split() for line in info.splitlines() if line.startswith("flags")), [])
    simd = ", ".join(f"{flag} {'yes' if flag in flags else 'no'}" for flag in ("avx2", "avx512f"))
    return f"{name} ({simd}; {os.cpu_count()} logical CPUs)"
