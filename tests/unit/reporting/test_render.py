"""Figures drawn once, in parallel and from the figure cache: the same bytes on every path."""

from __future__ import annotations

import io
import multiprocessing

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image

from emseat_sym.reporting import decimate, export, plots, render
from emseat_sym.reporting.psd import fig_acc_psd
from emseat_sym.reporting.style import figure_style

FORMATS = ("png", "pdf", "svg")


def _jobs(n=3000):
    t = np.arange(n) * 1e-3
    zc = 0.02 * np.sin(2 * np.pi * 1.5 * t)
    acc = {"a": 3.0 * np.sin(2 * np.pi * 5 * t), "b": np.cos(2 * np.pi * 7 * t)}
    return {
        "fig10_road.png": render.FigureJob(plots.fig_road, (t, 0.01 * np.sin(3 * t))),
        "figX_tracking.png": render.FigureJob(plots.fig_tracking,
                                              (t, 0.5 * zc + 1e-3 * np.sin(40 * t), 0.5 * zc,
                                               "seat and target")),
        "figX_acc.png": render.FigureJob(plots.fig_acceleration, (t, acc, "acceleration"),
                                         {"pulses": [(0.5, 0.6)]}),
        "figX_psd.png": render.FigureJob(fig_acc_psd, (t, acc)),
    }


def _files(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.delenv(render.FIGURE_CACHE_ENV_VAR, raising=False)
    return render.figure_cache(tmp_path / "cache")


# --------------------------------------------------------------------------- envelope
def test_envelope_keeps_every_peak_and_both_ends():
    x = np.linspace(0.0, 10.0, 100_001)
    y = 0.1 * np.sin(50 * x)
    y[[123, 50_000, 99_990]] = [5.0, -7.0, 3.0]       # one-sample spikes
    keep = decimate.envelope_indices(x, y, 0.0, 10.0, 500)
    assert np.all(np.diff(keep) > 0) and keep.size <= 4 * 500 + 2
    assert {0, 123, 50_000, 99_990, x.size - 1} <= set(keep.tolist())
    # per column the reduced trace spans the same values as the full one
    col = np.minimum((x * 50).astype(int), 499)
    for c in (0, 250, 499):
        full, kept = y[col == c], y[keep][col[keep] == c]
        assert kept.min() == full.min() and kept.max() == full.max()


def test_envelope_of_a_window_keeps_one_sample_beyond_each_edge():
    x = np.arange(1000.0)
    keep = decimate.envelope_indices(x, np.sin(x), 200.0, 300.0, 10)
    assert keep[0] == 199 and keep[-1] == 301


def _spike_png(line_fn, dpi=100):
    fig = Figure(figsize=(4.0, 2.0))
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    ax.set_axis_off()
    t = np.linspace(0.0, 1.0, 40_000)
    y = np.zeros_like(t)
    y[20_011] = 1.0                                    # one sample of 40 000
    line = line_fn(ax, t, y)
    ax.set_xlim(0.0, 1.0)
    ax.set_ylim(-0.05, 1.05)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return line, y, np.asarray(Image.open(buf).convert("L"))


def test_trace_line_keeps_its_data_and_draws_the_peak():
    line, y, png = _spike_png(lambda ax, t, y: decimate.plot_trace(ax, t, y, color="k"))
    _, _, ref = _spike_png(lambda ax, t, y: ax.plot(t, y, color="k")[0])
    assert isinstance(line, decimate.TraceLine)
    np.testing.assert_array_equal(line.get_ydata(), y)  # data untouched by the draw
    assert png[:12].min() < 128                         # the spike reaches the top
    diff = np.abs(png.astype(int) - ref.astype(int))
    assert (diff > 96).mean() < 0.002                   # and looks as drawn in full


def test_trace_line_leaves_short_traces_alone():
    fig = Figure()
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    line = decimate.plot_trace(ax, np.arange(100.0), np.arange(100.0))
    assert line._envelope(fig.canvas.get_renderer()) is None


# --------------------------------------------------------------------------- one layout
def test_figures_laid_out_once_write_what_savefig_writes(tmp_path):
    job = _jobs()["figX_tracking.png"]
    with figure_style():
        buf = io.BytesIO()
        job.build().savefig(buf, format="png", dpi=60)
    export.save_figures({"a.png": job.build()}, tmp_path, dpi=60)
    assert (tmp_path / "a.png").read_bytes() == buf.getvalue()
    fig = job.build()
    engine = fig.get_layout_engine()
    render.render_figure(fig, FORMATS, 60)
    assert fig.get_layout_engine() is engine          # restored afterwards


# --------------------------------------------------------------------------- cache
def test_job_digest_follows_the_data():
    t = np.arange(100) * 1e-3
    a = render.job_digest(render.FigureJob(plots.fig_road, (t, np.sin(t))))
    assert a == render.job_digest(render.FigureJob(plots.fig_road, (t.copy(), np.sin(t))))
    y = np.sin(t)
    y[50] += 1e-12
    assert a != render.job_digest(render.FigureJob(plots.fig_road, (t, y)))
    titled = render.FigureJob(plots.fig_road, (t, np.sin(t)), {"title": "x"})
    assert a != render.job_digest(titled)
    with pytest.raises(TypeError, match="cannot hash"):
        render.job_digest(render.FigureJob(plots.fig_road, (t, object())))


def test_cached_parallel_and_serial_outputs_are_byte_identical(tmp_path, cache, monkeypatch):
    jobs = _jobs()
    export.save_figures(jobs, tmp_path / "serial", dpi=40, formats=FORMATS, workers=1)
    export.save_figures(jobs, tmp_path / "cold", dpi=40, formats=FORMATS, cache=cache,
                       workers=2)
    monkeypatch.setattr(render, "_render_job", lambda *a: pytest.fail("drew a cached figure"))
    export.save_figures(jobs, tmp_path / "warm", dpi=40, formats=FORMATS, cache=cache)
    serial = _files(tmp_path / "serial")
    assert len(serial) == len(jobs) * len(FORMATS)
    assert _files(tmp_path / "cold") == serial == _files(tmp_path / "warm")


def test_a_changed_setting_is_a_new_entry(tmp_path, cache):
    jobs = {"fig10_road.png": _jobs()["fig10_road.png"]}
    export.save_figures(jobs, tmp_path / "a", dpi=40, cache=cache)
    export.save_figures(jobs, tmp_path / "b", dpi=50, cache=cache)
    export.save_figures(jobs, tmp_path / "c", dpi=40, formats="svg", cache=cache)
    assert len(list(cache.folder.iterdir())) == 3
    assert _files(tmp_path / "a") != _files(tmp_path / "b")


def test_a_corrupt_entry_is_drawn_again(tmp_path, cache):
    jobs = {"fig10_road.png": _jobs()["fig10_road.png"]}
    export.save_figures(jobs, tmp_path / "a", dpi=40, cache=cache)
    (entry,) = cache.folder.iterdir()
    blob = bytearray(entry.read_bytes())
    blob[-10] ^= 0xFF
    entry.write_bytes(bytes(blob))
    export.save_figures(jobs, tmp_path / "b", dpi=40, cache=cache)
    assert _files(tmp_path / "a") == _files(tmp_path / "b")
    assert entry.read_bytes() != bytes(blob)            # replaced by a sound entry


@pytest.mark.parametrize("value, on", [("0", False), ("off", False), ("1", True), ("", True)])
def test_the_environment_turns_the_cache_off(tmp_path, monkeypatch, value, on):
    monkeypatch.setenv(render.FIGURE_CACHE_ENV_VAR, value)
    assert (render.figure_cache(tmp_path) is not None) == on


def test_a_failing_worker_fails_the_set_and_writes_nothing(tmp_path):
    jobs = dict(_jobs())
    jobs["zz.png"] = render.FigureJob(plots.fig_road, (np.arange(5.0), np.zeros(4)))
    with pytest.raises(Exception, match="samples"):
        export.save_figures(jobs, tmp_path / "out", dpi=40, workers=2)
    assert not (tmp_path / "out").exists()


def test_matplotlib_settings_are_part_of_the_key_and_reach_fresh_workers(
        tmp_path, cache, monkeypatch):
    import matplotlib
    from emseat_sym.reporting.comfort_figures import fig_tradeoff
    jobs = {"a.png": render.FigureJob(fig_tradeoff, ([("x", "tab:blue", 0.01, 1.0, 90.0)],
                                                     "clean")),
            "b.png": _jobs()["fig10_road.png"]}
    def entries():
        return {p for p in (tmp_path / "cache").rglob("*") if p.is_file()}
    export.save_figures(jobs, tmp_path / "default", dpi=40, cache=cache, workers=1)
    first = entries()
    monkeypatch.setitem(matplotlib.rcParams, "font.size", 14.0)
    export.save_figures(jobs, tmp_path / "serial", dpi=40, workers=1)
    monkeypatch.setattr(render, "worker_context", lambda: multiprocessing.get_context("spawn"))
    export.save_figures(jobs, tmp_path / "spawned", dpi=40, cache=cache, workers=2)
    assert _files(tmp_path / "spawned") == _files(tmp_path / "serial")
    # every figure is drawn under the package style, so its bytes do not change; but the
    # settings are part of the key: the changed ones are stored beside the first
    assert first < entries() and len(entries() - first) >= len(jobs)


def test_workers_forked_from_the_warm_server_draw_the_same_bytes(tmp_path):
    assert render.prepare_drawing(workers=1) is None     # one core: drawn in this process
    assert render.prepare_drawing(workers=2, figures=1) is None          # and one figure
    context = render.prepare_drawing(workers=2)
    assert context.get_start_method() == "forkserver"
    jobs = _jobs()
    serial = render.render_jobs(jobs, ("png", "svg"), 40, workers=1)
    with render.start_rendering(jobs, ("png", "svg"), 40, workers=2,
                                context=context) as drawing:
        assert drawing.pool is not None and drawing.fresh is not None   # its own settings
        served = drawing.result()
    assert served == serial
    # a worker of that server starts with its first figure drawn (a spawned one would not)
    from concurrent.futures import ProcessPoolExecutor
    with ProcessPoolExecutor(1, mp_context=context) as pool:
        assert pool.submit(_warmed).result() == 1
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        assert pool.submit(_warmed).result() == 0


def _warmed() -> int:
    return render.warm_drawing.cache_info().currsize


def test_a_drawing_remembered_under_its_plan_is_known_as_drawn(tmp_path, cache):
    jobs = _jobs()
    plan = ("study", {"seed": 3}, ["fig10_road.png"])
    assert not render.drawn_before(plan, cache)
    with render.start_rendering(jobs, ("png",), 40, cache=cache, workers=1) as drawing:
        drawing.result()
        assert render.remember_drawing(plan, drawing)
    assert render.drawn_before(plan, cache)
    assert not render.drawn_before(("study", {"seed": 4}, ["fig10_road.png"]), cache)
    assert not render.drawn_before(plan, None)             # no figure cache: nothing known
    next(cache.folder.iterdir()).unlink()                  # one file gone: drawn again
    assert not render.drawn_before(plan, cache)
    with render.start_rendering(jobs, ("png",), 40, cache=None, workers=1) as drawing:
        drawing.result()
        assert not render.remember_drawing(plan, drawing)  # nothing to remember it by


def test_a_job_the_key_cannot_hold_is_drawn_uncached(tmp_path, cache):
    t = np.arange(100) * 1e-3
    jobs = {"a.png": render.FigureJob(plots.fig_road, (t, np.sin(t)), {"title": "x"})}
    bad = {"b.png": render.FigureJob(plots.fig_road, (t, np.sin(t)), {"title": _Opaque()})}
    export.save_figures({**jobs, **bad}, tmp_path, dpi=30, cache=cache)
    assert sorted(p.name for p in tmp_path.glob("*.png")) == ["a.png", "b.png"]
    assert len(list(cache.folder.iterdir())) == 1


class _Opaque:
    """A title matplotlib can print (str()) that the key does not know."""

    def __str__(self):
        return "opaque"
