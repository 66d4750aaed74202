"""The controller in single precision on a Cortex-M4F: ``emseat export mcu`` and the
``mcu`` section of ``emseat bench``.

* the float source is the double one's laws in float: no ``double`` left, compiles under
  ``-Wdouble-promotion -Wfloat-conversion -Werror`` on the host and for the Cortex-M4F;
* fed the states of the paper's SFC and ISMC runs (30 s, seed 0, no disturbance), its
  currents stay within the bounds below of the double controller's;
* with the float controller in the loop the seat acceleration RMS and its Wk-weighted
  RMS are those of the double loop to well within 0.5 %;
* on QEMU's mps2-an386 its currents and statuses are bit for bit the host's float ones,
  and a control call takes a few hundred instructions: microseconds at 168 MHz against
  the 1 ms sample period.

The tests that need ``arm-none-eabi-gcc`` and ``qemu-system-arm`` skip without them,
except under ``CI=true``, where they fail (``.ci/run`` installs them).
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import shutil
import subprocess

from pathlib import Path

import pytest

from emseat_sym.cli import main
from emseat_sym.export.mcu import ARM_CC, C_FLAGS, CPU_FLAGS, MCU_FLAGS, QEMU
from emseat_sym.toolchain.compiler import find_compiler

needs_cc = pytest.mark.needs_cc
GENERATED = Path(__file__).resolve().parents[1] / "generated" / "controller"
INSTALL = "apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm"


def _need(*tools):
    """Skip without ``tools`` (fail under CI=true, where they must be installed)."""
    missing = [t for t in tools if shutil.which(t) is None]
    if missing:
        why = f"{', '.join(missing)} not on PATH ({INSTALL})"
        if os.environ.get("CI") == "true":
            pytest.fail(f"{why}; CI=true needs them")
        pytest.skip(why)


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """``emseat export mcu --out DIR`` (cross-built where the tools are), and what it
    printed."""
    out = tmp_path_factory.mktemp("export") / "mcu"
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        assert main(["export", "mcu", "--out", str(out), "--quiet"]) == 0
    return out, printed.getvalue()


@pytest.fixture(scope="module")
def single(exported):
    out, _ = exported
    return {name: (out / "controller" / name).read_text()
            for name in ("emseat_controller.h", "emseat_controller.c")}


@pytest.fixture(scope="module")
def section(exported):
    from emseat_sym.bench.mcu_bench import mcu_section
    return mcu_section(folder=exported[0])


def _code(text: str) -> str:
    """C text without comments and string literals."""
    return re.sub(r'/\*.*?\*/|//[^\n]*|"(?:\\.|[^"\\])*"', " ", text, flags=re.S)


def test_single_source_is_the_double_one_in_float(single):
    double = {name: (GENERATED / name).read_text() for name in single}
    assert sorted(single) == ["emseat_controller.c", "emseat_controller.h"]
    for name, text in single.items():
        code = _code(text)
        assert not re.search(r"\bdouble\b", code), name
        # every floating literal carries the f suffix
        assert not re.search(r"(?<![\w.])\d+\.\d*(?:[eE][+-]?\d+)?(?![\w.fF])", code), name
        assert "`emseat export mcu`, in single precision" in text
        # the same functions and the same statements, line for line
        assert len(text.splitlines()) == len(double[name].splitlines())
    src = single["emseat_controller.c"]
    assert "sqrtf(fabsf(F))/sqrtf(K)" in src and "fminf(i_max" in src
    assert src.count("static inline float emseat_") == 5    # four laws and the sign
    for law in ("sfc", "ismc", "ismc_bias", "sfc_voltage"):
        assert f"emseat_{law}_control(" in single["emseat_controller.h"]


@needs_cc
def test_single_source_compiles_without_promotion_on_the_host(tmp_path, single):
    for name, text in single.items():
        (tmp_path / name).write_text(text)
    proc = subprocess.run([*find_compiler(), *C_FLAGS, "-c", "emseat_controller.c",
                           "-o", "c.o"], cwd=tmp_path, capture_output=True, text=True)
    assert proc.returncode == 0 and not proc.stderr, proc.stderr


def test_sources_name_the_flags_they_are_built_with(exported):
    out, _ = exported
    files = {p.relative_to(out).as_posix(): p for p in out.rglob("*") if p.is_file()}
    assert {"controller/emseat_controller.h", "pil/pil.c", "pil/pil_semihost.c",
            "pil/pil_stdio.c", "pil/mps2_an386.ld", "Makefile", "manifest.json"} <= set(files)
    make = files["Makefile"].read_text()
    for flag in (*CPU_FLAGS, *C_FLAGS, *MCU_FLAGS, "-icount shift=0", "mps2-an386"):
        assert flag in make
    assert "ORIGIN = 0x20000000" in files["pil/mps2_an386.ld"].read_text()


def test_export_refuses_a_file_as_out_before_any_work(tmp_path, capsys):
    target = tmp_path / "taken"
    target.write_text("mine")
    assert main(["export", "mcu", "--out", str(target), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--out" in err[0]
    assert target.read_text() == "mine" and sorted(tmp_path.iterdir()) == [target]


def test_export_writes_the_folder_and_cross_builds_it(exported, tmp_path):
    _need(ARM_CC)
    out, printed = exported
    assert re.search(r"controller \(emseat_controller.o\): flash \d+ B", printed)
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["precision"] == "single"
    for rel in manifest["files"]:
        assert (out / rel).is_file() and rel in printed
    build = manifest["build"]
    # The float controller: a few kB of code, no static RAM, a small stack.
    assert 2_000 < build["controller"]["flash"] < 16_000
    assert build["controller"]["ram"] == 0
    assert 0 < build["stack"]["emseat_ismc_control"] <= 256
    assert (out / "build" / "pil.elf").is_file()
    assert any("-mfpu=fpv4-sp-d16" in c and "-Werror" in c for c in build["commands"])
    # the Makefile builds the same, warning-free (in a copy: the fixture's is shared)
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    proc = subprocess.run(["make", "-s", "-B", "all"], cwd=copy, capture_output=True,
                          text=True)
    assert proc.returncode == 0 and "warning" not in proc.stderr, proc.stderr


@needs_cc
def test_float_currents_against_double_on_the_study_states(section):
    sfc, ismc = section["runs"]["sfc"], section["runs"]["ismc"]
    assert sfc["samples"] == ismc["samples"] == 30_000
    assert section["road_seed"] == 0 and section["case"] == "clean"
    # The law evaluated once in float: SFC to a few 1e-5 of the current; ISMC to under
    # 1e-3, its sliding surface s (kept near 0) being a difference of larger terms.
    assert sfc["current_error"]["max_rel"] <= 1e-4
    assert ismc["current_error"]["max_rel"] <= 2e-3
    assert sfc["current_error"]["max_abs_A"] <= 5e-5
    assert ismc["current_error"]["max_abs_A"] <= 5e-4
    for key in ("i_upper", "i_lower"):   # the bound covers many samples of each magnet
        assert ismc["current_error"]["currents"][key]["samples_rel"] > 10_000
    # Each advancing its own integral: SFC has none; the float ISMC integral drifts from
    # the double one over 30 000 samples (open loop), tens of mA at most.
    assert sfc["current_error_own_integral"] == sfc["current_error"]
    assert ismc["current_error_own_integral"]["max_abs_A"] <= 0.1


@needs_cc
def test_float_controller_in_the_loop_keeps_the_comfort_numbers(section):
    for name in ("sfc", "ismc"):
        comfort = section["runs"][name]["comfort"]
        for key in ("acc_rms", "acc_wk_rms"):
            c = comfort[key]
            assert 0.2 < c["double"] < 0.5, (name, key, c)   # m/s², the study's values
            assert abs(c["rel_diff"]) <= 5e-3                   # the requirement
            assert abs(c["rel_diff"]) <= 1e-5, (name, key, c)   # what float gives


@needs_cc
def test_qemu_returns_the_host_float_currents_bit_for_bit(section):
    _need(ARM_CC, QEMU)
    for name in ("sfc", "ismc"):
        pil = section["runs"][name]["pil"]
        assert pil["bit_identical"] and pil["mismatches"] == 0, name
        # a few hundred instructions per call: about 2-3 us at 168 MHz, < 1 % of 1 ms
        assert 150 <= pil["insns_mean"] <= 1_500, pil
        assert pil["insns_mean"] <= pil["insns_p99"] <= pil["insns_max"] <= 3_000
        assert pil["period_fraction_max"] < 0.02
    assert section["runs"]["ismc"]["pil"]["insns_mean"] > \
        section["runs"]["sfc"]["pil"]["insns_mean"]   # ISMC does more per sample
    assert section["build"]["controller"]["ram"] == 0


def test_bench_text_of_the_section(section):
    from emseat_sym.bench.mcu_bench import mcu_lines
    lines = mcu_lines(section)
    assert lines[0].startswith("mcu: the controller in float")
    rows = [ln for ln in lines if ln.startswith(("  sfc ", "  ismc "))]
    assert len(rows) == 2
