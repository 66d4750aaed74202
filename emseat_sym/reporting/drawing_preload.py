"""Imported first by the process figure workers are forked from
(:func:`emseat_sym.reporting.render.prepare_drawing`).

It loads every figure builder of a study and matplotlib's drawing, and draws one small
figure (:func:`~emseat_sym.reporting.render.warm_drawing`: the font cache, the mathtext
parser, the PNG encoder), so that each worker forked afterwards starts with all of it.
A failure of that first figure is left for the real figures to report, in the worker
that draws them: this module must not stop the process that forks the workers.
"""

from __future__ import annotations

from emseat_sym.reporting import coil_plots, comfort_figures, decimate, plots, psd
from emseat_sym.reporting.render import warm_drawing

__all__ = ["BUILDERS"]

BUILDERS = (coil_plots, comfort_figures, decimate, plots, psd)
"""The modules of the figure builders a study's workers unpickle by name."""

try:
    warm_drawing()
except Exception:   # noqa: BLE001 - reported by the figure that meets it, not here
    pass
