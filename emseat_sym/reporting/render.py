"""Figures to bytes: drawn once per format, in worker processes, and cached by content.

A figure set can be given as :class:`FigureJob` objects, each a figure builder (a function
of this package) with the exact data it draws. Such a set is

* **cached** — the bytes of each file are kept in a :class:`~emseat_sym.cache.ContentCache`
  (kind ``figures``) under the SHA-256 of the builder, its data, the package's source,
  the versions of matplotlib and Pillow, the style file, matplotlib's current settings,
  the format and the resolution;
  a hit is the stored bytes, a corrupt entry is detected, removed and drawn again.
  ``EMSEAT_FIGURE_CACHE=0`` turns the cache off;
* **drawn in parallel** — the figures not in the cache are built and drawn in worker
  processes, one per available core (in this process when there is one core or one
  figure); :func:`start_rendering` returns while they are drawn, so that the caller's
  next work overlaps the drawing. :func:`prepare_drawing`, called before other work,
  starts the process the workers are then forked from, with matplotlib loaded and warm
  (:mod:`~emseat_sym.reporting.drawing_preload`);
* **laid out once** — a figure with a layout engine is laid out at the PNG resolution
  and then drawn once per format with its layout fixed (matplotlib would lay it out again
  before every file).

Whatever the path, a figure's bytes are the same: builders and the drawing are
deterministic, and vector files carry no date.

Examples
--------
>>> import numpy as np
>>> from emseat_sym.reporting.plots import fig_road
>>> t = np.arange(0.0, 1.0, 1e-3)
>>> job = FigureJob(fig_road, (t, 0.01 * np.sin(t)))
>>> data = render_figure(job.build(), ("png",), dpi=30)
>>> data["png"][:4]
b'\\x89PNG'
>>> job_digest(job) == job_digest(FigureJob(fig_road, (t.copy(), 0.01 * np.sin(t))))
True
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
import os
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from emseat_sym.cache import ContentCache
from emseat_sym.limits import (WORKER_SERVER_ENV_VAR, result_of, usable_cores, worker_context,
                               worker_init)
from emseat_sym.reporting.style import STYLE_FILE, figure_style, new_figure

__all__ = ["FIGURE_CACHE_ENV_VAR", "METADATA", "DRAWING_PRELOAD", "FigureJob", "job_digest",
           "figure_cache", "render_figure", "warm_drawing", "remember_drawing", "drawn_before",
           "prepare_drawing", "Rendering", "start_rendering", "render_jobs"]

FIGURE_CACHE_ENV_VAR = "EMSEAT_FIGURE_CACHE"
"""Environment variable: ``0`` (or ``false``, ``no``, ``off``) turns the figure cache off."""

METADATA = {"pdf": {"CreationDate": None, "ModDate": None}, "svg": {"Date": None}}
"""File metadata per format: no dates in vector files, so a rerun writes the same bytes."""

DRAWING_PRELOAD = ("emseat_sym.reporting.drawing_preload",)
"""What the process of :func:`prepare_drawing` imports before it forks any worker: the
module that loads the figure builders and draws a first figure."""


@dataclass(frozen=True)
class FigureJob:
    """A figure to be built: ``build(*args, **kwargs)`` returns a matplotlib Figure.

    ``build`` is a module-level function (it is sent to worker processes by name);
    ``args`` and ``kwargs`` are the data it draws: arrays, numbers, strings, and tuples,
    lists, dicts and dataclasses of them. ``cost`` is the drawing time relative to a
    one-panel figure; the costliest jobs are started first (it is not part of the key).
    """

    build_fn: Callable
    args: tuple = ()
    kwargs: Mapping[str, Any] = field(default_factory=dict)
    cost: float = 1.0

    def build(self):
        """The Figure."""
        return self.build_fn(*self.args, **self.kwargs)


def _feed(h, obj) -> None:
    """Hash ``obj`` by type and content (order kept: it is the order things are drawn)."""
    if isinstance(obj, np.ndarray):
        a = np.ascontiguousarray(obj)
        h.update(b"A" + a.dtype.str.encode() + repr(a.shape).encode())
        h.update(a.tobytes() if a.dtype != object else repr(a.tolist()).encode())
    elif obj is None or isinstance(obj, (bool, int, float, complex, str, bytes, np.generic)):
        h.update(b"S" + type(obj).__name__.encode() + b":" + repr(obj).encode() + b"\0")
    elif isinstance(obj, (tuple, list)):
        h.update(b"L" + type(obj).__name__.encode() + str(len(obj)).encode() + b"(")
        for item in obj:
            _feed(h, item)
        h.update(b")")
    elif isinstance(obj, Mapping):
        h.update(b"D" + str(len(obj)).encode() + b"{")
        for k, v in obj.items():
            _feed(h, k)
            _feed(h, v)
        h.update(b"}")
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        _feed(h, f"{type(obj).__module__}.{type(obj).__qualname__}")
        _feed(h, {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)})
    elif callable(obj) and hasattr(obj, "__qualname__"):
        _feed(h, f"{obj.__module__}.{obj.__qualname__}")
    else:
        raise TypeError(f"a figure job cannot hash a {type(obj).__name__}")


def job_digest(job: FigureJob) -> str:
    """SHA-256 of the job's builder and of the data it draws."""
    h = hashlib.sha256()
    _feed(h, (job.build_fn, tuple(job.args), dict(job.kwargs)))
    return h.hexdigest()


@lru_cache(maxsize=1)
def _tools() -> tuple:
    import matplotlib
    import PIL
    style = hashlib.sha256(STYLE_FILE.read_bytes()).hexdigest()
    return ("matplotlib", matplotlib.__version__, "Pillow", PIL.__version__, "style", style)


def figure_cache(root=None) -> ContentCache | None:
    """The figure cache under ``root`` (default the package cache), or None when it is off."""
    if os.environ.get(FIGURE_CACHE_ENV_VAR, "").strip().lower() in ("0", "false", "no", "off"):
        return None
    return ContentCache("figures", root=root)


def _rc_settings() -> tuple[str, dict]:
    """The digest of matplotlib's current settings and how they differ from its startup.

    Figures built outside the package style (the Bode figures) read them; a worker
    started afresh reads the startup ones and is given the difference.
    """
    import matplotlib
    # the keys first: reading the ``backend`` entry would resolve it, importing pyplot
    params = matplotlib.rcParams
    rc = {k: params[k] for k in list(params.keys()) if not k.startswith("backend")}
    digest = hashlib.sha256(repr(sorted(rc.items())).encode()).hexdigest()
    orig = matplotlib.rcParamsOrig
    return digest, {k: v for k, v in rc.items() if k not in orig or orig[k] != v}


def _key(cache: ContentCache, digest: str, fmt: str, dpi: int, rc_digest: str) -> str:
    return cache.key("figure", digest, fmt, dpi, METADATA.get(fmt), _tools(), rc_digest)


def render_figure(fig, formats: Sequence[str], dpi: int) -> dict[str, bytes]:
    """``fig`` as the bytes of a file per format, laid out once at ``dpi``.

    A layout engine (constrained layout) is run once at ``dpi`` and switched off while the
    formats are drawn; the figure's engine and resolution are restored afterwards.
    """
    out: dict[str, bytes] = {}
    with figure_style():
        engine = fig.get_layout_engine() if hasattr(fig, "get_layout_engine") else None
        old_dpi = getattr(fig, "dpi", None)
        if engine is not None:
            fig.set_dpi(dpi)
            engine.execute(fig)
            fig.set_layout_engine(None)   # the style turns no automatic layout on
        try:
            for fmt in formats:
                buf = io.BytesIO()
                kw = {"format": fmt, "dpi": dpi}
                if fmt in METADATA:
                    kw["metadata"] = METADATA[fmt]
                fig.savefig(buf, **kw)
                out[fmt] = buf.getvalue()
        finally:
            if engine is not None:
                fig.set_layout_engine(engine)
                fig.set_dpi(old_dpi)
    return out


def _render_job(job: FigureJob, formats: tuple, dpi: int,
                rc: dict | None = None) -> dict[str, bytes]:
    if not rc:
        return render_figure(job.build(), formats, dpi)
    import matplotlib
    with matplotlib.rc_context(rc):
        return render_figure(job.build(), formats, dpi)


@lru_cache(maxsize=1)
def warm_drawing() -> None:
    """Draw one small figure here, once: matplotlib's drawing modules, the font cache,
    the mathtext parser and the PNG encoder are then loaded and built in this process,
    and workers forked from it start with them instead of each building its own."""
    fig = new_figure(1.0, 1.0)
    ax = fig.add_subplot()
    ax.plot([0.0, 1.0], [0.0, 1.0])
    ax.set_xlabel(r"$z_s$ (m)")
    ax.set_title("warm-up")
    render_figure(fig, ("png",), 20)


class Rendering:
    """Figure jobs being drawn: the cached ones read, the others in worker processes.

    Made by :func:`start_rendering`; :meth:`add` puts more jobs in (to the same
    workers), :meth:`result` waits for all of them. The caller works on meanwhile, so
    the drawing overlaps whatever it does next. Used as a context manager, the workers
    are stopped on the way out (at once if an exception leaves the block).
    """

    def __init__(self, formats: Sequence[str], dpi: int, cache: ContentCache | None,
                 workers: int | None, context=None):
        self.formats, self.dpi, self.cache = tuple(formats), dpi, cache
        self.context = context
        self.workers = usable_cores() if workers is None else max(1, int(workers))
        self.rc_digest, self.rc = _rc_settings()
        self.jobs: dict[str, FigureJob] = {}
        self.out: dict[str, dict[str, bytes]] = {}
        self.keys: dict[str, dict[str, str]] = {}
        self.futures: dict = {}
        self.pool = None
        self.fresh: dict | None = None

    def add(self, jobs: Mapping[str, FigureJob]) -> "Rendering":
        """Look ``jobs`` up in the cache and start drawing the others (names already
        added are skipped); the costliest are started first."""
        jobs = {name: job for name, job in jobs.items() if name not in self.jobs}
        self.jobs.update(jobs)
        for name, job in jobs.items():
            self.out[name] = {}
            if self.cache is None:
                continue
            try:
                digest = job_digest(job)
            except TypeError:             # data the key cannot hold: drawn, not cached
                continue
            self.keys[name] = {fmt: _key(self.cache, digest, fmt, self.dpi, self.rc_digest)
                               for fmt in self.formats}
            for fmt, key in self.keys[name].items():
                data = self.cache.load(key)
                if isinstance(data, bytes):
                    self.out[name][fmt] = data
        todo = {name: tuple(f for f in self.formats if f not in self.out[name])
                for name in jobs}
        todo = {name: fmts for name, fmts in todo.items() if fmts}
        if self.pool is None and min(self.workers, len(todo)) > 1:
            from concurrent.futures import ProcessPoolExecutor
            context = self.context or worker_context()
            if context.get_start_method() == "fork":
                warm_drawing()            # once here, not once in every worker
            self.pool = ProcessPoolExecutor(max_workers=min(self.workers, len(todo)),
                                            mp_context=context, initializer=worker_init)
            self.fresh = self.rc if context.get_start_method() != "fork" else None
        for name in sorted(todo, key=lambda name: -jobs[name].cost):
            if self.pool is not None:
                self.futures[name] = self.pool.submit(_render_job, jobs[name], todo[name],
                                                      self.dpi, self.fresh)
            else:                         # one core or one figure: drawn here, now
                self._keep(name, _render_job(jobs[name], todo[name], self.dpi))
        return self

    def file_keys(self) -> list[str] | None:
        """The figure cache's key of every file of every job added, or None when one has
        no key (no cache, or data the key cannot hold)."""
        if self.cache is None or set(self.keys) != set(self.jobs):
            return None
        return sorted(key for keys in self.keys.values() for key in keys.values())

    def _keep(self, name: str, files: Mapping[str, bytes]) -> None:
        self.out[name].update(files)
        if self.cache is not None and name in self.keys:
            for fmt, data in files.items():
                self.cache.store(self.keys[name][fmt], data)

    def result(self) -> dict[str, dict[str, bytes]]:
        """Name → format → bytes of every job added, waiting for those being drawn."""
        try:
            for name in list(self.futures):
                self._keep(name, result_of(self.futures.pop(name)))
        except BaseException:
            self.close(cancel=True)
            raise
        return self.out

    def close(self, cancel: bool = False) -> None:
        """Stop the workers (dropping the jobs not started yet with ``cancel``)."""
        if self.pool is not None:
            self.pool.shutdown(wait=not cancel, cancel_futures=cancel)
            self.pool = None

    def __enter__(self) -> "Rendering":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self.close(cancel=exc_type is not None)


def _plan_entry(plan: Sequence, cache: ContentCache) -> tuple[ContentCache, str]:
    """The cache beside the figure cache ``cache`` that notes drawings, and ``plan``'s key."""
    plans = ContentCache("figure_plans", root=cache.folder.parent)
    return plans, plans.key("plan", list(plan))


def remember_drawing(plan: Sequence, drawing: Rendering) -> bool:
    """Note, under ``plan`` (what determines a set of figures: e.g. a study's inputs),
    the files ``drawing`` made, so that :func:`drawn_before` can tell a repeat of the set
    before its data exist. Nothing is noted without a cache; returns whether it was."""
    keys = drawing.file_keys()
    if keys is None:
        return False
    plans, key = _plan_entry(plan, drawing.cache)
    return plans.store(key, keys)


def drawn_before(plan: Sequence, cache: ContentCache | None) -> bool:
    """Whether the last set drawn under ``plan`` (:func:`remember_drawing`) is still
    wholly in ``cache``: then repeating it draws nothing (a guess made before the data
    exist; a wrong one only costs time)."""
    if cache is None:
        return False
    plans, key = _plan_entry(plan, cache)
    keys = plans.load(key)
    return isinstance(keys, list) and all(cache.path(key).is_file() for key in keys)


def prepare_drawing(workers: int | None = None, figures: int | None = None):
    """Start the process figure workers will be forked from, and return at once.

    It is :mod:`multiprocessing`'s ``forkserver``, told to import :data:`DRAWING_PRELOAD`
    first: the figure builders and matplotlib are loaded and a first figure drawn
    (:func:`warm_drawing`) while the caller works on (a study's runs leave a core idle).
    Workers of a :class:`Rendering` given the returned context are then forked from it
    warm, and this process need not load matplotlib's drawing at all. The server and its
    workers end when this process (its thread that called here) does, even by SIGKILL.

    Like every start method but ``fork``, it has each worker import the main module: call
    it only from a program whose main module runs nothing on import (the command line's
    does not), from its main thread.

    Returns
    -------
    multiprocessing context or None
        The ``forkserver`` context, or None (nothing started) with fewer than two
        ``workers`` (default :func:`~emseat_sym.limits.usable_cores`) or ``figures``
        (how many will be drawn, if known), when figures are drawn in this process, or
        where ``forkserver`` is not available.
    """
    import multiprocessing
    n = usable_cores() if workers is None else max(1, int(workers))
    if figures is not None:
        n = min(n, int(figures))
    if n < 2 or "forkserver" not in multiprocessing.get_all_start_methods():
        return None
    from multiprocessing import forkserver
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(list(DRAWING_PRELOAD))
    # the server is started with this process's environment, marked as the server's
    os.environ[WORKER_SERVER_ENV_VAR] = "1"
    try:
        forkserver.ensure_running()
    finally:
        os.environ.pop(WORKER_SERVER_ENV_VAR, None)
    return context


def start_rendering(jobs: Mapping[str, FigureJob], formats: Sequence[str], dpi: int,
                    cache: ContentCache | None = None, workers: int | None = None,
                    context=None) -> Rendering:
    """Start drawing ``jobs`` (arguments as for :func:`render_jobs`) and return at once:
    a :class:`Rendering` to add more jobs to and to wait on. ``context`` is the
    :mod:`multiprocessing` context of its workers (default
    :func:`~emseat_sym.limits.worker_context`), e.g. that of :func:`prepare_drawing`."""
    return Rendering(formats, dpi, cache, workers, context).add(jobs)


def render_jobs(jobs: Mapping[str, FigureJob], formats: Sequence[str], dpi: int,
                cache: ContentCache | None = None,
                workers: int | None = None) -> dict[str, dict[str, bytes]]:
    """Name → format → bytes for every job, from the cache or drawn.

    Parameters
    ----------
    jobs : mapping of str to FigureJob
    formats : sequence of str
    dpi : int
    cache : ContentCache, optional
        Where file bytes are looked up and stored (None: draw everything, store nothing).
    workers : int, optional
        Worker processes for the figures to draw (default
        :func:`~emseat_sym.limits.usable_cores`); 1 draws in this process.
    """
    with start_rendering(jobs, formats, dpi, cache=cache, workers=workers) as drawing:
        return drawing.result()
