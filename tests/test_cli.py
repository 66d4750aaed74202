import json
import subprocess
import sys

import pytest
import sympy as sp

from emseat_sym.cli import main

ALLOWED = {"x1", "x2", "z_c", "dz_c", "m_s", "k_s", "c_s", "K", "delta"}


@pytest.fixture(scope="module")
def derive_json():
    import contextlib
    import io
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["derive", "--json"]) == 0
    return json.loads(buf.getvalue())


def test_derive_json_keys_and_types(derive_json):
    j = derive_json
    assert j["relative_degree"] == 2 and isinstance(j["singular_set"], str)
    assert set(j["lie_derivatives"]) == {"Lf_h", "Lg_h", "LgLf_h", "Lf2_h"}
    assert j["brunovsky"] == {"A": [[0, 1], [0, 0]], "B": [[0], [1]], "C": [[1, 0]]}
    assert (j["controllability_rank"], j["observability_rank"]) == (2, 2)
    assert j["specs"] == {"overshoot_max": 0.03, "peak_time_max": 0.15}
    assert j["zeta_min"] == pytest.approx(0.7448, abs=1e-4)
    assert j["wn_min"] == pytest.approx(31.39, abs=5e-3)
    names = {d["name"]: d for d in j["designs"]}
    assert {"derived", "paper"} <= set(names)
    for d in names.values():
        assert {"name", "zeta", "wn", "poles", "k", "L", "overshoot", "peak_time",
                "meets_specs"} <= set(d)
        assert all(len(p) == 2 for p in d["poles"]) and len(d["k"]) == 2
    assert names["derived"]["k"] == [1600.0, 60.0] and names["derived"]["meets_specs"] is True
    assert names["paper"]["k"] == [1206.25, 60.0] and names["paper"]["meets_specs"] is False
    im = j["ismc"]
    assert {"poles", "c0", "c1", "epsilon", "lambda", "closed_loop_poles", "overshoot",
            "peak_time"} <= set(im)
    assert (im["c0"], im["c1"], im["epsilon"], im["lambda"]) == (2000.0, 80.0, 1e-4, 500.0)


def test_expression_strings_parse_with_the_documented_names(derive_json):
    j = derive_json
    exprs = [j["singular_set"], j["alpha"], j["beta"], *j["lie_derivatives"].values()]
    for text in exprs:
        e = sp.sympify(text)
        assert {str(q) for q in e.free_symbols} <= ALLOWED, text
    alpha = sp.sympify(j["alpha"])
    x1, x2, z_c, dz_c, k_s, c_s, K, delta = sp.symbols("x1 x2 z_c dz_c k_s c_s K delta")
    assert sp.simplify(alpha - delta ** 2 * (k_s * z_c + c_s * dz_c - k_s * x1 - c_s * x2) / K) == 0


def test_derive_text_report(capsys):
    assert main(["derive"]) == 0
    out = capsys.readouterr().out
    assert "Relative degree r = 2" in out and "FAILS" in out and "meets" in out


@pytest.mark.parametrize("argv, needle", [
    (["derive", "--set", "m_s=-3"], "m_s = -3.0 kg is out of range"),
    (["derive", "--set", "nonsense=1"], "unknown parameter 'nonsense'"),
    (["derive", "--set", "zeta"], "must have the form name=value"),
    (["derive", "--set", "overshoot_max=1.5"], "overshoot_max"),
    (["derive", "--config", "/nonexistent/c.toml"], "does not exist"),
    (["derive", "--config", "/"], "cannot be read"),
    (["derive", "--set", "paper_k1=0"], "paper_k1 = 0.0"),
    (["derive", "--set", "paper_k2=-60"], "paper_k2 = -60.0"),
])
def test_bad_input_is_one_line_and_exit_2(capsys, argv, needle):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1 and "Traceback" not in err


def test_console_script_exit_status():
    proc = subprocess.run([sys.executable, "-m", "emseat_sym.cli", "derive", "--set", "k_s=0"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.strip().startswith("emseat derive: error: k_s = 0.0")
    assert proc.stdout == ""


def test_current_law_strings_are_the_derived_ones(derive_json):
    law = derive_json["current_law"]
    F, K, i_max, dd = sp.symbols("F K i_max delta_d")
    e = sp.sympify(law["i_lower"])
    # Positive force: the lower magnet, δ_d √(F/K), limited to i_max.
    val = e.subs({F: 300.0, K: 12.0, i_max: 5.0, dd: 0.2})
    assert float(val) == pytest.approx(0.2 * (300.0 / 12.0) ** 0.5)
    assert float(e.subs({F: -300.0, K: 12.0, i_max: 5.0, dd: 0.2})) == 0.0
    assert float(sp.sympify(law["i_upper"]).subs({F: -1e6, K: 12.0, i_max: 5.0,
                                                   sp.Symbol("delta_u"): 0.2})) == 5.0
