"""Stage 4 — verify: python-control checks of every design against the specs.

For the Brunovsky model: controllability and observability ranks (Sec. 3.1). For each
state-feedback design — the one derived from the chosen ζ, ωn and the gains printed in
the paper's Eq. 34 alike — the gains are recomputed with ``control.place`` and
``control.acker`` and compared; the closed loop's overshoot and peak time are measured
with ``control.step_info`` on a fine time grid and computed analytically, and judged
against the specs as they are: nothing is adjusted to make a design pass. The integral
sliding-mode loop is checked with the linear part of its reaching law. The designs of
:mod:`emseat_sym.symbolic.laws_extra` are checked by :mod:`emseat_sym.verify_extra`, and
their checks are part of the same :class:`SpecReport`.

The analytic step metrics assume a loop that reduces to ωn²/(s² + 2ζωn s + ωn²) — true
for the SFC loop (L = k1) and for the ISMC loop, whose reaching-law pole −λ cancels.

The step response on the grid is python-control's (:func:`step_response`: the same
exact discretization, advanced many samples at a time) and ``step_info`` measures it.
Inside :func:`checks_kept_in` (a derivation) each check is kept by its exact inputs, so a
parameter value that leaves a loop as it is does not check it again.
"""

from __future__ import annotations

import math
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import sympy as sp

from emseat_sym.cache import memoized
from emseat_sym.toolchain.versions import key_versions
from emseat_sym.symbolic.design import IsmcDesign, Specs, StateFeedbackDesign, spec_bounds, zeta_wn_from_poles
from emseat_sym.symbolic.linearize import brunovsky

if TYPE_CHECKING:
    from control import StateSpace

__all__ = [
    "StepMetrics",
    "DesignCheck",
    "IsmcCheck",
    "SpecReport",
    "ranks",
    "step_horizon",
    "step_metrics",
    "step_response",
    "analytic_step_metrics",
    "judge_step",
    "placed_gains",
    "python_control",
    "numeric_matrix",
    "numeric_complex",
    "check_design",
    "check_ismc",
    "verify",
    "CHECKS_KIND",
    "checks_kept_in",
    "kept",
]

STEP_POINTS = 40_001
"""Samples of the step-response grid: peak time resolved to 1e-4 of the peak time."""


CHECKS_KIND = "verify_checks"
"""Sub-folder of the content cache holding checks by their numeric inputs."""

CHECK_TOOLS = ("sympy", "control", "numpy", "scipy")
"""The packages a check's result depends on (part of its key)."""

_KEPT_IN: ContextVar = ContextVar("emseat_checks_kept_in", default=None)


@contextmanager
def checks_kept_in(root):
    """Within the block, each check of this module and of :mod:`emseat_sym.verify_extra`
    is kept in the content cache folder ``root`` (kind :data:`CHECKS_KIND`) under its
    exact inputs (the designs' exact numbers, the specs, the tool versions): a check of
    the same inputs is read back instead of made again, and equals the one made.
    Outside any such block every check is made."""
    token = _KEPT_IN.set(str(root))
    try:
        yield
    finally:
        _KEPT_IN.reset(token)


def _exact_text(x):
    """A JSON-able exact form of a check's input: SymPy objects as their srepr."""
    if isinstance(x, (sp.Basic, sp.MatrixBase)):
        return sp.srepr(x)
    if isinstance(x, Specs):
        return ["specs", repr(x.overshoot_max), repr(x.peak_time_max)]
    if isinstance(x, np.ndarray):
        return ["array", str(x.dtype), list(x.shape), [repr(v) for v in x.ravel().tolist()]]
    if isinstance(x, (list, tuple)):
        return [_exact_text(v) for v in x]
    if isinstance(x, dict):
        return {str(k): _exact_text(v) for k, v in x.items()}
    if isinstance(x, (str, bool, int)) or x is None:
        return x
    return repr(x)


def kept(name: str, inputs, compute):
    """``compute()``, kept by ``name`` and ``inputs`` inside :func:`checks_kept_in`."""
    root = _KEPT_IN.get()
    if root is None:
        return compute()
    return memoized(CHECKS_KIND, (name, _exact_text(inputs), key_versions(CHECK_TOOLS)),
                    compute, root=root)


def python_control():
    """python-control, imported on first use: loading it costs about a second, and a
    cached derivation needs it only when it verifies anew."""
    import control
    return control


def numeric_matrix(M) -> np.ndarray:
    """A SymPy (or any) matrix as a float array."""
    return np.array(sp.Matrix(M).evalf(), dtype=float)


def numeric_complex(p) -> complex:
    """A SymPy number as a complex, evaluated at 30 digits first."""
    return complex(sp.N(p, 30))


def placed_gains(k, poles) -> tuple[tuple, tuple, tuple, bool]:
    """``k`` and what ``control.place`` and ``control.acker`` give for ``poles`` on the
    chain of len(k) integrators, and whether ``k`` matches both to 1e-9 relative.

    ``place`` does not accept repeated poles: for them it is skipped and equals ``acker``.
    """
    control = python_control()
    A, B, _ = brunovsky(len(k))
    An, Bn = numeric_matrix(A), numeric_matrix(B)
    poles = [numeric_complex(p) for p in poles]
    acker_k = tuple(np.ravel(control.acker(An, Bn, poles)).real.tolist())
    if len(set(np.round(poles, 12))) == len(poles):
        place_k = tuple(np.ravel(control.place(An, Bn, poles)).real.tolist())
    else:
        place_k = acker_k
    k = tuple(float(ki) for ki in k)
    agree = bool(np.allclose(k, place_k, rtol=1e-9, atol=0) and
                 np.allclose(k, acker_k, rtol=1e-9, atol=0))
    return k, place_k, acker_k, agree


def ranks(A, B, C) -> tuple[int, int]:
    """Ranks of the controllability and observability matrices (python-control)."""
    def compute():
        control = python_control()
        An, Bn, Cn = numeric_matrix(A), numeric_matrix(B), numeric_matrix(C)
        return (int(np.linalg.matrix_rank(control.ctrb(An, Bn))),
                int(np.linalg.matrix_rank(control.obsv(An, Cn))))
    return kept("ranks", (A, B, C), compute)


@dataclass(frozen=True)
class StepMetrics:
    """Overshoot (fraction) and peak time (s), from ``step_info`` and analytically.

    ``peak_time_analytic`` is ``inf`` for a loop that does not overshoot (ζ ≥ 1).
    ``static_gain`` is the loop's DC gain y(∞)/y_d: spec (3), zero static error, asks
    for 1 (Eq. 33). ``step_info`` measures overshoot against the final value, so the
    static gain is judged on its own.
    """

    overshoot: float
    peak_time: float
    overshoot_analytic: float
    peak_time_analytic: float
    grid_step: float
    static_gain: float


def analytic_step_metrics(zeta: float, wn: float) -> tuple[float, float]:
    """Overshoot e^{−ζπ/√(1−ζ²)} and peak time π/(ωn√(1−ζ²)) (Eq. 28)."""
    if zeta >= 1:
        return 0.0, math.inf
    wd = wn * math.sqrt(1 - zeta ** 2)
    return math.exp(-zeta * math.pi / math.sqrt(1 - zeta ** 2)), math.pi / wd


def step_horizon(sys, zeta: float, wn: float) -> float:
    """End of the step-response grid, s: past the peak and past the slowest mode's settling.

    Four analytic peak times resolve an underdamped peak; twelve time constants of the
    slowest pole (its response within e^-12 of the end) make sure that an overdamped or
    nearly marginal loop has risen through 90 % of its final value, which ``step_info``
    needs for its rise and settling times.
    """
    control = python_control()
    _, tp_a = analytic_step_metrics(zeta, wn)
    decay = [-complex(p).real for p in np.atleast_1d(control.poles(sys))]
    decay = [d for d in decay if d > 0.0]
    horizon = 12.0 / min(decay) if decay else 12.0 / (zeta * wn)
    if math.isfinite(tp_a):
        horizon = max(horizon, 4 * tp_a)
    return horizon


STEP_BLOCK = 256
"""Grid steps advanced together by :func:`step_response`."""


def step_response(sys, t) -> np.ndarray:
    """The unit-step response of the LTI system ``sys`` on the uniform grid ``t``
    (from 0), computed as ``control.forced_response`` computes it, without its loop
    over the samples.

    Over each grid step the state advances by the exact discretization of ẋ = A x + B u
    with u held at 1 (python-control's matrix exponential of the augmented system);
    the recurrence x_{k+1} = A_d x_k + b_d is run :data:`STEP_BLOCK` steps at a time
    with the powers of A_d, which agrees with the sample-by-sample recurrence to
    rounding.
    """
    from scipy.linalg import expm
    ss = python_control().ss(sys)
    A, B, C, D = (np.asarray(M, dtype=float) for M in (ss.A, ss.B, ss.C, ss.D))
    n, dt = A.shape[0], float(t[1] - t[0])
    M = np.zeros((n + 2, n + 2))
    M[:n, :n], M[:n, n:n + 1], M[n, n + 1] = A * dt, B * dt, 1.0
    E = expm(M)
    Ad = E[:n, :n]
    b = E[:n, n]                       # Bd0 + Bd1 of the held unit input
    m = min(len(t), STEP_BLOCK)
    P, S = np.empty((m, n, n)), np.empty((m, n))
    P[0], S[0] = np.eye(n), 0.0
    for j in range(1, m):
        P[j], S[j] = Ad @ P[j - 1], Ad @ S[j - 1] + b
    X, x = np.empty((len(t), n)), np.zeros(n)
    for start in range(0, len(t), m):
        k = min(m, len(t) - start)
        X[start:start + k] = P[:k] @ x + S[:k]
        x = Ad @ X[start + k - 1] + b
    return X @ C[0] + D[0, 0]


def step_metrics(sys: StateSpace, zeta: float, wn: float) -> StepMetrics:
    """Step metrics of a stable loop on a grid fine enough to resolve the peak.

    A response that never exceeds its final value has no peak: its peak time is ``inf``
    (not the end of the grid, where ``step_info`` puts the maximum of a monotone rise).
    """
    control = python_control()
    os_a, tp_a = analytic_step_metrics(zeta, wn)
    t = np.linspace(0.0, step_horizon(sys, zeta, wn), STEP_POINTS)
    final = sys.dcgain()
    y = step_response(sys, t) if final else None
    # python-control judges the response as it judges its own (a zero final value, with
    # no overshoot to measure against, is left to it whole)
    info = control.step_info(sys, T=t) if y is None else \
        control.step_info(y, T=t, yfinal=final)
    overshoot = float(info["Overshoot"]) / 100.0
    peak_time = float(info["PeakTime"]) if overshoot > 0.0 else math.inf
    return StepMetrics(overshoot=overshoot, peak_time=peak_time,
                       overshoot_analytic=os_a, peak_time_analytic=tp_a,
                       grid_step=float(t[1] - t[0]),
                       static_gain=float(np.real(control.dcgain(sys))))


STATIC_GAIN_TOL = 1e-9
"""Largest |G(0) − 1| accepted as zero static error."""


def judge_step(step: StepMetrics, specs: Specs) -> tuple[bool, bool, bool]:
    """Whether ``step`` meets the overshoot, the peak-time and the static-error spec."""
    # A loop with no overshoot has no peak: its peak-time spec is not met.
    meets_os = step.overshoot <= specs.overshoot_max
    meets_tp = math.isfinite(step.peak_time) and step.peak_time <= specs.peak_time_max
    meets_se = math.isfinite(step.static_gain) and abs(step.static_gain - 1) <= STATIC_GAIN_TOL
    return meets_os, meets_tp, meets_se


@dataclass(frozen=True)
class DesignCheck:
    """Verification of one state-feedback design.

    Attributes
    ----------
    name : str
    zeta, wn : float
    poles : tuple of complex
    k : tuple of float
        The design's gains [k1, k2].
    L : float
    place_k, acker_k : tuple of float
        Gains python-control computes for the same poles (``place`` is skipped, and
        equals ``acker``, for repeated poles, which it does not accept).
    gains_agree : bool
        ``k`` matches both to 1e-9 relative.
    step : StepMetrics
    meets_overshoot, meets_peak_time, meets_static_error, meets_specs : bool
        ``meets_specs`` needs all three (Sec. 3.1: σ ≤ 3 %, t_p ≤ 0.15 s, e_p = 0).
    """

    name: str
    zeta: float
    wn: float
    poles: tuple
    k: tuple
    L: float
    place_k: tuple
    acker_k: tuple
    gains_agree: bool
    step: StepMetrics
    meets_overshoot: bool
    meets_peak_time: bool
    meets_static_error: bool
    meets_specs: bool


def check_design(design: StateFeedbackDesign, specs: Specs) -> DesignCheck:
    """Recompute the gains with python-control and measure the step response."""
    return kept("check_design", (design.name, design.poles, design.k, design.L, design.zeta,
                                 design.wn, specs), lambda: _check_design(design, specs))


def _check_design(design: StateFeedbackDesign, specs: Specs) -> DesignCheck:
    control = python_control()
    poles = [numeric_complex(p) for p in design.poles]
    k, place_k, acker_k, agree = placed_gains(design.k, design.poles)
    Acl, Bcl, Ccl = design.closed_loop()
    sys = control.ss(numeric_matrix(Acl), numeric_matrix(Bcl), numeric_matrix(Ccl), 0.0)
    zeta, wn = float(design.zeta), float(design.wn)
    step = step_metrics(sys, zeta, wn)
    meets_os, meets_tp, meets_se = judge_step(step, specs)
    return DesignCheck(name=design.name, zeta=zeta, wn=wn, poles=tuple(poles), k=k,
                       L=float(design.L), place_k=place_k, acker_k=acker_k, gains_agree=agree,
                       step=step, meets_overshoot=meets_os, meets_peak_time=meets_tp,
                       meets_static_error=meets_se, meets_specs=meets_os and meets_tp and meets_se)


@dataclass(frozen=True)
class IsmcCheck:
    """Verification of the integral sliding-mode loop (reaching law's linear part).

    Attributes
    ----------
    poles : tuple of complex
        Assigned sliding poles.
    c0, c1, epsilon, lam : float
    closed_loop_poles : tuple of complex
        Eigenvalues of the 3-state loop [z1, z2, ξ]: the sliding poles and −λ.
    zeta, wn : float
        Of the sliding poles.
    step : StepMetrics
    meets_overshoot, meets_peak_time, meets_static_error, meets_specs : bool
    """

    poles: tuple
    c0: float
    c1: float
    epsilon: float
    lam: float
    closed_loop_poles: tuple
    zeta: float
    wn: float
    step: StepMetrics
    meets_overshoot: bool
    meets_peak_time: bool
    meets_static_error: bool
    meets_specs: bool


def check_ismc(design: IsmcDesign, specs: Specs) -> IsmcCheck:
    """Poles and step metrics of the ISMC loop, ε sgn(s) left out (it is nonlinear)."""
    inputs = (design.poles, design.c0, design.c1, design.epsilon, design.lam, design.error,
              design.surface, design.law, specs)
    return kept("check_ismc", inputs, lambda: _check_ismc(design, specs))


def _check_ismc(design: IsmcDesign, specs: Specs) -> IsmcCheck:
    control = python_control()
    A, B, C = design.linear_closed_loop()
    sys = control.ss(numeric_matrix(A), numeric_matrix(B), numeric_matrix(C), 0.0)
    cl_poles = tuple(sorted((complex(p) for p in control.poles(sys)),
                            key=lambda p: (p.real, p.imag)))
    zeta, wn = (float(q) for q in zeta_wn_from_poles(design.poles))
    # The reaching-law mode (pole −λ) cannot be excited from y_d; dropping it keeps the
    # step analysis defined for λ = 0, where that pole sits at the origin.
    step = step_metrics(control.tf(sys).minreal(), zeta, wn)
    meets_os, meets_tp, meets_se = judge_step(step, specs)
    return IsmcCheck(poles=tuple(numeric_complex(p) for p in design.poles),
                     c0=float(design.c0),
                     c1=float(design.c1), epsilon=float(design.epsilon), lam=float(design.lam),
                     closed_loop_poles=cl_poles, zeta=zeta, wn=wn, step=step,
                     meets_overshoot=meets_os, meets_peak_time=meets_tp,
                     meets_static_error=meets_se,
                     meets_specs=meets_os and meets_tp and meets_se)


@dataclass(frozen=True)
class SpecReport:
    """Everything verified about a set of designs.

    Attributes
    ----------
    specs : Specs
    zeta_min, wn_min : float
        Bounds of Eq. 29 (ωn at ζ = ζ_min).
    controllability_rank, observability_rank, order : int
    designs : tuple of DesignCheck
    ismc : IsmcCheck
    further : tuple of LoopCheck
        The checks of :mod:`emseat_sym.verify_extra`, one per run of a further design.
    """

    specs: Specs
    zeta_min: float
    wn_min: float
    controllability_rank: int
    observability_rank: int
    order: int
    designs: tuple = field(default_factory=tuple)
    ismc: IsmcCheck | None = None
    further: tuple = field(default_factory=tuple)

    def design(self, name: str) -> DesignCheck:
        """The check of the design called ``name``."""
        for d in self.designs:
            if d.name == name:
                return d
        raise KeyError(name)

    def further_check(self, name: str):
        """The :class:`~emseat_sym.verify_extra.LoopCheck` of the run called ``name``."""
        for d in self.further:
            if d.name == name:
                return d
        raise KeyError(name)


def verify(lin, designs, ismc_design: IsmcDesign, specs: Specs, further=()) -> SpecReport:
    """Run every check.

    Parameters
    ----------
    lin : Linearization
        Supplies the Brunovsky (A, B, C).
    designs : sequence of StateFeedbackDesign
    ismc_design : IsmcDesign
    specs : Specs
    further : sequence of LoopCheck
        The checks of the further designs, made by :mod:`emseat_sym.verify_extra`.
    """
    def bounds():
        b = spec_bounds(specs)
        return float(b.zeta_min), float(b.wn_min)
    zeta_min, wn_min = kept("spec_bounds", (specs,), bounds)
    rc, ro = ranks(lin.A, lin.B, lin.C)
    return SpecReport(specs=specs, zeta_min=zeta_min, wn_min=wn_min,
                      controllability_rank=rc, observability_rank=ro, order=lin.A.shape[0],
                      designs=tuple(check_design(d, specs) for d in designs),
                      ismc=check_ismc(ismc_design, specs), further=tuple(further))
