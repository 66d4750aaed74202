"""The input fault suite: every bad input a command or the Python API is given.

One table row per scenario: the command line, the exit status it must end with, the
pattern of the first line on stderr, and (for the commands that write) an output
folder that must not exist afterwards. Hostile files (a FIFO, links to devices, nested
arrays, values of the wrong type) are made in the test's folder and named in a row by
``{name}``; ``{out}`` is the output folder. A row marked ``PROCESS`` runs as a separate
``emseat`` process, under a timeout: a file that blocks or work that is not refused
must fail the row, not hang the suite. The API table does the same for the Python
calls: the project's exception and its message, never a raw TypeError or KeyError.

A new scenario is a new row.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys

import numpy as np
import pytest

from emseat_sym.cli import main
from emseat_sym.errors import ParameterError
from emseat_sym.runs import CASES, run_cases
from emseat_sym.study.sweep_grid import sweep_runs

from test_faults import _env

PROCESS = "process"

FILES = {
    "nested.toml": "m_s = " + "[" * 5000 + "]" * 5000 + "\n",
    "nested_grid.toml": "[grid]\nm_s = " + "[" * 5000 + "]" * 5000 + "\n",
    "retune_text.toml": 'retune = "false"\n[grid]\nm_s = "70,80"\n',
    "seeds_text.toml": 'seeds = "20"\n',
    "laws_number.toml": "laws = 5\n",
    "seed_params.toml": "[params]\nseed = 4\n",
    "shallow.toml": "m_s = [[[[[[1]]]]]]\n",
}


@pytest.fixture
def hostile(tmp_path):
    """The scenario files, by name, and the output folder (not created)."""
    names = {"out": str(tmp_path / "out")}
    for name, text in FILES.items():
        (tmp_path / name).write_text(text)
        names[name.split(".")[0]] = str(tmp_path / name)
    os.mkfifo(tmp_path / "fifo")
    names["fifo"] = str(tmp_path / "fifo")
    for name, target in (("zero", "/dev/zero"), ("urandom", "/dev/urandom")):
        (tmp_path / f"{name}.toml").symlink_to(target)
        names[name] = str(tmp_path / f"{name}.toml")
    return names


# Runs per scenario of a sweep (every sweepable law in every case) and per seed of a
# study's ensemble (each of those runs in the cases the registry runs it in).
PER_POINT = len(sweep_runs()) * len(CASES)
PER_SEED = sum(len(run_cases(r)) for r in sweep_runs().values())
LAW_LIST = ", ".join(sweep_runs())

# (id, argv, exit status, first stderr line, how)
CLI_SCENARIOS = [
    # work and memory limits, counted before anything is built or run
    ("seeds-over-time", "reproduce --seeds 100000 --max-seconds 10 --max-memory 64 "
     "--out {out}", 2, rf"error: seeds = 100000 \({100000 * PER_SEED} runs of 30000 steps\) needs "
     r"about \d+ s of compute; the limit is 10 s \(raise it with --max-seconds S\)$", PROCESS),
    ("seeds-over-memory", "reproduce --seeds 100000 --out {out}", 2,
     r"needs about \d+ GiB of memory; the limit is 2 GiB", PROCESS),
    ("sweep-limits", "sweep --grid m_s=70,90 --seeds 20 --max-seconds 1 --out {out}", 2,
     rf"error: the sweep \({2 * 20 * PER_POINT} runs of 30000 steps\) needs about \d+ s of "
     r"compute; the "
     r"limit is 1 s", None),
    ("sweep-memory", "sweep --grid m_s=55:120:100000 --seeds 50 --out {out}", 2,
     rf"error: the sweep \({100000 * 50 * PER_POINT} runs of 30000 steps\) needs about "
     r"\d+ GiB of memory",
     PROCESS),
    ("traces-memory", "sweep --grid m_s=70,90 --seeds 300 --traces --out {out}", 2,
     rf"\({2 * 300 * PER_POINT} runs of 30000 steps, 5 traces each\) needs about "
     r"\d+ GiB of memory", None),
    ("grid-counted-first", "sweep --grid m_s=55:120:100000 --grid k_s=20000:30000:100000 "
     "--out {out}", 2, rf"error: the sweep has {100000 ** 2 * PER_POINT} runs; allowed at most 1e\+08$",
     PROCESS),
    # files: the sweep file has the parameter file's checks
    ("sweep-config-fifo", "sweep --sweep-config {fifo} --out {out}", 2,
     r"error: sweep file '.*fifo' cannot be read: not a regular file$", PROCESS),
    ("sweep-config-zero", "sweep --sweep-config {zero} --out {out}", 2,
     r"error: sweep file '.*zero.toml' cannot be read: not a regular file$", PROCESS),
    ("sweep-config-urandom", "sweep --sweep-config {urandom} --out {out}", 2,
     r"cannot be read: not a regular file$", PROCESS),
    ("config-fifo", "derive --config {fifo}", 2,
     r"error: config file '.*fifo' cannot be read: not a regular file$", PROCESS),
    ("config-nested", "derive --config {nested}", 2,
     r"error: config file '.*nested.toml' is not valid TOML: its values are nested too "
     r"deeply$", None),
    ("sweep-config-nested", "sweep --sweep-config {nested_grid} --out {out}", 2,
     r"is not valid TOML: its values are nested too deeply$", None),
    ("config-array", "derive --config {shallow}", 2,
     r"error: m_s = \[\[\[\[\[\[1\]\]\]\]\]\] is not a number$", None),
    # sweep files: values of the wrong type are refused, not coerced
    ("retune-text", "sweep --sweep-config {retune_text} --out {out}", 2,
     r"retune = 'false' is not allowed; true or false$", None),
    ("seeds-text", "sweep --sweep-config {seeds_text} --out {out}", 2,
     r"seeds = '20' is not allowed; give a count", None),
    ("laws-number", "sweep --sweep-config {laws_number} --out {out}", 2,
     r"laws = 5 is not allowed; give names of passive", None),
    ("seed-in-sweep-file", "sweep --grid m_s=70,80 --sweep-config {seed_params} --out {out}", 2,
     r"error: seed = 4 is not used by a sweep: road seeds are their own dimension", None),
    # grids, seeds, laws
    ("grid-twice", "sweep --grid m_s=70,80 --grid m_s=90 --out {out}", 2,
     r"error: --grid names axis m_s twice", None),
    ("range-overflow", "sweep --grid m_s=1e400:2:3 --out {out}", 2,
     r"error: grid axis m_s: m_s = inf kg is not finite; allowed \(0, inf\)$", None),
    ("laws-bogus", "sweep --grid m_s=70,80 --laws bogus --out {out}", 2,
     rf"error: law = 'bogus' is not allowed; choose one of {LAW_LIST}$", None),
    ("laws-coil", "sweep --grid m_s=70,80 --laws sfc_voltage --out {out}", 2,
     r"law = 'sfc_voltage' is not allowed \(it drives another plant or tunes its own\)",
     None),
    ("laws-empty", "sweep --grid m_s=70,80 --laws= --out {out}", 2, r"error: laws = \(\) must name", None),
    ("sweep-set-seed", "sweep --grid m_s=70,80 --set seed=3 --out {out}", 2,
     r"error: seed = 3 is not used by a sweep", None),
    ("sweep-seeds-0", "sweep --grid m_s=70,80 --seeds 0 --out {out}", 2,
     r"error: seeds = 0 is out of range; allowed 1 \.\. 100000$", None),
    ("reproduce-seeds-0", "reproduce --seeds 0 --out {out}", 2,
     r"error: seeds = 0 is out of range; allowed 1 \.\. 100000$", None),
    ("reproduce-plant", "reproduce --plant pwm --out {out}", 2,
     r"error: plant = 'pwm' is not allowed; choose one of ideal, coil, voice_coil, hybrid$", None),
    ("sweep-plant", "sweep --plant pwm --grid m_s=70,80 --out {out}", 2,
     r"error: plant = 'pwm' is not allowed; choose one of ideal, coil, voice_coil, hybrid$", None),
    ("sweep-plant-law", "sweep --plant coil --laws passive_tuned --grid m_s=70 "
     "--out {out}", 2, r"law = 'passive_tuned' is not allowed \(it drives another plant "
     r"or tunes its own\)", None),
    ("huge-seeds", "sweep --grid m_s=70,80 --seeds 1" + "0" * 300 + " --out {out}", 2,
     r"error: seeds = 1e\+300 is out of range; allowed 1 \.\. 100000$", None),
    # the Dask wait
    ("dask-timeout-nan", "sweep --grid m_s=70,80 --dask local:1 --dask-timeout nan --out {out}", 2,
     r"error: --dask-timeout = nan is out of range; allowed \(0, 86400\] s$", None),
    ("dask-timeout-inf", "sweep --grid m_s=70,80 --dask local:1 --dask-timeout inf --out {out}", 2,
     r"error: --dask-timeout = inf is out of range", None),
    ("dask-timeout-negative", "sweep --grid m_s=70,80 --dask tcp://127.0.0.1:9 --dask-timeout -1 "
     "--out {out}", 2, r"error: --dask-timeout = -1.0 is out of range", None),
    # parameters
    ("bias-above-limit", "reproduce --set i_bias=6 --plant coil --out {out}", 2,
     r"error: i_bias = 6.0 A is above the current limit; allowed \[0, i_max = 5\] A$", None),
    ("dt-denormal", "derive --allow-implausible --set dt=5e-324", 2,
     r"error: t_end / dt = 30 s / 4.94066e-324 s is more than 1e\+12 steps", None),
    ("zeta-tiny", "derive --allow-implausible --set zeta=1e-300", 2,
     r"error: zeta = 1e-300 is out of range; allowed \[1e-06, 1e\+06\]$", None),
    ("wn-huge", "derive --allow-implausible --set wn=1e300", 2,
     r"error: wn = 1e\+300 rad/s is out of range; allowed \[1e-06, 1e\+08\]$", None),
    ("wn-huge-reproduce", "reproduce --set wn=1e300 --out {out}", 2,
     r"error: wn = 1e\+300 rad/s is out of range", None),
    ("digits", "derive --set current_substeps=1" + "0" * 300, 2,
     r"error: current_substeps = 1e\+300 is out of range; allowed \[1, 1000\]$", None),
    ("digits-seed", "reproduce --set seed=1" + "0" * 300 + " --out {out}", 2,
     r"error: seed = 1e\+300 is out of range; allowed \[0, inf\), below 2\^63$", None),
    ("digits-workers", "sweep --grid m_s=70,80 --workers 1" + "0" * 300 + " --out {out}", 2,
     r"error: workers = 1e\+300 is not allowed; a whole number 1 \.\. 1024$", None),
    ("digits-batch", "bench --batch 1" + "0" * 300, 2,
     r"error: --batch 1e\+300 needs about 6.0e\+297 s of compute; the limit is 3600 s", None),
    # sizing axes
    ("supplies-empty", "size --tracking --quick --supplies= --out {out}", 2,
     r"error: --supplies is empty; give comma-separated values in V, or none to skip$",
     None),
    ("supplies-implausible", "size --tracking --quick --supplies 1e12 --out {out}", 2,
     r"error: --supplies 1e\+12 V is outside the plausible range of V_bat \[1, 1000\] V; "
     r"pass --allow-implausible", None),
    ("budgets-implausible", "size --tracking --quick --budgets 1e9 --out {out}", 2,
     r"error: --budgets 1e\+09 kg is outside the plausible copper mass \[0.05, 100\] kg",
     None),
    ("budget-implausible", "size --tracking --quick --budget 1e9 --out {out}", 2,
     r"error: --budget 1e\+09 kg is outside the plausible copper mass", None),
    # designs the values leave without a finite solution
    ("pole-implausible", "derive --set ismc_pole_re=-1e300", 2,
     r"error: ismc_pole_re = -1e\+300 1/s is outside the plausible range", None),
]


def _argv(text: str, names: dict) -> list[str]:
    return [word.format(**names) for word in text.split()]


@pytest.mark.parametrize("argv, status, first, how",
                         [row[1:] for row in CLI_SCENARIOS],
                         ids=[row[0] for row in CLI_SCENARIOS])
def test_bad_input_is_refused_in_one_line_before_any_work(hostile, capsys, monkeypatch,
                                                         argv, status, first, how):
    args = _argv(argv, hostile)
    if how == PROCESS:
        code, out, err = _in_process_group(args, timeout=600)
    else:
        code = main(args)
        out, err = capsys.readouterr()
    lines = err.splitlines()
    assert code == status, err[-2000:]
    assert lines and re.search(first, lines[0]), lines[:1]
    assert lines[0].startswith(f"emseat {args[0]}: error: ")
    assert "Traceback" not in err and out == ""
    assert not os.path.exists(hostile["out"])


@pytest.mark.parametrize("argv, cause", [
    ("derive --allow-implausible --set ismc_pole_re=-1e300", "LinAlgError"),
    ("derive --allow-implausible --set wn=1e8 --set zeta=1e6", "NoConvergence"),
])
def test_a_design_without_a_finite_solution_ends_in_one_line(capsys, argv, cause):
    """Values let through by --allow-implausible that leave no finite design: after the
    warnings about the values, one error line naming the cause, exit 2."""
    assert main(argv.split()) == 2
    err = capsys.readouterr().err
    last = err.strip().splitlines()[-1]
    assert last.startswith("emseat derive: error: the controllers cannot be designed and "
                           f"verified for these values ({cause}"), last
    assert "Traceback" not in err


def _in_process_group(args: list[str], timeout: float) -> tuple[int, str, str]:
    """``emseat args`` in a session of its own, all of which is killed if it does not
    end within ``timeout`` s (work that was not refused must not outlive its row)."""
    proc = subprocess.Popen([sys.executable, "-m", "emseat_sym.cli", *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=_env(), start_new_session=True)
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail(f"emseat {' '.join(args)[:200]} was not refused within {timeout:g} s")
    return proc.returncode, out, err


def test_a_closed_stdout_is_one_line_not_a_traceback():
    proc = subprocess.run(["sh", "-c", '"$0" -m emseat_sym.cli params >&-', sys.executable],
                          capture_output=True, text=True, timeout=600, env=_env())
    assert proc.returncode == 1
    assert proc.stderr == "emseat params: error: cannot write the output: standard output " \
                          "is closed\n"


def test_env_compile_timeout_is_bounded(monkeypatch):
    from emseat_sym.toolchain.subproc import compile_timeout
    monkeypatch.setenv("EMSEAT_CC_TIMEOUT", "1e308")
    with pytest.raises(ParameterError, match=r"EMSEAT_CC_TIMEOUT = '1e308' is out of "
                                             r"range; allowed \(0, 86400\] s"):
        compile_timeout()
    monkeypatch.setenv("EMSEAT_CC_TIMEOUT", "600")
    assert compile_timeout() == 600.0


# --------------------------------------------------------------------------- the API


def _params():
    from emseat_sym.params import Params
    return Params()


def _sweep(**kw):
    from emseat_sym.study.sweep import sweep
    return sweep(progress=False, **kw)


def _plan(**kw):
    from emseat_sym.study.sweep_grid import sweep_plan
    return sweep_plan(_params(), **kw)


def _size(**kw):
    from emseat_sym.study.sizing import size
    return size(quick=True, **kw)


def _call(module, name, *args):
    import importlib
    return getattr(importlib.import_module(module), name)(*args)


def _loop(*args):
    from emseat_sym.backends.control_systems import linear_loop
    return linear_loop(*args)


API_SCENARIOS = [
    ("huge-int", lambda: _params().with_overrides({"m_s": 10 ** 400}),
     r"^m_s = 1e\+400 kg is not finite; allowed \(0, inf\)$"),
    ("not-a-mapping", lambda: _params().with_overrides(None),
     r"^overrides = None is not allowed; pass a mapping"),
    ("name-not-text", lambda: _params().with_overrides({1: 2.0}),
     r"^parameter name 1 is not text"),
    ("bias", lambda: _params().with_overrides({"i_bias": 6.0}),
     r"^i_bias = 6.0 A is above the current limit"),
    ("assignment-not-text", lambda: _params().with_assignments([5]),
     r"^--set 5 must have the form name=value$"),
    ("assignments-text", lambda: _params().with_assignments("m_s=70"),
     r"^assignments = 'm_s=70' is not allowed; pass a list"),
    ("seeds-text", lambda: _sweep(seeds="3"), r"^seeds = '3' is not allowed"),
    ("seeds-float", lambda: _plan(grid={}, seeds=2.5), r"^seeds = 2.5 is not allowed"),
    ("seeds-list-text", lambda: _plan(grid={}, seeds=["1"]), r"^seed = '1' is not a number"),
    ("laws-number", lambda: _plan(grid={}, laws=5), r"^laws = 5 is not allowed"),
    ("laws-unhashable", lambda: _plan(grid={}, laws=[["ismc"]]),
     r"^laws = \[\['ismc'\]\] is not allowed"),
    ("retune-text", lambda: _plan(grid={}, retune="false"), r"^retune = 'false' is not allowed"),
    ("grid-text", lambda: _plan(grid="m_s=70,80"), r"^grid = 'm_s=70,80' is not allowed"),
    ("axis-mapping", lambda: _plan(grid={"m_s": {"a": 1}}),
     r"^grid axis m_s = \{'a': 1\} is neither text nor a sequence"),
    ("axis-name", lambda: _plan(grid={5: [1.0]}), r"^grid axis name 5 is not text"),
    ("traces-number", lambda: _sweep(traces=5), r"^traces = 5 is not allowed"),
    ("seed-param", lambda: _sweep(params=_params().with_overrides({"seed": 2})),
     r"^seed = 2 is not used by a sweep"),
    ("dask-timeout", lambda: _sweep(dask="local:1", dask_timeout=float("nan")),
     r"^--dask-timeout = nan is out of range"),
    ("grid-before-points", lambda: _plan(grid={"m_s": "55:120:100000",
                                               "k_s": "20000:30000:100000"}),
     rf"^the sweep has {100000 ** 2 * PER_POINT} runs"),
    ("supplies-implausible", lambda: _size(supplies=[1e12]),
     r"^--supplies 1e\+12 V is outside the plausible range"),
    ("supplies-number", lambda: _size(supplies=5), r"^--supplies 5 is not allowed"),
    ("law-type", lambda: _loop(None, 5), r"^law = int is not allowed"),
    ("derive-params", lambda: _call("emseat_sym.derivation", "derive", 5),
     r"^params = int is not allowed; pass a Params"),
    ("study-params", lambda: _call("emseat_sym.study.simulate", "run_study", "x"),
     r"^params = str is not allowed; pass a Params"),
    ("reproduce-params", lambda: _call("emseat_sym.study.reproduce", "reproduce", 5),
     r"^params = int is not allowed; pass a Params"),
    ("sweep-out", lambda: _sweep(grid={"m_s": [70.0]}, out=5),
     r"^out = int is not allowed; give a folder path"),
    ("codegen-out", lambda: _call("emseat_sym.embedded.writer", "write_generated", 5),
     r"^out = int is not allowed; give a folder path"),
    ("law-name", lambda: _loop(None, "bogus"), r"^run = 'bogus' is not allowed"),
]


@pytest.mark.parametrize("call, message", [row[1:] for row in API_SCENARIOS],
                         ids=[row[0] for row in API_SCENARIOS])
def test_bad_api_input_raises_the_projects_error(call, message):
    with pytest.raises(ParameterError) as info:
        call()
    text = str(info.value)
    assert re.search(message, text) and "\n" not in text and len(text) < 600, text


def test_numpy_numbers_are_numbers_and_a_run_name_is_a_law():
    p = _params().with_overrides({"m_s": np.float32(75.5), "current_substeps": np.int64(4),
                                  "seed": np.int64(3)})
    assert (p.vehicle.m_s, p.driver.current_substeps, p.road.seed) == (75.5, 4, 3)
    assert type(p.vehicle.m_s) is float and type(p.driver.current_substeps) is int
    from emseat_sym.backends.control_systems import linear_loop
    from emseat_sym.derivation import derive
    by_name = linear_loop(None, "ismc")
    by_law = linear_loop(None, derive().laws["ismc"])
    assert np.array_equal(by_name.A, by_law.A) and np.array_equal(by_name.B, by_law.B)


def test_an_axis_of_the_largest_size_is_checked_at_its_ends():
    """Its values are checked alone and, against the other parameters, at both ends."""
    from emseat_sym.study.sweep_grid import axis_values
    name, values = axis_values("z0", "0.01:0.3:100000")
    assert name == "z0" and len(values) == 100_000 and values[-1] == 0.3
    with pytest.raises(ParameterError, match="grid axis z0: z0 = 0.45 m does not fit"):
        axis_values("z0", "0.01:0.45:100000")
