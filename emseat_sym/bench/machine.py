"""The machine a bench ran on: processor, load, platform, tool versions, build options.

Examples
--------
>>> m = machine_info()
>>> {"cpu", "cores", "compiler_version", "cflags"} <= set(m)
True
"""

from __future__ import annotations

import os
import platform

from emseat_sym.backends.loop_io import MAPACCUM_BASE
from emseat_sym.bench.batch import thread_count
from emseat_sym.toolchain.compiler import DEFAULT_CFLAGS
from emseat_sym.toolchain.versions import tool_versions

__all__ = ["machine_info"]


def _cpu_name() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return cpu


def machine_info() -> dict:
    """The ``machine`` part of the bench result (call it first: the load is the machine's).

    Returns
    -------
    dict
        ``cpu``, ``cores``, ``loadavg_1_5_15min``, ``threads_available``, ``platform``,
        ``python``, the versions of :func:`~emseat_sym.toolchain.versions.tool_versions`
        (``casadi``, ``numpy``, ``scipy``, ``control``, ``sympy``, ``compiler``,
        ``compiler_version``), ``cflags``, ``cse`` and ``mapaccum_base``.
    """
    try:
        load = [round(x, 2) for x in os.getloadavg()]
    except (AttributeError, OSError):  # not on Unix
        load = None
    return {
        "cpu": _cpu_name(),
        "cores": os.cpu_count(),
        "loadavg_1_5_15min": load,
        "threads_available": thread_count(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        **tool_versions(("casadi", "numpy", "scipy", "control", "sympy")),
        "cflags": list(DEFAULT_CFLAGS),
        "cse": True,
        "mapaccum_base": MAPACCUM_BASE,
    }
