"""What the numbers were measured on: CPU, cores, library versions, SIMD clone choice."""

import os
import platform
import sys
import time

import cv2
import numpy as np

import lianpu

# Flags glibc's resolver needs for the x86-64-v3 clones of the hot loops (``abm`` is how
# /proc/cpuinfo names LZCNT). The FFD kernels live on avx2 and fma.
V3_FLAGS = ("avx", "avx2", "bmi1", "bmi2", "f16c", "fma", "abm", "movbe", "xsave")


def _cpuinfo():
    """(model name, set of flags) of the first CPU in /proc/cpuinfo."""
    model, flags = None, None
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                key, _, value = (part.strip() for part in line.partition(":"))
                if key == "model name" and model is None:
                    model = value
                elif key == "flags" and flags is None:
                    flags = set(value.split())
    except OSError:
        pass
    return model or platform.processor() or "unknown", flags or set()


def describe(mode):
    """dict: the machine and software the run measures."""
    model, flags = _cpuinfo()
    missing = [f for f in V3_FLAGS if f not in flags]
    return {
        "mode": mode,
        "cpu": model,
        "cores": f"{len(os.sched_getaffinity(0))} usable of {os.cpu_count()}",
        "x86-64-v3 clones": "yes (avx2, fma, ...)" if not missing
        else f"no, baseline code (missing {' '.join(missing)})",
        "threads": "1 (OpenBLAS/OMP env, cv2.setNumThreads(1); lianpu is single-threaded)",
        "python": sys.version.split()[0],
        "numpy": np.__version__,
        "opencv": cv2.__version__,
        "lianpu": f"{lianpu.__version__} ({os.path.dirname(lianpu._core.__file__)})",
        "_core built": time.strftime("%Y-%m-%d %H:%M:%S",
                                     time.localtime(os.path.getmtime(lianpu._core.__file__))),
    }
