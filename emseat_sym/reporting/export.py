"""Figures to files: PNG, PDF and SVG, each written atomically, under the package style.

A figure set is keyed by PNG file names (:func:`emseat_sym.reporting.names.figure_name`);
the other formats take the same stem. Vector files carry no creation date, so the same
study writes the same bytes. How the bytes are made (laid out once, in worker processes,
from the figure cache) is :mod:`emseat_sym.reporting.render`.

Examples
--------
>>> figure_file("fig14_acceleration_clean.png", "svg")
'fig14_acceleration_clean.svg'
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Mapping, Sequence

from emseat_sym._atomic import atomic_write, atomic_write_bytes
from emseat_sym.errors import ParameterError
from emseat_sym.reporting.render import (METADATA, FigureJob, Rendering, render_figure,
                                         render_jobs)
from emseat_sym.reporting.style import DPI_DEFAULT, check_dpi, figure_style, parse_formats

__all__ = ["figure_file", "save_figures"]

_NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.\-]*\.png$")


def figure_file(name: str, fmt: str) -> str:
    """The file name of figure ``name`` (a ``*.png`` key) in format ``fmt``."""
    return name[: -len(".png")] + "." + fmt


def save_figures(figs: Mapping, out_dir, dpi: int = DPI_DEFAULT,
                 formats: Sequence[str] | str = ("png",), cache=None,
                 workers: int | None = None,
                 rendering: Rendering | None = None) -> list[Path]:
    """Write figures in each of ``formats``, each file atomically.

    Parameters
    ----------
    figs : mapping of str to Figure or FigureJob
        File name (a plain ``*.png`` name, no directory part) → figure, or the
        :class:`~emseat_sym.reporting.render.FigureJob` that builds it. Jobs are looked
        up in ``cache`` and the others drawn in worker processes; Figures are drawn here.
    out_dir : str or Path
        Target directory; created if needed.
    dpi : int, optional
        Raster resolution of PNG files, default 150; vector files are resolution-free.
    formats : sequence of str or str, optional
        Any of ``png``, ``pdf``, ``svg`` (or ``"png,pdf"``); default PNG only.
    cache : ContentCache, optional
        The figure cache (:func:`~emseat_sym.reporting.render.figure_cache`) for jobs;
        default none (every figure is drawn).
    workers : int, optional
        Worker processes for the jobs (default one per available core).
    rendering : Rendering, optional
        A drawing already started (:func:`~emseat_sym.reporting.render.start_rendering`
        with the same ``formats`` and ``dpi``): the jobs are added to it and its bytes
        written; ``cache`` and ``workers`` are then its own.

    Returns
    -------
    list of Path
        The written files: figure by figure in the order of ``figs``, each in the order
        of ``formats``.

    Raises
    ------
    ParameterError
        If a name is not a plain PNG file name, a value is not a Figure, a format is
        unknown or ``dpi`` out of range; checked for all entries before any file is
        written. If rendering fails midway, the file being written is left untouched and
        its temporary file removed.
    """
    formats = parse_formats(formats)
    dpi = check_dpi(dpi)
    for name, fig in figs.items():
        if not isinstance(name, str) or not _NAME_RE.match(name):
            raise ParameterError(
                f"figure name {name!r} is not allowed; use a plain file name ending in "
                ".png (letters, digits, '_', '-', '.'; no directory part)")
        if not isinstance(fig, FigureJob) and not hasattr(fig, "savefig"):
            raise ParameterError(
                f"figs[{name!r}] is a {type(fig).__name__}, not a matplotlib Figure")
    out_dir = Path(out_dir)
    jobs = {name: fig for name, fig in figs.items() if isinstance(fig, FigureJob)}
    if rendering is not None:
        if (rendering.formats, rendering.dpi) != (formats, dpi):
            raise ParameterError(f"the rendering draws {', '.join(rendering.formats)} at "
                                 f"{rendering.dpi} dpi, not {', '.join(formats)} at {dpi}")
        drawn = rendering.add(jobs).result()
    else:
        drawn = render_jobs(jobs, formats, dpi, cache=cache, workers=workers) if jobs else {}
    paths = []
    for name, fig in figs.items():
        if name in drawn:
            for fmt in formats:
                paths.append(atomic_write_bytes(out_dir / figure_file(name, fmt),
                                                drawn[name][fmt]))
            continue
        if hasattr(fig, "get_layout_engine"):   # a Figure: laid out once, every format
            for fmt, data in render_figure(fig, formats, dpi).items():
                paths.append(atomic_write_bytes(out_dir / figure_file(name, fmt), data))
            continue
        with figure_style():                    # any other object that can savefig
            for fmt in formats:
                kw = {"format": fmt, "dpi": dpi, **({"metadata": METADATA[fmt]}
                                                    if fmt in METADATA else {})}
                paths.append(atomic_write(out_dir / figure_file(name, fmt),
                                          lambda fh, fig=fig, kw=kw: fig.savefig(fh, **kw)))
    return paths
