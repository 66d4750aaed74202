"""The guards of the embeddable C controller, scenario by scenario and under a fuzzer.

* ``emseat_params_check`` accepts the committed initialisers and refuses each broken
  rule (NaN, zero, negative K, z0, gap_total, i_max; z0 at or beyond gap_total), and
  ``emseat_params_problem`` names the field;
* every law returns a status; on an error both currents and the force are 0: the
  armature outside the gap, a NaN measurement, bad parameters, a bad sample period;
  the coil-aware laws likewise (the bias drive's currents and force, the voltage law's
  voltages), for their own inputs too (flux linkages, body acceleration, update period,
  the coil fields of the parameters) and a bias coefficient that underflows;
* the ISMC integral is held through a bad sample and continues from the last good value,
  a non-finite integral is reset to 0, and it is kept within its documented bound;
* saturation is reported with the current at i_max;
* every public law function of the generated C returns a status and goes through the
  shared guards, so a law added later is guarded the same way;
* a fuzz driver built with ``-fsanitize=address,undefined,float-divide-by-zero
  -fno-sanitize-recover=all`` drives all four laws and the check with one million random
  and adversarial samples and finds no broken promise and no sanitizer report;
* the README's C snippet builds and runs.
"""

from __future__ import annotations

import ctypes
import math
import re
import subprocess
from pathlib import Path

import pytest

from emseat_sym.embedded import COIL_MEAS_FIELDS, MEAS_FIELDS, PARAM_FIELDS, STRICT_CFLAGS
from emseat_sym.embedded.cprinter import param_checks
from emseat_sym.embedded.fields import PARAM_RULES, param_rule
from emseat_sym.toolchain.compiler import find_compiler

REPO = Path(__file__).resolve().parents[1]
CONTROLLER = REPO / "generated" / "controller"
FUZZ = Path(__file__).resolve().parent / "c" / "controller_fuzz.c"
CC = find_compiler()
needs_cc = pytest.mark.needs_cc
SANITIZE = ("-fsanitize=address,undefined,float-divide-by-zero", "-fno-sanitize-recover=all")
FUZZ_SAMPLES = 1_000_000

# The status bits, as the header documents them.
OK, SATURATED, XI_HELD, XI_CLAMPED, XI_RESET = 0, 1, 2, 4, 8
GAP_OUTSIDE, NONFINITE, BAD_PARAMS, NUMERIC, NULL_ARG = 16, 32, 64, 128, 256
ERRORS = 0x1F0
NAN, INF = float("nan"), float("inf")


class CParams(ctypes.Structure):
    _fields_ = [(f.name, ctypes.c_double) for f in PARAM_FIELDS]


class CMeas(ctypes.Structure):
    _fields_ = [(f.name, ctypes.c_double) for f in MEAS_FIELDS]


class CCoilMeas(ctypes.Structure):
    _fields_ = [(f.name, ctypes.c_double) for f in COIL_MEAS_FIELDS]


def _cc(*args):
    proc = subprocess.run([*CC, *map(str, args)], capture_output=True, text=True)
    assert proc.returncode == 0, f"compiler failed: {' '.join(map(str, args))}\n{proc.stderr}"
    return proc


@pytest.fixture(scope="module")
def lib(tmp_path_factory):
    so = tmp_path_factory.mktemp("guards") / "libemseat_controller.so"
    _cc(*STRICT_CFLAGS, "-O2", "-fPIC", "-shared", CONTROLLER / "emseat_controller.c",
        "-o", so, "-lm")
    lib = ctypes.CDLL(str(so))
    dbl, ptr, st = ctypes.c_double, ctypes.POINTER, ctypes.c_uint
    lib.emseat_params_check.restype = st
    lib.emseat_params_check.argtypes = [ptr(CParams)]
    lib.emseat_params_problem.restype = ctypes.c_char_p
    lib.emseat_params_problem.argtypes = [ptr(CParams)]
    lib.emseat_status_str.restype = ctypes.c_char_p
    lib.emseat_status_str.argtypes = [st]
    lib.emseat_sfc_control.restype = st
    lib.emseat_sfc_control.argtypes = [ptr(CParams), ptr(CMeas), ptr(dbl), ptr(dbl), ptr(dbl)]
    lib.emseat_ismc_control.restype = st
    lib.emseat_ismc_control.argtypes = [ptr(CParams), ptr(CMeas), dbl, ptr(dbl), ptr(dbl),
                                        ptr(dbl), ptr(dbl)]
    lib.emseat_sfc_currents.restype = dbl
    lib.emseat_sfc_currents.argtypes = [ptr(CParams), ptr(CMeas), ptr(dbl), ptr(dbl)]
    lib.emseat_ismc_step.restype = dbl
    lib.emseat_ismc_step.argtypes = [ptr(CParams), ptr(CMeas), dbl, ptr(dbl), ptr(dbl),
                                     ptr(dbl)]
    lib.emseat_ismc_bias_control.restype = st
    lib.emseat_ismc_bias_control.argtypes = [ptr(CParams), ptr(CMeas), dbl, ptr(dbl),
                                             ptr(dbl), ptr(dbl), ptr(dbl)]
    lib.emseat_sfc_voltage_control.restype = st
    lib.emseat_sfc_voltage_control.argtypes = [ptr(CParams), ptr(CMeas), ptr(CCoilMeas),
                                               dbl, ptr(dbl), ptr(dbl), ptr(dbl)]
    lib.emseat_params_default.restype = CParams
    lib.emseat_params_paper_sfc.restype = CParams
    return lib


def _params(lib, **changes):
    p = lib.emseat_params_default()
    for name, value in changes.items():
        setattr(p, name, value)
    return p


MEAS = (-0.002, 0.08, 0.004, -0.05)


def sfc(lib, p, meas=MEAS):
    F, iu, il = ctypes.c_double(7.0), ctypes.c_double(7.0), ctypes.c_double(7.0)
    st = lib.emseat_sfc_control(p, CMeas(*meas), ctypes.byref(F), ctypes.byref(iu),
                                ctypes.byref(il))
    return st, F.value, iu.value, il.value


def ismc(lib, p, xi, meas=MEAS, T_s=1e-3):
    F, iu, il = ctypes.c_double(7.0), ctypes.c_double(7.0), ctypes.c_double(7.0)
    x = ctypes.c_double(xi)
    st = lib.emseat_ismc_control(p, CMeas(*meas), T_s, ctypes.byref(x), ctypes.byref(F),
                                 ctypes.byref(iu), ctypes.byref(il))
    return st, F.value, iu.value, il.value, x.value


def bias(lib, p, xi, meas=MEAS, T_s=1e-3):
    F, iu, il = ctypes.c_double(7.0), ctypes.c_double(7.0), ctypes.c_double(7.0)
    x = ctypes.c_double(xi)
    st = lib.emseat_ismc_bias_control(p, CMeas(*meas), T_s, ctypes.byref(x),
                                      ctypes.byref(F), ctypes.byref(iu), ctypes.byref(il))
    return st, F.value, iu.value, il.value, x.value


COIL_MEAS = (290.0, 310.0, 0.5)   # psi_upper, psi_lower (V s), a_c (m/s^2)


def voltage(lib, p, meas=MEAS, coil=COIL_MEAS, h=1e-4):
    law = (ctypes.c_double * 2)(7.0, 7.0)
    uu, ul = ctypes.c_double(7.0), ctypes.c_double(7.0)
    st = lib.emseat_sfc_voltage_control(p, CMeas(*meas), CCoilMeas(*coil), h, law,
                                        ctypes.byref(uu), ctypes.byref(ul))
    return st, law[0], law[1], uu.value, ul.value


def _safe(out):
    return out[1:4] == (0.0, 0.0, 0.0)


def _off(out):
    """The voltage law's safe state: no voltage demanded, none applied."""
    return out[1:] == (0.0, 0.0, 0.0, 0.0)


# --------------------------------------------------------------------------- parameters
@needs_cc
def test_initialisers_pass_the_check(lib):
    for fn in ("emseat_params_default", "emseat_params_paper_sfc"):
        p = getattr(lib, fn)()
        assert lib.emseat_params_check(p) == OK and lib.emseat_params_problem(p) is None
    assert lib.emseat_params_check(None) == NULL_ARG


@needs_cc
@pytest.mark.parametrize("name,value,problem", [
    ("K", NAN, "K must be finite and > 0"), ("K", 0.0, "K must be finite and > 0"),
    ("K", -12.0, "K must be finite and > 0"), ("z0", NAN, "z0 must be finite and > 0"),
    ("z0", 0.0, "z0 must be finite and > 0"), ("z0", 0.4, "z0 must be < gap_total"),
    ("z0", 0.5, "z0 must be < gap_total"), ("gap_total", 0.0, "gap_total must be finite"),
    ("gap_total", -0.4, "gap_total must be finite"), ("gap_total", INF, "gap_total must"),
    ("i_max", NAN, "i_max must be finite and > 0"), ("i_max", -5.0, "i_max must be"),
    ("m_s", 0.0, "m_s must be"), ("c_s", -1.0, "c_s must be finite and >= 0"),
    ("lam", -1.0, "lam must be"), ("k1", INF, "k1 must be finite"),
    ("c0", NAN, "c0 must be finite"), ("ratio", -INF, "ratio must be finite"),
    ("R", -1.0, "R must be finite and >= 0"), ("V_bat", 0.0, "V_bat must be finite and > 0"),
    ("recovery", 0.5, "recovery must be 0 or 1"), ("recovery", NAN, "recovery must be"),
    ("i0", 0.0, "i0 must be finite and > 0"), ("k3_v", NAN, "k3_v must be finite"),
    ("L_v", INF, "L_v must be finite")])
def test_bad_parameters_are_refused_and_command_nothing(lib, name, value, problem):
    p = _params(lib, **{name: value})
    assert lib.emseat_params_check(p) == BAD_PARAMS
    assert lib.emseat_params_problem(p).decode().startswith(problem)
    out = sfc(lib, p)
    assert out[0] == BAD_PARAMS and _safe(out)
    out = ismc(lib, p, 1e-5)
    assert out[0] & BAD_PARAMS and _safe(out) and out[4] == 1e-5  # integral held
    out = bias(lib, p, 1e-5)
    assert out[0] & BAD_PARAMS and _safe(out) and out[4] == 1e-5
    out = voltage(lib, p)
    assert out[0] & BAD_PARAMS and _off(out)
    # The former interface commands nothing either (it used to drive i_max or -i_max).
    iu, il = ctypes.c_double(7.0), ctypes.c_double(7.0)
    assert lib.emseat_sfc_currents(p, CMeas(*MEAS), ctypes.byref(iu), ctypes.byref(il)) == 0
    assert (iu.value, il.value) == (0.0, 0.0)


def test_every_field_has_a_check():
    body, doc = param_checks()
    for f in PARAM_FIELDS:   # finite, or one of a set of values (which are finite)
        one_of = param_rule(f.name).startswith("in ") and f"(p->{f.name} == " in body
        assert f"isfinite(p->{f.name})" in body or one_of, f.name
    assert "p->recovery == 0.0 || p->recovery == 1.0" in body
    assert set(PARAM_RULES) <= {f.name for f in PARAM_FIELDS}
    assert param_rule("K") == "> 0" and "z0 < gap_total" in doc
    source = (CONTROLLER / "emseat_controller.c").read_text()
    assert body in source
    header = (CONTROLLER / "emseat_controller.h").read_text()
    assert doc in header


# --------------------------------------------------------------------------- measurements
@needs_cc
@pytest.mark.parametrize("delta_u", [-1e-9, -0.01, 0.4 + 1e-9, 0.5, -1e300])
def test_armature_outside_the_gap_commands_nothing(lib, delta_u):
    p = _params(lib)
    z_s = 0.01
    meas = (z_s, 0.3, z_s - p.z0 + delta_u, 0.0)
    for out in (sfc(lib, p, meas), ismc(lib, p, 2e-5, meas), bias(lib, p, 2e-5, meas)):
        assert out[0] & GAP_OUTSIDE and _safe(out)
    assert ismc(lib, p, 2e-5, meas)[4] == 2e-5 == bias(lib, p, 2e-5, meas)[4]
    out = voltage(lib, p, meas)
    assert out[0] & GAP_OUTSIDE and _off(out)


@needs_cc
def test_gap_ends_are_inside(lib):
    p = _params(lib)
    for delta_u in (0.0, p.gap_total):
        meas = (0.0, 0.3, -p.z0 + delta_u, 0.0)
        st, F, iu, il = sfc(lib, p, meas)
        assert not st & ERRORS and iu >= 0 and il >= 0


@needs_cc
@pytest.mark.parametrize("k", range(4))
@pytest.mark.parametrize("bad", [NAN, INF, -INF])
def test_non_finite_measurement_commands_nothing(lib, k, bad):
    meas = list(MEAS)
    meas[k] = bad
    p = _params(lib)
    assert sfc(lib, p, meas)[0] & NONFINITE and _safe(sfc(lib, p, meas))
    out = ismc(lib, p, 3e-5, meas)
    assert out[0] == NONFINITE | XI_HELD and _safe(out) and out[4] == 3e-5
    out = bias(lib, p, 3e-5, meas)
    assert out[0] == NONFINITE | XI_HELD and _safe(out) and out[4] == 3e-5
    out = voltage(lib, p, meas)
    assert out[0] == NONFINITE and _off(out)


# --------------------------------------------------------------------------- coil laws
@needs_cc
def test_coil_laws_command_within_their_ranges(lib):
    p = _params(lib)
    st, F, iu, il, xi = bias(lib, p, 0.0)
    assert st in (OK, SATURATED) and 0 < iu < p.i_max and 0 < il < p.i_max
    assert iu + il == pytest.approx(2 * p.i0, rel=1e-15)          # i0 -+ i_c
    assert F == ismc(lib, p, 0.0)[1] and xi == ismc(lib, p, 0.0)[4]  # the same ISMC
    st, law_u, law_l, uu, ul = voltage(lib, p)
    assert st == SATURATED and abs(uu) <= p.V_bat and abs(ul) <= p.V_bat
    assert (uu, ul) == tuple(min(max(u, -p.V_bat), p.V_bat) for u in (law_u, law_l))
    p.recovery = 0.0
    st, law_u, law_l, uu, ul = voltage(lib, p, coil=(310.0, 290.0, 0.5))
    assert st == SATURATED and law_u < 0 and uu == 0.0   # no recovery: nothing below 0


@needs_cc
def test_unipolar_current(lib):
    """A coil with almost no flux gets no voltage that would drive it below zero."""
    p = _params(lib)
    h = 1e-4
    for psi in (0.0, -1e-3, 1e-9, 1e-3):
        st, law_u, law_l, uu, ul = voltage(lib, p, coil=(psi, psi, -50.0), h=h)
        assert not st & ERRORS
        delta_u = -MEAS[0] + p.z0 + MEAS[2]
        for u, delta in ((uu, delta_u), (ul, p.gap_total - delta_u)):
            i = psi * delta / (2 * p.K)
            assert u >= min(p.R * i - psi / h, 0.0) - 1e-9 and u >= -p.V_bat
            if psi >= 0:
                assert psi + h * (u - p.R * i) >= -1e-12   # the flux stays >= 0 over h
            else:
                assert u >= 0                               # only up from below zero


@needs_cc
@pytest.mark.parametrize("k", range(3))
@pytest.mark.parametrize("bad", [NAN, INF, -INF])
def test_non_finite_coil_measurement_applies_nothing(lib, k, bad):
    coil = list(COIL_MEAS)
    coil[k] = bad
    out = voltage(lib, _params(lib), coil=coil)
    assert out[0] == NONFINITE and _off(out)


@needs_cc
@pytest.mark.parametrize("h", [NAN, 0.0, -1e-4, INF])
def test_bad_update_period_is_refused(lib, h):
    out = voltage(lib, _params(lib), h=h)
    assert out[0] == BAD_PARAMS and _off(out)


@needs_cc
def test_coil_laws_refuse_null_arguments(lib):
    p = _params(lib)
    uu, ul = ctypes.c_double(7.0), ctypes.c_double(7.0)
    st = lib.emseat_sfc_voltage_control(p, CMeas(*MEAS), None, 1e-4, None, ctypes.byref(uu),
                                        ctypes.byref(ul))
    assert st & NULL_ARG and (uu.value, ul.value) == (0.0, 0.0)
    st = lib.emseat_sfc_voltage_control(p, CMeas(*MEAS), CCoilMeas(*COIL_MEAS), 1e-4, None,
                                        ctypes.byref(uu), ctypes.byref(ul))
    assert st in (OK, SATURATED) and uu.value != 7.0      # u_law may be NULL
    F = ctypes.c_double(7.0)
    st = lib.emseat_ismc_bias_control(p, CMeas(*MEAS), 1e-3, None, ctypes.byref(F),
                                      ctypes.byref(uu), ctypes.byref(ul))
    assert st & NULL_ARG and (F.value, uu.value, ul.value) == (0.0, 0.0, 0.0)


@needs_cc
def test_bias_coefficient_underflow_is_an_error(lib):
    """K, i0 and the gaps so small that b = 2 K i0 (delta_u^2 + delta_d^2) is 0 in double:
    the law would divide by zero; it refuses instead."""
    p = _params(lib, K=5e-324, i0=1e-300)
    assert lib.emseat_params_check(p) == OK
    out = bias(lib, p, 1e-5)
    assert out[0] == NUMERIC | XI_HELD and _safe(out) and out[4] == 1e-5
    assert not sfc(lib, p)[0] & ERRORS      # the other laws do not need b


@needs_cc
def test_bias_integral_recovers_after_a_nan_sample(lib):
    p = _params(lib)
    clean, xi = [], 0.0
    for _ in range(4):
        out = bias(lib, p, xi)
        clean.append(out)
        xi = out[4]
    glitched, xi = [], 0.0
    for k in range(5):
        out = bias(lib, p, xi, meas=(NAN, *MEAS[1:]) if k == 1 else MEAS)
        if k != 1:
            glitched.append(out)
        xi = out[4]
    assert glitched == clean


@needs_cc
def test_overflowing_force_is_an_error(lib):
    out = sfc(lib, _params(lib), (0.0, 1e308, 0.0, -1e308))
    assert out[0] & NUMERIC and _safe(out)


# --------------------------------------------------------------------------- integral
@needs_cc
def test_integral_recovers_after_a_nan_sample(lib):
    """A NaN sample is skipped: the run continues as if that sample never happened."""
    p = _params(lib)
    clean, xi = [], 0.0
    for _ in range(5):
        out = ismc(lib, p, xi)
        clean.append(out)
        xi = out[4]
    glitched, xi = [], 0.0
    for k in range(6):
        out = ismc(lib, p, xi, meas=(NAN, *MEAS[1:]) if k == 2 else MEAS)
        if k == 2:
            assert out[0] == NONFINITE | XI_HELD and _safe(out) and out[4] == xi
        else:
            glitched.append(out)
        xi = out[4]
    assert glitched == clean  # bit for bit
    assert all(math.isfinite(o[4]) and o[2] > 0 for o in glitched)


@needs_cc
@pytest.mark.parametrize("T_s", [NAN, 0.0, -0.0, -1e-3, INF, -INF])
def test_bad_sample_period_is_refused(lib, T_s):
    out = ismc(lib, _params(lib), 4e-5, T_s=T_s)
    assert out[0] == BAD_PARAMS | XI_HELD and _safe(out) and out[4] == 4e-5


@needs_cc
@pytest.mark.parametrize("xi", [NAN, INF, -INF])
def test_non_finite_integral_is_reset(lib, xi):
    p = _params(lib)
    out = ismc(lib, p, xi)
    assert out[0] == NONFINITE | XI_RESET | XI_HELD and _safe(out) and out[4] == 0.0
    assert ismc(lib, p, out[4]) == ismc(lib, p, 0.0)   # then as from a fresh start


@needs_cc
def test_integral_bound(lib):
    p = _params(lib)
    bound = 1.0 * p.gap_total  # EMSEAT_XI_HORIZON = 1 s
    out = ismc(lib, p, 10.0)
    assert out[0] & XI_CLAMPED and not out[0] & ERRORS
    assert out[1:] == ismc(lib, p, bound)[1:]   # as if the caller had passed the bound
    out = ismc(lib, p, -bound, T_s=1e6, meas=(0.01, 0.0, 0.0, 0.0))   # e > 0: grows
    assert out[0] & XI_CLAMPED and out[4] == bound
    out = ismc(lib, p, 0.0, T_s=1e300, meas=(0.01, 0.0, 0.0, 0.0))
    assert out[4] == bound
    header = (CONTROLLER / "emseat_controller.h").read_text()
    assert "#define EMSEAT_XI_HORIZON 1.0" in header


# --------------------------------------------------------------------------- saturation
@needs_cc
def test_saturation_is_reported(lib):
    p = _params(lib)
    st, F, iu, il = sfc(lib, p, (0.05, 2.0, -0.05, -2.0))
    assert st == SATURATED and max(iu, il) == p.i_max and F != 0
    st, F, iu, il = sfc(lib, p)
    assert st == OK and 0 < max(iu, il) < p.i_max


@needs_cc
def test_status_strings(lib):
    text = {bit: lib.emseat_status_str(bit).decode() for bit in
            (OK, SATURATED, XI_HELD, XI_CLAMPED, XI_RESET, GAP_OUTSIDE, NONFINITE,
             BAD_PARAMS, NUMERIC, NULL_ARG, 1 << 12)}
    assert text[OK] == "ok" and text[1 << 12] == "unknown status bits"
    assert len(set(text.values())) == len(text)
    # errors before notices
    assert lib.emseat_status_str(SATURATED | GAP_OUTSIDE).decode() == text[GAP_OUTSIDE]


# --------------------------------------------------------------------------- structure
def test_every_public_law_returns_a_status_through_the_guards():
    """A law function added to the templates must be wrapped like the others."""
    header = (CONTROLLER / "emseat_controller.h").read_text()
    source = (CONTROLLER / "emseat_controller.c").read_text()
    protos = re.findall(r"^(\w[\w ]*?\**)\s*\b(emseat_\w+)\(const emseat_params_t \*p, "
                        r"const emseat_meas_t \*m", header, flags=re.M)
    former = {"emseat_sfc_currents", "emseat_ismc_step"}
    laws = {name for ret, name in protos if name not in former}
    assert laws >= {"emseat_sfc_control", "emseat_ismc_control", "emseat_ismc_bias_control",
                    "emseat_sfc_voltage_control"}
    assert all(ret.strip() == "emseat_status_t" for ret, name in protos if name in laws)
    raw = set(re.findall(r"static inline (?:double|void) (emseat_\w+_law_)\(", source))
    assert len(raw) == len(laws)
    for name in laws:
        body = source.split(f"emseat_status_t {name}(")[1].split("\n}\n")[0]
        assert "emseat_guard_inputs_(p, m)" in body
        assert re.search(r"emseat_guard_outputs\w*_\(", body), name
        assert re.search(r"return emseat_finish\w*_\(", body), name
        assert sum(f"{r}(" in body for r in raw) == 1, name
    for name in former:   # the former interface only forwards to a guarded law
        body = source.split(f"double {name}(")[1].split("\n}\n")[0]
        assert "_control(" in body and "_law_(" not in body


# --------------------------------------------------------------------------- fuzz
def _sanitizers_available(tmp_path) -> bool:
    probe = tmp_path / "probe.c"
    probe.write_text("int main(void) { return 0; }\n")
    proc = subprocess.run([*CC, *SANITIZE, str(probe), "-o", str(tmp_path / "probe")],
                          capture_output=True, text=True)
    return proc.returncode == 0


@needs_cc
def test_fuzz_under_sanitizers(tmp_path):
    if not _sanitizers_available(tmp_path):
        pytest.skip("this C compiler cannot build with AddressSanitizer / UBSan")
    exe = tmp_path / "controller_fuzz"
    _cc(*STRICT_CFLAGS, "-O1", "-g", *SANITIZE, "-I", CONTROLLER, FUZZ,
        CONTROLLER / "emseat_controller.c", "-o", exe, "-lm")
    proc = subprocess.run([str(exe), str(FUZZ_SAMPLES), "1"], capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-4000:]
    assert proc.stderr == ""   # no sanitizer report, no broken promise
    lines = proc.stdout.splitlines()
    counts = dict(re.findall(r"(\w+)=(\d+)", lines[0]))
    assert int(counts["samples"]) >= FUZZ_SAMPLES
    assert int(counts["sfc_calls"]) >= FUZZ_SAMPLES <= int(counts["ismc_calls"])
    assert int(counts["bias_calls"]) >= FUZZ_SAMPLES <= int(counts["voltage_calls"])
    assert int(counts["params_checks"]) >= FUZZ_SAMPLES
    assert int(counts["valid_tails"]) > 10_000
    bits = {w[1]: int(w[2]) for w in (line.split() for line in lines[1:])}
    assert set(bits) == {"SATURATED", "XI_HELD", "XI_CLAMPED", "XI_RESET", "GAP_OUTSIDE",
                         "NONFINITE_INPUT", "BAD_PARAMS", "NUMERIC", "NULL_ARG"}
    # every condition was reached many times (NULL arguments are checked up front)
    assert all(n > 1000 for name, n in bits.items() if name != "NULL_ARG"), bits


# --------------------------------------------------------------------------- README
@needs_cc
def test_readme_snippet_builds_and_runs(tmp_path):
    readme = (REPO / "README.md").read_text()
    section = readme.split("## Embedding the controller in C")[1].split("\n## ")[0]
    code = section.split("```c\n")[1].split("```")[0]
    main = tmp_path / "my_main.c"
    main.write_text(code)
    exe = tmp_path / "my_controller"
    _cc(*STRICT_CFLAGS, "-O2", "-I", CONTROLLER, main, CONTROLLER / "emseat_controller.c",
        "-o", exe, "-lm")
    proc = subprocess.run([str(exe)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout.splitlines()
    assert out[0].startswith("SFC : F = ") and out[0].endswith("(ok)")
    assert out[1].startswith("ISMC: F = ") and out[1].endswith("(ok)")
