"""Figures of a sweep: measures against each axis, heat maps and seed distributions.

Every figure is a :class:`matplotlib.figure.Figure` drawn on an Agg canvas (no pyplot
state). Bands are 95 % confidence intervals of the mean over the road seeds
(Student's t); with one seed there is no band. Where a grid has more axes than a figure
shows, the other axes are held at the grid value nearest the nominal parameter.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Mapping

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from emseat_sym._atomic import atomic_write
from emseat_sym.params import field_info
from emseat_sym.runs import CASES, REFERENCE_RUN, RUNS

__all__ = ["mean_interval", "axis_figure", "heatmap_figure", "seed_figure",
           "sweep_figures", "save_sweep_figures"]

_PANELS = (("acc_wk_rms", "Wk-weighted RMS a_w (m/s²)"),
           ("acc_reduction_pct", "reduction of RMS acc. vs. passive (%)"))


def mean_interval(values: np.ndarray, axis: int = -1, level: float = 0.95):
    """Mean and the half-width of its ``level`` t-interval along ``axis`` (NaNs ignored).

    Examples
    --------
    >>> m, h = mean_interval(np.array([1.0, 2.0, 3.0]))
    >>> float(m), round(float(h), 4)
    (2.0, 2.4841)
    """
    from scipy import stats
    values = np.asarray(values, dtype=float)
    n = np.sum(np.isfinite(values), axis=axis)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.nanmean(values, axis=axis) if values.size else np.nan
        sd = np.nanstd(values, axis=axis, ddof=1) if np.max(n, initial=0) > 1 else 0 * n
        half = np.where(n > 1, stats.t.ppf(0.5 + level / 2, np.maximum(n - 1, 1))
                        * sd / np.sqrt(np.maximum(n, 1)), 0.0)
    return mean, half


def _nominal(ds) -> dict:
    nested = json.loads(ds.attrs.get("nominal_params", "{}"))
    return {k: v for group in nested.values() for k, v in group.items()}


def _axes(ds) -> list[str]:
    return list(json.loads(ds.attrs.get("axes", "[]")))


def _hold_others(ds, keep) -> object:
    """``ds`` with every axis not in ``keep`` held at the value nearest nominal."""
    nominal = _nominal(ds)
    sel = {}
    for name in _axes(ds):
        if name in keep:
            continue
        vals = ds[name].values
        target = nominal.get(name)
        if vals.dtype.kind in "fiu" and isinstance(target, (int, float)):
            sel[name] = vals[int(np.argmin(np.abs(vals - target)))]
        else:
            sel[name] = target if target in list(vals) else vals[0]
    return ds.sel(sel) if sel else ds, sel


def _label(name: str) -> str:
    unit = field_info(name).unit
    return f"{name} ({unit})" if unit not in ("", "1") else name


def _held_text(sel: Mapping) -> str:
    return ", ".join(f"{k} = {v}" for k, v in sel.items())


def axis_figure(ds, axis: str) -> Figure:
    """a_w and the reduction against one axis, per law and case, with 95 % bands."""
    sub, held = _hold_others(ds, {axis})
    cases = list(ds["case"].values)
    fig = Figure(figsize=(5.0 * len(cases), 6.5), layout="constrained")
    FigureCanvasAgg(fig)
    grid = fig.subplots(len(_PANELS), len(cases), squeeze=False, sharex=True)
    x = sub[axis].values
    numeric = x.dtype.kind in "fiu"
    xs = x if numeric else np.arange(len(x))
    for c, case in enumerate(cases):
        for r, (measure, ylabel) in enumerate(_PANELS):
            ax = grid[r, c]
            for law in ds["law"].values:
                if measure == "acc_reduction_pct" and law == REFERENCE_RUN:
                    continue
                data = sub[measure].sel(law=law, case=case).transpose(axis, "seed").values
                mean, half = mean_interval(data, axis=1)
                run = RUNS[str(law)]
                ax.plot(xs, mean, marker="o", ms=3, color=run.color, label=run.label)
                if np.any(half > 0):
                    ax.fill_between(xs, mean - half, mean + half, color=run.color,
                                    alpha=0.2, lw=0)
            ax.set_ylabel(ylabel)
            ax.grid(True, alpha=0.3)
            if r == 0:
                ax.set_title(CASES[str(case)].label)
            if r == len(_PANELS) - 1:
                ax.set_xlabel(_label(axis))
                if not numeric:
                    ax.set_xticks(xs, [str(v) for v in x])
    grid[0, 0].legend(fontsize="small")
    n_seeds = ds.sizes["seed"]
    title = f"against {axis}: mean over {n_seeds} seed(s), band 95 % CI of the mean"
    fig.suptitle(title + (f" ({_held_text(held)})" if held else ""), fontsize="medium")
    return fig


def heatmap_figure(ds, x_axis: str, y_axis: str, measure: str = "acc_reduction_pct",
                   case: str | None = None) -> Figure:
    """Seed-mean ``measure`` over two axes, one panel per law.

    A sweep of the reference run alone has no reduction to show: its map is then that
    of the Wk-weighted acceleration.
    """
    sub, held = _hold_others(ds, {x_axis, y_axis})
    case = str(ds["case"].values[0]) if case is None else case
    if measure == "acc_reduction_pct" and set(ds["law"].values) <= {REFERENCE_RUN}:
        measure = "acc_wk_rms"
    laws = [str(v) for v in ds["law"].values
            if not (measure == "acc_reduction_pct" and v == REFERENCE_RUN)]
    fig = Figure(figsize=(4.2 * max(1, len(laws)), 3.8), layout="constrained")
    FigureCanvasAgg(fig)
    axs = fig.subplots(1, max(1, len(laws)), squeeze=False)[0]
    data = {law: sub[measure].sel(law=law, case=case).mean("seed")
            .transpose(y_axis, x_axis).values for law in laws}
    finite = [v[np.isfinite(v)] for v in data.values() if np.isfinite(v).any()]
    lo = min(float(v.min()) for v in finite) if finite else 0.0
    hi = max(float(v.max()) for v in finite) if finite else 1.0
    for ax, law in zip(axs, laws):
        im = ax.imshow(data[law], origin="lower", aspect="auto", vmin=lo, vmax=hi,
                       cmap="viridis")
        ax.set_xticks(range(ds.sizes[x_axis]), [f"{v:g}" if isinstance(v, float) else
                                                str(v) for v in ds[x_axis].values],
                      rotation=90, fontsize="x-small")
        ax.set_yticks(range(ds.sizes[y_axis]), [f"{v:g}" if isinstance(v, float) else
                                                str(v) for v in ds[y_axis].values],
                      fontsize="x-small")
        ax.set_xlabel(_label(x_axis))
        ax.set_ylabel(_label(y_axis))
        ax.set_title(RUNS[law].label, fontsize="small")
    fig.colorbar(im, ax=list(axs), label=f"{measure} ({ds[measure].attrs.get('units', '')})")
    text = f"{measure}, {CASES[case].label}, mean over {ds.sizes['seed']} seed(s)"
    fig.suptitle(text + (f" ({_held_text(held)})" if held else ""), fontsize="medium")
    return fig


def seed_figure(ds, measure: str = "acc_wk_rms") -> Figure:
    """The distribution of ``measure`` over the seeds per law and case (at nominal)."""
    sub, held = _hold_others(ds, set())
    cases = list(ds["case"].values)
    fig = Figure(figsize=(5.0 * len(cases), 4.0), layout="constrained")
    FigureCanvasAgg(fig)
    axs = fig.subplots(1, len(cases), squeeze=False)[0]
    laws = [str(v) for v in ds["law"].values]
    for ax, case in zip(axs, cases):
        samples = [sub[measure].sel(law=law, case=case).values.ravel() for law in laws]
        samples = [s[np.isfinite(s)] for s in samples]
        ax.boxplot(samples, showmeans=True)
        ax.set_xticks(range(1, len(laws) + 1), [RUNS[law].label for law in laws],
                      rotation=20, fontsize="small")
        for k, (law, s) in enumerate(zip(laws, samples), start=1):
            jitter = np.linspace(-0.12, 0.12, len(s)) if len(s) > 1 else np.zeros(len(s))
            ax.plot(k + jitter, s, ".", color=RUNS[law].color, alpha=0.6)
        ax.set_title(CASES[str(case)].label)
        ax.set_ylabel(f"{measure} ({ds[measure].attrs.get('units', '')})")
        ax.grid(True, axis="y", alpha=0.3)
    text = f"{measure} over {ds.sizes['seed']} road seed(s)"
    fig.suptitle(text + (f" ({_held_text(held)})" if held else ""), fontsize="medium")
    return fig


def sweep_figures(ds) -> dict[str, Figure]:
    """Every figure of a sweep by file stem."""
    figs = {}
    axes = _axes(ds)
    for axis in axes:
        if ds.sizes[axis] > 1:
            figs[f"sweep_{axis}"] = axis_figure(ds, axis)
    multi = [a for a in axes if ds.sizes[a] > 1]
    for i, a in enumerate(multi):
        for b in multi[i + 1:]:
            figs[f"sweep_heatmap_{a}_{b}"] = heatmap_figure(ds, a, b)
    figs["sweep_seeds"] = seed_figure(ds)
    return figs


def save_sweep_figures(ds, out) -> list[Path]:
    """Draw :func:`sweep_figures` and write each as ``<out>/<stem>.png`` (atomically)."""
    out = Path(out)
    files = []
    for stem, fig in sweep_figures(ds).items():
        files.append(atomic_write(out / f"{stem}.png",
                                  lambda fh, fig=fig: fig.savefig(fh, format="png", dpi=110)))
    return files
