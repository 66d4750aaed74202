import math

import pytest

from emseat_sym.errors import ParameterError
from emseat_sym.params import MU_0, Params, parse_assignment


def test_defaults_are_the_papers_values():
    p = Params()
    v = p.vehicle
    assert (v.m_t, v.m_c, v.m_s) == (45.0, 330.0, 80.0)
    assert (v.k_t, v.k_c, v.k_s) == (170_000.0, 13_000.0, 35_000.0)
    assert (v.c_s, v.c_c) == (300.0, 2000.0)
    m = p.magnet
    assert (m.K, m.gap_total, m.z0, m.i_max, m.V_bat, m.N_turns) == (12.0, 0.4, 0.2, 5.0, 48.0, 1e4)
    assert (p.sim.dt, p.sim.t_end) == (1e-3, 30.0)
    assert (p.road.road_class, p.road.speed_kmh) == ("C", 60.0)
    d = p.disturbance
    assert (d.d_amp, d.d_period, d.d_width) == (800.0, 5.0, 0.15)
    assert p.control.ratio == 0.5
    assert p.n_steps == 30_000


def test_pole_area_matches_eq48():
    # S = 12 / (pi 1e-7 N^2) with N = 10 000 turns is 0.38 m^2 (Sec. 5.2).
    p = Params()
    assert p.pole_area == pytest.approx(12 / (math.pi * 1e-7 * 1e8))
    assert round(p.pole_area, 2) == 0.38
    assert MU_0 * p.magnet.N_turns ** 2 * p.pole_area / 4 == pytest.approx(p.magnet.K)


def test_static_deflection_explains_the_seated_armature_position():
    # 0.22 m unloaded, 0.2 m seated: the occupant compresses the seat spring by m_s g / k_s.
    p = Params()
    drop = p.magnet.z0_unloaded - p.magnet.z0
    assert p.static_deflection == pytest.approx(drop, rel=0.15)


@pytest.mark.parametrize("name, value, needle", [
    ("m_s", -1.0, "m_s"),
    ("m_c", 0.0, "m_c"),
    ("k_s", 0.0, "k_s"),
    ("c_s", -5.0, "c_s"),
    ("K", float("nan"), "K"),
    ("k_t", float("inf"), "k_t"),
    ("z0", 0.4, "z0"),
    ("z0", 0.55, "z0"),
    ("dt", 0.0, "dt"),
    ("d_width", 1.0, "d_width"),
    ("overshoot_max", 0.0, "overshoot_max"),
    ("road_class", "Z", "road_class"),
    ("noise_convention", "matlab", "noise_convention"),
    ("seed", 1.5, "seed"),
    ("m_s", "heavy", "m_s"),
])
def test_bad_values_name_the_parameter(name, value, needle):
    with pytest.raises(ParameterError) as info:
        Params().with_overrides({name: value})
    msg = str(info.value)
    assert needle in msg and "\n" not in msg


def test_out_of_range_message_gives_the_allowed_range():
    with pytest.raises(ParameterError, match=r"m_s = -1.0 kg is out of range; allowed \(0, inf\)"):
        Params().with_overrides({"m_s": -1.0})


def test_delta_min_must_fit_the_gaps():
    with pytest.raises(ParameterError, match="delta_min"):
        Params().with_overrides({"delta_min": 0.2})


def test_unknown_name_lists_the_allowed_ones():
    with pytest.raises(ParameterError, match="unknown parameter 'mass'.*m_s"):
        Params().with_overrides({"mass": 1.0})


def test_group_qualified_and_nested_overrides():
    p = Params().with_overrides({"vehicle.m_s": 70.0, "road": {"seed": 3}})
    assert p.vehicle.m_s == 70.0 and p.road.seed == 3
    with pytest.raises(ParameterError, match="unknown parameter 'road.m_s'"):
        Params().with_overrides({"road.m_s": 1.0})


def test_params_are_frozen():
    p = Params()
    with pytest.raises(Exception):
        p.vehicle.m_s = 1.0


def test_assignments_parse_types():
    assert parse_assignment("m_s=75") == ("m_s", 75.0)
    assert parse_assignment("seed = 4") == ("seed", 4)
    assert parse_assignment("noise_convention=simulink") == ("noise_convention", "simulink")
    for bad in ("m_s", "m_s=abc", "seed=2.5"):
        with pytest.raises(ParameterError):
            parse_assignment(bad)


def test_toml_overrides(tmp_path):
    f = tmp_path / "c.toml"
    f.write_text('m_s = 72.5\n[road]\nroad_class = "D"\nseed = 9\n')
    p = Params.from_toml(f)
    assert (p.vehicle.m_s, p.road.road_class, p.road.seed) == (72.5, "D", 9)
    with pytest.raises(ParameterError, match="does not exist"):
        Params.from_toml(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("m_s = = 3")
    with pytest.raises(ParameterError, match="not valid TOML"):
        Params.from_toml(bad)


def test_to_dict_round_trips():
    p = Params().with_overrides({"m_s": 90.0})
    assert Params().with_overrides(p.to_dict()) == p


def test_integer_values_keep_every_digit():
    assert parse_assignment("seed=9007199254740993") == ("seed", 9007199254740993)
    assert Params().with_assignments(["seed=9007199254740993"]).road.seed == 9007199254740993


def test_a_short_magnet_spacing_names_both_gaps():
    with pytest.raises(ParameterError, match=r"gap_total = 0\.1 m") as err:
        Params().with_assignments(["gap_total=0.1"])
    assert "z0 = 0.2 m" in str(err.value)


def test_implausible_values_are_refused_unless_allowed():
    from emseat_sym.params import implausible
    assert Params().check_plausible() == []
    fast = Params().with_overrides({"speed_kmh": 1e300, "m_s": 0.5})
    assert len(implausible(fast)) == 2
    with pytest.raises(ParameterError, match="m_s = 0.5 kg is outside the plausible range.*"
                                             "--allow-implausible"):
        fast.check_plausible()
    assert len(fast.check_plausible(allow=True)) == 2


def test_field_info_comes_from_the_metadata():
    from emseat_sym.params import VECTOR_NAMES, field_info
    rows = Params.describe()
    assert [r.name for r in rows if r.vector] == list(VECTOR_NAMES)
    assert field_info("road.road_class").allowed.startswith("A, B, C")
    assert Params().vector() == [Params().value(n) for n in VECTOR_NAMES]
    with pytest.raises(ParameterError, match="unknown parameter 'nope'"):
        field_info("nope")
