"""Tests of Stage 7 figures: the study set's names and shapes, PNG output, input checks."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure

from emseat_sym import runs as registry
from emseat_sym.reporting import export, plots
from emseat_sym.errors import ParameterError

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
RUNS = tuple(r.name for r in registry.ideal_runs())   # the runs a study on the ideal plant draws
CASES = tuple(registry.CASES)

PAPER_SET = (
    "fig10_road.png",
    "fig12_tracking_sfc_clean.png",
    "fig13_tracking_ismc_clean.png",
    "fig14_acceleration_clean.png",
    "fig15_tracking_sfc_disturbed.png",
    "fig16_tracking_ismc_disturbed.png",
    "fig17_acceleration_disturbed.png",
    "fig18_currents_clean.png",
)
TRACKING_EXTRAS = tuple(  # controlled runs the paper does not show, in registry order
    f"figX_tracking_{r.name}_{c}.png" for r in registry.ideal_runs()
    if r.controlled and not r.paper_figures for c in registry.CASES)
EXTRAS = TRACKING_EXTRAS + (
    "figX_acc_psd_clean.png",
    "figX_acc_psd_disturbed.png",
)
assert TRACKING_EXTRAS[:2] == ("figX_tracking_sfc_derived_clean.png",
                               "figX_tracking_sfc_derived_disturbed.png")


def _make_traces(runs=RUNS, n=2000, dt=1e-3):
    """2 s of sines standing in for a study: distinct amplitude per run, pulses if disturbed."""
    t = np.arange(n) * dt
    tr = {"t": t, "zr": 0.01 * np.sin(2 * np.pi * 1.3 * t)}
    zc = 0.02 * np.sin(2 * np.pi * 1.5 * t)
    for k, run in enumerate(runs):
        for case in CASES:
            d = np.where((t % 1.0) < 0.15, 800.0, 0.0) if case == "disturbed" else 0 * t
            p = f"{run}/{case}/"
            tr[p + "zc"] = zc
            tr[p + "zs"] = 0.5 * zc + 1e-3 * (k + 1) * np.sin(2 * np.pi * 6 * t) - 1e-6 * d
            tr[p + "zt"] = 0.5 * tr["zr"]
            tr[p + "acc"] = (3.0 - k * 0.5) * np.sin(2 * np.pi * 5 * t)
            tr[p + "i_upper"] = 1.0 + 0.5 * np.sin(2 * np.pi * 2 * t) ** 2
            tr[p + "i_lower"] = 0.3 * np.cos(2 * np.pi * 2 * t) ** 2
            tr[p + "d"] = d
    return tr


@pytest.fixture(scope="module")
def traces():
    return _make_traces()


@pytest.fixture(scope="module")
def figs(traces):
    return plots.study_figures(traces)


def _lines(ax):
    return len(ax.get_lines())


def test_study_figures_names_in_order(figs):
    assert tuple(figs) == PAPER_SET + EXTRAS
    assert all(isinstance(f, Figure) for f in figs.values())


@pytest.mark.parametrize("name, n_axes, lines_per_axes", [
    ("fig10_road.png", 1, [1]),
    ("fig12_tracking_sfc_clean.png", 2, [2, 1]),
    ("fig13_tracking_ismc_clean.png", 2, [2, 1]),
    ("fig14_acceleration_clean.png", 1, [3]),
    ("fig15_tracking_sfc_disturbed.png", 2, [2, 1]),
    ("fig16_tracking_ismc_disturbed.png", 2, [2, 1]),
    ("fig17_acceleration_disturbed.png", 1, [3]),
    ("fig18_currents_clean.png", 4, [1, 1, 1, 1]),
    ("figX_tracking_sfc_derived_clean.png", 2, [2, 1]),
    ("figX_acc_psd_clean.png", 1, [3]),
])
def test_study_figure_shapes(figs, name, n_axes, lines_per_axes):
    fig = figs[name]
    assert len(fig.axes) == n_axes
    assert [_lines(ax) for ax in fig.axes] == lines_per_axes
    assert fig.axes[0].get_title() or fig.get_suptitle()


def test_tracking_uses_ratio_times_body_and_paper_gains_run(traces):
    figs = plots.study_figures(traces, ratio=0.25, psd=False)
    ax_main, ax_err = figs["fig12_tracking_sfc_clean.png"].axes
    zs_line, yd_line = ax_main.get_lines()
    np.testing.assert_allclose(zs_line.get_ydata(), traces["sfc/clean/zs"])
    np.testing.assert_allclose(yd_line.get_ydata(), 0.25 * traces["sfc/clean/zc"])
    np.testing.assert_allclose(ax_err.get_lines()[0].get_ydata(),
                               traces["sfc/clean/zs"] - 0.25 * traces["sfc/clean/zc"])
    assert "Eq. 34" in ax_main.get_title()


def test_acceleration_figure_draws_passive_first(figs, traces):
    lines = figs["fig14_acceleration_clean.png"].axes[0].get_lines()
    assert [ln.get_label() for ln in lines][0] == "passive"
    np.testing.assert_allclose(lines[0].get_ydata(), traces["passive/clean/acc"])


def test_currents_panels_follow_paper_layout(figs):
    titles = [ax.get_title() for ax in figs["fig18_currents_clean.png"].axes]
    assert titles[0].startswith("(a)") and "upper" in titles[0] and "feedback" in titles[0]
    assert titles[3].startswith("(d)") and "lower" in titles[3] and "sliding" in titles[3]


def test_currents_limit_line_when_given():
    t = np.arange(100) * 1e-3
    fig = plots.fig_currents(t, {"a": (t, t)}, i_max=5.0)
    assert len(fig.axes) == 2
    assert [_lines(ax) for ax in fig.axes] == [2, 2]


def test_psd_shades_comfort_band(figs):
    ax = figs["figX_acc_psd_clean.png"].axes[0]
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    spans = [p for p in ax.patches if p.get_label().startswith("4")]
    assert spans, "4–8 Hz band is not shaded"
    # the sines sit at 5 Hz: each PSD peaks there
    for line in ax.get_lines():
        f, p = line.get_xdata(), line.get_ydata()
        assert 4.0 < f[np.argmax(p)] < 6.0


def test_optional_figures_dropped_when_absent():
    figs = plots.study_figures(_make_traces(runs=("passive", "sfc", "ismc")), psd=False)
    assert tuple(figs) == PAPER_SET


def test_npz_traces_work(tmp_path, traces):
    np.savez(tmp_path / "traces.npz", **traces)
    with np.load(tmp_path / "traces.npz") as data:
        figs = plots.study_figures(data, psd=False)
    assert set(PAPER_SET) <= set(figs)


def test_missing_traces_are_all_named(traces):
    broken = {k: v for k, v in traces.items()
              if k not in ("ismc/disturbed/acc", "sfc/clean/i_lower")}
    with pytest.raises(ParameterError, match="2 key") as exc:
        plots.study_figures(broken)
    assert "ismc/disturbed/acc" in str(exc.value) and "sfc/clean/i_lower" in str(exc.value)


def test_length_mismatch_is_refused():
    t = np.arange(10) * 1e-3
    with pytest.raises(ParameterError, match="zs has 9 samples"):
        plots.fig_tracking(t, np.zeros(9), np.zeros(10), "x")
    with pytest.raises(ParameterError, match="1-D"):
        plots.fig_road(t, np.zeros((10, 2)))
    with pytest.raises(ParameterError, match="empty"):
        plots.fig_acceleration(t, {}, "x")
    with pytest.raises(ParameterError, match="pair"):
        plots.fig_currents(t, {"a": (t,)})


def test_save_figures_writes_pngs_atomically(tmp_path, traces):
    figs = {k: v for k, v in plots.study_figures(traces, psd=False).items()
            if k in ("fig10_road.png", "fig18_currents_clean.png")}
    out = tmp_path / "figs"
    paths = export.save_figures(figs, out, dpi=40)
    assert [p.name for p in paths] == list(figs)
    for p in paths:
        data = p.read_bytes()
        assert data[:8] == PNG_MAGIC and len(data) > 1000
    assert sorted(f.name for f in out.iterdir()) == sorted(figs)  # no temp files left


def test_save_figures_overwrites_in_place(tmp_path):
    t = np.arange(50) * 1e-3
    (tmp_path / "fig10_road.png").write_bytes(b"old")
    export.save_figures({"fig10_road.png": plots.fig_road(t, t)}, tmp_path, dpi=30)
    assert (tmp_path / "fig10_road.png").read_bytes()[:8] == PNG_MAGIC
    assert [f.name for f in tmp_path.iterdir()] == ["fig10_road.png"]


@pytest.mark.parametrize("bad", ["../escape.png", "sub/x.png", "x.jpg", ".hidden.png"])
def test_save_figures_refuses_bad_names_before_writing(tmp_path, bad):
    t = np.arange(50) * 1e-3
    fig = plots.fig_road(t, t)
    with pytest.raises(ParameterError, match="not allowed"):
        export.save_figures({"ok.png": fig, bad: fig}, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_save_figures_cleans_up_after_a_failed_render(tmp_path):
    class Broken:
        def savefig(self, fh, **kw):
            fh.write(b"partial")
            raise RuntimeError("render failed")

    (tmp_path / "a.png").write_bytes(b"old")
    with pytest.raises(RuntimeError, match="render failed"):
        export.save_figures({"a.png": Broken()}, tmp_path)
    assert [f.name for f in tmp_path.iterdir()] == ["a.png"]
    assert (tmp_path / "a.png").read_bytes() == b"old"
    with pytest.raises(ParameterError, match="not a matplotlib Figure"):
        export.save_figures({"b.png": 42}, tmp_path)


# --------------------------------------------------------------------------- registry
def _extended_registry(monkeypatch, *extra):
    from types import MappingProxyType
    monkeypatch.setattr(registry, "RUNS", MappingProxyType(
        {**registry.RUNS, **{r.name: r for r in extra}}))


def test_a_new_run_is_drawn_without_edits_here(monkeypatch):
    # one registry entry, not in the paper: its tracking comes after the paper's figures
    _extended_registry(monkeypatch, registry.Run(
        "lqr", "linear quadratic", "tab:green", law="sfc", gains="derived",
        design="derived"))
    figs = plots.study_figures(_make_traces(RUNS + ("lqr",)))
    n = len(TRACKING_EXTRAS)
    assert tuple(figs) == PAPER_SET + EXTRAS[:n] + (
        "figX_tracking_lqr_clean.png", "figX_tracking_lqr_disturbed.png") + EXTRAS[n:]
    assert "linear quadratic" in figs["figX_tracking_lqr_clean.png"].axes[0].get_title()


def test_a_new_paper_run_takes_its_figure_number(monkeypatch):
    _extended_registry(monkeypatch, registry.Run(
        "lqr", "linear quadratic", "tab:green", law="sfc", gains="derived",
        design="derived", paper_figures={"tracking": {"clean": 19}}))
    figs = plots.study_figures(_make_traces(RUNS + ("lqr",)))
    names = list(figs)
    assert names.index("fig19_tracking_lqr_clean.png") == len(PAPER_SET)
    assert "figX_tracking_lqr_disturbed.png" in names
    # a paper run is drawn with the others, in its registry colour and label
    acc = figs["fig14_acceleration_clean.png"].axes[0]
    assert [ln.get_label() for ln in acc.get_lines()][-1] == "linear quadratic"
    assert acc.get_lines()[-1].get_color() == "tab:green"
    assert len(figs["fig18_currents_clean.png"].axes) == 6
    with pytest.raises(ParameterError, match="lqr/clean/acc"):
        plots.study_figures(_make_traces(RUNS))


# --------------------------------------------------------------------------- figure sets
def test_names_without_traces_are_the_jobs_names(traces, monkeypatch):
    from emseat_sym.reporting import figure_sets
    assert plots.study_figure_names(RUNS) == tuple(plots.study_figure_jobs(traces))
    assert plots.study_figure_names(RUNS, psd=False) == PAPER_SET + TRACKING_EXTRAS
    names = figure_sets.study_figure_names("ideal")
    assert names[:len(PAPER_SET + EXTRAS)] == PAPER_SET + EXTRAS
    assert names[len(PAPER_SET + EXTRAS):] == (
        "figX_bode_acc_s-acc_c.png", "figX_bode_z_s-z_r.png", "figX_bode_acc_s-dz_r.png",
        "figX_comfort_tradeoff.png")
    assert figure_sets.select_figures("paper") == PAPER_SET
    assert figure_sets.select_figures(None) == PAPER_SET
    assert figure_sets.select_figures("all") == names
    assert figure_sets.select_figures(["figX_acc_psd_clean", "paper"]) == \
        PAPER_SET + ("figX_acc_psd_clean.png",)
    # the coil plant: no Bode figures, its coil figures (numbered as Fig. 18) are the paper's
    coil = figure_sets.study_figure_names("coil")
    assert not [n for n in coil if "bode" in n]
    assert figure_sets.select_figures("paper", "coil") == PAPER_SET + tuple(
        f"fig18_{k}_coil_{c}.png" for c in CASES for k in ("currents", "voltages"))
    # a new paper run takes its place in the paper's set
    _extended_registry(monkeypatch, registry.Run(
        "lqr", "linear quadratic", "tab:green", law="sfc", gains="derived",
        design="derived", paper_figures={"tracking": {"clean": 19}}))
    assert "fig19_tracking_lqr_clean.png" in figure_sets.select_figures("paper")
    with pytest.raises(ParameterError, match="choose paper, all or names"):
        figure_sets.select_figures("fig19_tracking_lqr")


def test_the_coil_figures_names_without_traces_are_the_jobs_names():
    from emseat_sym.params import Params
    from emseat_sym.reporting.coil_plots import actuator_figure_jobs
    from emseat_sym.reporting.names import actuator_figure_names
    from emseat_sym.system.actuators import get_actuator
    tr = _make_traces()
    for run in RUNS:
        for case in CASES:
            tr[f"{run}/{case}/u_upper"] = tr[f"{run}/{case}/u_lower"] = 0 * tr["t"]
    assert tuple(actuator_figure_jobs(tr, Params())) == actuator_figure_names(
        get_actuator("coil"))
    assert actuator_figure_names(get_actuator("ideal")) == ()
