"""Embeddable controller C, the committed ``generated/`` tree and the consistency harness.

* the committed files are what ``emseat codegen`` writes today (where the tool versions
  match the manifest) and their hashes are the manifest's;
* the controller compiles cleanly under ``-std=c99 -Wall -Wextra -Werror -pedantic`` and
  keeps no writable global state;
* a C harness evaluates it at more than 10,000 states (saturated, switching at F ≈ 0,
  sliding surface at s = 0, gaps at the ends of their range) and agrees with the SymPy
  laws to 1e-12 relative, with an error floor that follows the rounding of F and δ;
* a closed loop that calls the compiled controller each step retraces the CasADi run;
* relative degree, α, β, ranks and gains agree with python-control and a numeric solve
  across random parameter sets;
* the example program builds and prints the currents the SymPy laws give.
"""

from __future__ import annotations

import ctypes
import dataclasses
import hashlib
import json
import math
import os
import shutil
import subprocess
from pathlib import Path

import casadi as ca
import control
import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from emseat_sym.embedded import embed
from emseat_sym.backends.closed_loop import closed_loop
from emseat_sym.backends.loop_io import OUTPUT_NAMES, initial_state, param_vector
from emseat_sym.toolchain.build import load_external
from emseat_sym.toolchain.compiler import compile_shared, find_compiler
from emseat_sym.symbolic.design import integral_sliding_mode, state_feedback
from emseat_sym.symbolic.laws import controller_law, passive_law
from emseat_sym.symbolic.symbols import I_MAX, TS, XI
from emseat_sym.embedded import (CLOSED_LOOP_LAWS, EXAMPLE_ISMC_STEPS, EXAMPLE_MEAS,
                                 MEAS_FIELDS, PARAM_FIELDS, STRICT_CFLAGS,
                                 manifest_tool_versions, param_defaults, write_generated)
from emseat_sym.errors import CodegenError, ParameterError
from emseat_sym.runs import GAIN_SOURCES, RUNS
from emseat_sym.symbolic.linearize import brunovsky
from emseat_sym.symbolic.model import gaps
from emseat_sym.symbolic.symbols import SYM
from emseat_sym.params import Params
from emseat_sym.study.road import road_profile
from emseat_sym.study.disturbance import disturbance_signal

REPO = Path(__file__).resolve().parents[1]
GENERATED = REPO / "generated"
CONTROLLER = GENERATED / "controller"
HARNESS = Path(__file__).resolve().parent / "c" / "controller_harness.c"
CC = find_compiler()   # the command the C tests run; skipping is conftest's needs_cc
needs_cc = pytest.mark.needs_cc


P = Params()
X1, X2, ZC, DZC = SYM["x1"], SYM["x2"], SYM["z_c"], SYM["dz_c"]
PHYSICAL = ("m_s", "k_s", "c_s", "K", "z0", "gap_total", "i_max")
_PHYS_SYMS = [SYM[n] for n in PHYSICAL[:-1]] + [I_MAX]
_ARGS = [X1, X2, ZC, DZC, XI, TS, *_PHYS_SYMS]


def _cc(*args):
    """Run the C compiler (no shell); fail the test with its stderr."""
    proc = subprocess.run([*CC, *map(str, args)], capture_output=True, text=True)
    assert proc.returncode == 0, f"compiler failed: {' '.join(map(str, args))}\n{proc.stderr}"
    return proc


# --------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def regenerated(tmp_path_factory, derivation):
    out = tmp_path_factory.mktemp("generated")
    files = write_generated(out, Params(), derivation=derivation)
    return out, files


@pytest.fixture(scope="module")
def harness(tmp_path_factory):
    exe = tmp_path_factory.mktemp("harness") / "controller_harness"
    _cc(*STRICT_CFLAGS, "-O2", "-I", CONTROLLER, HARNESS, CONTROLLER / "emseat_controller.c",
        "-o", exe, "-lm")
    return exe


@pytest.fixture(scope="module")
def controller_lib(tmp_path_factory):
    so = tmp_path_factory.mktemp("lib") / "libemseat_controller.so"
    _cc(*STRICT_CFLAGS, "-O2", "-ffp-contract=off", "-fPIC", "-shared",
        CONTROLLER / "emseat_controller.c", "-o", so, "-lm")
    lib = ctypes.CDLL(str(so))
    dbl, ptr = ctypes.c_double, ctypes.POINTER
    lib.emseat_sfc_control.restype = ctypes.c_uint
    lib.emseat_sfc_control.argtypes = [ptr(CParams), ptr(CMeas), ptr(dbl), ptr(dbl),
                                       ptr(dbl)]
    lib.emseat_ismc_control.restype = ctypes.c_uint
    lib.emseat_ismc_control.argtypes = [ptr(CParams), ptr(CMeas), dbl, ptr(dbl), ptr(dbl),
                                        ptr(dbl), ptr(dbl)]
    lib.emseat_params_default.restype = CParams
    lib.emseat_params_paper_sfc.restype = CParams
    return lib


class CParams(ctypes.Structure):
    _fields_ = [(f.name, ctypes.c_double) for f in PARAM_FIELDS]


class CMeas(ctypes.Structure):
    _fields_ = [(f.name, ctypes.c_double) for f in MEAS_FIELDS]


# --------------------------------------------------------------------------- committed tree
def _tree(root: Path) -> dict:
    return {p.relative_to(root).as_posix(): p.read_bytes()
            for p in sorted(root.rglob("*")) if p.is_file()}


def test_manifest_hashes_match_the_committed_files():
    manifest = json.loads((GENERATED / "manifest.json").read_text())
    tree = _tree(GENERATED)
    assert set(tree) == set(manifest["files"]) | {"manifest.json"}
    for rel, entry in manifest["files"].items():
        data = tree[rel]
        assert hashlib.sha256(data).hexdigest() == entry["sha256"], rel
        assert len(data) == entry["bytes"], rel
    # every parameter but the end stops' and the iron's: the committed loops carry no
    # stops and ideal iron
    assert manifest["parameters"] == {g: v for g, v in P.to_dict().items()
                                      if g not in ("stops", "iron")}
    assert set(manifest["tools"]) == {"sympy", "casadi"}


def _require_manifest_tools(pinned: dict, here: dict) -> None:
    """Skip where the tool versions differ from the manifest's; under CI=true, fail."""
    if pinned == here:
        return
    msg = (f"generated/ was written with {pinned}, this environment has {here}: byte "
           "equality is only promised for the same tool versions")
    if os.environ.get("CI") == "true":
        pins = " ".join(f"{k}=={v}" for k, v in sorted(pinned.items()))
        pytest.fail(f"{msg}. CI must check the committed generated/ against a fresh "
                    f"regeneration: install the pinned versions (pip install {pins}, "
                    "which `make` does from the constraints file)", pytrace=False)
    pytest.skip(msg)


def test_tool_mismatch_skips_locally_and_fails_under_ci(monkeypatch):
    pinned, other = {"sympy": "1.0", "casadi": "3.0"}, {"sympy": "9.9", "casadi": "3.0"}
    _require_manifest_tools(pinned, dict(pinned))          # same versions: no verdict
    monkeypatch.delenv("CI", raising=False)
    with pytest.raises(pytest.skip.Exception):
        _require_manifest_tools(pinned, other)
    monkeypatch.setenv("CI", "true")
    with pytest.raises(pytest.fail.Exception, match="install the pinned versions.*"
                                                    "sympy==1.0"):
        _require_manifest_tools(pinned, other)


def test_committed_files_are_what_codegen_writes(regenerated):
    manifest = json.loads((GENERATED / "manifest.json").read_text())
    here = manifest_tool_versions()
    assert here == {"sympy": sp.__version__, "casadi": ca.__version__}
    _require_manifest_tools(manifest["tools"], here)
    out, files = regenerated
    fresh, committed = _tree(out), _tree(GENERATED)
    assert sorted(fresh) == sorted(committed), "file sets differ: run `emseat codegen`"
    stale = [rel for rel in fresh if fresh[rel] != committed[rel]]
    assert not stale, f"stale generated code, run `emseat codegen --out generated`: {stale}"
    assert [p.relative_to(out).as_posix() for p in files] == [
        *sorted(r for r in fresh if r != "manifest.json"), "manifest.json"]


def test_generation_leaves_no_temporaries_and_removes_stale_files(regenerated, tmp_path,
                                                                 derivation):
    out = tmp_path / "gen"
    shutil.copytree(regenerated[0], out)
    manifest = json.loads((out / "manifest.json").read_text())
    manifest["files"]["closed_loop/old_closed_loop.c"] = {"sha256": "0", "bytes": 0}
    (out / "closed_loop" / "old_closed_loop.c").write_text("/* from an older run */\n")
    (out / "manifest.json").write_text(json.dumps(manifest))
    (out / "notes.txt").write_text("not ours: kept\n")
    assert (out / "closed_loop" / "sfc_coil_loop.c").is_file()
    # one closed loop and no coil loop: every other file of the set is no longer written
    # (and no coil loop is built, seconds each)
    write_generated(out, Params(), derivation=derivation, laws=("passive",), coil_laws=())
    names = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert "closed_loop/old_closed_loop.c" not in names
    assert "closed_loop/ismc_closed_loop.c" not in names  # no longer generated
    assert not [n for n in names if n.endswith(("_coil_loop.c", "_coil_loop.h"))]
    assert "closed_loop/passive_closed_loop.c" in names and "notes.txt" in names
    assert not [n for n in names if Path(n).name.startswith(".")]


def test_cli_codegen_uses_embed(monkeypatch, tmp_path, capsys):
    from emseat_sym.cli import main
    seen = {}

    def fake(out, params):
        seen["args"] = (out, params)
        return [Path(out) / "x.c"]

    monkeypatch.setattr(embed, "write_generated", fake)
    assert main(["codegen", "--out", str(tmp_path), "--set", "m_s=75"]) == 0
    assert seen["args"][0] == str(tmp_path) and seen["args"][1].vehicle.m_s == 75.0
    assert capsys.readouterr().out.strip() == str(tmp_path / "x.c")


# --------------------------------------------------------------------------- the lifted laws
def test_lifted_laws_are_checked_against_the_derivation(derivation):
    src = embed.controller_source(derivation)
    assert src == embed.controller_source(derivation)  # deterministic text
    broken = dataclasses.replace(derivation, laws={**derivation.laws,
                                                   "sfc": derivation.laws["sfc_derived"]})
    with pytest.raises(CodegenError, match="does not reproduce the derived law"):
        embed.controller_source(broken)


def test_header_defaults_are_the_derived_values(derivation):
    header = (CONTROLLER / "emseat_controller.h").read_text()
    for macro, which in ((GAIN_SOURCES["derived"].c_initializer, "derived"),
                         (GAIN_SOURCES["paper"].c_initializer, "paper")):
        block = header.split(f"#define {macro} {{")[1].split("}")[0]
        rows = [line.split("/*") for line in block.splitlines() if "/*" in line]
        got = {c.strip(" */\\"): float(v.strip(" ,")) for v, c in rows}
        assert got == param_defaults(derivation, which)
        assert list(got) == [f.name for f in PARAM_FIELDS]
    assert param_defaults(derivation, "derived")["k1"] == 1600.0
    assert param_defaults(derivation, "paper")["k1"] == 1206.25
    assert f"#define EMSEAT_T_S_DEFAULT {P.sim.dt!r}" in header


def test_struct_field_docs_come_from_the_params_metadata():
    from emseat_sym.params import field_info
    # results of the designs, the coil's resistance and the driver's flag: no parameters
    local = {"k1", "k2", "L", "c0", "c1", "R", "recovery", "k1_v", "k2_v", "k3_v", "L_v"}
    renamed = {"i0": "i_bias"}
    for f in PARAM_FIELDS:
        if f.name in local:
            continue
        info = field_info(renamed.get(f.name, f.name))
        assert (f.unit, f.doc, f.ref) == (info.unit, info.doc, info.ref), f.name
    assert {f.name for f in PARAM_FIELDS} - local == {
        "m_s", "k_s", "c_s", "K", "z0", "gap_total", "i_max", "ratio", "epsilon", "lam",
        "V_bat", "i0"}
    header = (CONTROLLER / "emseat_controller.h").read_text()
    assert "double c_s;       /**< seat suspension damping, N s/m (Table 1) */" in header


def test_registry_drives_the_closed_loops_and_initialisers(derivation):
    assert CLOSED_LOOP_LAWS == tuple(RUNS)
    header = (CONTROLLER / "emseat_controller.h").read_text()
    source = (CONTROLLER / "emseat_controller.c").read_text()
    first = next(iter(GAIN_SOURCES.values())).c_initializer
    for src in GAIN_SOURCES.values():
        assert f"#define {src.c_initializer} {{ \\" in header
        assert f"p = {src.c_initializer};" in source
    # The former names stay usable, as aliases of the renamed initialisers.
    assert f"#define EMSEAT_PARAMS_DEFAULT {first}" in header
    assert f"#define EMSEAT_PARAMS_PAPER_SFC {GAIN_SOURCES['paper'].c_initializer}" in header
    example = (CONTROLLER / "example" / "main.c").read_text()
    assert f"const emseat_params_t p = {first};" in example
    # Every controlled run's law family has an embeddable function.
    emb = embed.embedded_laws(derivation.linearization)
    # (The laws of emseat_sym.symbolic.laws_extra and the comfort laws have no
    # embeddable C yet.)
    import emseat_sym.runs as registry
    not_embedded = {registry.LAW_SFC_INTEGRAL, registry.LAW_ISMC_BOUNDARY,
                    registry.LAW_ISMC_ANTIWINDUP, registry.LAW_SFC_LOWPASS,
                    registry.LAW_SKYHOOK, registry.LAW_H2}
    assert {r.law for r in RUNS.values() if r.controlled} - not_embedded <= set(emb)
    assert param_defaults(derivation) == param_defaults(derivation, next(iter(GAIN_SOURCES)))
    with pytest.raises(ParameterError, match="gains = 'lqr' is not allowed"):
        param_defaults(derivation, "lqr")


def test_printer_refuses_what_c_cannot_hold():
    from emseat_sym.embedded.cprinter import StructPrinter, c_double
    with pytest.raises(CodegenError, match="not finite"):
        c_double(float("nan"))
    pw = sp.Piecewise((X1, X1 > 0), (X2, X1 < 0))
    with pytest.raises(CodegenError, match="final"):
        StructPrinter({}).doprint(pw)


def test_embedded_modules_run_their_doctests_and_stay_small():
    import doctest
    import importlib
    names = ("emseat_sym.embedded", "emseat_sym.embedded.fields",
             "emseat_sym.embedded.lift", "emseat_sym.embedded.coil_lift",
             "emseat_sym.embedded.cprinter", "emseat_sym.embedded.writer")
    attempted = 0
    for name in names:
        mod = importlib.import_module(name)
        result = doctest.testmod(mod, optionflags=doctest.ELLIPSIS)
        assert result.failed == 0, name
        attempted += result.attempted
        assert len(Path(mod.__file__).read_text().splitlines()) <= 500, name
    assert attempted >= 10


@needs_cc
def test_former_initialiser_names_still_build(tmp_path):
    """User code written against EMSEAT_PARAMS_DEFAULT / _PAPER_SFC still compiles."""
    first = next(iter(GAIN_SOURCES.values())).c_initializer
    paper = GAIN_SOURCES["paper"].c_initializer
    main = tmp_path / "old.c"
    main.write_text(
        '#include <string.h>\n#include "emseat_controller.h"\n'
        "int main(void)\n{\n"
        "    const emseat_params_t a = EMSEAT_PARAMS_DEFAULT, b = EMSEAT_PARAMS_PAPER_SFC;\n"
        f"    const emseat_params_t c = {first}, d = {paper};\n"
        "    const emseat_params_t e = emseat_params_default(), f = emseat_params_paper_sfc();\n"
        "    return (memcmp(&a, &c, sizeof a) || memcmp(&b, &d, sizeof b)\n"
        "            || memcmp(&a, &e, sizeof a) || memcmp(&b, &f, sizeof b)) ? 1 : 0;\n"
        "}\n")
    exe = tmp_path / "old"
    _cc(*STRICT_CFLAGS, "-I", CONTROLLER, main, CONTROLLER / "emseat_controller.c", "-o",
        exe, "-lm")
    assert subprocess.run([str(exe)]).returncode == 0


# --------------------------------------------------------------------------- C hygiene
@pytest.mark.parametrize("flags", [STRICT_CFLAGS,
                                   (*STRICT_CFLAGS, "-O2", "-Wconversion", "-Wshadow",
                                    "-Wstrict-prototypes", "-Wmissing-prototypes",
                                    "-Wdouble-promotion", "-Wcast-qual")],
                         ids=["issue-flags", "extra-warnings"])
@needs_cc
def test_controller_compiles_cleanly(tmp_path, flags):
    obj = tmp_path / "emseat_controller.o"
    proc = _cc(*flags, "-c", CONTROLLER / "emseat_controller.c", "-o", obj)
    assert proc.stderr == ""
    nm = shutil.which("nm")
    if nm:
        symbols = subprocess.run([nm, str(obj)], capture_output=True, text=True,
                                 check=True).stdout.split("\n")
        kinds = {line.split()[-2] for line in symbols if len(line.split()) >= 2}
        # D/d: initialised data, B/b: zero-initialised data, C: common: writable globals.
        assert not kinds & set("DdBbC"), symbols
        undefined = {line.split()[-1] for line in symbols if line.split()[-2:-1] == ["U"]}
        assert undefined <= {"sqrt", "fabs", "fmin", "fmax", "pow"}, undefined  # libm only


def test_header_is_usable_from_cpp(tmp_path):
    cxx = shutil.which("c++") or shutil.which("g++")
    if cxx is None:
        pytest.skip("no C++ compiler")
    main = tmp_path / "use.cpp"
    main.write_text('#include "emseat_controller.h"\n'
                    "int main() { emseat_params_t p = emseat_params_default();\n"
                    "  emseat_meas_t m = {0.0, 0.0, 0.0, 0.0}; double a, b;\n"
                    "  return emseat_sfc_currents(&p, &m, &a, &b) == 0.0 ? 0 : 1; }\n")
    proc = subprocess.run([cxx, "-std=c++11", "-Wall", "-Wextra", "-Werror", "-pedantic",
                           "-I", str(CONTROLLER), "-fsyntax-only", str(main)],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr


def test_source_has_no_allocation_recursion_or_mutable_globals():
    text = (CONTROLLER / "emseat_controller.c").read_text()
    for word in ("malloc", "calloc", "realloc", "free(", "alloca", "static double",
                 "goto"):
        assert word not in text
    for fn in ("emseat_sfc_currents", "emseat_ismc_step", "emseat_params_default",
               "emseat_params_paper_sfc", "emseat_sgn_"):
        defs = text.count(f"{fn}(")
        # the helper: its definition and one use per sliding-mode law (ismc, ismc_bias)
        expected = 3 if fn == "emseat_sgn_" else 1
        assert defs == expected, fn
    header = (CONTROLLER / "emseat_controller.h").read_text()
    assert header.count('extern "C"') == 1 and "#ifndef EMSEAT_CONTROLLER_H" in header


# --------------------------------------------------------------------------- harness
class Reference:
    """A derived law evaluated with NumPy float64, plus the size of its rounding."""

    def __init__(self, law):
        terms = sp.Add.make_args(sp.expand(law.force))
        exprs = [law.force, law.i_upper, law.i_lower, law.xi_next,
                 sp.Add(*[sp.Abs(t) for t in terms])]
        self.fn = sp.lambdify(_ARGS, exprs, "numpy")
        self.ratio = float(law.ratio)

    def __call__(self, S, phys):
        n = S.shape[0]
        cols = [S[:, k] for k in range(6)] + [np.full(n, phys[k]) for k in PHYSICAL]
        return [np.broadcast_to(np.asarray(v, dtype=float), (n,)) for v in self.fn(*cols)]


def _check(name, S, c_out, ref, phys):
    """Compare C (F, i_upper, i_lower[, xi_next]) with the reference, state by state."""
    F_r, iu_r, il_r, xin_r, scale = ref(S, phys)
    F_c, iu_c, il_c = c_out[:, 0], c_out[:, 1], c_out[:, 2]
    z_s, z_c = S[:, 0], S[:, 2]
    K, z0, gap = phys["K"], phys["z0"], phys["gap_total"]
    dF = 1e-14 * scale                      # rounding of F: a few ulps of its terms
    ddelta = 1e-15 * (np.abs(z_s) + np.abs(z_c) + z0 + gap)    # rounding of δ
    a = np.abs(F_r)
    # |Δ sqrt(|F|)| over the F interval, so that F ≈ 0 (and a magnet switch) is covered.
    dsqrt = (np.sqrt(a + dF) - np.sqrt(np.maximum(a - dF, 0.0))) / math.sqrt(K)
    du = z0 + z_c - z_s
    tol = {
        "F": 1e-12 * a + dF,
        "i_upper": 1e-12 * np.abs(iu_r) + (np.abs(du) + ddelta) * dsqrt
        + ddelta * np.sqrt((a + dF) / K),
        "i_lower": 1e-12 * np.abs(il_r) + (np.abs(gap - du) + ddelta) * dsqrt
        + ddelta * np.sqrt((a + dF) / K),
    }
    err = {"F": np.abs(F_c - F_r), "i_upper": np.abs(iu_c - iu_r),
           "i_lower": np.abs(il_c - il_r)}
    if c_out.shape[1] > 3:
        xi, T_s = S[:, 4], S[:, 5]
        tol["xi_next"] = 1e-12 * np.abs(xin_r) + 1e-15 * (
            np.abs(xi) + T_s * (np.abs(z_s) + np.abs(ref.ratio * z_c)))
        err["xi_next"] = np.abs(c_out[:, 3] - xin_r)
    for key in err:
        bad = np.flatnonzero(~(err[key] <= tol[key]))
        assert bad.size == 0, (f"{name} {key}: {bad.size} states disagree; worst "
                               f"{S[bad[0]]} err {err[key][bad[0]]:.3g} tol "
                               f"{tol[key][bad[0]]:.3g}")
    assert np.all(iu_c * il_c == 0.0), f"{name}: both magnets on at once"
    # Away from F ≈ 0 (cancellation) and the gap ends, plain 1e-12 relative agreement.
    clean = (a > 1e-3 * scale) & (np.minimum(du, gap - du) > 1e-3)
    assert clean.mean() > 0.5
    for key, c, r in (("i_upper", iu_c, iu_r), ("i_lower", il_c, il_r)):
        on = clean & (r > 0)
        assert np.all(np.abs(c[on] - r[on]) <= 1e-12 * r[on]), f"{name} {key} (relative)"


def _states(rng, phys, gains, F_sfc, F_ismc, scale=1.0):
    """Random measured states, by kind; rows ``z_s dz_s z_c dz_c xi T_s``."""
    def n(k):
        return max(int(k * scale), 20)

    def block(m, zr=0.03, vr=0.3, xr=2e-4):
        z_s = rng.uniform(-zr, zr, m)
        z_c = rng.uniform(-zr, zr, m)
        T_s = np.where(rng.random(m) < 0.5, 1e-3, rng.uniform(1e-4, 1e-2, m))
        return np.column_stack([z_s, rng.uniform(-vr, vr, m), z_c, rng.uniform(-vr, vr, m),
                                rng.uniform(-xr, xr, m), T_s])

    kinds = {"generic": block(n(4000))}
    # Large excursions and speeds: the required current far beyond i_max.
    kinds["saturated"] = block(n(2000), zr=0.09, vr=3.0, xr=3e-3)
    # F ≈ 0: F is c_s dz_c + (the rest), so solve for dz_c, then nudge across zero.
    for law, force in (("sfc", F_sfc), ("ismc", F_ismc)):
        B = block(n(1000))
        B[:, 3] = B[:, 1]
        B[:, 3] -= force(B) / phys["c_s"]
        nudge = rng.choice([-1.0, 0.0, 1.0], len(B)) * 10.0 ** rng.uniform(-13, -7, len(B))
        B[:, 3] += nudge / phys["c_s"]
        kinds[f"F0_{law}"] = B
    # The armature at the ends of the gap range: δ_u ∈ {0, tiny, …, δ_min} and mirrored.
    B = block(n(1500), vr=0.5)
    ends = np.array([0.0, 1e-12, 1e-9, 1e-6, 1e-3])
    du = rng.choice(ends, len(B))
    du = np.where(rng.random(len(B)) < 0.5, du, phys["gap_total"] - du)
    B[:, 2] = B[:, 0] - phys["z0"] + du
    kinds["gap_edge"] = B
    # The sliding surface s = c1 z_s + dz_s + c0 xi near zero (sign clearly determined) …
    B = block(n(500))
    B[:, 1] = -(gains["c1"] * B[:, 0] + gains["c0"] * B[:, 4])
    B[:, 1] += rng.choice([-1.0, 1.0], len(B)) * 10.0 ** rng.uniform(-9, -6, len(B))
    kinds["s_near0"] = B
    # … and exactly zero in any evaluation order: sgn(0) = 0 (Eq. 46).
    B = block(n(200))
    B[:, 0] = rng.integers(-40, 41, len(B)) / 1024.0
    B[:, 4] = 0.0
    B[:, 1] = -(gains["c1"] * B[:, 0])
    kinds["s_zero"] = B
    kinds["rest"] = np.zeros((1, 6)) + [0, 0, 0, 0, 0, 1e-3]
    return kinds


def _run_harness(exe, values, S):
    lines = [" ".join(repr(float(values[f.name])) for f in PARAM_FIELDS), str(len(S))]
    lines += [" ".join(repr(float(v)) for v in row) for row in S]
    proc = subprocess.run([str(exe)], input="\n".join(lines) + "\n", capture_output=True,
                          text=True, check=True)
    out = np.loadtxt(proc.stdout.splitlines(), ndmin=2)
    assert out.shape == (len(S), 7)
    return out


def _inside_gap(S, phys):
    """Rows whose armature lies between the magnet faces, in the C's own arithmetic."""
    delta_u = -S[:, 0] + phys["z0"] + S[:, 2]
    return (delta_u >= 0.0) & (-delta_u + phys["gap_total"] >= 0.0)


def _harness_case(exe, values, sfc_law, ismc_law, seed, scale=1.0):
    phys = {k: values[k] for k in PHYSICAL}
    ref_sfc, ref_ismc = Reference(sfc_law), Reference(ismc_law)
    kinds = _states(np.random.default_rng(seed), phys, values,
                    lambda S: ref_sfc(S, phys)[0], lambda S: ref_ismc(S, phys)[0], scale)
    # The guarded C refuses a state with the armature outside the gap (both currents 0,
    # EMSEAT_GAP_OUTSIDE; tests/test_embedded_guards.py): the law is compared on the
    # states it accepts, and the harness fails on any error status.
    kinds = {k: B[_inside_gap(B, phys)] for k, B in kinds.items()}
    S = np.vstack(list(kinds.values()))
    out = _run_harness(exe, values, S)
    _check("sfc", S, out[:, 0:3], ref_sfc, phys)
    _check("ismc", S, np.column_stack([out[:, 3:6], out[:, 6]]), ref_ismc, phys)
    return kinds, S, out


@needs_cc
def test_harness_agrees_with_sympy_at_10000_states(harness, derivation):
    values = param_defaults(derivation, "derived")
    kinds, S, out = _harness_case(harness, values, derivation.laws["sfc_derived"],
                                  derivation.laws["ismc"], seed=4)
    assert len(S) >= 10_000
    i_max = values["i_max"]
    sizes = {k: len(v) for k, v in kinds.items()}
    offs = np.cumsum([0, *sizes.values()])
    rows = {k: slice(offs[j], offs[j + 1]) for j, k in enumerate(sizes)}
    sat = out[rows["saturated"]]
    assert (np.maximum(sat[:, 1], sat[:, 2]) == i_max).mean() > 0.3  # saturation exercised
    assert (sat[:, 4] == i_max).any() and (sat[:, 5] == i_max).any()  # both magnets
    f0 = out[rows["F0_sfc"]]
    assert (f0[:, 1] > 0).any() and (f0[:, 2] > 0).any()  # both sides of the switch
    assert np.all(np.maximum(f0[:, 1], f0[:, 2]) < 1e-3)   # tiny currents near F = 0
    assert np.all(out[rows["rest"]] == 0.0)                 # F = 0: both magnets off
    # s = 0 exactly: a sign(0) of ±1 would shift F by m_s ε = 8 mN, far beyond tolerance.
    assert np.all(values["c1"] * S[rows["s_zero"], 0] + S[rows["s_zero"], 1] == 0.0)


@needs_cc
def test_harness_paper_gains(harness, derivation):
    _harness_case(harness, param_defaults(derivation, "paper"), derivation.laws["sfc"],
                  derivation.laws["ismc"], seed=5, scale=0.3)


@needs_cc
@pytest.mark.parametrize("seed", [11, 12, 13])
def test_harness_random_parameter_sets(harness, derivation, seed):
    """The gains and physical parameters pass through the struct: random designs."""
    rng = np.random.default_rng(seed)
    zeta, wn = rng.uniform(0.4, 1.6), rng.uniform(10.0, 80.0)
    pole = complex(rng.uniform(-80.0, -10.0), rng.uniform(0.0, 40.0))
    eps, lam, ratio = rng.uniform(0.0, 1e-2), rng.uniform(10.0, 800.0), rng.uniform(-1, 1)
    lin = derivation.linearization
    sf = state_feedback(round(zeta, 3), round(wn, 2))
    sm = integral_sliding_mode((pole, pole.conjugate()), eps, lam)
    sfc_law = controller_law("sfc", sf.law, ratio, lin)
    ismc_law = controller_law("ismc", sm.law, ratio, lin, integral=True)
    values = {**param_defaults(derivation, "derived"),
              "m_s": rng.uniform(40, 150), "k_s": rng.uniform(1e4, 8e4),
              "c_s": rng.uniform(50, 3000), "K": rng.uniform(1, 50), "z0": rng.uniform(0.05, 0.3),
              "i_max": rng.uniform(1, 20), "ratio": float(sfc_law.ratio),
              "k1": float(sf.k[0]), "k2": float(sf.k[1]), "L": float(sf.L),
              "c0": float(sm.c0), "c1": float(sm.c1), "epsilon": float(sm.epsilon),
              "lam": float(sm.lam)}
    values["gap_total"] = values["z0"] + rng.uniform(0.05, 0.3)
    _harness_case(harness, values, sfc_law, ismc_law, seed=seed, scale=0.2)


# --------------------------------------------------------------------------- closed loop
def _plant_step(cl, dt):
    """RK4 of the plant with held currents: the closed loop's step without its controller."""
    x = ca.SX.sym("x", 6)
    iu, il = ca.SX.sym("iu"), ca.SX.sym("il")
    w, p = ca.SX.sym("w", 2), ca.SX.sym("p", len(param_vector(P)))
    k1 = cl.ode(x, iu, il, w[0], w[1], p)
    k2 = cl.ode(x + dt / 2 * k1, iu, il, w[0], w[1], p)
    k3 = cl.ode(x + dt / 2 * k2, iu, il, w[0], w[1], p)
    k4 = cl.ode(x + dt * k3, iu, il, w[0], w[1], p)
    return ca.Function("plant_step", [x, iu, il, w, p],
                       [x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4), k1[1]])


@needs_cc
@pytest.mark.parametrize("name,gains", [("sfc", "paper"), ("sfc_derived", "derived"),
                                        ("ismc", "derived")])
def test_closed_loop_with_the_c_controller_matches_casadi(controller_lib, derivation, name,
                                                          gains):
    """2 s of class-C road with ±7 kN seat pulses (75 ms every 0.25 s, alternating in
    sign): both coils hit their 5 A limit and the magnets take turns."""
    dt, n = P.sim.dt, 2000
    road = road_profile(n, dt, seed=7, speed=P.speed)
    pulses = P.with_overrides({"d_period": 0.5, "d_amp": 7000.0})
    d = (disturbance_signal(pulses, road.t)
         - disturbance_signal(pulses.with_overrides({"d_delay": 0.25}), road.t))
    W = np.vstack([road.zr, d])
    p = param_vector(P)
    cl = closed_loop(derivation.laws[name], dt)
    Y_ref = np.array(cl.run(n)(initial_state(), W, p, p)[1])

    plant = _plant_step(cl, dt)
    cp = CParams(**param_defaults(derivation, gains))
    x, xi = np.zeros(6), ctypes.c_double(0.0)
    iu, il, force = ctypes.c_double(), ctypes.c_double(), ctypes.c_double()
    Y = np.empty_like(Y_ref)
    statuses = set()
    for k in range(n):
        m = CMeas(x[0], x[1], x[2], x[3])
        xi_k = xi.value
        if name == "ismc":
            status = controller_lib.emseat_ismc_control(cp, m, dt, ctypes.byref(xi),
                                                        ctypes.byref(force),
                                                        ctypes.byref(iu), ctypes.byref(il))
        else:
            status = controller_lib.emseat_sfc_control(cp, m, ctypes.byref(force),
                                                       ctypes.byref(iu), ctypes.byref(il))
        statuses.add(status)
        x_next, acc = plant(x, iu.value, il.value, W[:, k], p)
        Y[:, k] = [*x, xi_k, float(acc), iu.value, il.value]
        x = np.array(x_next).ravel()

    scale = np.maximum(np.abs(Y_ref).max(axis=1), 1e-12)
    worst = (np.abs(Y - Y_ref).max(axis=1) / scale)
    assert worst.max() <= 1e-9, dict(zip(OUTPUT_NAMES, worst))
    # The guarded calls report saturation as it happens and no error on this road.
    assert statuses == {0, 1}, statuses  # EMSEAT_OK, EMSEAT_SATURATED
    cur_u, cur_l = Y_ref[OUTPUT_NAMES.index("i_upper")], Y_ref[OUTPUT_NAMES.index("i_lower")]
    i_max = P.magnet.i_max
    assert (cur_u == i_max).any() and (cur_l == i_max).any()  # saturation, both coils
    assert ((cur_u > 0) & (cur_u < i_max)).any() and ((cur_l > 0) & (cur_l < i_max)).any()


@needs_cc
@pytest.mark.parametrize("name", embed.CLOSED_LOOP_LAWS)
def test_committed_closed_loop_c_matches_casadi(tmp_path, derivation, name):
    """The committed CasADi C builds, and its step is CasADi's step; its run is 30 s long."""
    so = compile_shared(GENERATED / "closed_loop" / f"{name}_closed_loop.c",
                        flags=("-O1", "-fPIC", "-shared", "-ffp-contract=off"),
                        cache_dir=tmp_path)
    cl = closed_loop(derivation.laws[name], P.sim.dt)
    rng = np.random.default_rng(2)
    X = rng.normal(0.0, [[0.02], [0.2], [0.02], [0.2], [0.01], [0.1], [1e-4]], (7, 300))
    # a law's own states (an estimator's) after the seat's and ξ
    X = np.vstack([X, rng.normal(0.0, 1e-3, (cl.step.size1_in(0) - 7, 300))])
    W = np.vstack([rng.normal(0.0, 0.01, 300), rng.normal(0.0, 500.0, 300)])
    p = param_vector(P)
    got = [np.array(v) for v in load_external(f"{name}_step", so).map(300)(X, W, p, p)]
    want = [np.array(v) for v in cl.step.map(300)(X, W, p, p)]
    for g, w in zip(got, want):
        assert np.abs(g - w).max() <= 1e-12 * max(1.0, np.abs(w).max())
    run = load_external(f"{name}_run", so)
    assert run.size_in(1) == (2, P.n_steps) and run.size_out(1) == (len(OUTPUT_NAMES),
                                                                    P.n_steps)


@needs_cc
def test_struct_defaults_through_the_abi(controller_lib, derivation):
    for fn, which in (("emseat_params_default", "derived"),
                      ("emseat_params_paper_sfc", "paper")):
        got = getattr(controller_lib, fn)()
        assert {f.name: getattr(got, f.name) for f in PARAM_FIELDS} == \
            param_defaults(derivation, which)


# --------------------------------------------------------------------------- example
@needs_cc
def test_example_builds_runs_and_prints_the_expected_currents(tmp_path, derivation):
    exe = tmp_path / "example"
    _cc(*STRICT_CFLAGS, "-O2", "-I", CONTROLLER, CONTROLLER / "example" / "main.c",
        CONTROLLER / "emseat_controller.c", "-o", exe, "-lm")
    lines = subprocess.run([str(exe)], capture_output=True, text=True,
                           check=True).stdout.splitlines()
    assert len(lines) == 1 + EXAMPLE_ISMC_STEPS

    def numbers(line):
        words = line.split()
        return [float(words[k + 2]) for k, w in enumerate(words) if w in
                ("F", "i_upper", "i_lower", "xi")]

    vals = dict(zip((X1, X2, ZC, DZC), EXAMPLE_MEAS))
    vals.update({s: getattr(P.vehicle if hasattr(P.vehicle, n) else P.magnet, n)
                 for n, s in zip(PHYSICAL, _PHYS_SYMS)})
    vals[TS] = P.sim.dt

    def expected(law, xi):
        env = {**vals, XI: xi}
        return [float(sp.sympify(e).subs(env)) for e in
                (law.force, law.i_upper, law.i_lower, law.xi_next)]

    F, iu, il, _ = expected(derivation.laws["sfc_derived"], 0.0)
    assert lines[0].startswith("sfc ")
    assert numbers(lines[0]) == pytest.approx([F, iu, il], rel=1e-11, abs=1e-12)
    assert il > 0 and iu == 0  # this measurement asks the lower magnet to pull down
    xi = 0.0
    for line in lines[1:]:
        F, iu, il, xi_next = expected(derivation.laws["ismc"], xi)
        assert line.startswith("ismc ")
        assert numbers(line) == pytest.approx([F, iu, il, xi_next], rel=1e-11, abs=1e-12)
        xi = xi_next
    assert iu > 0 and il == 0


# --------------------------------------------------------------------------- python-control
_ODE = None


def _ode():
    global _ODE
    if _ODE is None:
        _ODE = closed_loop(passive_law("passive"), P.sim.dt).ode
    return _ODE


def _alpha_beta_fn(lin, magnet):
    delta = sp.Function("delta")(X1)
    gap = gaps()[magnet]
    args = [X1, X2, ZC, DZC, SYM["m_s"], SYM["k_s"], SYM["c_s"], SYM["K"], SYM["z0"],
            SYM["gap_total"]]
    return sp.lambdify(args, [lin.alpha.subs(delta, gap), lin.beta.subs(delta, gap)], "math")


@pytest.fixture(scope="module")
def ab_fns(derivation):
    return {"lower": _alpha_beta_fn(derivation.linearization, "lower"),
            "upper": _alpha_beta_fn(derivation.linearization_upper, "upper")}


@settings(max_examples=30, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(m_s=st.floats(40, 150), k_s=st.floats(1e4, 8e4), c_s=st.floats(50, 3000),
       K=st.floats(1, 50), zeta=st.floats(0.3, 2.0).filter(lambda z: abs(z - 1) > 0.02),
       wn=st.floats(5, 100), pole_re=st.floats(-90, -5), pole_im=st.floats(1, 40),
       lam=st.floats(1, 900), z_s=st.floats(-0.05, 0.05), dz_s=st.floats(-1, 1),
       z_c=st.floats(-0.05, 0.05), dz_c=st.floats(-1, 1), v=st.floats(-200, 200))
def test_symbolic_results_agree_with_python_control(derivation, ab_fns, m_s, k_s, c_s, K,
                                                    zeta, wn, pole_re, pole_im, lam, z_s,
                                                    dz_s, z_c, dz_c, v):
    lin = derivation.linearization
    prm = P.with_overrides({"m_s": m_s, "k_s": k_s, "c_s": c_s, "K": K})
    p = param_vector(prm)
    z0, gap = prm.magnet.z0, prm.magnet.gap_total
    x6 = [z_s, dz_s, z_c, dz_c, 0.0, 0.0]

    # Relative degree, α and β from the plant itself: y = z_s, y' = dz_s carries no u,
    # y'' is affine in u = i², and u = α + β v solves y'' = v (Eq. 17–18).
    for magnet in ("lower", "upper"):
        def acc(u):
            i = math.sqrt(u)
            iu, il = (0.0, i) if magnet == "lower" else (i, 0.0)
            xdot = np.array(_ode()(x6, iu, il, 0.0, 0.0, p)).ravel()
            return xdot[0], xdot[1]
        (v0, a0), (v1, a1) = acc(0.0), acc(1.0)
        assert v0 == v1 == dz_s                   # L_g h = 0
        g = a1 - a0
        assert g != 0                             # L_g L_f h ≠ 0 → r = 2
        u_star = (v - a0) / g                     # numeric solve of y'' = v
        alpha, beta = ab_fns[magnet](z_s, dz_s, z_c, dz_c, m_s, k_s, c_s, K, z0, gap)
        scale = abs(a0 / g) + abs(v / g)
        assert alpha + beta * v == pytest.approx(u_star, rel=1e-9, abs=1e-12 * scale)
        assert beta == pytest.approx(1 / g, rel=1e-9)
    assert lin.relative_degree == 2 and derivation.linearization_upper.relative_degree == 2

    # Ranks: the Brunovsky pair, and the seat's local linearization at this state.
    A, B, C = (np.array(M, dtype=float) for M in brunovsky(2))
    sym_ctrb = sp.Matrix.hstack(lin.B, lin.A * lin.B).rank()
    sym_obsv = sp.Matrix.vstack(lin.C, lin.C * lin.A).rank()
    assert np.linalg.matrix_rank(control.ctrb(A, B)) == sym_ctrb == 2
    assert np.linalg.matrix_rank(control.obsv(A, C)) == sym_obsv == 2
    sys_ = lin.system
    delta = sp.Function("delta")(X1)
    subs = {SYM["m_s"]: sp.Rational(m_s), SYM["k_s"]: sp.Rational(k_s),
            SYM["c_s"]: sp.Rational(c_s), SYM["K"]: sp.Rational(K),
            SYM["z0"]: sp.Rational(z0), SYM["gap_total"]: sp.Rational(gap)}
    rhs = sys_.rhs().subs(delta, gaps()["lower"]).subs(subs)
    Ax = rhs.jacobian(sys_.x)
    Bx = rhs.jacobian(sp.Matrix([sys_.u]))
    point = {X1: sp.Rational(z_s), X2: sp.Rational(dz_s), ZC: sp.Rational(z_c),
             DZC: sp.Rational(dz_c), sys_.u: sp.Integer(1)}
    Axn, Bxn = Ax.subs(point), Bx.subs(point)
    assert sp.Matrix.hstack(Bxn, Axn * Bxn).rank() == np.linalg.matrix_rank(
        control.ctrb(np.array(Axn, dtype=float), np.array(Bxn, dtype=float))) == 2

    # Gains: coefficient matching (Eq. 30–33) against place / acker.
    sf = state_feedback(zeta, wn)
    poles = [complex(sp.N(q, 30)) for q in sf.poles]
    k = np.array([float(q) for q in sf.k])
    for fn in (control.place, control.acker):
        assert np.ravel(fn(A, B, poles)).real == pytest.approx(k, rel=1e-9)
    assert float(sf.L) == pytest.approx(float(sf.k[0]), rel=1e-12)   # unit static gain
    # ISMC: s² + c1 s + c0 from the poles (Eq. 42–43); the linear loop's poles.
    pole = complex(pole_re, pole_im)
    sm = integral_sliding_mode((pole, pole.conjugate()), 1e-4, lam)
    assert [1.0, float(sm.c1), float(sm.c0)] == pytest.approx(
        np.poly([pole, pole.conjugate()]).real, rel=1e-12)
    Al, Bl, Cl = sm.linear_closed_loop()
    got = np.sort_complex(control.poles(control.ss(np.array(Al, dtype=float),
                                                   np.array(Bl, dtype=float),
                                                   np.array(Cl, dtype=float), 0)))
    want = np.sort_complex(np.array([pole, pole.conjugate(), -lam]))
    assert np.abs(got - want).max() <= 1e-7 * np.abs(want).max()


def test_unknown_law_writes_nothing(tmp_path):
    from emseat_sym.embedded.embed import write_generated
    from emseat_sym.errors import CodegenError
    out = tmp_path / "gen"
    with pytest.raises(CodegenError, match="law 'lqr' is not derived"):
        write_generated(out, laws=("sfc", "lqr"))
    assert not out.exists() or not any(out.rglob("*"))
