"""The voice coil and the hybrid pair: what their geometry gives, recomputed here from the
geometry alone (the magnetic circuit written out in NumPy), and the refusal of a hybrid
that would leave the seat unstable with the power off."""

from __future__ import annotations

import math

import numpy as np
import pytest

from emseat_sym.errors import ParameterError
from emseat_sym.params import MU_0, Params
from emseat_sym.system.actuators import ACTUATORS
from emseat_sym.system.actuators.designs import HybridDesign, VoiceCoilDesign
from emseat_sym.system.actuators.hybrid import HybridPair
from emseat_sym.system.actuators.voice_coil import VoiceCoil


def pair_force(d: HybridDesign, x, i):
    """Force on the seat (positive downward) of the biased pair at x = z_c − z_s and
    control current i, from the circuit: magnet MMF H_c l_m and N i in series with the
    reluctance (2δ + l_m/μ_r)/(μ0 S), attraction φ²/(μ0 S)."""
    M = d.H_c * d.l_m

    def R(delta):
        return (2 * delta + d.l_m / d.mu_r) / (MU_0 * d.S_h)

    phi_u = (M - d.N_h * i) / R(d.g_0 + x)
    phi_l = (M + d.N_h * i) / R(d.g_0 - x)
    return (phi_l ** 2 - phi_u ** 2) / (MU_0 * d.S_h)


def hybrid_armature(d: HybridDesign) -> float:
    """The iron plate between the magnets, by hand: faces w × b (w along the flux path,
    S = w b, b = aspect w), each coil's build t from its window N A_w / (k_fill) of height
    2 t; the plate 2 w + t long, b wide, 2 w min(B, B_sat)/B_sat thick, B the gap's at the
    end stop (0.1 g0) with 5 A adding to the magnet."""
    lim = d.limits
    w = math.sqrt(d.S_h / d.pole_aspect)
    b = d.pole_aspect * w
    t = math.sqrt(d.N_h * d.wire_area_h / lim.fill_factor / d.window_aspect)
    B = MU_0 * (d.H_c * d.l_m + d.N_h * 5.0) / (2 * 0.1 * d.g_0 + d.l_m / d.mu_r)
    return 7650.0 * (2 * w + t) * b * 2 * w * min(B, 1.2) / 1.2


def test_the_hybrids_power_off_stiffness_and_frequency_follow_from_its_geometry():
    p, d = Params(), HybridDesign()
    a = HybridPair(d)
    info = a.summary(p)
    m = p.vehicle.m_s + hybrid_armature(d)          # the armature moves with the seat
    assert info["armature_mass_kg"] == pytest.approx(hybrid_armature(d), rel=1e-9)
    assert info["m_s_with_armature_kg"] == pytest.approx(m, rel=1e-12)
    h = 1e-6
    k_neg = (pair_force(d, h, 0.0) - pair_force(d, -h, 0.0)) / (2 * h)
    assert info["negative_stiffness_N_per_m"] == pytest.approx(k_neg, rel=1e-6)
    # the magnets pull the seat away from rest, and less than the seat's spring holds
    assert 0 < k_neg < 0.9 * p.vehicle.k_s
    k_off = p.vehicle.k_s - k_neg
    assert info["power_off_stiffness_N_per_m"] == pytest.approx(k_off, rel=1e-6)
    f_off = math.sqrt(k_off / m) / (2 * math.pi)
    assert info["f_power_off_Hz"] == pytest.approx(f_off, rel=1e-6)
    assert f_off < info["f_seat_Hz"] == pytest.approx(
        math.sqrt(35000.0 / m) / (2 * math.pi))
    # the force is odd and linear in the current at rest, its slope the force constant
    for i in (0.5, 2.0, 5.0):
        assert pair_force(d, 0.0, i) == pytest.approx(-pair_force(d, 0.0, -i), rel=1e-12)
        assert pair_force(d, 0.0, i) == pytest.approx(i * pair_force(d, 0.0, 1.0), rel=1e-12)
    assert info["force_constant_N_per_A"] == pytest.approx(pair_force(d, 0.0, 1.0), rel=1e-9)
    # away from rest it is not: the magnets' pull and an i² term appear
    assert pair_force(d, 0.02, 0.0) > 0.02 * k_neg
    # the bias field and the winding's inductance N² (1/R_u + 1/R_l) at rest
    D = 2 * d.g_0 + d.l_m / d.mu_r
    assert info["bias_flux_density_T"] == pytest.approx(MU_0 * d.H_c * d.l_m / D, rel=1e-9)
    assert info["inductance_rest_H"] == pytest.approx(2 * d.N_h ** 2 * MU_0 * d.S_h / D,
                                                      rel=1e-9)


@pytest.mark.parametrize("change", [{"l_m": 0.12}, {"S_h": 0.25}, {"g_0": 0.03}])
def test_a_hybrid_the_seat_could_not_carry_with_the_power_off_is_refused(change):
    a = HybridPair(HybridDesign(**change))
    k_neg = a.rest_values()["k_neg"]
    assert k_neg >= 0.9 * 35000.0
    with pytest.raises(ParameterError, match="negative stiffness .* is not below 0.9 k_s"):
        a.check_params(Params())
    from emseat_sym.study.simulate import build_simulator
    with pytest.raises(ParameterError, match="stable with the power off"):
        build_simulator(Params().with_overrides({"t_end": 0.01}), runs=("passive",),
                        actuator=a)


def test_a_softer_seat_is_refused_the_default_hybrid():
    a = ACTUATORS["hybrid"]
    a.check_params(Params().with_overrides({"k_s": 3000.0}))      # 2.25 kN/m < 2.7 kN/m
    with pytest.raises(ParameterError, match="0.9 k_s = 2160 N/m"):
        a.check_params(Params().with_overrides({"k_s": 2400.0}))


def test_the_voice_coil_is_b_l_n_and_the_wire():
    d = VoiceCoilDesign()
    assert d.k_f == pytest.approx(0.35 * math.pi * 0.32 * 400)
    assert d.R == pytest.approx(1.72e-8 * math.pi * 0.32 * 400 / 1.25e-6)
    info = VoiceCoil(d).summary(Params())
    assert info["negative_stiffness_N_per_m"] == 0.0
    assert info["force_at_i_max_N"] == pytest.approx(5.0 * d.k_f)
    assert info["V_bat"] == 48.0 and info["i_max_A"] == 5.0


def test_the_voice_coils_force_does_not_depend_on_the_position():
    """No negative stiffness: the plant's force reads the current and k_f alone."""
    plant = VoiceCoil().plant()
    force = plant.outputs["F_act"]
    assert {str(s) for s in force.free_symbols} == {"i_vc", "k_f"}
    from emseat_sym.symbolic.voice_coil import force_checks
    assert force_checks() == {k: True for k in force_checks()}


def test_the_hybrid_circuit_gives_one_force_inductance_and_energy():
    from emseat_sym.symbolic.hybrid import force_checks
    checks = force_checks()
    assert checks and all(checks.values()), checks
    # the plant's force, evaluated, is the circuit's of the test above
    import sympy as sp
    a = HybridPair()
    plant = a.plant()
    d = a.design
    x, i = 0.013, 1.7
    s = plant.symbol
    lam = sp.Symbol("lam_h", real=True)
    from emseat_sym.symbolic.hybrid import flux_linkage
    at = {s("z_s"): 0.0, s("z_c"): x, **{s(n): v for n, v in a.values().items()}}
    gaps = (d.g_0 + x, d.g_0 - x)
    kw = {"S": d.S_h, "l_m": d.l_m, "mu_r": d.mu_r, "N": d.N_h, "H_c": d.H_c,
          "mu_0": MU_0}
    at[lam] = float(flux_linkage(i, *gaps, **kw))
    assert float(plant.outputs["F_act"].subs(at)) == pytest.approx(pair_force(d, x, i),
                                                                   rel=1e-9)
    assert float(plant.outputs["i_lower"].subs(at)) == pytest.approx(i, rel=1e-9)


def test_the_new_actuators_report_every_common_output_and_their_force():
    from emseat_sym.system.actuator import PLANT_OUTPUTS
    for name in ("voice_coil", "hybrid"):
        a = ACTUATORS[name]
        assert set(PLANT_OUTPUTS) <= set(a.output_names)
        assert {"F_act", "W_field", "E_bat", "E_R", "E_mech", "sat_frac"} <= set(
            a.output_names)
        assert a.trace_units["F_act"] == "N"
        assert set(a.measure_names) == set(ACTUATORS["coil"].measure_names)
        x0 = a.initial_state(Params(), None)
        assert x0.shape == (a.output_names.index("xi") + 1,) and not x0.any()


def test_the_command_line_refuses_an_unstable_hybrid_before_any_work(capsys, tmp_path):
    from emseat_sym.cli import main
    out = tmp_path / "never"
    assert main(["reproduce", "--plant", "hybrid", "--set", "k_s=2400", "--quiet",
                 "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "negative stiffness" in err and "0.9 k_s = 2160 N/m" in err
    assert err.count("\n") == 1 and "Traceback" not in err and not out.exists()
