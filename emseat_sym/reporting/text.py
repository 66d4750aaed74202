"""Numbers as text and results as JSON: the formatting the report uses, results.json I/O.

Every file is written atomically (a temporary file in the same directory, then
``os.replace``), so a reader never sees half a file and a failed write leaves nothing.

Examples
--------
>>> format_number(-1.85848e-5)
'-1.858e-5'
>>> format_number(0.426445)
'0.4264'
>>> to_jsonable({"x": (1, 2.5)})
{'x': [1, 2.5]}
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any, Mapping, Optional, Sequence

import numpy as np

from emseat_sym._atomic import atomic_write
from emseat_sym.errors import ParameterError
from emseat_sym.io.records import Pole

__all__ = [
    "format_number",
    "format_paper",
    "format_design",
    "format_pole",
    "format_poles",
    "format_values",
    "to_jsonable",
    "write_results_json",
    "read_results_json",
]


# --------------------------------------------------------------------------- numbers
def format_number(x: Any, sig: int = 4, strip: bool = False) -> str:
    """Format a value for a Markdown table.

    Parameters
    ----------
    x : float, int, bool, str or None
        The value. ``None`` prints as an em dash, booleans as ``yes`` / ``no``.
    sig : int, optional
        Significant figures (default 4).
    strip : bool, optional
        Drop trailing zeros of the mantissa (used to quote the paper's numbers as printed).

    Returns
    -------
    str
        Fixed notation for magnitudes in [1e-3, 1e6), scientific (``-1.858e-5``) otherwise.
        Integers in fixed range are never rounded away (``174000`` stays ``174000``).
    """
    if x is None:
        return "—"
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    if isinstance(x, str):
        return x
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    try:
        v = float(x)
    except (TypeError, ValueError):
        return str(x)
    if math.isnan(v):
        return "NaN"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    if v == 0.0:
        return "0"
    mag = abs(v)
    if 1e-3 <= mag < 1e6:
        decimals = max(0, sig - 1 - math.floor(math.log10(mag)))
        text = f"{v:.{decimals}f}"
        if strip and "." in text:
            text = text.rstrip("0").rstrip(".")
        return text
    mantissa, exponent = f"{v:.{sig - 1}e}".split("e")
    if strip and "." in mantissa:
        mantissa = mantissa.rstrip("0").rstrip(".")
    return f"{mantissa}e{int(exponent)}"


def format_paper(x: Any) -> str:
    """A number the paper prints, quoted unrounded (up to 7 significant figures).

    Examples
    --------
    >>> format_paper(4.59371e-6), format_paper(66.8)
    ('4.59371e-6', '66.8')
    """
    return format_number(x, sig=7, strip=True)


def format_design(x: Any) -> str:
    """A design value (gain, pole part) to 6 significant figures, trailing zeros dropped.

    Gains such as 1206.25 must not be rounded to 4 figures.

    Examples
    --------
    >>> format_design(1206.25), format_design(60.0)
    ('1206.25', '60')
    """
    return format_number(x, sig=6, strip=True)


def format_pole(p: Pole) -> str:
    """A pole written as ``[re, im]`` (the results schema's :data:`Pole`).

    Examples
    --------
    >>> format_pole([-30.0, -17.5]), format_pole([-500.0, 0.0])
    ('-30 - 17.5j', '-500')
    """
    re_, im = (float(v) for v in p)
    if im == 0:
        return format_design(re_)
    sign = "+" if im > 0 else "-"
    return f"{format_design(re_)} {sign} {format_design(abs(im))}j"


def format_poles(poles: Optional[Sequence[Pole]]) -> str:
    """A list of poles, each ``[re, im]``; None prints as an em dash.

    Examples
    --------
    >>> format_poles([[-40.0, 20.0], [-40.0, -20.0]])
    '[-40 + 20j, -40 - 20j]'
    """
    if poles is None:
        return format_number(None)
    return "[" + ", ".join(format_pole(p) for p in poles) + "]"


def format_values(values: Optional[Sequence[float]]) -> str:
    """A list of design values, e.g. gains ``[k1, k2]``; None prints as an em dash.

    Examples
    --------
    >>> format_values([1600.0, 60.0])
    '[1600, 60]'
    """
    if values is None:
        return format_number(None)
    return "[" + ", ".join(format_design(x) for x in values) + "]"


# --------------------------------------------------------------------------- files
def _key_path(parts: tuple) -> str:
    return "results" + "".join(f"[{p!r}]" for p in parts)


def to_jsonable(obj: Any, _where: tuple = ()) -> Any:
    """Return a copy of ``obj`` made of plain JSON types.

    NumPy scalars become Python numbers, arrays and tuples become lists, paths become
    strings.

    Parameters
    ----------
    obj : any
        Nested mappings, sequences, numbers, strings, booleans, None.

    Returns
    -------
    object
        The converted copy.

    Raises
    ------
    ParameterError
        If a number is NaN or infinite (JSON has no such values and a NaN measure means a
        run went wrong), if a mapping key is not a string, or on an unsupported type. The
        message names where in the structure the value sits.
    """
    if isinstance(obj, Mapping):
        out = {}
        for key, value in obj.items():
            if isinstance(key, np.str_):
                key = str(key)
            if not isinstance(key, str):
                raise ParameterError(
                    f"{_key_path(_where)} has key {key!r} of type {type(key).__name__}; "
                    "only string keys are allowed in results.json")
            out[key] = to_jsonable(value, _where + (key,))
        return out
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.str_):
        return str(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        if not math.isfinite(v):
            raise ParameterError(
                f"{_key_path(_where)} = {v!r} is not a finite number; results.json accepts "
                "finite numbers only (a NaN measure usually means a run failed)")
        return v
    if isinstance(obj, np.ndarray):
        return [to_jsonable(v, _where + (i,)) for i, v in enumerate(obj.tolist())]
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v, _where + (i,)) for i, v in enumerate(obj)]
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    raise ParameterError(
        f"{_key_path(_where)} has a value of type {type(obj).__name__} ({obj!r}); allowed: "
        "mappings, lists, numbers, strings, booleans, None")


def write_results_json(path, results: Mapping[str, Any]) -> Path:
    """Write ``results`` as JSON, atomically, with sorted keys.

    Parameters
    ----------
    path : str or Path
        Target file; its directory is created if needed.
    results : mapping
        The study's results (:class:`emseat_sym.io.records.Results`).

    Returns
    -------
    Path
        The written file.

    Raises
    ------
    ParameterError
        If a value is NaN or infinite or not convertible (see :func:`to_jsonable`). The
        check runs before any file is opened, so nothing is left on disk.
    """
    data = to_jsonable(results)
    # sort_keys makes two runs of the same study diff line by line
    text = json.dumps(data, indent=2, sort_keys=True, ensure_ascii=False, allow_nan=False)
    payload = (text + "\n").encode("utf-8")
    return atomic_write(Path(path), lambda fh: fh.write(payload))


def read_results_json(path) -> dict[str, Any]:
    """Read a results file written by :func:`write_results_json`.

    Raises
    ------
    ParameterError
        If the file is missing or not valid JSON.
    """
    path = Path(path)
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ParameterError(f"results file {str(path)!r} does not exist") from None
    except json.JSONDecodeError as exc:
        raise ParameterError(f"results file {str(path)!r} is not valid JSON: {exc}") from None
