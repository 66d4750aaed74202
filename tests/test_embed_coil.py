"""The coil-aware laws of the embeddable C: against SymPy, against the coil plant's loop.

* the bias-current and the voltage law compile cleanly, and a C harness evaluates them
  at thousands of random in-range states (generic, saturated, bias force ≈ 0, sliding
  surface at 0, gaps at the ends of their range, voltages inside and outside the
  driver's range, flux at and below the law's floor), with and without energy
  recovery, for the derived and random designs; the outputs agree with the SymPy
  expressions of the coil drives (built here from the public SymPy functions, as the
  coil plant's loop builds them) to 1e-12 relative, with an error floor that follows
  the rounding of the sums they cancel;
* along a run of the coil plant (CasADi's VM), the compiled C gives, at each sample, the
  current commands of the bias drive and the voltages of the voltage drive that the loop
  applied;
* the committed coil-loop C (``generated/closed_loop/*_coil_loop.c``) compiled by the
  project's toolchain retraces CasADi's VM over a whole 30 s run, one run per drive.
"""

from __future__ import annotations

import ctypes
import subprocess
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from emseat_sym.backends.closed_loop import closed_loop
from emseat_sym.backends.loop_io import param_vector
from emseat_sym.backends.coil_loop import OUTPUT_NAMES, STATE_NAMES, coil_loop
from emseat_sym.backends.loop_io import coil_initial_state as initial_state
from emseat_sym.backends.loop_io import coil_param_vector
from emseat_sym.embedded import (COIL_MEAS_FIELDS, MEAS_FIELDS, PARAM_FIELDS, STRICT_CFLAGS,
                                 param_defaults)
from emseat_sym.embedded.coil_lift import coil_key, coil_values
from emseat_sym.params import Params
from emseat_sym.runs import DRIVE_BIAS, DRIVE_CURRENT, DRIVE_VOLTAGE, RUNS
from emseat_sym.study.road import road_from_params
from emseat_sym.symbolic.coil import current_from_flux, driver_voltage
from emseat_sym.symbolic.coil_control import (PSI_MIN, bias_current_law, pole_placement,
                                              voltage_design, voltage_law)
from emseat_sym.symbolic.design import integral_sliding_mode
from emseat_sym.symbolic.laws import controller_law
from emseat_sym.symbolic.model import gaps
from emseat_sym.symbolic.symbols import SYM
from emseat_sym.symbolic.symbols import COIL, I_MAX, TS, XI
from emseat_sym.toolchain.build import load_external
from emseat_sym.toolchain.compiler import compile_shared, find_compiler

REPO = Path(__file__).resolve().parents[1]
GENERATED = REPO / "generated"
CONTROLLER = GENERATED / "controller"
HARNESS = Path(__file__).resolve().parent / "c" / "coil_harness.c"
CC = find_compiler()
needs_cc = pytest.mark.needs_cc

P = Params()
BIAS_RUN = next(r for r in RUNS.values() if r.drive == DRIVE_BIAS)
VOLTAGE_RUN = next(r for r in RUNS.values() if r.drive == DRIVE_VOLTAGE)
X1, X2, ZC, DZC = SYM["x1"], SYM["x2"], SYM["z_c"], SYM["dz_c"]
PSI_U, PSI_L, A_C, H = COIL["psi_u"], COIL["psi_l"], COIL["a_c"], COIL["h"]
R, V_BAT, REC, I0, K, Z0, GAP = (COIL["R"], COIL["V_bat"], COIL["recovery"], COIL["i0"],
                                 SYM["K"], SYM["z0"], SYM["gap_total"])
PHYSICAL = ("m_s", "k_s", "c_s", "K", "z0", "gap_total", "i_max", "R", "V_bat", "recovery",
            "i0")
_PHYS_SYMS = [SYM[n] for n in PHYSICAL[:6]] + [I_MAX, R, V_BAT, REC, I0]
_ARGS = [X1, X2, ZC, DZC, XI, TS, PSI_U, PSI_L, A_C, H, *_PHYS_SYMS]
_F = sp.Symbol("F_req", real=True)


def _cc(*args):
    proc = subprocess.run([*CC, *map(str, args)], capture_output=True, text=True)
    assert proc.returncode == 0, f"compiler failed: {' '.join(map(str, args))}\n{proc.stderr}"
    return proc


@pytest.fixture(scope="module")
def harness(tmp_path_factory):
    exe = tmp_path_factory.mktemp("coil_harness") / "coil_harness"
    _cc(*STRICT_CFLAGS, "-O2", "-I", CONTROLLER, HARNESS, CONTROLLER / "emseat_controller.c",
        "-o", exe, "-lm")
    return exe


class CParams(ctypes.Structure):
    _fields_ = [(f.name, ctypes.c_double) for f in PARAM_FIELDS]


class CMeas(ctypes.Structure):
    _fields_ = [(f.name, ctypes.c_double) for f in MEAS_FIELDS]


class CCoilMeas(ctypes.Structure):
    _fields_ = [(f.name, ctypes.c_double) for f in COIL_MEAS_FIELDS]


@pytest.fixture(scope="module")
def lib(tmp_path_factory):
    so = tmp_path_factory.mktemp("coil_lib") / "libemseat_controller.so"
    _cc(*STRICT_CFLAGS, "-O2", "-ffp-contract=off", "-fPIC", "-shared",
        CONTROLLER / "emseat_controller.c", "-o", so, "-lm")
    lib = ctypes.CDLL(str(so))
    dbl, ptr = ctypes.c_double, ctypes.POINTER
    lib.emseat_ismc_bias_control.restype = ctypes.c_uint
    lib.emseat_ismc_bias_control.argtypes = [ptr(CParams), ptr(CMeas), dbl, ptr(dbl),
                                             ptr(dbl), ptr(dbl), ptr(dbl)]
    lib.emseat_sfc_voltage_control.restype = ctypes.c_uint
    lib.emseat_sfc_voltage_control.argtypes = [ptr(CParams), ptr(CMeas), ptr(CCoilMeas),
                                               dbl, ptr(dbl), ptr(dbl), ptr(dbl)]
    return lib


# --------------------------------------------------------------------------- reference
def _abs_terms(expr):
    return sp.Add(*[sp.Abs(t) for t in sp.Add.make_args(sp.expand(expr))])


class Reference:
    """The coil drives as the coil plant's loop builds them, evaluated with NumPy float64.

    Bias: :func:`bias_current_law` of the law's force (and the law's integral update).
    Voltage: :func:`voltage_law` of the design at max(ψ_l, PSI_MIN) with F_opp = ψ_u²/(4K),
    the upper coil's dead-beat voltage R i_u + (2K i0/z0 − ψ_u)/h as the loop writes it,
    both through :func:`driver_voltage`. Plus the sums of absolute terms that the
    rounding of the force and of the voltage law scales with.
    """

    def __init__(self, bias_law, design, ratio):
        g = gaps()
        drive = bias_current_law(_F)
        i_u = current_from_flux(PSI_U, g["upper"])
        i_l = current_from_flux(PSI_L, g["lower"])
        u_l = voltage_law(design, ratio).xreplace({COIL["psi"]: sp.Max(PSI_L, PSI_MIN),
                                                   COIL["F_opp"]: PSI_U ** 2 / (4 * K)})
        u_u = R * i_u + (2 * K * I0 / Z0 - PSI_U) / H
        self.exprs = {
            "F": bias_law.force, "F_scale": _abs_terms(bias_law.force),
            "xi_next": bias_law.xi_next,
            "u_upper_law": u_u, "u_lower_law": u_l,
            "u_upper_scale": sp.Abs(R * i_u) + (sp.Abs(2 * K * I0 / Z0) + sp.Abs(PSI_U)) / H,
            "u_lower_scale": _abs_terms(u_l),
            "lo_upper_scale": sp.Abs(R * i_u) + sp.Abs(PSI_U) / H,
            "lo_lower_scale": sp.Abs(R * i_l) + sp.Abs(PSI_L) / H,
        }
        self.fn = sp.lambdify(_ARGS, list(self.exprs.values()), "numpy")
        u = sp.Symbol("u_law", real=True)
        a, b, c = drive["coefficients"]
        du, dd = g["upper"], g["lower"]
        # what the quadratic's own rounding scales with: c's terms, b^2 and 4ac
        c_terms = sp.Abs(_F) * dd ** 2 * du ** 2 + K * I0 ** 2 * (du ** 2 + dd ** 2)
        self.drive_fn = sp.lambdify([_F, *_ARGS], [drive["i_upper"], drive["i_lower"]],
                                    "numpy")
        self.quad_fn = sp.lambdify([_F, *_ARGS], [drive["i_c"], b, b ** 2 - 4 * a * c,
                                                  b ** 2 + 4 * sp.Abs(a * c), c_terms],
                                   "numpy")
        self.driver_fn = sp.lambdify([u, *_ARGS], [driver_voltage(u, V_BAT, REC, PSI_U, i_u,
                                                                  R, H),
                                                   driver_voltage(u, V_BAT, REC, PSI_L, i_l,
                                                                  R, H)], "numpy")

    def __call__(self, S, phys):
        n = S.shape[0]
        cols = [S[:, k] for k in range(10)] + [np.full(n, phys[k]) for k in PHYSICAL]
        vals = [np.broadcast_to(np.asarray(v, dtype=float), (n,)) for v in self.fn(*cols)]
        out = dict(zip(self.exprs, vals))
        F = out["F"]
        out["i_upper"], out["i_lower"] = (np.broadcast_to(v, (n,)) for v in
                                          self.drive_fn(F, *cols))
        dF = 1e-14 * out["F_scale"]
        hi, lo = self.drive_fn(F + dF, *cols), self.drive_fn(F - dF, *cols)
        out["i_upper_dF"] = np.abs(np.asarray(hi[0]) - np.asarray(lo[0]))
        out["i_lower_dF"] = np.abs(np.asarray(hi[1]) - np.asarray(lo[1]))
        i_c, b, disc, disc_terms, c_terms = (np.broadcast_to(np.asarray(v, float), (n,))
                                             for v in self.quad_fn(F, *cols))
        ddisc = 2e-15 * disc_terms
        dsqrt = ddisc / (np.sqrt(np.maximum(disc, 0.0)) + np.sqrt(ddisc))
        den = b + np.sqrt(np.maximum(disc, 0.0))
        # i_c = -2c/den: rounding of c, and of the discriminant (cancelling where the
        # gap of one magnet is much smaller than the other's)
        out["i_c_round"] = (2e-15 * c_terms + np.abs(i_c) * dsqrt) / den
        out["u_upper"] = np.asarray(self.driver_fn(out["u_upper_law"], *cols)[0], float)
        out["u_lower"] = np.asarray(self.driver_fn(out["u_lower_law"], *cols)[1], float)
        return out


COLUMNS = ("F", "i_upper", "i_lower", "xi_next", "u_upper_law", "u_lower_law", "u_upper",
           "u_lower")


def _tolerances(ref, S):
    """Per output: 1e-12 relative plus the rounding of what the C sums and cancels."""
    xi, T_s, z_s, z_c = S[:, 4], S[:, 5], S[:, 0], S[:, 2]
    tol = {"F": 1e-12 * np.abs(ref["F"]) + 1e-14 * ref["F_scale"],
           "xi_next": 1e-12 * np.abs(ref["xi_next"]) + 1e-15 * (
               np.abs(xi) + T_s * (np.abs(z_s) + np.abs(z_c)))}
    for side in ("upper", "lower"):
        # the currents: a few ulps of i0 +- i_c, plus what F's rounding moves them by
        tol[f"i_{side}"] = (1e-12 * np.abs(ref[f"i_{side}"]) + ref[f"i_{side}_dF"]
                            + ref["i_c_round"] + 1e-15)
        law = 1e-12 * np.abs(ref[f"u_{side}_law"]) + 1e-14 * ref[f"u_{side}_scale"]
        tol[f"u_{side}_law"] = law
        # the driver only clips: its bound R i - psi/h rounds with its two terms
        tol[f"u_{side}"] = law + 1e-14 * ref[f"lo_{side}_scale"] + 1e-12 * np.abs(
            ref[f"u_{side}"])
    return tol


def _check(S, out, ref, phys, name):
    tol = _tolerances(ref, S)
    for j, key in enumerate(COLUMNS):
        err = np.abs(out[:, j] - ref[key])
        bad = np.flatnonzero(~(err <= tol[key]))
        assert bad.size == 0, (f"{name} {key}: {bad.size} of {len(S)} states disagree; "
                               f"worst state {S[bad[0]]}: C {out[bad[0], j]!r}, SymPy "
                               f"{ref[key][bad[0]]!r}, tol {tol[key][bad[0]]:.3g}")
    i_max, V = phys["i_max"], phys["V_bat"]
    assert np.all((out[:, 1:3] >= 0) & (out[:, 1:3] <= i_max))
    assert np.all(np.abs(out[:, 6:8]) <= V)
    if phys["recovery"] == 0.0:
        assert np.all(out[:, 6:8] >= 0.0)
    # The status: saturation exactly where a command is clipped, nothing else.
    at_bound = np.isin(out[:, 1], (0.0, i_max)) | np.isin(out[:, 2], (0.0, i_max))
    assert np.array_equal(out[:, 8].astype(int) & 1, at_bound.astype(int))
    cut = (out[:, 6] != out[:, 4]) | (out[:, 7] != out[:, 5])
    assert np.array_equal(out[:, 9].astype(int), cut.astype(int))
    # Away from cancellation, plain 1e-12 relative agreement.
    for j, key in ((1, "i_upper"), (2, "i_lower"), (5, "u_lower_law"), (4, "u_upper_law")):
        r = ref[key]
        if key.startswith("u_"):
            clean = np.abs(r) > 1e-3 * ref[key.replace("_law", "_scale")]
        else:
            clean = (r > 1e-3) & (ref["i_upper_dF"] + ref["i_lower_dF"] + ref["i_c_round"]
                                  < 1e-13 * r)
        assert clean.sum() > 0.1 * len(r), key
        assert np.all(np.abs(out[clean, j] - r[clean]) <= 1e-12 * np.abs(r[clean])), key


def _states(rng, phys, values, ref, scale=1.0):
    """Random in-range states by kind; rows ``z_s dz_s z_c dz_c xi T_s psi_u psi_l a_c h``."""
    def n(k):
        return max(int(k * scale), 20)

    psi_b = 2 * phys["K"] * phys["i0"] / phys["z0"]

    def block(m, zr=0.03, vr=0.3, xr=2e-4):
        z_s, z_c = rng.uniform(-zr, zr, m), rng.uniform(-zr, zr, m)
        T_s = np.where(rng.random(m) < 0.5, 1e-3, rng.uniform(1e-4, 1e-2, m))
        h = np.where(rng.random(m) < 0.5, 1e-4, 10.0 ** rng.uniform(-6, -2, m))
        return np.column_stack([z_s, rng.uniform(-vr, vr, m), z_c, rng.uniform(-vr, vr, m),
                                rng.uniform(-xr, xr, m), T_s,
                                rng.uniform(0.0, 2.0, m) * psi_b,
                                rng.uniform(0.0, 2.0, m) * psi_b,
                                rng.uniform(-20.0, 20.0, m), h])

    kinds = {"generic": block(n(3000)), "large": block(n(1000), zr=0.09, vr=3.0, xr=3e-3)}
    # The bias drive at F ~ 0 (i_c ~ 0): F = c_s dz_c + (the rest), solve for dz_c.
    B = block(n(800))
    B[:, 3] = B[:, 1]
    B[:, 3] -= ref(B, phys)["F"] / phys["c_s"]
    B[:, 3] += rng.choice([-1.0, 0.0, 1.0], len(B)) * 10.0 ** rng.uniform(-13, -7,
                                                                        len(B)) / phys["c_s"]
    kinds["F0"] = B
    # Gaps at the ends of their range.
    B = block(n(800), vr=0.5)
    du = rng.choice(np.array([0.0, 1e-12, 1e-9, 1e-6, 1e-3]), len(B))
    du = np.where(rng.random(len(B)) < 0.5, du, phys["gap_total"] - du)
    B[:, 2] = B[:, 0] - phys["z0"] + du
    kinds["gap_edge"] = B
    # The sliding surface exactly 0: sgn(0) = 0 (Eq. 46).
    B = block(n(200))
    B[:, 0] = rng.integers(-40, 41, len(B)) / 1024.0
    B[:, 4] = 0.0
    B[:, 1] = -(values["c1"] * B[:, 0])
    kinds["s_zero"] = B
    # Voltages the driver can apply: a_c (the lower law is affine in it) and psi_u (the
    # upper coil's voltage is affine in it) solved for a target inside +-V_bat.
    B = block(n(1500), zr=1e-3, vr=1e-2)
    V = phys["V_bat"]
    du = phys["z0"] + B[:, 2] - B[:, 0]
    slope = phys["R"] * du / (2 * phys["K"]) - 1.0 / B[:, 9]
    B[:, 6] = (rng.uniform(-1.2, 1.2, len(B)) * V - psi_b / B[:, 9]) / slope
    B = B[(B[:, 6] >= 0.0) & (B[:, 6] <= 2 * psi_b)]
    u0 = ref(B, phys)["u_lower_law"]
    B1 = B.copy()
    B1[:, 8] += 1.0
    B[:, 8] += (rng.uniform(-1.2, 1.2, len(B)) * V - u0) / (ref(B1, phys)["u_lower_law"] - u0)
    kinds["in_range"] = B
    # Flux at, below and around the law's floor (the unipolar rule and the floor act).
    B = block(n(600))
    tiny = np.array([-1e-3, -1e-9, 0.0, 1e-12, PSI_MIN, 1e-6, 1e-3, 1.0])
    B[:, 7] = rng.choice(tiny, len(B))
    B[:, 6] = np.where(rng.random(len(B)) < 0.5, rng.choice(tiny, len(B)), B[:, 6])
    kinds["low_flux"] = B
    return kinds


def _inside_gap(S, phys):
    delta_u = -S[:, 0] + phys["z0"] + S[:, 2]
    return (delta_u >= 0.0) & (-delta_u + phys["gap_total"] >= 0.0)


def _run_harness(exe, values, S):
    lines = [" ".join(repr(float(values[f.name])) for f in PARAM_FIELDS), str(len(S))]
    lines += [" ".join(repr(float(v)) for v in row) for row in S]
    proc = subprocess.run([str(exe)], input="\n".join(lines) + "\n", capture_output=True,
                          text=True)
    assert proc.returncode == 0, proc.stderr
    out = np.loadtxt(proc.stdout.splitlines(), ndmin=2)
    assert out.shape == (len(S), 10)
    return out


def _harness_case(exe, values, bias_law, design, seed, scale=1.0):
    phys = {k: values[k] for k in PHYSICAL}
    ref = Reference(bias_law, design, values["ratio"])
    kinds = _states(np.random.default_rng(seed), phys, values, ref, scale)
    kinds = {k: B[_inside_gap(B, phys)] for k, B in kinds.items()}
    S = np.vstack(list(kinds.values()))
    out = _run_harness(exe, values, S)
    _check(S, out, ref(S, phys), phys, f"seed {seed}")
    return kinds, S, out


# --------------------------------------------------------------------------- C vs SymPy
@needs_cc
@pytest.mark.parametrize("recovery", [1.0, 0.0])
def test_harness_agrees_with_sympy(harness, derivation, recovery):
    values = {**param_defaults(derivation, "derived"), "recovery": recovery}
    c = derivation.params.control
    design = voltage_design(c.zeta, c.wn, derivation.params.driver.coil_pole)
    kinds, S, out = _harness_case(harness, values, derivation.laws[BIAS_RUN.name], design,
                                  seed=21 + int(recovery))
    assert len(S) >= 7000
    i_max, V = values["i_max"], values["V_bat"]
    # Both ends of every range are reached, and commands strictly inside them.
    assert (out[:, 1:3] == i_max).any() and (out[:, 1:3] == 0.0).any()
    assert ((out[:, 2] > 0) & (out[:, 2] < i_max) & (out[:, 1] > 0)).mean() > 0.2
    assert (out[:, 6:8] == V).any() and (np.abs(out[:, 6:8]) < V).mean() > 0.1
    assert (out[:, 6:8] == (-V if recovery else 0.0)).any()
    # The unipolar rule binds somewhere: a voltage above -V_bat but below 0 (recovery),
    # never below 0 without it.
    if recovery:
        assert ((out[:, 6:8] < 0) & (out[:, 6:8] > -V) & (out[:, 4:6] < out[:, 6:8])).any()
    # Where neither current is clipped, they are i0 -+ i_c and deliver the force F.
    du = values["z0"] + S[:, 2] - S[:, 0]
    dd = values["gap_total"] - du
    inner = (out[:, 1] > 0) & (out[:, 1] < i_max) & (out[:, 2] > 0) & (out[:, 2] < i_max)
    inner &= np.minimum(du, dd) > 1e-2
    assert inner.sum() > 1000
    iu, il, F = out[inner, 1], out[inner, 2], out[inner, 0]
    assert np.allclose(iu + il, 2 * values["i0"], rtol=1e-13, atol=0)
    pull = values["K"] * np.column_stack([il ** 2 / dd[inner] ** 2, iu ** 2 / du[inner] ** 2])
    assert np.all(np.abs(pull[:, 0] - pull[:, 1] - F) <= 1e-12 * pull.sum(axis=1)
                  + 1e-9 * np.abs(F))


@needs_cc
@pytest.mark.parametrize("seed", [31, 32])
def test_harness_random_designs(harness, derivation, seed):
    """Gains, coil values and physical parameters pass through the struct."""
    rng = np.random.default_rng(seed)
    pole = complex(rng.uniform(-80.0, -10.0), rng.uniform(0.0, 40.0))
    sm = integral_sliding_mode((pole, pole.conjugate()), rng.uniform(0.0, 1e-2),
                               rng.uniform(10.0, 800.0))
    ratio = round(rng.uniform(-1, 1), 3)
    law = controller_law("bias", sm.law, ratio, derivation.linearization, integral=True)
    re, im, real = (int(v) for v in rng.integers((10, 0, 50), (80, 60, 400)))
    design = pole_placement((-re + im * sp.I, -re - im * sp.I, -real))
    values = {**param_defaults(derivation, "derived"),
              "m_s": rng.uniform(40, 150), "k_s": rng.uniform(1e4, 8e4),
              "c_s": rng.uniform(50, 3000), "K": rng.uniform(1, 50),
              "z0": rng.uniform(0.05, 0.3), "i_max": rng.uniform(1, 20), "ratio": ratio,
              "c0": float(sm.c0), "c1": float(sm.c1), "epsilon": float(sm.epsilon),
              "lam": float(sm.lam), "R": rng.uniform(0.0, 500.0),
              "V_bat": rng.uniform(12.0, 400.0), "recovery": float(rng.integers(0, 2)),
              "k1_v": float(design.k[0]), "k2_v": float(design.k[1]),
              "k3_v": float(design.k[2]), "L_v": float(design.L)}
    values["gap_total"] = values["z0"] + rng.uniform(0.05, 0.3)
    values["i0"] = rng.uniform(0.05, 0.9) * values["i_max"]
    _harness_case(harness, values, law, design, seed=seed, scale=0.4)


def test_defaults_are_the_coil_plants_values(derivation):
    values = param_defaults(derivation)
    pk = dict(zip(("R", "V_bat", "recovery", "i0"), coil_param_vector(P)))
    assert {k: values[k] for k in pk} == pytest.approx(pk, rel=0, abs=0)
    c = P.control
    design = voltage_design(c.zeta, c.wn, P.driver.coil_pole)
    assert [values[k] for k in ("k1_v", "k2_v", "k3_v", "L_v")] == [
        float(design.k[0]), float(design.k[1]), float(design.k[2]), float(design.L)]
    freewheel = P.with_overrides({"drive": "freewheel", "i_bias": 1.5})
    assert coil_values(freewheel)["recovery"] == 0.0 and coil_values(freewheel)["i0"] == 1.5
    assert coil_key(BIAS_RUN) == "ismc_bias" and coil_key(VOLTAGE_RUN) == "sfc_voltage"


# --------------------------------------------------------------------------- C vs coil loop
def _coil_trace(derivation, run, n=600):
    """600 samples of the coil plant (one inner update per sample), with a coil the
    supply can drive (3 ohm, 40 V), so that voltages are inside and at the limits."""
    p = P.with_overrides({"t_end": n * P.sim.dt, "resistance": "given", "R_coil": 3.0,
                          "V_bat": 40.0})
    loop = coil_loop(derivation.laws[run.name], p, run.drive, substeps=1)
    road = road_from_params(p)
    d = np.zeros_like(road.zr)
    Y = loop.simulate(p, road.zr, d)
    return p, road.zr, d, Y


@needs_cc
def test_bias_commands_are_the_coil_loops(lib, derivation):
    p, zr, d, Y = _coil_trace(derivation, BIAS_RUN)
    row = OUTPUT_NAMES.index
    cp = CParams(**{**param_defaults(derivation, BIAS_RUN.gains), **coil_values(p)})
    xi, F = ctypes.c_double(), ctypes.c_double()
    iu, il = ctypes.c_double(), ctypes.c_double()
    got = np.empty((3, Y.shape[1]))
    for k in range(Y.shape[1]):   # the C at each sample's state, as the loop's controller
        x = Y[:len(STATE_NAMES), k]
        xi.value = x[STATE_NAMES.index("xi")]
        st = lib.emseat_ismc_bias_control(cp, CMeas(*x[:4]), p.sim.dt, ctypes.byref(xi),
                                          ctypes.byref(F), ctypes.byref(iu),
                                          ctypes.byref(il))
        assert not st & 0x1F0, st
        got[:, k] = iu.value, il.value, xi.value
    cmd = np.vstack([Y[row("i_upper_cmd")], Y[row("i_lower_cmd")]])
    assert np.abs(got[:2] - cmd).max() <= 1e-12 * P.magnet.i_max
    xi_next = Y[row("xi"), 1:]        # the loop's integral at the next sample
    assert np.abs(got[2, :-1] - xi_next).max() <= 1e-12 * np.abs(xi_next).max()
    assert np.ptp(cmd[0]) > 1e-3 and np.abs(xi_next).max() > 0   # commands and xi move


@needs_cc
def test_voltages_are_the_coil_loops(lib, derivation):
    p, zr, d, Y = _coil_trace(derivation, VOLTAGE_RUN)
    row = OUTPUT_NAMES.index
    ode = closed_loop(derivation.laws[VOLTAGE_RUN.name], p.sim.dt).ode
    cp = CParams(**{**param_defaults(derivation, VOLTAGE_RUN.gains), **coil_values(p)})
    pv = param_vector(p)
    law = (ctypes.c_double * 2)()
    uu, ul = ctypes.c_double(), ctypes.c_double()
    got = np.empty((2, Y.shape[1]))
    for k in range(Y.shape[1]):
        x = Y[:len(STATE_NAMES), k]
        i_u, i_l = Y[row("i_upper"), k], Y[row("i_lower"), k]
        a_c = float(ode(x[:6], i_u, i_l, zr[k], d[k], pv)[3])
        c = CCoilMeas(x[STATE_NAMES.index("psi_upper")], x[STATE_NAMES.index("psi_lower")],
                      a_c)
        st = lib.emseat_sfc_voltage_control(cp, CMeas(*x[:4]), c, p.sim.dt, law,
                                            ctypes.byref(uu), ctypes.byref(ul))
        assert not st & 0x1F0, st
        got[:, k] = uu.value, ul.value
    want = np.vstack([Y[row("u_upper")], Y[row("u_lower")]])
    V = p.magnet.V_bat
    assert np.abs(got - want).max() <= 1e-12 * V
    assert (np.abs(want) < V).mean() > 0.3 and (np.abs(want) == V).any()


# --------------------------------------------------------------------------- coil-loop C
@needs_cc
@pytest.mark.parametrize("drive", [DRIVE_CURRENT, DRIVE_BIAS, DRIVE_VOLTAGE])
def test_committed_coil_loop_c_matches_casadi(tmp_path, derivation, drive):
    """One controlled run per drive: its committed C, compiled and loaded by the toolchain,
    retraces CasADi's VM over the whole run."""
    run = next(r for r in RUNS.values() if r.controlled and r.drive == drive)
    name = run.name
    so = compile_shared(GENERATED / "closed_loop" / f"{name}_coil_loop.c",
                        flags=("-O1", "-fPIC", "-shared", "-ffp-contract=off"),
                        cache_dir=tmp_path)
    loop = coil_loop(derivation.laws[name], P, drive)
    compiled = load_external(f"{name}_coil_run", so)
    road = road_from_params(P)
    W = np.vstack([road.zr, np.zeros_like(road.zr)])
    args = (initial_state(P, drive), W, param_vector(P), param_vector(P),
            coil_param_vector(P))
    got = [np.array(v) for v in compiled(*args)]
    want = [np.array(v) for v in loop.run(P.n_steps)(*args)]
    assert got[1].shape == (len(OUTPUT_NAMES), P.n_steps)
    for g, w in zip(got, want):
        scale = np.maximum(np.abs(w).max(axis=-1, keepdims=True), 1e-300)
        worst = np.abs(g - w) / scale
        assert worst.max() <= 1e-12, dict(zip(OUTPUT_NAMES, worst.max(axis=-1)))
    step = load_external(f"{name}_{drive}_coil_step", so)
    assert step.name_in() == ["x", "w", "p", "pc", "pk"]
