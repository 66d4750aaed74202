"""MATLAB files of the studies: names, tables as structs, parameters and gains, writing.

Every study folder carries one MATLAB 5 file (``traces.mat`` of ``emseat reproduce``,
``sweep.mat`` of ``emseat sweep``, ``sizing.mat`` of ``emseat size``), each with the
parameters it ran with and, where controllers were designed, their gains:

- ``params``: every parameter by its flat name (``params.m_s``, SI, strings as char),
  ``params_units`` the same fields with their units;
- ``gains``: one struct per design of the derivation (``gains.derived.k1``,
  ``gains.ismc.lam``, ``gains.sfc_integral.k``; poles as complex column vectors),
  ``gains_units`` of the same shape; a sweep whose controllers are designed for each
  grid point also has ``point_gains``, the same struct with every value an array over
  the grid axes (:func:`stacked_gains`).

A table (one row per record) becomes a struct of column vectors, numbers as doubles
(NaN where a value is missing), words as cell arrays of char.

Examples
--------
>>> matlab_name("sfc_derived")
'sfc_derived'
>>> column([1.0, None, True])
array([ 1., nan,  1.])
>>> column(["gap", None]).tolist()
['gap', '']
>>> vals, units = params_struct({"vehicle": {"m_s": 80.0}, "road": {"road_class": "C"}})
>>> vals, units["m_s"]
({'m_s': 80.0, 'road_class': 'C'}, 'kg')
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from emseat_sym._atomic import atomic_write
from emseat_sym.params import field_info
from emseat_sym.runs import LAW_ISMC

__all__ = ["matlab_name", "column", "table_struct", "params_struct", "gains_struct",
           "stacked_gains",
           "write_mat"]

_MATLAB_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,62}$")

_DESIGN_UNITS = {"k1": "1/s^2", "k2": "1/s", "L": "1/s^2", "zeta": "1", "wn": "rad/s",
                 "poles": "1/s"}
_ISMC_UNITS = {"c0": "1/s^2", "c1": "1/s", "epsilon": "m/s^2", "lam": "1/s", "zeta": "1",
               "wn": "rad/s", "poles": "1/s", "closed_loop_poles": "1/s"}
_EXTRA_UNITS = {"k": "SI: the seat's acceleration demand v (m/s^2) per unit of each "
                     "loop state, in the order of the design's states",
                "poles": "1/s", "closed_loop_poles": "1/s", "epsilon": "m/s^2",
                "disturbance_bound": "m/s^2", "phi": "m/s", "layer_gain": "1/s",
                "reaching_pole": "1/s", "max_sample_period": "s", "corner_hz": "Hz",
                "omega_f": "rad/s", "ratio": "1"}


def matlab_name(name: str) -> str:
    """``name`` if it is a valid MATLAB variable or field name, else ValueError."""
    if not _MATLAB_RE.match(name):
        raise ValueError(f"{name!r} is not a valid MATLAB name (a letter, then up to 62 "
                         "letters, digits or '_')")
    return name


def column(values: Sequence) -> np.ndarray:
    """One table column: doubles (None as NaN, booleans as 0/1), or, if any value is a
    word, a cell array of char (None as '')."""
    values = list(values)
    if any(isinstance(v, str) for v in values):
        out = np.empty(len(values), dtype=object)
        out[:] = ["" if v is None else str(v) for v in values]
        return out
    return np.array([np.nan if v is None else float(v) for v in values], dtype=float)


def table_struct(names: Sequence[str], rows: Sequence[Sequence]) -> dict:
    """A table as a struct of columns: field ``names[j]`` holds column j of ``rows``."""
    return {matlab_name(n): column([r[j] for r in rows]) for j, n in enumerate(names)}


def params_struct(config: Mapping[str, Mapping]) -> tuple[dict, dict]:
    """``params`` and ``params_units`` of a nested parameter dict (``Params.to_dict()``):
    every parameter under its flat name."""
    values, units = {}, {}
    for group in config.values():
        for name, value in group.items():
            values[matlab_name(name)] = value if isinstance(value, str) else float(value)
            units[name] = field_info(name).unit
    return values, units


def _poles(pairs) -> np.ndarray:
    return np.array([complex(re_, im) for re_, im in pairs], dtype=complex)


def _numbers(d: Mapping) -> dict:
    return {matlab_name(k): float(v) for k, v in d.items()
            if isinstance(v, (int, float)) and not isinstance(v, bool) and v is not None}


def _new(gains: Mapping, name: str) -> str:
    if name in gains:
        raise ValueError(f"design {name!r} is both the derivation's and the actuator's")
    return matlab_name(name)


def _extra_unit(field: str) -> str:
    if field in _EXTRA_UNITS:
        return _EXTRA_UNITS[field]
    if field[0] == "k" and field[1:].isdigit():
        return _EXTRA_UNITS["k"]
    return "Hz" if field.endswith("_hz") else "1"


def gains_struct(summary: Mapping, actuator: Mapping | None = None) -> tuple[dict, dict]:
    """``gains`` and ``gains_units`` of a derivation summary
    (:func:`~emseat_sym.derivation.derivation_dict`, ``results.json``'s ``derive``) and
    of the actuator's own designs (``plant_info["designs"]``: name → gains, ``poles`` as
    (re, im) pairs, ``units``; the coil's voltage drive).

    One struct per design: the state-feedback designs (``derived``, ``paper``) with k1,
    k2, L, ζ, ωn and poles; ``ismc`` with c0, c1, ε, λ, ζ, ωn, the surface and the
    closed-loop poles; each further design with its gain vector ``k`` (also as k1 …
    kn), poles and its numeric design parameters; each of the actuator's as it gives it.
    """
    gains, units = {}, {}
    for name, design in (actuator or {}).items():
        gains[matlab_name(name)] = {**_numbers(design), **(
            {"poles": _poles(design["poles"])} if "poles" in design else {})}
        units[name] = {f: design.get("units", {}).get(f, "") for f in gains[name]}
    for d in summary.get("designs", ()):
        gains[_new(gains, d["name"])] = {"k1": float(d["k"][0]), "k2": float(d["k"][1]),
                                         "L": float(d["L"]), "zeta": float(d["zeta"]),
                                         "wn": float(d["wn"]), "poles": _poles(d["poles"])}
        units[d["name"]] = dict(_DESIGN_UNITS)
    im = summary.get(LAW_ISMC)
    if im:
        gains[_new(gains, LAW_ISMC)] = {"c0": float(im["c0"]), "c1": float(im["c1"]),
                         "epsilon": float(im["epsilon"]), "lam": float(im["lambda"]),
                         "zeta": float(im["zeta"]), "wn": float(im["wn"]),
                         "poles": _poles(im["poles"]),
                         "closed_loop_poles": _poles(im["closed_loop_poles"])}
        units[LAW_ISMC] = dict(_ISMC_UNITS)
    for x in summary.get("extra_designs", ()):
        k = [float(v) for v in x["k"]]
        g = {"k": np.array(k), **{f"k{j + 1}": v for j, v in enumerate(k)},
             "poles": _poles(x["poles"]), "closed_loop_poles": _poles(x["closed_loop_poles"]),
             **_numbers(x.get("details", {}))}
        gains[_new(gains, x["name"])] = g
        units[x["name"]] = {f: _extra_unit(f) for f in g}
    return gains, units


def stacked_gains(structs: Sequence[Mapping], shape: Sequence[int]) -> dict:
    """The :func:`gains_struct` values of every grid point (``structs``, C order over
    the axes of lengths ``shape``) as one struct: each value an array whose first axes
    are the grid's (a number: ``shape``; poles or a gain vector: ``shape`` then its own).

    Examples
    --------
    >>> g = stacked_gains([{"derived": {"k1": float(k), "poles": np.array([-k, -2j])}}
    ...                    for k in range(6)], (2, 3))
    >>> g["derived"]["k1"].shape, g["derived"]["poles"].shape, float(g["derived"]["k1"][1, 0])
    ((2, 3), (2, 3, 2), 3.0)
    """
    shape = tuple(int(n) for n in shape)
    if not structs or len(structs) != int(np.prod(shape)):
        raise ValueError(f"{len(structs)} gain structs for a grid of shape {shape}")
    first = structs[0]
    out: dict = {}
    for design, fields in first.items():
        out[design] = {}
        for f in fields:
            try:
                values = [np.asarray(s[design][f]) for s in structs]
                stacked = np.stack(values)
            except (KeyError, ValueError) as exc:
                raise ValueError(f"gains.{design}.{f} is not one shape at every grid "
                                 f"point: {exc}") from None
            out[design][f] = stacked.reshape(shape + stacked.shape[1:])
    if any(set(s) != set(first) for s in structs):
        raise ValueError("the grid points do not have the same designs")
    return out


def write_mat(path, variables: Mapping) -> Path:
    """``variables`` as a MATLAB 5 file at ``path`` (atomically), 1-D arrays as columns."""
    from scipy.io import savemat
    for name in variables:
        matlab_name(name)
    return atomic_write(path, lambda fh: savemat(fh, dict(variables), oned_as="column"))
