"""Synthesis of the frequency-weighted H2 / LQG comfort law (python-control's steps on SciPy).

The design model is the 3-DOF car of Eq. 6 linearized about rest (force input F,
positive downward on the seat, as the feedback-linearizing inversion of Eq. 27 makes it
exactly while no current saturates), augmented with, as states:

* the ISO 8608 road's shaping filter ż_r = −a z_r + b w (:func:`~emseat_sym.shaping.road_shaping`),
  w white noise of one-sided PSD 1 (two-sided 1/2), as the study's road is made;
* the two accelerometers' leaky integrators q̇ = ω_f (ż − q) of the seat and the floor
  (corner ω_f = 2π :data:`~emseat_sym.control.laws.skyhook.LEAK_HZ`, as the skyhook
  law's), whose outputs ż − q are the velocities the accelerometers give;
* the ISO 2631-1 Wk weighting of the seat acceleration z̈_s (eight states,
  :func:`~emseat_sym.shaping.wk_state_space`).

The 17 states are ordered as :data:`DESIGN_STATES`. The cost weighs the Wk-weighted
seat acceleration a_w, the stroke z_s − z_c and the force,
J = E[a_w² + ρ_t (z_s − z_c)² + ρ_F F² + ρ_h F_h²]; F_h = s/(s + ω_h) F is the force
above the corner ω_h = 2π f_h, a frequency-shaped force weight that rolls the law off
above f_h so that it tolerates computation delay (ρ_h = 0 by default: no such weight
and no further state). With ρ_h > 0 the model gains the state F_lp = ω_h/(s + ω_h) F
(:data:`FORCE_STATE`, N), F_h = F − F_lp; the law knows it exactly (it is driven by the
force the law is told was applied), so the Kalman filter estimates only the 17 states and
the law carries F_lp beside them. The measurements are what a seat can carry:
the two integrated accelerometers and the relative displacement (the armature's stroke),
y = (ż_s − q_s, ż_c − q_c, z_s − z_c), with white measurement noise, and the Kalman
filter's process noise is the road's w and a white force error on the seat.

The model is discretized at the controller's sample time dt (zero-order hold on F and w,
``control.c2d``) and the law is the discrete LQG of it: the state-feedback gain K from
``control.dlqr`` (the continuous cost integrated over a sample, ≈ dt × the weights) and
the Kalman filter from ``control.dlqe`` in its current-estimate form (the measurement at
t_k corrects the estimate before the force of t_k is computed):

    x̂_k = x̂⁻_k + M (y_k − C_y x̂⁻_k),   F_k = −K x̂_k,   x̂⁻_{k+1} = A_d x̂_k + B_d F̃_k,

with F̃_k the force the saturated currents make (the estimator is told what the seat got:
anti-windup). Both Riccati equations are solved by SciPy, in the steps of python-control's
``dlqr``, ``dlqe``, ``c2d`` and ``dlyap`` with ``method="scipy"`` (the same numbers, bit
for bit, a test compares them), so the design neither depends on whether slycot is
installed nor waits for python-control's import.

:func:`closed_loop_measures` gives the linear closed loop's verdict: its spectral radius,
and the RMS a_w, stroke and force of the sampled LQG on the road (discrete Lyapunov
equation; a_w² is the squared H2 norm from w to a_w times the noise's two-sided PSD),
and :func:`passive_measures` the same for the seat without force.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from emseat_sym.blas import one_blas_thread
from emseat_sym.control.car_linear import VEHICLE, car_matrices
from emseat_sym.errors import ParameterError
from emseat_sym.seat_signals import STATES
from emseat_sym.shaping import ISO_8608_GD_N0, road_shaping, wk_state_space

__all__ = ["DESIGN_STATES", "FORCE_STATE", "MEASUREMENTS", "DesignModel", "design_model",
           "H2Design", "Estimator", "estimator", "synthesize", "law_matrices", "LoopMeasures",
           "loop_matrices", "closed_loop_measures", "passive_measures"]

DESIGN_STATES = (*STATES, "z_r", "q_s", "q_c", *(f"wk{k}" for k in range(8)))
"""The design model's states: the car's (m, m/s), the road height (m), the seat's and the
floor's leaky-integrator states (m/s) and the Wk filter's (its own units)."""

FORCE_STATE = "F_lp"
"""The state a frequency-shaped force weight adds after :data:`DESIGN_STATES`: the force
low-passed at the weight's corner, ω_h/(s + ω_h) F, N."""

MEASUREMENTS = ("v_s", "v_c", "stroke")
"""What the law measures: the seat's and the floor's velocity from their accelerometers'
leaky integrators (m/s) and the relative displacement z_s − z_c (m)."""

ROAD_PSD_TWO_SIDED = 0.5
"""Two-sided PSD of the road filter's white noise (one-sided 1, ISO 8608's Gd), 1/s."""

@dataclass(frozen=True)
class DesignModel:
    """The continuous augmented model (states :data:`DESIGN_STATES`).

    ẋ = A x + B F + G w; z = C_z x + D_z F (a_w, stroke, force); y = C_y x.
    """

    A: np.ndarray
    B: np.ndarray
    G: np.ndarray
    Cz: np.ndarray
    Dz: np.ndarray
    Cy: np.ndarray


def design_model(params, leak_hz: float) -> DesignModel:
    """The augmented model of ``params`` (vehicle, road class and speed) with the
    leaky integrators' corner ``leak_hz`` (Hz)."""
    v = params.vehicle
    A_p, bF, br = car_matrices({n: getattr(v, n) for n in VEHICLE})
    r = params.road
    # the speed from its field, not the parameter set's property (which a derivation's
    # key would count as reading every parameter)
    a_r, b_r = road_shaping(ISO_8608_GD_N0[r.road_class], r.speed_kmh / 3.6, r.n0, r.n00)
    Aw, Bw, Cw, _ = wk_state_space()
    wf = 2.0 * math.pi * float(leak_hz)
    n = len(DESIGN_STATES)
    i = DESIGN_STATES.index
    A = np.zeros((n, n))
    B = np.zeros((n, 1))
    G = np.zeros((n, 1))
    A[:6, :6], A[:6, i("z_r")], B[:6, 0] = A_p, br, bF
    A[i("z_r"), i("z_r")], G[i("z_r"), 0] = -a_r, b_r
    for q, vel in (("q_s", "dz_s"), ("q_c", "dz_c")):
        A[i(q), i(vel)], A[i(q), i(q)] = wf, -wf
    w = slice(i("wk0"), n)
    # the seat acceleration z̈_s = A_p[1] x + b_r[1] z_r + b_F[1] F drives the Wk filter
    A[w, :6] = np.outer(Bw[:, 0], A_p[1])
    A[w, i("z_r")] = Bw[:, 0] * br[1]
    A[w, w] = Aw
    B[w, 0] = Bw[:, 0] * bF[1]
    Cz = np.zeros((3, n))
    Dz = np.zeros((3, 1))
    Cz[0, w] = Cw[0]
    Cz[1, i("z_s")], Cz[1, i("z_c")] = 1.0, -1.0
    Dz[2, 0] = 1.0
    Cy = np.zeros((3, n))
    Cy[0, i("dz_s")], Cy[0, i("q_s")] = 1.0, -1.0
    Cy[1, i("dz_c")], Cy[1, i("q_c")] = 1.0, -1.0
    Cy[2, i("z_s")], Cy[2, i("z_c")] = 1.0, -1.0
    return DesignModel(A=A, B=B, G=G, Cz=Cz, Dz=Dz, Cy=Cy)


def _discrete(model: DesignModel, dt: float):
    """(A_d, B_d, G_d): the model sampled with a zero-order hold on F and w, the matrix
    exponential of the augmented [A, B, G; 0] (python-control's ``c2d``, as SciPy's
    ``cont2discrete`` makes it)."""
    from scipy.linalg import expm
    n = model.A.shape[0]
    AB = np.hstack([np.array(model.A, dtype=float),
                    np.array(np.hstack([model.B, model.G]), dtype=float)])
    ms = expm(dt * np.vstack([AB, np.zeros((2, n + 2))]))[:n, :]
    Bd = np.array(ms[:, n:], dtype=float)
    return np.array(ms[:, :n], dtype=float), Bd[:, :1], Bd[:, 1:]


def _dare_doubling(A, B, Q, R, S=None, max_steps: int = 200):
    """X of the discrete Riccati equation by the structured doubling algorithm.

    The cross term is taken out first (A - B R⁻¹Sᵀ, Q - S R⁻¹Sᵀ); then, from A₀ = A,
    G₀ = B R⁻¹ Bᵀ and H₀ = Q, each step with W = I + GₖHₖ makes
    Aₖ₊₁ = Aₖ W⁻¹ Aₖ, Gₖ₊₁ = Gₖ + Aₖ W⁻¹ Gₖ Aₖᵀ and Hₖ₊₁ = Hₖ + Aₖᵀ Hₖ W⁻¹ Aₖ, and Hₖ
    converges to X quadratically in the doubled horizon. None when it does not settle
    within ``max_steps``.
    """
    from scipy.linalg import solve
    A, B, Q, R = (np.array(M, ndmin=2, dtype=float) for M in (A, B, Q, R))
    if S is not None:
        RiSt = solve(R, np.array(S, ndmin=2, dtype=float).T)
        A, Q = A - B @ RiSt, Q - S @ RiSt
    G, H, eye = B @ solve(R, B.T), Q.copy(), np.eye(A.shape[0])
    with np.errstate(all="ignore"):          # a diverging run ends in inf: None below
        for _ in range(max_steps):
            W = eye + G @ H
            try:
                WA, WG = solve(W, A), solve(W, G)
            except (np.linalg.LinAlgError, ValueError):
                return None
            A, G, H_next = A @ WA, G + A @ WG @ A.T, H + A.T @ H @ WA
            if not np.all(np.isfinite(H_next)):
                return None
            done = np.max(np.abs(H_next - H)) <= 1e-14 * max(1.0, np.max(np.abs(H_next)))
            H = H_next
            if done:
                return 0.5 * (H + H.T)
    return None


def _riccati_residual(A, B, Q, R, S, X) -> float:
    """The largest entry of the discrete Riccati equation's residual at X, relative to
    the largest of X and Q."""
    from scipy.linalg import solve
    cross = A.T @ X @ B + (0.0 if S is None else S)
    res = A.T @ X @ A - X - cross @ solve(B.T @ X @ B + R, cross.T) + Q
    return float(np.max(np.abs(res)) / max(np.max(np.abs(X)), np.max(np.abs(Q)), 1e-300))


def _dare(A, B, Q, R, S=None):
    """(X, closed-loop eigenvalues, G) of the discrete Riccati equation, X from SciPy and
    G = (BᵀXB + R)⁻¹(BᵀXA + Sᵀ): python-control's ``dare`` with ``method="scipy"``, step
    for step, so ``dlqr`` and ``dlqe`` below give its numbers without importing it.

    SciPy's Schur method can fail to reorder an ill-conditioned pencil (the design model's
    slow modes put eigenvalues within 1e-5 of the unit circle; one seat mass in two
    hundred, 103.5 kg, does it); X then comes from the doubling algorithm
    (:func:`_dare_doubling`), checked by its residual.

    Raises
    ------
    numpy.linalg.LinAlgError
        If neither gives a solution: the numeric failure a derivation reports in one line
        (:func:`emseat_sym.derivation.derive`), as it did SciPy's own.
    """
    from scipy.linalg import eigvals, solve, solve_discrete_are
    A, B, Q, R = (np.array(M, ndmin=2) for M in (A, B, Q, R))
    S = None if S is None else np.array(S, ndmin=2)
    try:
        X = solve_discrete_are(A, B, Q, R, e=None, s=S)
    except (ValueError, np.linalg.LinAlgError) as exc:
        X = _dare_doubling(A, B, Q, R, S)
        if X is None or not _riccati_residual(A, B, Q, R, S, X) < 1e-9:
            raise np.linalg.LinAlgError("the discrete Riccati equation has no solution "
                                        f"SciPy or the doubling algorithm finds ({exc})"
                                        ) from exc
    rhs = B.T @ X @ A if S is None else B.T @ X @ A + S.T
    G = solve(B.T @ X @ B + R, rhs)
    return X, eigvals(A - B @ G), G


def _dlqr(A, B, Q, R, N):
    """(K, X, eigenvalues): the discrete LQR of ``control.dlqr(A, B, Q, R, N)``."""
    f = (np.array(M, ndmin=2, dtype=float) for M in (A, B, Q, R, N))
    X, E, K = _dare(*f)
    return K, X, E


def _dlqe(A, G, C, QN, RN):
    """(L, P, eigenvalues): the Kalman filter of ``control.dlqe(A, G, C, QN, RN)``."""
    A, G, C, QN, RN = (np.array(M, ndmin=2, dtype=float) for M in (A, G, C, QN, RN))
    P, E, LT = _dare(A.T, C.T, G @ QN @ G.T, RN)
    return LT.T, P, E


def _dlyap(A, Q):
    """X = A X Aᵀ + Q (``control.dlyap`` with ``method="scipy"``)."""
    from scipy.linalg import solve_discrete_lyapunov
    return solve_discrete_lyapunov(np.array(A, ndmin=2), np.array(Q, ndmin=2))


@dataclass(frozen=True)
class H2Design:
    """The sampled LQG law of :func:`synthesize`.

    Attributes
    ----------
    weights : emseat_sym.control.laws.h2.H2Weights
    dt : float
        Sample time, s.
    Ad, Bd, Gd : numpy.ndarray
        The design model discretized (states :data:`DESIGN_STATES`).
    Cy, Cz, Dz : numpy.ndarray
    K : numpy.ndarray
        State-feedback gain (1 × 17; 1 × 18 with a frequency-shaped force weight),
        F = −K x̂, N per unit state.
    M : numpy.ndarray
        Kalman filter's current-estimate gain (17 × 3; with F_lp a row of zeros
        after them: the measurements do not correct it).
    L : numpy.ndarray
        Its predictor gain, ``control.dlqe``'s (17 × 3), L = A_d M.
    regulator_poles, estimator_poles : tuple of complex
        Eigenvalues of A_d − B_d K and of the filter's error dynamics.
    states : tuple of str
        The model's states: :data:`DESIGN_STATES`, and :data:`FORCE_STATE` after them
        with a frequency-shaped force weight.
    """

    weights: object
    dt: float
    Ad: np.ndarray
    Bd: np.ndarray
    Gd: np.ndarray
    Cy: np.ndarray
    Cz: np.ndarray
    Dz: np.ndarray
    K: np.ndarray
    M: np.ndarray
    L: np.ndarray
    regulator_poles: tuple
    estimator_poles: tuple
    states: tuple = DESIGN_STATES


def _force_shaped(model: DesignModel, Ad, Bd, Gd, weights, dt: float):
    """The model with the force weight's low-pass state F_lp (A, B, G, C_z, D_z, C_y, and
    the sampled A_d, B_d, G_d): F_h = F − F_lp enters the cost as a fourth output."""
    wh = 2.0 * math.pi * float(weights.force_hf_hz)
    n = model.A.shape[0]
    A = np.zeros((n + 1, n + 1))
    A[:n, :n], A[n, n] = model.A, -wh
    B = np.vstack([model.B, [[wh]]])
    G = np.vstack([model.G, [[0.0]]])
    Cz = np.zeros((4, n + 1))
    Cz[:3, :n], Cz[3, n] = model.Cz, -1.0
    Dz = np.vstack([model.Dz, [[1.0]]])
    Cy = np.hstack([model.Cy, np.zeros((model.Cy.shape[0], 1))])
    shaped = DesignModel(A=A, B=B, G=G, Cz=Cz, Dz=Dz, Cy=Cy)
    # F_lp's own step under the hold is exact and decoupled from the car's states
    phi = math.exp(-wh * dt)
    Ad2 = np.zeros((n + 1, n + 1))
    Ad2[:n, :n], Ad2[n, n] = Ad, phi
    Bd2 = np.vstack([Bd, [[1.0 - phi]]])
    Gd2 = np.vstack([Gd, [[0.0]]])
    return shaped, Ad2, Bd2, Gd2


@dataclass(frozen=True)
class Estimator:
    """The part of a synthesis that the cost's weights do not reach: the design model,
    its sampled form and the Kalman filter, which read only the car, the road, the sample
    time, the leak corner and the noise values (:func:`estimator`). A search over the
    stroke or force weights computes it once and hands it to every :func:`synthesize`.

    Attributes
    ----------
    dt : float
        Sample time, s.
    leak_hz, velocity_noise, stroke_noise, force_noise : float
        The weights' values it was made of.
    model : DesignModel
    Ad, Bd, Gd : numpy.ndarray
        The model sampled with a zero-order hold.
    L, M : numpy.ndarray
        The filter's predictor and current-estimate gains (17 × 3).
    poles : tuple of complex
        Eigenvalues of its error dynamics.
    """

    dt: float
    leak_hz: float
    velocity_noise: float
    stroke_noise: float
    force_noise: float
    model: DesignModel
    Ad: np.ndarray
    Bd: np.ndarray
    Gd: np.ndarray
    L: np.ndarray
    M: np.ndarray
    poles: tuple

    def fits(self, params, weights) -> bool:
        """Whether this is the estimator of ``weights`` at ``params``'s sample time
        (the car and road are the caller's to keep)."""
        return (self.dt == float(params.sim.dt)
                and (self.leak_hz, self.velocity_noise, self.stroke_noise,
                     self.force_noise) == _noise_values(weights))


def _noise_values(weights) -> tuple:
    return (float(weights.leak_hz), float(weights.velocity_noise),
            float(weights.stroke_noise), float(weights.force_noise))


@one_blas_thread
def estimator(params, weights) -> Estimator:
    """The design model of ``params`` sampled at ``params.sim.dt`` and its Kalman filter,
    for the leak corner and noise values of ``weights`` (see the module notes)."""
    dt = float(params.sim.dt)
    model = design_model(params, weights.leak_hz)
    Ad, Bd, Gd = _discrete(model, dt)
    # process noise: the road's w and a force error on the seat, as sampled white noise
    Gn = np.hstack([Gd, Bd])
    Qn = np.diag([ROAD_PSD_TWO_SIDED / dt, float(weights.force_noise) ** 2 / dt])
    Rn = np.diag([float(weights.velocity_noise) ** 2, float(weights.velocity_noise) ** 2,
                  float(weights.stroke_noise) ** 2])
    L, P, est = _dlqe(Ad, Gn, model.Cy, Qn, Rn)
    M = P @ model.Cy.T @ np.linalg.inv(model.Cy @ P @ model.Cy.T + Rn)
    leak, vn, sn, fn = _noise_values(weights)
    return Estimator(dt=dt, leak_hz=leak, velocity_noise=vn, stroke_noise=sn,
                     force_noise=fn, model=model, Ad=Ad, Bd=Bd, Gd=Gd,
                     L=np.asarray(L, dtype=float), M=M,
                     poles=tuple(complex(p) for p in np.ravel(est)))


@one_blas_thread
def synthesize(params, weights, estimated: Estimator | None = None) -> H2Design:
    """The discrete LQG law of ``weights`` (the attributes of
    :class:`~emseat_sym.control.laws.h2.H2Weights`) on the design model of ``params`` at
    its sample time ``params.sim.dt`` (see the module notes).

    ``estimated``, the :func:`estimator` of the same ``params`` and of weights with the
    same leak corner and noise values, saves computing the filter again; the law is the
    same to the last bit.

    Raises
    ------
    ParameterError
        If ``estimated`` was made for another sample time, leak corner or noise values.
    """
    if estimated is None:
        estimated = estimator(params, weights)
    elif not estimated.fits(params, weights):
        raise ParameterError(
            "estimated is the filter of another sample time, leak corner or noise "
            "values; allowed: estimator(params, weights) of these weights")
    dt = estimated.dt
    model, Ad, Bd, Gd = estimated.model, estimated.Ad, estimated.Bd, estimated.Gd
    L, M = estimated.L, estimated.M
    rho = [1.0, float(weights.travel), float(weights.force)]
    states = DESIGN_STATES
    if float(weights.force_hf) > 0.0:
        model, Ad, Bd, Gd = _force_shaped(model, Ad, Bd, Gd, weights, dt)
        rho.append(float(weights.force_hf))
        states = (*DESIGN_STATES, FORCE_STATE)
        # the law knows F_lp: its estimate is not corrected by the measurements
        M = np.vstack([M, np.zeros((1, M.shape[1]))])
        L = np.vstack([L, np.zeros((1, L.shape[1]))])
    W = np.diag(rho)
    Q = model.Cz.T @ W @ model.Cz * dt
    R = model.Dz.T @ W @ model.Dz * dt
    N = model.Cz.T @ W @ model.Dz * dt
    K, _, reg = _dlqr(Ad, Bd, Q, R, N)
    return H2Design(weights=weights, dt=dt, Ad=Ad, Bd=Bd, Gd=Gd, Cy=model.Cy, Cz=model.Cz,
                    Dz=model.Dz, K=np.asarray(K, dtype=float), M=M, L=L,
                    regulator_poles=tuple(complex(p) for p in np.ravel(reg)),
                    estimator_poles=estimated.poles, states=states)


def law_matrices(design: H2Design):
    """``(A, B, C, D)`` of the sampled law of ``design`` as the law family writes it
    (:func:`~emseat_sym.control.laws.h2.h2_design`): states (ξ, ξ_c, x̂⁻), ξ and ξ_c the
    accelerometers' leaky integrators by forward Euler; inputs (ż_s, ż_c, z_s − z_c,
    F_applied); output the force command F = C x + D u, N."""
    dt = design.dt
    wf = 2.0 * math.pi * float(design.weights.leak_hz)
    n = design.Ad.shape[0]
    # y = S x + T u: the velocities less the integrators' states, and the stroke
    S = np.zeros((3, n + 2))
    S[0, 0] = S[1, 1] = -1.0
    T = np.zeros((3, 4))
    T[0, 0] = T[1, 1] = T[2, 2] = 1.0
    post = np.eye(n) - design.M @ design.Cy
    AM = design.Ad @ design.M
    A = np.zeros((n + 2, n + 2))
    B = np.zeros((n + 2, 4))
    A[0, 0] = A[1, 1] = 1.0 - dt * wf
    B[0, 0] = B[1, 1] = dt * wf
    A[2:, 2:] = design.Ad @ post
    A[2:, :] += AM @ S
    B[2:, :] = AM @ T
    B[2:, 3] += design.Bd[:, 0]
    C = np.zeros((1, n + 2))
    C[0, 2:] = (-design.K @ post)[0]
    C += -design.K @ design.M @ S
    D = -design.K @ design.M @ T
    return A, B, C, D


@dataclass(frozen=True)
class LoopMeasures:
    """The linear sampled loop on the road (nominal plant, ideal force).

    Attributes
    ----------
    spectral_radius : float
        Largest |eigenvalue| of the closed loop (plant and estimator), 1.
    a_w : float
        RMS Wk-weighted seat acceleration, m/s² (the H2 norm from w to a_w times √(1/2)).
    travel_rms : float
        RMS stroke z_s − z_c, m.
    force_rms : float
        RMS force, N (0 for the passive seat).
    """

    spectral_radius: float
    a_w: float
    travel_rms: float
    force_rms: float

    def to_dict(self) -> dict:
        """Plain dict for results files."""
        return asdict(self)


def _rms(Acl, Bcl, Ccl) -> np.ndarray:
    """RMS of the outputs ``Ccl`` x of x⁺ = A_cl x + B_cl e, e white of unit variance:
    the state covariance from the discrete Lyapunov equation."""
    X = _dlyap(Acl, Bcl @ Bcl.T)
    return np.sqrt(np.maximum(np.diag(Ccl @ X @ Ccl.T), 0.0))


def loop_matrices(design: H2Design, Ad=None, Bd=None, Gd=None):
    """``(A_cl, B_cl, C_cl)`` of the sampled LQG on the plant ``(Ad, Bd, Gd)`` (default the
    design's own): state (plant, estimator prior), input the road's w scaled to unit
    variance per sample, outputs (a_w, stroke, F)."""
    Ad = design.Ad if Ad is None else Ad
    Bd = design.Bd if Bd is None else Bd
    Gd = design.Gd if Gd is None else Gd
    n = design.Ad.shape[0]
    MC = design.M @ design.Cy
    Kx = -design.K @ MC                     # F from the plant's state (through y)
    Kh = -design.K @ (np.eye(n) - MC)       # and from the prior estimate
    Acl = np.block([[Ad + Bd @ Kx, Bd @ Kh],
                    [design.Ad @ MC + design.Bd @ Kx,
                     design.Ad @ (np.eye(n) - MC) + design.Bd @ Kh]])
    Bcl = np.vstack([Gd, np.zeros_like(Gd)]) * math.sqrt(ROAD_PSD_TWO_SIDED / design.dt)
    Ccl = np.vstack([np.hstack([design.Cz[:2], np.zeros((2, n))]), np.hstack([Kx, Kh])])
    return Acl, Bcl, Ccl


@one_blas_thread
def closed_loop_measures(design: H2Design) -> LoopMeasures:
    """The linear closed loop of ``design`` on its own model (see the module notes)."""
    Acl, Bcl, Ccl = loop_matrices(design)
    radius = float(np.max(np.abs(np.linalg.eigvals(Acl))))
    if not radius < 1.0:
        return LoopMeasures(radius, math.inf, math.inf, math.inf)
    a_w, tr, f = _rms(Acl, Bcl, Ccl)
    return LoopMeasures(radius, float(a_w), float(tr), float(f))


@one_blas_thread
def passive_measures(params, leak_hz: float) -> LoopMeasures:
    """The seat of ``params`` without force on the same road and sample time."""
    dt = float(params.sim.dt)
    model = design_model(params, leak_hz)
    Ad, _, Gd = _discrete(model, dt)
    radius = float(np.max(np.abs(np.linalg.eigvals(Ad))))
    a_w, tr = _rms(Ad, Gd * math.sqrt(ROAD_PSD_TWO_SIDED / dt), model.Cz[:2])
    return LoopMeasures(radius, float(a_w), float(tr), 0.0)
