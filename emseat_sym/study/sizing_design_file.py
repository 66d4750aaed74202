"""A sized design as a file: ``design.json`` written by ``emseat size --out`` and read by
``emseat reproduce --design``.

The file holds what a workshop and an independent simulator need: the actuator type, the
point of its design axes and the hardware it gives (every field of the actuator's design,
or the coil's parameters), the law (its registry run and its gains at the parameters),
the supply and current limit, the limits with their values and the check over the road
seeds and with the pulse. :func:`load_design` checks a file and gives back the actuator,
the parameters and the run, so that a study runs on that hardware and law.

Examples
--------
>>> load_design("/nonexistent/design.json")
Traceback (most recent call last):
...
emseat_sym.errors.ParameterError: --design /nonexistent/design.json cannot be read: no such file
"""

from __future__ import annotations

import dataclasses
import json
import math
from fractions import Fraction
from pathlib import Path

import numpy as np

import emseat_sym.runs as registry
from emseat_sym.control.laws import get_law
from emseat_sym.errors import ParameterError
from emseat_sym.params import Params
from emseat_sym.study.sizing_space import SPACES

__all__ = ["DESIGN_FORMAT", "design_record", "write_design", "load_design"]

DESIGN_FORMAT = "emseat-design/1"
"""The ``format`` field of a design file."""

_PARAM_KEYS = ("gap_total", "z0", "z0_unloaded", "K", "resistance", "R_coil", "i_bias",
               "V_bat", "i_max", "ismc_pole_re", "ismc_pole_im")


def _plain(x):
    """``x`` as JSON: numbers as floats, arrays as lists, expressions as text."""
    if isinstance(x, bool) or x is None or isinstance(x, str):
        return x
    if isinstance(x, (int, float, Fraction, np.floating, np.integer)):
        v = float(x)
        return v if math.isfinite(v) else None
    if isinstance(x, np.ndarray):
        return _plain(x.tolist())
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if dataclasses.is_dataclass(x):
        return {f.name: _plain(getattr(x, f.name)) for f in dataclasses.fields(x)}
    try:
        return float(x)
    except (TypeError, ValueError):
        return str(x)


def _gains(run: str, params: Params) -> dict:
    r = registry.get_run(run)
    design = get_law(r.law).designs(params).get(r.design) if r.design else None
    if design is None:
        return {"derived": f"the paper's design of {r.design or run} at these parameters "
                           f"(emseat derive)"}
    return _plain(design)


def design_record(check: dict, base: Params) -> dict:
    """The design file's object for one checked design (a ``checked`` entry of
    :func:`~emseat_sym.study.sizing_types.size_types`) at the search's parameters."""
    act, p, copper = SPACES[check["type"]].candidate(check["design"], base)
    hw = getattr(act, "design", None)
    hardware = hw.to_dict() if hw is not None else {k: _plain(p.to_dict().get(k))
                                                    for k in _PARAM_KEYS}
    return {"format": DESIGN_FORMAT, "actuator": check["type"],
            "geometry": dict(check["design"]), "hardware": hardware,
            "copper_kg": copper,
            "supply": {"V_bat_V": p.magnet.V_bat, "i_max_A": p.magnet.i_max},
            "law": {"run": check["law"], "label": registry.get_run(check["law"]).label,
                    "gains": _gains(check["law"], p)},
            "limits": check["limits"], "pulse_limits": check["pulse_limits"],
            "check": {k: check[k] for k in (
                "seeds", "reduction_passive_mean_pct", "reduction_conventional_mean_pct",
                "reduction_passive_min_pct", "seeds_aim_holds", "seeds_within_limits",
                "power_W", "binds", "pulse_contact", "aim_met")}}


def write_design(path, check: dict, base: Params) -> Path:
    """Write :func:`design_record` to ``path`` (JSON)."""
    path = Path(path)
    path.write_text(json.dumps(design_record(check, base), indent=2) + "\n")
    return path


def load_design(path, params: Params | None = None):
    """``(actuator, params, run)`` of the design file ``path``: the hardware as the
    actuator (or the coil's parameters), the supply and current limit put into
    ``params`` (default the paper's), and the law's registry run.

    Raises
    ------
    ParameterError
        One line naming what is wrong: an unreadable file, not a design file, an unknown
        actuator type or run, or a geometry that is not the type's axes.
    """
    where = f"--design {path}"
    try:
        obj = json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise ParameterError(f"{where} cannot be read: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ParameterError(f"{where} cannot be read: {exc.__class__.__name__}") from None
    except json.JSONDecodeError as exc:
        raise ParameterError(f"{where} is not JSON (line {exc.lineno}); give the "
                             f"design.json that emseat size --out writes") from None
    if not isinstance(obj, dict) or obj.get("format") != DESIGN_FORMAT:
        raise ParameterError(f"{where} is not a design file (format {DESIGN_FORMAT!r}); "
                             f"give the design.json that emseat size --out writes")
    kind = obj.get("actuator")
    if kind not in SPACES:
        raise ParameterError(f"{where}: actuator {kind!r} is not allowed; choose one of "
                             f"{', '.join(SPACES)}")
    law = obj.get("law", {}).get("run") if isinstance(obj.get("law"), dict) else None
    if law not in SPACES[kind].laws:
        raise ParameterError(f"{where}: law run {law!r} is not allowed on {kind}; choose "
                             f"one of {', '.join(SPACES[kind].laws)}")
    geometry = obj.get("geometry")
    axes = [a.name for a in SPACES[kind].axes]
    if not isinstance(geometry, dict) or sorted(geometry) != sorted(axes) or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            and v > 0 for v in geometry.values()):
        raise ParameterError(f"{where}: geometry must give {', '.join(axes)} as positive "
                             f"numbers")
    supply = obj.get("supply") if isinstance(obj.get("supply"), dict) else {}
    base = Params() if params is None else params
    try:
        base = base.with_overrides({"V_bat": supply.get("V_bat_V", base.magnet.V_bat),
                                    "i_max": supply.get("i_max_A", base.magnet.i_max)})
        act, p, _ = SPACES[kind].candidate(geometry, base)
    except ParameterError as exc:
        raise ParameterError(f"{where}: {exc}") from None
    return act, p, law
