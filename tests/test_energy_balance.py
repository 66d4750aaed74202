"""Every actuator closes its energy balance on a real run: what the supply put in equals
the heat, the change of the stored field energy and the work done on seat and body."""

from __future__ import annotations

import numpy as np
import pytest

import emseat_sym.runs as registry
from emseat_sym.params import Params
from emseat_sym.study.disturbance import disturbance_signal
from emseat_sym.study.road import road_from_params
from emseat_sym.study.simulate import build_simulator

P = Params().with_overrides({"t_end": 5.0})
TERMS = ("supplied_J", "dissipated_J", "stored_change_J", "mechanical_J")


@pytest.fixture(scope="module")
def inputs():
    t = np.arange(P.n_steps) * P.sim.dt
    return road_from_params(P).zr, disturbance_signal(P, t)


# (actuator, run, largest relative residual): the ideal sources' mechanical term is a
# trapezoidal quadrature over the samples; the coil, voice-coil and hybrid loops integrate
# every term with RK4.
CASES = [("ideal", "sfc", 1e-4), ("ideal", "ismc", 1e-4), ("coil", "sfc", 1e-10),
         ("coil", "ismc_bias", 1e-10), ("voice_coil", "sfc", 1e-6),
         ("voice_coil", "ismc", 1e-6), ("hybrid", "sfc", 1e-6), ("hybrid", "ismc", 1e-6)]


@pytest.mark.parametrize("actuator,run,tolerance", CASES)
def test_the_balance_closes(inputs, actuator, run, tolerance):
    zr, d = inputs
    sim = build_simulator(P, runs=(run,), actuator=actuator)
    clean = sim.actuator.energy(sim.simulate(run, zr, np.zeros_like(d)).y, P,
                                registry.get_run(run))
    pulsed = sim.actuator.energy(sim.simulate(run, zr, d).y, P, registry.get_run(run))
    for e in (clean, pulsed):
        assert e["relative"] < tolerance, e
        assert e["residual_J"] == pytest.approx(
            e["supplied_J"] - e["dissipated_J"] - e["stored_change_J"] - e["mechanical_J"])
    # the pulses move the armature: it shows in the mechanical term
    assert pulsed["mechanical_J"] != pytest.approx(clean["mechanical_J"], rel=1e-2)
    if actuator == "ideal":
        assert clean["dissipated_J"] == 0.0
    else:
        assert clean["dissipated_J"] > 0.0


def _motion_balance(y, names, zr, d, params, magnet_power):
    """Mechanical energy of seat, body and tire (from the static equilibrium) over each
    sample against the work done on them, J: (change of energy, work, residual).

    The road and the pulse are held over a sample, so the energy is compared on each
    sample's interval with the road height of that sample (the road's steps are not
    work the magnets do); the pulse's work −d Δz_s is exact; the dampers' loss and the
    magnets' power are integrated by the trapezoidal rule."""
    v = {n: params.value(n) for n in ("m_s", "m_c", "m_t", "k_s", "c_s", "k_c", "c_c", "k_t")}
    row = names.index
    zs, vs, zc, vc, zt, vt = (y[row(n)] for n in ("z_s", "dz_s", "z_c", "dz_c", "z_t", "dz_t"))

    def energy(k, road):
        return (0.5 * (v["m_s"] * vs[k] ** 2 + v["m_c"] * vc[k] ** 2 + v["m_t"] * vt[k] ** 2)
                + 0.5 * v["k_s"] * (zs[k] - zc[k]) ** 2 + 0.5 * v["k_c"] * (zc[k] - zt[k]) ** 2
                + 0.5 * v["k_t"] * (zt[k] - road) ** 2)

    a, b = np.arange(zs.size - 1), np.arange(1, zs.size)
    change = float(np.sum(energy(b, zr[a]) - energy(a, zr[a])))
    loss = v["c_s"] * (vs - vc) ** 2 + v["c_c"] * (vc - vt) ** 2
    dt = params.sim.dt
    p0, p1 = magnet_power
    work = float(np.sum(p0 + p1 - loss[a] - loss[b]) * dt / 2 - np.sum(d[a] * (zs[b] - zs[a])))
    return change, work, change - work


def _ideal_magnet_power(y, names, params):
    """F (ż_c − ż_s) at both ends of every sample, with the current held over it."""
    from emseat_sym.backends.loop_io import gap_values
    row = names.index
    mg = params.magnet
    du, dd = gap_values(y[row("z_s")], y[row("z_c")], mg.z0, mg.gap_total)
    iu2, il2 = y[row("i_upper")][:-1] ** 2, y[row("i_lower")][:-1] ** 2
    rel = y[row("dz_c")] - y[row("dz_s")]
    ends = []
    for k in (slice(None, -1), slice(1, None)):
        force = mg.K * (il2 / dd[k] ** 2 - iu2 / du[k] ** 2)
        ends.append(force * rel[k])
    return ends


def test_the_motion_takes_the_work_of_the_ideal_sources(inputs):
    """The seat, body and tire gain the energy the magnet forces and the pulse put in,
    less what the dampers take: the loop's dynamics use the force the actuator's energy
    record says it delivered."""
    zr, d = inputs
    sim = build_simulator(P, runs=("sfc",), actuator="ideal")
    y = sim.simulate("sfc", zr, d).y
    names = sim.actuator.output_names
    change, work, residual = _motion_balance(y, names, zr, d, P,
                                             _ideal_magnet_power(y, names, P))
    assert abs(residual) < 1e-3 * max(abs(change), abs(work)), (change, work)
    e = sim.actuator.energy(y, P, registry.get_run("sfc"))
    assert e["relative"] < 1e-4


def test_a_force_on_the_wrong_side_breaks_the_motion_balance(inputs):
    """The balance can fail: with the two magnets' currents swapped, each force acts on
    the wrong side and the motion no longer carries the work."""
    zr, d = inputs
    sim = build_simulator(P, runs=("sfc",), actuator="ideal")
    y = sim.simulate("sfc", zr, d).y.copy()
    names = sim.actuator.output_names
    row = names.index
    y[[row("i_upper"), row("i_lower")]] = y[[row("i_lower"), row("i_upper")]]
    change, work, residual = _motion_balance(y, names, zr, d, P,
                                             _ideal_magnet_power(y, names, P))
    assert abs(residual) > 0.1 * max(abs(change), abs(work)), (change, work)


def _force_power(y, names):
    """F_act (ż_c − ż_s) at both ends of every sample."""
    row = names.index
    p = y[row("F_act")] * (y[row("dz_c")] - y[row("dz_s")])
    return p[:-1], p[1:]


@pytest.mark.parametrize("actuator", ["voice_coil", "hybrid"])
def test_the_motion_takes_the_work_of_the_reported_force(inputs, actuator):
    """The seat, body and tire gain the work of the force the actuator reports (its
    energy record's mechanical term): the force in the dynamics is ``F_act``, sign and
    all (the force varies within a sample, so the trapezoid's error is larger here)."""
    zr, d = inputs
    sim = build_simulator(P, runs=("ismc",), actuator=actuator)
    y = sim.simulate("ismc", zr, d).y
    names = sim.actuator.output_names
    # the seat carries the actuator's moving armature
    on_seat = sim.actuator.loaded(P)
    change, work, residual = _motion_balance(y, names, zr, d, on_seat,
                                             _force_power(y, names))
    assert abs(residual) < 1e-3 * max(abs(change), abs(work)), (change, work)
    # the force's work is a few per cent of the motion's: with its sign turned, the
    # residual is that work twice, many times the quadrature's error
    p0, p1 = _force_power(y, names)
    minus = _motion_balance(y, names, zr, d, on_seat, (-p0, -p1))[2]
    assert abs(minus) > 20 * abs(residual), (minus, residual)


def _flipped(actuator: str):
    """The actuator with one sign turned the wrong way: the voice coil's back-EMF in its
    circuit (the current loop still follows its command), the hybrid pair's stored energy
    written W' − i λ instead of i λ − W'."""
    from emseat_sym.system.actuators import get_actuator
    base = type(get_actuator(actuator))

    class Flipped(base):
        name = f"{actuator}_flipped"
        source_keyed = False

        if actuator == "voice_coil":
            def rhs(self, s):
                emf = s("k_f") * (s("dz_c") - s("dz_s"))
                return [(s("u_vc") - s("R_vc") * s("i_vc") + emf) / s("L_vc")]
        else:
            def stored_energy(self, s):
                return -super().stored_energy(s)

    return Flipped()


@pytest.mark.parametrize("actuator", ["voice_coil", "hybrid"])
def test_a_sign_error_breaks_the_balance(inputs, actuator):
    """The balance is a check: with one sign of the model wrong, the supplied energy no
    longer equals the heat, the stored change and the work."""
    from emseat_sym.system import actuators
    zr, d = inputs
    # a quarter second: the voice coil's back-EMF turned is k_f²/R = 3.6 kN s/m of
    # negative damping, which throws the seat against its stop at 0.35 s
    short = P.with_overrides({"t_end": 0.25})
    zr, d = zr[:short.n_steps], d[:short.n_steps]
    saved = dict(actuators._REGISTRY)
    try:
        sim = build_simulator(short, runs=("sfc",), actuator=_flipped(actuator))
        e = sim.actuator.energy(sim.simulate("sfc", zr, d).y, short,
                                registry.get_run("sfc"))
    finally:
        actuators._REGISTRY.clear()
        actuators._REGISTRY.update(saved)
    # a hundred times the closing balance's tolerance (the copper loss, the largest term,
    # is most of the supplied energy on a 48 V winding)
    assert e["relative"] > 1e-4, e
