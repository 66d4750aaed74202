"""Measures of a run in one import: signal basics, ISO 2631-1 weighting, run measures.

The work is done by :mod:`~emseat_sym.evaluation.signals` (RMS, peak, crest factor),
:mod:`~emseat_sym.evaluation.wk_filter` (the ISO 2631-1 weightings Wk and Wd and their
digital filters), :mod:`~emseat_sym.evaluation.iso2631` (a_w, VDV, MTVV, comfort) and
:mod:`~emseat_sym.evaluation.metrics` (tracking error, energy, reduction and all the
measures of a run at once). The names are loaded on first use, so importing one module of
this package does not load the others.
"""

from __future__ import annotations

from emseat_sym._lazy import lazy_exports

_EXPORTS = {
    "rms": "emseat_sym.evaluation.signals",
    "peak": "emseat_sym.evaluation.signals",
    "crest_factor": "emseat_sym.evaluation.signals",
    "WK_PARAMETERS": "emseat_sym.shaping",
    "WD_PARAMETERS": "emseat_sym.evaluation.wk_filter",
    "weighting_sos": "emseat_sym.evaluation.wk_filter",
    "weighting_transfer": "emseat_sym.evaluation.wk_filter",
    "ISO_2631_WK_TABLE": "emseat_sym.evaluation.iso2631",
    "WK_FS_MIN": "emseat_sym.evaluation.iso2631",
    "wk_transfer": "emseat_sym.evaluation.iso2631",
    "wk_magnitude": "emseat_sym.evaluation.iso2631",
    "wk_sos": "emseat_sym.evaluation.iso2631",
    "weighted": "emseat_sym.evaluation.iso2631",
    "weighted_rms": "emseat_sym.evaluation.iso2631",
    "vdv": "emseat_sym.evaluation.iso2631",
    "mtvv": "emseat_sym.evaluation.iso2631",
    "ISO_2631_COMFORT": "emseat_sym.evaluation.iso2631",
    "ISO_2631_COMFORT_SOURCE": "emseat_sym.evaluation.iso2631",
    "comfort_reactions": "emseat_sym.evaluation.iso2631",
    "error_stats": "emseat_sym.evaluation.metrics",
    "mean_power": "emseat_sym.evaluation.metrics",
    "energy_per_hour": "emseat_sym.evaluation.metrics",
    "reduction_pct": "emseat_sym.evaluation.metrics",
    "RunMeasures": "emseat_sym.evaluation.metrics",
    "measure_run": "emseat_sym.evaluation.metrics",
}

__all__ = list(_EXPORTS)


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
