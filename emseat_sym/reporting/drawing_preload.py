"""Imported first by the process figure workers are forked from
(:func:`emseat_sym.reporting.render.prepare_drawing`).

It loads every figure builder of a study and matplotlib's drawing. In that process (the
environment says so: :data:`~emseat_sym.limits.WORKER_SERVER_ENV_VAR`) it also makes the process ignore Ctrl-C,
which is the command's to handle, and draws one small figure
(:func:`~emseat_sym.reporting.render.warm_drawing`: the font cache, the mathtext
parser, the PNG encoder), so that each worker forked afterwards starts with all of it.
A failure of that first figure is left for the real figures to report, in the worker
that draws them: this module must not stop the process that forks the workers. Imported
anywhere else, it only imports.
"""

from __future__ import annotations

import os
import signal

from emseat_sym.limits import WORKER_SERVER_ENV_VAR

_SERVER = os.environ.pop(WORKER_SERVER_ENV_VAR, None) == "1"   # not passed on to workers
if _SERVER:   # before the imports: a Ctrl-C at the terminal reaches this process too
    signal.signal(signal.SIGINT, signal.SIG_IGN)

from emseat_sym.reporting import coil_plots, comfort_figures, decimate, plots, psd  # noqa: E402
from emseat_sym.reporting.render import warm_drawing  # noqa: E402

__all__ = ["BUILDERS"]

BUILDERS = (coil_plots, comfort_figures, decimate, plots, psd)
"""The modules of the figure builders a study's workers unpickle by name."""

if _SERVER:
    try:
        warm_drawing()
    except Exception:   # noqa: BLE001 - reported by the figure that meets it, not here
        pass
