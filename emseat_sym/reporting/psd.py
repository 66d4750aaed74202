"""The acceleration PSD figures (no counterpart in the paper): Welch spectra, log–log.

Examples
--------
>>> import numpy as np
>>> t = np.arange(0, 10, 1e-3)
>>> fig = fig_acc_psd(t, {"seat": np.sin(2 * np.pi * 5 * t)})
>>> fig.axes[0].get_xscale()
'log'
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Mapping

import numpy as np

from emseat_sym.errors import ParameterError
from emseat_sym.reporting.style import (SINGLE_COLUMN_IN, as_trace, figure_style,
                                        new_figure, panel_title, style_axes)

if TYPE_CHECKING:  # drawing loads matplotlib's figure machinery; making jobs does not
    from matplotlib.figure import Figure

__all__ = ["COMFORT_BAND_HZ", "PSD_F_MAX_HZ", "fig_acc_psd"]

COMFORT_BAND_HZ = (4.0, 8.0)
"""Band of vertical vibration to which a seated person is most sensitive (ISO 2631-1), Hz."""

PSD_F_MAX_HZ = 50.0
"""Upper end of the PSD figures, Hz: above it a 3-DOF seat model shows numerical floor."""

_trace = as_trace


def fig_acc_psd(t, accs: Mapping[str, Any], title: str = "seat acceleration PSD (Welch)",
                band: tuple[float, float] | None = COMFORT_BAND_HZ,
                nperseg: int | None = None,
                colors: Mapping[str, str] | None = None) -> Figure:
    """Power spectral densities of seat acceleration (no counterpart in the paper).

    Both axes are limited to what is shown: frequencies up to :data:`PSD_F_MAX_HZ`, and
    the PSD range of the lines within that band (no empty decades).

    Parameters
    ----------
    t : array_like
        Time, s; uniformly spaced.
    accs : mapping of str to array_like
        Legend label → seat acceleration, m/s².
    title : str, optional
        Short panel label.
    band : (float, float) or None, optional
        Frequency band to shade, Hz; default the 4–8 Hz band of highest human
        sensitivity. None shades nothing.
    nperseg : int, optional
        Welch segment length; default 4096 samples (about 0.24 Hz resolution at 1 ms), or
        the whole trace if shorter.
    colors : mapping of str to str, optional
        Legend label → matplotlib colour.

    Returns
    -------
    Figure
        One log–log axes with one line per entry of ``accs``.

    Raises
    ------
    ParameterError
        If ``accs`` is empty, an array does not match ``t`` or ``t`` is not increasing.
    """
    from scipy.signal import welch  # scipy is needed only for this figure

    t = _trace("t", t)
    if not accs:
        raise ParameterError("accs is empty; give at least one label → acceleration")
    dt = (t[-1] - t[0]) / (t.size - 1)
    if not dt > 0:
        raise ParameterError(f"t must increase; its mean step is {dt!r} s")
    seg = min(t.size, nperseg or 4096)
    spectra = {}
    for label, a in accs.items():
        f, pxx = welch(_trace(f"accs[{label!r}]", a, t.size), fs=1.0 / dt, nperseg=seg)
        spectra[label] = (f[1:], pxx[1:])  # skip f = 0, which a log axis cannot show
    f_hi = max(f[-1] for f, _ in spectra.values())
    f_lo, f_top = max(0.2, 1.0 / (seg * dt)), min(f_hi, PSD_F_MAX_HZ)
    shown = np.concatenate([p[(f >= f_lo) & (f <= f_top) & (p > 0)]
                            for f, p in spectra.values()])
    with figure_style():
        fig = new_figure(SINGLE_COLUMN_IN, 3.1)
        ax = fig.add_subplot()
        for label, (f, pxx) in spectra.items():
            kw = {"color": colors[label]} if colors and label in colors else {}
            ax.loglog(f, pxx, lw=0.9, label=label, **kw)
        if band is not None:
            ax.axvspan(band[0], band[1], color="gold", alpha=0.25, lw=0,
                       label=f"{band[0]:g}–{band[1]:g} Hz")
        ax.set_xlim(f_lo, f_top)
        if shown.size:
            ax.set_ylim(shown.min() / 2.0, shown.max() * 2.0)
        panel_title(ax, title)
        style_axes(ax, "frequency (Hz)", "PSD ((m/s²)²/Hz)", legend=False)
        # below the axes, so that no line is hidden behind it
        fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=2,
                   frameon=False, columnspacing=1.0)
        ax.grid(True, which="minor", alpha=0.15, linewidth=0.3)
    return fig
