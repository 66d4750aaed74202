"""Progress lines, progress bars and small number helpers shared by the commands.

Examples
--------
>>> finite_or_none(1.5), finite_or_none(float("inf")), finite_or_none(float("nan"))
(1.5, None, None)
"""

from __future__ import annotations

import math
import os
import sys
from functools import lru_cache

__all__ = ["say", "progress_bar", "finite_or_none", "one_line_warning"]


def say(progress: bool, text: str) -> None:
    """Print ``text`` on stderr when ``progress`` is true (stdout stays for results)."""
    if progress and sys.stderr is not None:     # None: the process has no stderr
        try:
            print(text, file=sys.stderr, flush=True)
        except (BrokenPipeError, ValueError):
            # The reader of the progress lines went away (``2>&1 | head -1``) or the
            # stream was closed: progress is not the command's result, so it goes on
            # without it (and later messages go nowhere, never to stdout).
            sys.stderr = open(os.devnull, "w", encoding="utf-8")


def progress_bar(total: int, unit: str, desc: str, enabled: bool):
    """A :mod:`tqdm` bar on stderr with its ETA (nothing shown unless ``enabled``).

    The bar starts no monitor thread (tqdm's default is one per process, left running
    after the bar closes), so worker processes can still be forked afterwards
    (:func:`~emseat_sym.limits.worker_context`).
    """
    return _bar_class()(total=total, unit=unit, file=sys.stderr, desc=desc,
                        disable=not enabled or sys.stderr is None,
                        dynamic_ncols=True, smoothing=0.05)


@lru_cache(maxsize=1)
def _bar_class():
    from tqdm import tqdm

    class Bar(tqdm):
        monitor_interval = 0

    return Bar


def finite_or_none(x) -> float | None:
    """``x`` as a float, or None where it is not finite (JSON has no inf or NaN)."""
    x = float(x)
    return x if math.isfinite(x) else None


def one_line_warning(message, category, filename, lineno, file=None, line=None):
    """A :func:`warnings.showwarning` that prints ``emseat: warning:`` and the message's
    first line on stderr (the command line's, and its workers')."""
    if sys.stderr is not None:
        print(f"emseat: warning: {str(message).splitlines()[0]}", file=sys.stderr,
              flush=True)
