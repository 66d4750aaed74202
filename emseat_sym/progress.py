"""Progress lines and small number helpers shared by the commands.

Examples
--------
>>> finite_or_none(1.5), finite_or_none(float("inf")), finite_or_none(float("nan"))
(1.5, None, None)
"""

from __future__ import annotations

import math
import sys

__all__ = ["say", "finite_or_none"]


def say(progress: bool, text: str) -> None:
    """Print ``text`` on stderr when ``progress`` is true (stdout stays for results)."""
    if progress:
        print(text, file=sys.stderr, flush=True)


def finite_or_none(x) -> float | None:
    """``x`` as a float, or None where it is not finite (JSON has no inf or NaN)."""
    x = float(x)
    return x if math.isfinite(x) else None
