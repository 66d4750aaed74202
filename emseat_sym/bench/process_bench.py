"""Whole-process timings of what a user waits for: ``emseat derive``, ``emseat reproduce``
and ``import emseat_sym``, each in a fresh Python process.

Every command runs as ``python -m emseat_sym.cli ...`` with this package first on the
path and ``EMSEAT_CACHE_DIR`` pointing at a temporary folder, so the user's own cache is
neither used nor touched:

- *derive*: uncached runs each get a new, empty cache folder; cached runs reuse the
  folder the last uncached run filled.
- *study*: a cold ``emseat reproduce`` starts from an empty cache folder (no derivation,
  no compiled loop), warm runs reuse the folder a cold run filled; each writes into a
  temporary ``--out``. A third row repeats the warm runs with the figure cache switched
  off (``EMSEAT_FIGURE_CACHE=0``), alternating with them, so that what the figure cache
  saves is read off side by side.
- *whatif*: after one ``emseat reproduce`` has filled a cache folder, the exact repeat,
  the same study with one parameter changed (``--set m_s=...``, a new value each time)
  and with a new road seed (``--seed ...``), alternating, as ratios to the repeat;
- *cold*: ``emseat reproduce`` on an empty cache folder, each followed by its exact
  repeat, as the ratio of the two;
- *retune*: after one ``emseat sweep --retune`` has filled a cache folder (the derivation
  and every law's compiled lane run), the sweep over two values of m_s new to it, each
  followed by its exact repeat: what a grid point that was never designed costs;
- *codegen*: ``emseat codegen --out`` into a new folder each time, after one ``emseat
  derive`` filled the cache folder (the derivation is read, every controller and loop is
  printed again): its CPU seconds are what the goal judges;
- *import*: ``import emseat_sym`` timed with ``perf_counter`` inside the child, next to
  the wall time of the whole child and of a bare interpreter.

The children run as a user's Python does, reading and writing the package's bytecode
(``__pycache__``): an environment that sets ``PYTHONDONTWRITEBYTECODE`` (some containers
and CI images do) would otherwise have every child compile the package's sources again,
a few tenths of a second a process that no user waits for. The bytecode is written once,
before the first timing (:func:`compile_package`).

Each timing keeps the wall seconds of the child (until it exits) and the CPU seconds of
the child and of every process it started (``RUSAGE_CHILDREN``): on Linux the bench is,
while it times a command, the reaper of the processes that command leaves behind
(``PR_SET_CHILD_SUBREAPER``), such as the server ``emseat reproduce`` forks its figure
workers from, and waits for them before the next timing, so their CPU counts and they
take no core from it. On a shared machine, wall ≫ CPU means the command waited for a
core, not that it worked more.

Examples
--------
>>> r = time_command(["-c", "pass"], env={})
>>> r["wall_s"] > 0 and r["cpu_s"] >= 0 and r["returncode"] == 0
True
>>> ratio(2.0, 0.5)
4.0
>>> ratio(1.0, None) is None
True
"""

from __future__ import annotations

import compileall
import contextlib
import os
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from functools import lru_cache
from pathlib import Path

import numpy as np

from emseat_sym.cache import CACHE_ENV_VAR
from emseat_sym.errors import EmseatError
from emseat_sym.limits import linux_prctl

__all__ = ["FIGURE_CACHE_ENV_VAR", "WHATIF_MASS", "WHATIF_SEED", "compile_package",
           "time_command", "ratio",
           "summarise", "derive_section", "study_section", "whatif_section", "cold_section",
           "retune_section", "codegen_section", "import_section", "RETUNE_MASSES"]

FIGURE_CACHE_ENV_VAR = "EMSEAT_FIGURE_CACHE"
"""Environment variable that switches the figure cache off when ``0``."""

WHATIF_MASS = 76.0
"""Seat and occupant mass m_s (kg) of the first changed-parameter study (the next ones
add 1 kg each, so every one is new to the cache; the paper's is 80 kg)."""

WHATIF_SEED = 5
"""Road seed of the first new-seed study (the next ones add 1; the default seed is 0)."""

RETUNE_MASSES = (71.0, 73.0)
"""The m_s grid (kg) of the first timed retuned sweep (the next ones add 0.5 kg to each,
so every point is new to the cache)."""

_ROOT = Path(__file__).resolve().parents[2]  # the folder holding the emseat_sym package
_CLI = ["-m", "emseat_sym.cli"]
_IMPORT_SNIPPET = ("import time; t = time.perf_counter(); import emseat_sym; "
                   "print(time.perf_counter() - t)")


_PR_SET_CHILD_SUBREAPER = 36
ORPHAN_WAIT_S = 30.0
"""How long a timing waits for the processes a command left behind before it ends them."""


def _child_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _reaper(on: bool) -> bool:
    """Be (or stop being) the parent of this process's orphaned descendants (Linux, with
    ``/proc`` to find them); whether it is."""
    return os.path.isdir("/proc") and linux_prctl(_PR_SET_CHILD_SUBREAPER, on) and on


def _children() -> set[int]:
    """The pids whose parent is this process (from ``/proc``)."""
    me, out = os.getpid(), set()
    for entry in os.scandir("/proc"):
        if not entry.name.isdigit():
            continue
        try:
            stat = Path(entry.path, "stat").read_text()
        except OSError:        # it ended meanwhile
            continue
        if int(stat.rsplit(")", 1)[1].split()[1]) == me:
            out.add(int(entry.name))
    return out


def _reap(before: set[int]) -> None:
    """Wait for the processes a command left behind (now children of this one), killing
    them after :data:`ORPHAN_WAIT_S` (and leaving one that will not go 5 s later); their
    CPU is then in ``RUSAGE_CHILDREN``."""
    deadline = time.monotonic() + ORPHAN_WAIT_S
    while left := _children() - before:
        late = time.monotonic() - deadline
        if late > 5.0:
            return
        for pid in left:
            if late > 0:
                with contextlib.suppress(ProcessLookupError, PermissionError):
                    os.kill(pid, signal.SIGKILL)
            with contextlib.suppress(ChildProcessError):
                os.waitpid(pid, os.WNOHANG)
        time.sleep(0.05)


@lru_cache(maxsize=1)
def compile_package() -> None:
    """Write the bytecode of the package's modules that lack it, once per bench (quietly;
    a read-only install is left as it is)."""
    compileall.compile_dir(str(_ROOT / "emseat_sym"), quiet=2)


def _env(extra: dict) -> dict:
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)     # Python's default: bytecode is kept
    env["PYTHONPATH"] = os.pathsep.join([str(_ROOT)] + ([env["PYTHONPATH"]]
                                                      if env.get("PYTHONPATH") else []))
    env.update(extra)
    return env


def time_command(args, env: dict, timeout: float = 600.0) -> dict:
    """Run ``python ARGS`` once: ``{"wall_s", "cpu_s", "returncode", "stdout"}``.

    A command that fails raises :class:`~emseat_sym.errors.EmseatError` with the last
    line of its stderr.
    """
    compile_package()
    reaper = _reaper(True)
    before = _children() if reaper else set()
    c0, t0 = _child_cpu(), time.perf_counter()
    try:
        proc = subprocess.run([sys.executable, *args], env=_env(env), capture_output=True,
                              text=True, timeout=timeout)
        wall = time.perf_counter() - t0
    finally:
        if reaper:
            _reap(before)
            _reaper(False)   # orphans of anything else go to init again
    cpu = _child_cpu() - c0
    if proc.returncode != 0:
        tail = (proc.stderr.strip().splitlines() or ["(no output)"])[-1]
        raise EmseatError(f"bench: `python {' '.join(args)}` exited with "
                          f"{proc.returncode}: {tail}")
    return {"wall_s": wall, "cpu_s": cpu, "returncode": proc.returncode,
            "stdout": proc.stdout}


def ratio(slow: float | None, fast: float | None) -> float | None:
    """``slow / fast``, or None if either is missing or ``fast`` is not positive."""
    if slow is None or fast is None or fast <= 0:
        return None
    return slow / fast


def summarise(runs: list[dict]) -> dict:
    """Median, minimum and maximum wall seconds and the median CPU seconds of ``runs``.

    Examples
    --------
    >>> s = summarise([{"wall_s": 3.0, "cpu_s": 1.0}, {"wall_s": 1.0, "cpu_s": 0.5},
    ...                {"wall_s": 2.0, "cpu_s": 0.7}])
    >>> s["median_s"], s["min_s"], s["max_s"], s["cpu_median_s"], s["n"]
    (2.0, 1.0, 3.0, 0.7, 3)
    """
    wall = [r["wall_s"] for r in runs]
    cpu = [r["cpu_s"] for r in runs]
    return {"median_s": float(np.median(wall)), "min_s": float(np.min(wall)),
            "max_s": float(np.max(wall)), "cpu_median_s": float(np.median(cpu)),
            "times_s": [float(w) for w in wall], "n": len(runs)}


def _load() -> list[float] | None:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except (AttributeError, OSError):
        return None


def derive_section(repeat: int = 3, runner=time_command) -> dict:
    """``emseat derive`` uncached (fresh cache folder each run) and cached, ``repeat`` each.

    Returns
    -------
    dict
        ``{"command", "uncached": summary, "cached": summary, "speedup", "loadavg"}`` with
        ``speedup`` = uncached median / cached median.
    """
    load = _load()
    uncached, cached = [], []
    with tempfile.TemporaryDirectory(prefix="emseat-bench-") as tmp:
        for k in range(repeat):
            cache = Path(tmp, f"cache{k}")
            uncached.append(runner([*_CLI, "derive"], {CACHE_ENV_VAR: str(cache)}))
        for _ in range(repeat):
            cached.append(runner([*_CLI, "derive"], {CACHE_ENV_VAR: str(cache)}))
    u, c = summarise(uncached), summarise(cached)
    return {"command": "emseat derive", "uncached": u, "cached": c,
            "speedup": ratio(u["median_s"], c["median_s"]), "loadavg": [load, _load()]}


def study_section(cold: int = 2, warm: int = 3, runner=time_command) -> dict:
    """``emseat reproduce --quiet`` cold (empty cache folder) and warm, into a temporary
    ``--out``; warm again with the figure cache off, each such run right after a warm one.

    Returns
    -------
    dict
        ``{"command", "cold", "warm", "warm_no_figure_cache": summary, "speedup",
        "figure_cache_speedup", "loadavg"}`` with ``speedup`` = cold median / warm
        median and ``figure_cache_speedup`` = warm without / warm with the figure cache.
    """
    load = _load()
    cold_runs, warm_runs, plain_runs = [], [], []
    with tempfile.TemporaryDirectory(prefix="emseat-bench-") as tmp:
        for k in range(cold):
            cache, out = Path(tmp, f"cache{k}"), Path(tmp, f"out{k}")
            cold_runs.append(runner([*_CLI, "reproduce", "--quiet", "--out", str(out)],
                                    {CACHE_ENV_VAR: str(cache)}))
            if k + 1 < cold:  # keep the last filled folder for the warm runs only
                shutil.rmtree(out, ignore_errors=True)
        args = [*_CLI, "reproduce", "--quiet", "--out", str(out)]
        for _ in range(warm):
            warm_runs.append(runner(args, {CACHE_ENV_VAR: str(cache)}))
            plain_runs.append(runner(args, {CACHE_ENV_VAR: str(cache),
                                            FIGURE_CACHE_ENV_VAR: "0"}))
    c, w, p = summarise(cold_runs), summarise(warm_runs), summarise(plain_runs)
    return {"command": "emseat reproduce --quiet --out TMP", "cold": c, "warm": w,
            "warm_no_figure_cache": p, "speedup": ratio(c["median_s"], w["median_s"]),
            "figure_cache_speedup": ratio(p["median_s"], w["median_s"]),
            "loadavg": [load, _load()]}


def _reproduce(out: Path) -> list[str]:
    return [*_CLI, "reproduce", "--quiet", "--out", str(out)]


def whatif_section(repeat: int = 2, runner=time_command) -> dict:
    """What a user changing one thing waits for: ``emseat reproduce --quiet`` after a
    study (its cache folder filled by one untimed run), ``repeat`` times each of the
    exact repeat, one changed parameter (m_s from :data:`WHATIF_MASS`) and a new road
    seed (from :data:`WHATIF_SEED`), in turn, all on the same cache folder and ``--out``.

    Returns
    -------
    dict
        ``{"command", "repeat", "parameter", "seed": summary, "changes",
        "parameter_over_repeat", "seed_over_repeat", "loadavg"}``; ``changes`` lists
        the options of each changed run.
    """
    load = _load()
    same, param, seed = [], [], []
    changes = {"parameter": [], "seed": []}
    with tempfile.TemporaryDirectory(prefix="emseat-bench-") as tmp:
        env, args = {CACHE_ENV_VAR: str(Path(tmp, "cache"))}, _reproduce(Path(tmp, "out"))
        runner(args, env)                                   # the study the changes follow
        for k in range(repeat):
            same.append(runner(args, env))
            changes["parameter"].append(["--set", f"m_s={WHATIF_MASS + k:g}"])
            param.append(runner(args + changes["parameter"][-1], env))
            changes["seed"].append(["--seed", str(WHATIF_SEED + k)])
            seed.append(runner(args + changes["seed"][-1], env))
    r, p, s = summarise(same), summarise(param), summarise(seed)
    return {"command": "emseat reproduce --quiet --out TMP", "repeat": r, "parameter": p,
            "seed": s, "changes": changes,
            "parameter_over_repeat": ratio(p["median_s"], r["median_s"]),
            "seed_over_repeat": ratio(s["median_s"], r["median_s"]),
            "loadavg": [load, _load()]}


def cold_section(repeat: int = 2, runner=time_command) -> dict:
    """``emseat reproduce --quiet`` on a fresh, empty cache folder (nothing derived,
    compiled, measured or drawn), each run followed by its exact repeat on the folder it
    filled, ``repeat`` times.

    Returns
    -------
    dict
        ``{"command", "fresh", "repeat": summary, "fresh_over_repeat", "loadavg"}``.
    """
    load = _load()
    fresh, same = [], []
    with tempfile.TemporaryDirectory(prefix="emseat-bench-") as tmp:
        for k in range(repeat):
            env, args = {CACHE_ENV_VAR: str(Path(tmp, f"cache{k}"))}, _reproduce(
                Path(tmp, f"out{k}"))
            fresh.append(runner(args, env))
            same.append(runner(args, env))
    f, r = summarise(fresh), summarise(same)
    return {"command": "emseat reproduce --quiet --out TMP", "fresh": f, "repeat": r,
            "fresh_over_repeat": ratio(f["median_s"], r["median_s"]),
            "loadavg": [load, _load()]}


def retune_section(repeat: int = 2, runner=time_command) -> dict:
    """What widening a retuned grid costs: ``emseat sweep --retune --seeds 1`` over the two
    values of :data:`RETUNE_MASSES` (new to the cache: each of ``repeat`` sweeps moves them
    by 0.5 kg), each followed by its exact repeat, after one untimed retuned sweep at the
    paper's m_s filled the cache folder.

    Returns
    -------
    dict
        ``{"command", "points", "new_points", "repeat": summary, "new_over_repeat",
        "grids", "loadavg"}``; ``grids`` lists each timed sweep's ``--grid``.
    """
    load = _load()
    new, same, grids = [], [], []
    with tempfile.TemporaryDirectory(prefix="emseat-bench-") as tmp:
        env = {CACHE_ENV_VAR: str(Path(tmp, "cache"))}

        def sweep(grid: str, out: str) -> list[str]:
            return [*_CLI, "sweep", "--retune", "--seeds", "1", "--quiet", "--no-plots",
                    "--grid", grid, "--out", str(Path(tmp, out))]
        runner(sweep("m_s=80", "first"), env)        # the compiled loops the sweeps load
        for k in range(repeat):
            grids.append("m_s=" + ",".join(f"{m + 0.5 * k:g}" for m in RETUNE_MASSES))
            new.append(runner(sweep(grids[-1], f"new{k}"), env))
            same.append(runner(sweep(grids[-1], f"again{k}"), env))
    n, r = summarise(new), summarise(same)
    return {"command": "emseat sweep --retune --seeds 1 --quiet --no-plots --grid GRID "
                       "--out TMP", "points": len(RETUNE_MASSES), "new_points": n,
            "repeat": r, "new_over_repeat": ratio(n["median_s"], r["median_s"]),
            "grids": grids, "loadavg": [load, _load()]}


def codegen_section(repeat: int = 2, runner=time_command) -> dict:
    """``emseat codegen --out TMP/generatedK`` ``repeat`` times, after one untimed ``emseat
    derive`` on the same cache folder.

    Returns
    -------
    dict
        ``{"command", "codegen": summary, "loadavg"}``.
    """
    load = _load()
    runs = []
    with tempfile.TemporaryDirectory(prefix="emseat-bench-") as tmp:
        env = {CACHE_ENV_VAR: str(Path(tmp, "cache"))}
        runner([*_CLI, "derive"], env)                     # the derivation codegen reads
        for k in range(repeat):
            runs.append(runner([*_CLI, "codegen", "--out", str(Path(tmp, f"generated{k}"))],
                               env))
    return {"command": "emseat codegen --out TMP", "codegen": summarise(runs),
            "loadavg": [load, _load()]}


def import_section(repeat: int = 5, runner=time_command) -> dict:
    """``import emseat_sym`` in a fresh interpreter, ``repeat`` times.

    Returns
    -------
    dict
        ``{"median_s", ...}`` of the import itself (``perf_counter`` in the child), with
        ``process`` (the whole child's wall and CPU time) and ``bare_interpreter``
        (``python -c pass``) for comparison.
    """
    imports, processes, bare = [], [], []
    with tempfile.TemporaryDirectory(prefix="emseat-bench-") as tmp:
        env = {CACHE_ENV_VAR: tmp}
        for _ in range(repeat):
            r = runner(["-c", _IMPORT_SNIPPET], env)
            processes.append(r)
            imports.append({"wall_s": float(r["stdout"].strip().splitlines()[-1]),
                            "cpu_s": 0.0})
            bare.append(runner(["-c", "pass"], env))
    out = summarise(imports)
    del out["cpu_median_s"]  # not measured inside the child
    out["process"] = summarise(processes)
    out["bare_interpreter"] = summarise(bare)
    return out
