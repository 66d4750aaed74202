"""Tests of Stage 7 report: results.json writing, the paper comparison and the Markdown report."""

from __future__ import annotations

import copy
import json
import re

import numpy as np
import pytest

from emseat_sym import runs as registry
from emseat_sym.reporting import report
from emseat_sym.reporting.names import figure_caption
from emseat_sym.reporting.text import format_number, read_results_json, write_results_json
from emseat_sym.errors import ParameterError
from emseat_sym.params import Params

FIGURES = ["fig10_road.png", "fig12_tracking_sfc_clean.png", "figX_acc_psd_clean.png"]


def _measures(scale: float) -> dict:
    return dict(acc_rms=np.float64(0.5 * scale), acc_reduction_pct=65.0,
                acc_wk_rms=np.float32(0.25), vdv=0.9, err_mean=-2.0e-5, err_var=4.0e-6,
                i_upper_max=2.5, i_lower_max=np.float64(1.25),
                energy_J_per_h=np.float64(170000.0))


@pytest.fixture
def results():
    runs = {run: {case: _measures(2.0 if run == "passive" else 1.0) for case in registry.CASES}
            for run in registry.RUNS}
    runs["passive"]["clean"]["acc_reduction_pct"] = 0.0
    return {
        "config": Params().to_dict(),
        "road": {"class": "C", "speed_kmh": 60.0, "noise_convention": "iso", "seed": 7,
                 "rms_m": 0.00612},
        "runs": runs,
        "meta": {"engine": "c", "wall_time_s": 3.5, "versions": {"numpy": np.__version__}},
    }


@pytest.fixture
def derive():
    return {
        "designs": [
            {"name": "paper", "zeta": 0.8638, "wn": 34.73,
             "poles": [[-30.0, 17.5], [-30.0, -17.5]], "k": [1206.25, 60.0], "L": 1206.25,
             "overshoot": 0.0045, "peak_time": 0.1795, "meets_specs": False},
            {"name": "derived", "zeta": 0.75, "wn": 40.0,
             "poles": [[-30.0, 26.4575], [-30.0, -26.4575]], "k": [1600.0, 60.0],
             "L": 1600.0, "overshoot": 0.0284, "peak_time": 0.1187, "meets_specs": True},
        ],
        "ismc": {"poles": [[-40.0, 20.0], [-40.0, -20.0]], "c0": 2000.0, "c1": 80.0,
                 "epsilon": 1e-4, "lambda": 500.0, "closed_loop_poles": [[-500.0, 0.0]],
                 "overshoot": 0.002, "peak_time": 0.157, "meets_specs": True},
        "zeta_min": 0.74479, "wn_min": 31.39,
    }


# --------------------------------------------------------------------------- paper values
def test_paper_values_as_printed():
    pv = report.paper_values()
    assert pv["passive"]["clean"]["acc_rms"] == 1.438585
    assert pv["sfc"]["clean"]["acc_rms"] == 0.426445
    assert pv["ismc"]["clean"]["acc_rms"] == 0.478052
    assert pv["sfc"]["clean"]["err_mean"] == -1.85848e-5
    assert pv["sfc"]["clean"]["err_var"] == 4.59371e-6
    assert pv["ismc"]["clean"]["err_mean"] == -1.5e-5
    assert pv["ismc"]["clean"]["err_var"] == 3.04127e-6
    assert pv["sfc"]["clean"]["energy_J_per_h"] == 174000.0
    assert pv["ismc"]["clean"]["energy_J_per_h"] == 176640.0
    assert all("disturbed" not in cases for cases in pv.values())
    # the printed reductions follow from the printed RMS values
    for run in ("sfc", "ismc"):
        pct = 100 * (1 - pv[run]["clean"]["acc_rms"] / pv["passive"]["clean"]["acc_rms"])
        assert pct == pytest.approx(pv[run]["clean"]["acc_reduction_pct"], abs=0.05)
    with pytest.raises(TypeError):
        pv["sfc"]["clean"]["acc_rms"] = 0.0


@pytest.mark.parametrize("x, sig, strip, text", [
    (-1.85848e-5, 4, False, "-1.858e-5"),
    (0.426445, 4, False, "0.4264"),
    (174000.0, 4, False, "174000"),
    (2.5e6, 4, False, "2.500e6"),
    (66.8, 7, True, "66.8"),
    (4.59371e-6, 7, True, "4.59371e-6"),
    (0.0, 4, False, "0"),
    (None, 4, False, "—"),
    (True, 4, False, "yes"),
    (float("nan"), 4, False, "NaN"),
])
def test_format_number(x, sig, strip, text):
    assert format_number(x, sig=sig, strip=strip) == text


# --------------------------------------------------------------------------- results.json
def test_results_json_round_trip(tmp_path, results):
    results["extra"] = {"arr": np.array([1.5, 2.5]), "n": np.int64(3), "ok": np.bool_(True),
                        "tup": (1, 2)}
    path = write_results_json(tmp_path / "out" / "results.json", results)
    text = path.read_text(encoding="utf-8")
    back = json.loads(text)
    assert back["runs"]["sfc"]["clean"]["acc_rms"] == 0.5
    assert type(back["runs"]["sfc"]["clean"]["acc_wk_rms"]) is float
    assert back["runs"]["passive"]["clean"]["energy_J_per_h"] == 170000.0
    assert back["extra"] == {"arr": [1.5, 2.5], "n": 3, "ok": True, "tup": [1, 2]}
    assert back["config"]["disturbance"]["d_amp"] == 800.0
    assert back == read_results_json(path)
    assert list(back) == sorted(back)  # stable, sorted key order
    assert text.endswith("\n")
    # writing the same results again gives the same bytes
    write_results_json(path, results)
    assert path.read_text(encoding="utf-8") == text
    assert [p.name for p in path.parent.iterdir()] == ["results.json"]


@pytest.mark.parametrize("bad", [float("nan"), np.float64("nan"), float("inf"),
                                 np.array([1.0, np.nan])])
def test_results_json_refuses_non_finite_and_writes_nothing(tmp_path, results, bad):
    results["runs"]["ismc"]["disturbed"]["err_var"] = bad
    with pytest.raises(ParameterError, match=r"\['ismc'\]\['disturbed'\]\['err_var'\]"):
        write_results_json(tmp_path / "results.json", results)
    assert list(tmp_path.iterdir()) == []


def test_results_json_keeps_old_file_when_refused(tmp_path, results):
    path = write_results_json(tmp_path / "results.json", results)
    before = path.read_bytes()
    broken = copy.deepcopy(results)
    broken["runs"]["sfc"]["clean"]["acc_rms"] = float("nan")
    with pytest.raises(ParameterError):
        write_results_json(path, broken)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["results.json"]


def test_results_json_refuses_odd_keys_and_types(tmp_path):
    with pytest.raises(ParameterError, match="string keys"):
        write_results_json(tmp_path / "r.json", {"runs": {1: {}}})
    with pytest.raises(ParameterError, match="type object"):
        write_results_json(tmp_path / "r.json", {"x": object()})
    assert list(tmp_path.iterdir()) == []


def test_read_results_json_errors(tmp_path):
    with pytest.raises(ParameterError, match="does not exist"):
        read_results_json(tmp_path / "nope.json")
    (tmp_path / "bad.json").write_text("{", encoding="utf-8")
    with pytest.raises(ParameterError, match="not valid JSON"):
        read_results_json(tmp_path / "bad.json")


# --------------------------------------------------------------------------- comparison
def test_comparison_rows_ratios(results):
    pv = report.paper_values()
    for run in ("passive", "sfc", "ismc"):
        for key, paper in pv[run]["clean"].items():
            results["runs"][run]["clean"][key] = 2.0 * paper
    rows = report.comparison_rows(results)
    assert len(rows) == sum(len(c["clean"]) for c in pv.values())
    for r in rows:
        assert r["paper"] == pv[r["run"]][r["case"]][r["measure"]]
        assert r["value"] == pytest.approx(2.0 * r["paper"])
        assert r["ratio"] == pytest.approx(2.0)
        assert r["difference"] == pytest.approx(r["paper"])
        assert r["unit"] and r["label"]
    assert rows[0]["run"] == "passive" and rows[0]["measure"] == "acc_rms"


def test_comparison_rows_tolerate_missing_runs():
    rows = report.comparison_rows({"runs": {"sfc": {"clean": {"acc_rms": 0.426445}}}})
    sfc = [r for r in rows if r["run"] == "sfc" and r["measure"] == "acc_rms"][0]
    assert sfc["ratio"] == pytest.approx(1.0) and sfc["difference"] == pytest.approx(0.0)
    others = [r for r in rows if r is not sfc]
    assert all(r["value"] is None and r["ratio"] is None for r in others)


# --------------------------------------------------------------------------- markdown
def _row(md: str, label: str) -> str:
    hits = [ln for ln in md.splitlines() if ln.startswith(f"| {label} |")]
    assert len(hits) == 1, f"no single table row for {label!r}"
    return hits[0]


def test_report_puts_paper_and_run_values_in_one_row(results):
    results["runs"]["sfc"]["clean"]["acc_rms"] = 0.4321
    results["runs"]["ismc"]["clean"]["err_var"] = 3.5e-6
    md = report.render_report_md(results, FIGURES)
    row = _row(md, "seat acceleration RMS, state feedback (Eq. 34 gains)")
    assert "| 0.426445 |" in row and "| 0.4321 |" in row
    row = _row(md, "tracking error variance, integral sliding mode")
    assert "| 3.04127e-6 |" in row and "| 3.500e-6 |" in row
    row = _row(md, "seat acceleration RMS, passive")
    assert "| 1.438585 |" in row and "| 1.000 |" in row
    row = _row(md, "energy per hour (paper's estimate), integral sliding mode")
    assert "| 176640 |" in row and "| 170000 |" in row
    row = _row(md, "acceleration RMS reduction vs passive, state feedback (Eq. 34 gains)")
    assert "| 70.4 |" in row and "| 65.00 |" in row


def test_report_study_header_and_noise_convention(results):
    md = report.render_report_md(results, FIGURES)
    assert "class C" in md and "60 km/h" in md and "seed 7" in md
    assert "Noise convention: `iso`" in md
    assert "variance 1/(2 dt)" in md and "variance 1/dt" in md
    assert "doubled" in md
    results["road"]["noise_convention"] = "simulink"
    assert "Noise convention: `simulink`" in report.render_report_md(results)


def test_report_full_table_and_notes(results):
    md = report.render_report_md(results, FIGURES)
    for run in registry.RUNS:
        for case in registry.CASES:
            assert f"| {run} | {case} |" in md
    assert "acc_wk_rms" in md and "vdv" in md
    assert "not the resistive loss" in md and "48 V" in md
    assert "800 N" in md and "period 5 s" in md and "15 %" in md and "downward" in md
    assert "## Controller design" not in md  # no derive section given


def test_report_disturbance_read_from_config(results):
    results["config"]["disturbance"].update(d_amp=500.0, d_period=4.0, d_width=0.25)
    md = report.render_report_md(results)
    assert "500 N" in md and "period 4 s" in md and "25 %" in md and "(1 s per pulse)" in md


def test_report_derive_section(results, derive):
    results["derive"] = derive
    md = report.render_report_md(results)
    assert "## Controller design" in md
    paper = _row(md, "paper")
    assert "[1206.25, 60]" in paper and "-30 + 17.5j" in paper and paper.endswith("| no |")
    derived = _row(md, "derived")
    assert "[1600, 60]" in derived and "-30 + 26.4575j" in derived
    assert derived.endswith("| yes |")
    assert "overshoot ≤ 3 %" in md and "peak time ≤ 0.15 s" in md
    assert "| c0 (1/s²) | 2000 |" in md and "| ε (m/s²) | 1e-4 |" in md
    assert "ζ ≥ 0.7448" in md and "| meets specs | yes |" in md


def test_report_derive_from_pipeline_shape(results, derive):
    # the derivation stage writes poles as [re, im] pairs and may add analytic values
    derive["designs"][1]["poles"] = [[-30.0, 26.4575], [-30.0, -26.4575]]
    derive["designs"][1]["peak_time_analytic"] = 0.11874
    derive["designs"][0]["peak_time_analytic"] = None
    derive["ismc"]["closed_loop_poles"] = [[-500.0, 0.0], [-40.0, 20.0], [-40.0, -20.0]]
    results["derive"] = derive
    md = report.render_report_md(results)
    assert "-30 - 26.4575j" in _row(md, "derived") and "| 0.1187 |" in _row(md, "derived")
    assert "[-500, -40 + 20j, -40 - 20j]" in md


def test_report_survives_sparse_results():
    md = report.render_report_md({"runs": {}})
    assert md.startswith("# ") and "not recorded" in md


def test_report_figure_links_and_atomic_write(tmp_path, results):
    out = tmp_path / "out"
    out.mkdir()
    fig_paths = [out / name for name in FIGURES]
    for p in fig_paths:
        p.write_bytes(b"\x89PNG\r\n\x1a\n")
    path = report.write_report_md(out / "report.md", results, fig_paths)
    md = path.read_text(encoding="utf-8")
    for name in FIGURES:
        assert f"]({name})" in md  # relative to the report, not absolute
    assert re.search(r"!\[[^\]]*Fig\. 12[^\]]*\]\(fig12_tracking_sfc_clean\.png\)", md)
    assert "no counterpart in the paper" in md
    assert sorted(p.name for p in out.iterdir()) == sorted(FIGURES + ["report.md"])


def test_report_links_bare_names_next_to_report(tmp_path, results, monkeypatch):
    out = tmp_path / "out"
    out.mkdir()
    (out / "fig10_road.png").write_bytes(b"x")
    monkeypatch.chdir(tmp_path)
    md = report.write_report_md("out/report.md", results,
                                ["fig10_road.png", "out/fig10_road.png"]).read_text("utf-8")
    assert md.count("](fig10_road.png)") == 2


def test_report_names_the_figures_not_drawn(results):
    md = report.render_report_md(results, ["fig10_road.png"],
                                 omitted_figures=["figX_acc_psd_clean.png",
                                                  "figX_comfort_tradeoff.png"])
    figures = md[md.index("## Figures"):].split("\n## ")[0]
    assert "](fig10_road.png)" in figures and "](figX_" not in figures
    assert ("Not drawn in this run (2): `figX_acc_psd_clean`, `figX_comfort_tradeoff`. "
            "`emseat reproduce --figures all` draws every figure") in figures
    # nothing drawn: the section still says how to draw them
    md = report.render_report_md(results, [], omitted_figures=["fig10_road.png"])
    assert "## Figures\n\nNot drawn in this run (1): `fig10_road`" in md
    assert "## Figures" not in report.render_report_md(results)


def test_figure_caption():
    assert figure_caption("fig17_acceleration_disturbed.png").endswith(
        "with disturbance (cf. paper Fig. 17)")
    assert "derived gains" in figure_caption("figX_tracking_sfc_derived_clean.png")
    assert figure_caption("something_else.png") == "something_else"


def test_report_comfort_section(results):
    md = report.render_report_md(results)
    assert "## Comfort (ISO 2631-1, Annex C)" in md
    a_w = results["runs"]["ismc"]["clean"]["acc_wk_rms"]
    from emseat_sym.evaluation.iso2631 import comfort_reactions
    assert " / ".join(comfort_reactions(a_w)) in md


def test_report_follows_the_registry(monkeypatch, results):
    from types import MappingProxyType
    extra = registry.Run("lqr", "linear quadratic", "tab:green", law="sfc",
                         gains="derived", design="derived")
    monkeypatch.setattr(registry, "RUNS", MappingProxyType({**registry.RUNS, "lqr": extra}))
    results["runs"]["lqr"] = copy.deepcopy(results["runs"]["sfc"])
    md = report.render_report_md(results, ["figX_tracking_lqr_clean.png"])
    assert "| lqr | clean |" in md and "`lqr` = linear quadratic" in md
    assert "| linear quadratic | no disturbance |" in md  # comfort table
    assert figure_caption("figX_tracking_lqr_disturbed.png") == (
        "Seat displacement and target, linear quadratic, with disturbance "
        "(no counterpart in the paper)")
    # runs are ordered as registered, so the new run's rows follow the known ones
    lines = [ln for ln in md.splitlines() if ln.startswith("| lqr |")]
    assert md.index(lines[0]) > md.index("| ismc | disturbed |")
    assert len(report.comparison_rows(results)) == 11  # the paper's values are unchanged


def test_report_html_images_are_kept_apart_from_the_inline_patterns():
    from emseat_sym.reporting.html import markdown_to_html
    data = "data:image/png;base64,ab*cd*ef`g`h**i**"            # would match every pattern
    out = markdown_to_html("See ![fig *1*](f.png) and *this*.", resolve=lambda src: data)
    assert out == (f'<p>See <img alt="fig *1*" src="{data}"> and <em>this</em>.</p>')
    # a NUL of the text itself is no placeholder
    assert markdown_to_html("![a](x.png) b \x000\x00") == (
        '<p><img alt="a" src="x.png"> b \ufffd0\ufffd</p>')


def test_report_shows_the_further_designs_verdicts(results, derivation):
    from emseat_sym.derivation import derivation_dict
    results["derive"] = derivation_dict(derivation)
    md = report.render_report_md(results).split("### Further designs")[1].split("\n## ")[0]
    row = _row(md, registry.RUNS["sfc_integral"].label)
    assert "| 2.708 | 2.708 |" in row and "| 0.1269 | 0.1269 |" in row
    assert row.endswith("| yes |")
    row = _row(md, registry.RUNS["ismc_boundary"].label)
    assert "[-1000, -40 - 20j, -40 + 20j]" in row and "| 0.1571 |" in row
    assert row.endswith("| no |")
    assert _row(md, registry.RUNS["sfc_lowpass"].label).endswith("| yes |")
