"""The magnetic-levitation example (examples/maglev.py): a plant that is not the seat goes
through derive → verify → closed-loop C → simulate → embeddable C with the package as it
is, and every stage is checked against numbers worked out by hand."""

import ctypes
import importlib.util
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

ROOT = Path(__file__).resolve().parents[1]


def _load():
    spec = importlib.util.spec_from_file_location("maglev", ROOT / "examples" / "maglev.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


maglev = _load()
S = maglev.PLANT.symbol


@pytest.fixture(scope="module")
def design():
    return maglev.design()


def test_the_linearization_is_the_hand_derived_one(design):
    lin = design.linearization
    y, v, i, m, g, C, R, L = (S(n) for n in ("y", "v", "i", "m", "g", "C", "R", "L"))
    assert design.relative_degree == 3 and lin.proven
    # L_g L_f^2 h = -2 C i / (m y^2 L); alpha = -L_f^3 h / L_g L_f^2 h
    assert sp.simplify(lin.beta + m * y ** 2 * L / (2 * C * i)) == 0
    assert sp.simplify(lin.alpha - i * (L * v + R * y) / y) == 0
    assert [sp.simplify(e - w) for e, w in
            zip(lin.phi, (y, v, g - C * i ** 2 / (m * y ** 2)))] == [0, 0, 0]


def test_gains_and_python_control_verdict(design):
    from emseat_sym.control.tracking import check_tracking
    # (s + 40)((s + 40)^2 + 30^2) = s^3 + 120 s^2 + 5700 s + 100000
    assert design.k == (100000.0, 5700.0, 120.0) and design.L == 100000.0
    c = check_tracking(design)
    assert c.passes and c.gains_agree and c.poles_agree
    assert c.controllability_rank == c.observability_rank == 3
    assert c.static_gain == pytest.approx(1.0, abs=1e-12)
    assert np.allclose(c.place_k, design.k, rtol=1e-9)


def _linear_response(design, z0, y_ref, t):
    """z1(t) of the designed chain z' = (A - B k) z + B L y_ref from z0."""
    from scipy.linalg import expm
    A = np.array(design.linearization.A.tolist(), dtype=float)
    B = np.array(design.linearization.B.tolist(), dtype=float)
    Acl = A - B @ np.array(design.k)[None, :]
    z_inf = -np.linalg.solve(Acl, B[:, 0] * design.L * y_ref)
    return np.array([(z_inf + expm(Acl * tk) @ (z0 - z_inf))[0] for tk in t])


@pytest.mark.needs_cc
def test_closed_loop_c_follows_the_designed_linear_response(design):
    loop, t, tr = maglev.step_run(dt=1e-4, t_end=0.3)
    y0, y1 = 0.012, 0.010
    z0 = np.array([y0, 0.0, 0.0])     # held still: v = 0, and the magnet carries the ball
    lin = _linear_response(design, z0, y1, t[::100])
    # sampled at 10 kHz with the voltage held: within 0.5 % of the 2 mm step
    assert np.max(np.abs(tr["y"][::100] - lin)) < 0.005 * (y0 - y1)
    assert tr["y"][-1] == pytest.approx(y1, abs=1e-7)
    assert np.max(np.abs(tr["u"])) <= maglev.SUPPLY_V
    # at rest at the end the coil holds the ball: u = R i with i = y sqrt(m g / C)
    assert tr["i"][-1] == pytest.approx(maglev.hold_current(y1), rel=1e-5)
    assert tr["u"][-1] == pytest.approx(10.0 * maglev.hold_current(y1), rel=1e-4)


def test_the_loop_applies_the_symbolic_law(design):
    """Each sample's voltage is the SymPy law at that sample's state (CasADi VM)."""
    loop, t, tr = maglev.step_run(dt=1e-3, t_end=0.1, engine="casadi_vm")
    values = {S(k): v for k, v in maglev.PLANT.values().items()}
    values.update(design.law.parameters)
    f = sp.lambdify([S("y"), S("v"), S("i"), design.law.references[0]],
                    design.u.subs(values), "numpy")
    want = np.clip(f(tr["y"], tr["v"], tr["i"], 0.010), -maglev.SUPPLY_V, maglev.SUPPLY_V)
    assert np.allclose(tr["u"], want, rtol=1e-12, atol=1e-12)


@pytest.mark.needs_cc
def test_embeddable_c_equals_the_symbolic_law(design, tmp_path):
    from emseat_sym.embedded.any_law import law_c_source
    from emseat_sym.toolchain.compiler import find_compiler
    src = law_c_source(maglev.PLANT, design.law, "maglev_law")
    for name, text in src.items():
        (tmp_path / name).write_text(text)
    so = tmp_path / "libmaglev_law.so"
    cc = find_compiler()
    subprocess.run([*([cc] if isinstance(cc, str) else list(cc)), "-std=c99", "-O2",
                    "-Wall", "-Wextra", "-Werror", "-pedantic", "-fPIC", "-shared",
                    "-o", str(so), str(tmp_path / "maglev_law.c"), "-lm"],
                   check=True, capture_output=True, text=True)
    lib = ctypes.CDLL(str(so))
    names = [q.name for q in maglev.PLANT.parameters] + [str(k) for k in design.law.parameters]

    class Params(ctypes.Structure):
        _fields_ = [(n, ctypes.c_double) for n in names]

    class State(ctypes.Structure):
        _fields_ = [("unused_", ctypes.c_double)]

    defaults = Params.in_dll(lib, "MAGLEV_LAW_DEFAULTS")
    want_defaults = {**maglev.PLANT.values(),
                     **{str(k): v for k, v in design.law.parameters.items()}}
    assert {n: getattr(defaults, n) for n in names} == want_defaults
    step = lib.maglev_law_step
    arr = ctypes.POINTER(ctypes.c_double)
    step.argtypes = [arr, arr, ctypes.POINTER(Params), ctypes.POINTER(State), arr]
    values = {S(k): v for k, v in maglev.PLANT.values().items()}
    values.update(design.law.parameters)
    f = sp.lambdify([S("y"), S("v"), S("i"), design.law.references[0]],
                    design.u.subs(values), "math")
    rng = np.random.default_rng(7)
    out = (ctypes.c_double * 1)()
    for _ in range(500):
        y, v, i, r = rng.uniform(0.004, 0.02), rng.normal(0, 0.05), rng.uniform(0.1, 2), \
            rng.uniform(0.005, 0.015)
        meas = (ctypes.c_double * 3)(y, v, i)
        ref = (ctypes.c_double * 1)(r)
        assert step(meas, ref, ctypes.byref(defaults), ctypes.byref(State()), out) == 0
        want = min(max(f(y, v, i, r), -maglev.SUPPLY_V), maglev.SUPPLY_V)
        assert out[0] == pytest.approx(want, rel=1e-12, abs=1e-12)
    # a non-finite result (no current: the input gain vanishes) is refused, out untouched
    out[0] = 123.0
    meas = (ctypes.c_double * 3)(0.01, 0.0, 0.0)
    assert step(meas, (ctypes.c_double * 1)(0.01), ctypes.byref(defaults),
                ctypes.byref(State()), out) == -1
    assert out[0] == 123.0


@pytest.mark.needs_cc
def test_the_example_runs_as_a_script(tmp_path):
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "maglev.py"), "--out",
                        str(tmp_path / "c")], capture_output=True, text=True, timeout=600,
                       cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert "relative degree 3 of 3 states" in r.stdout and "(agree: True)" in r.stdout
    assert {p.name for p in (tmp_path / "c").iterdir()} == {"maglev_law.h", "maglev_law.c"}


def test_plant_and_law_refuse_what_does_not_fit():
    from emseat_sym.backends.composed_loop import composed_loop
    from emseat_sym.errors import ParameterError
    from emseat_sym.symbolic.plant import Law, Plant, Quantity as Q
    with pytest.raises(ParameterError, match="not a new identifier"):
        Plant("p", states=(Q("x", "m"), Q("x", "m")), inputs=(), rhs=lambda s: [0, 0])
    with pytest.raises(ParameterError, match="has no value"):
        Plant("p", states=(Q("x", "m"),), inputs=(), parameters=(Q("k", "N/m"),),
              rhs=lambda s: [0])
    with pytest.raises(ParameterError, match="not an input"):
        composed_loop(maglev.PLANT, Law("bad", drives={"y": 0}), 1e-3)
    with pytest.raises(ParameterError, match="does not measure"):
        composed_loop(maglev.PLANT, Law("blind", drives={"u": S("y")}), 1e-3)
    with pytest.raises(ParameterError, match="not affine"):
        maglev.PLANT.affine("y", "u") and Plant(
            "q", states=(Q("x", "m"),), inputs=(Q("w", "1"),),
            rhs=lambda s: [s("w") ** 2]).affine("x", "w")
    assert math.isclose(maglev.hold_current(0.01), 0.01 * math.sqrt(0.05 * 9.81 / 1e-4))
