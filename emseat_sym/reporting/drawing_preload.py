"""Imported first by the process figure workers are forked from
(:func:`emseat_sym.reporting.render.prepare_drawing`).

It loads every figure builder of a study and matplotlib's drawing. In that process (the
environment says so: :data:`~emseat_sym.limits.WORKER_SERVER_ENV_VAR`) it also sets the
process up as a worker of the command (:func:`~emseat_sym.limits.worker_init`: Ctrl-C is
the command's to handle, and the process ends when the command does, even by SIGKILL;
its own workers end with it) and draws one small figure
(:func:`~emseat_sym.reporting.render.warm_drawing`: the font cache, the mathtext parser,
the PNG encoder), so that each worker forked afterwards starts with all of it. There a
failure is left for the real figures to report, in the worker that draws them: the
process that forks the workers must not stop. Imported anywhere else, it only imports.
"""

from __future__ import annotations

import os

from emseat_sym.limits import WORKER_SERVER_ENV_VAR, worker_init

_SERVER = os.environ.pop(WORKER_SERVER_ENV_VAR, None) == "1"   # not passed on to workers
if _SERVER:   # before the imports: a Ctrl-C at the terminal reaches this process too
    worker_init()

try:
    from emseat_sym.reporting import coil_plots, comfort_figures, decimate, plots, psd  # noqa: F401
    from emseat_sym.reporting.render import warm_drawing
    if _SERVER:
        warm_drawing()
except Exception:   # noqa: BLE001 - in the server, reported by the figure that meets it
    if not _SERVER:
        raise

__all__: list[str] = []
