"""Whole-process timings of ``emseat derive`` with a changed parameter value.

After one ``emseat derive`` with the paper's values on an empty cache folder (timed as
``first``), each run changes one value that no earlier run used, so neither the printed
output nor the derivation is in the cache:

- ``plant``: the seat mass m_s (it reaches the boundary layer's switching gain and the
  paper verdict's simulation, none of the checked loops);
- ``design``: the damping ratio ζ (the derived gains and the loops checked with them,
  which python-control checks anew).

The parametric derivation (:mod:`emseat_sym.parametric`) makes both a substitution into
the laws derived for the first run.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from emseat_sym.bench.process_bench import summarise, time_command
from emseat_sym.cache import CACHE_ENV_VAR

__all__ = ["changed_section"]

_CLI = ["-m", "emseat_sym.cli", "derive"]


def changed_section(repeat: int = 3, runner=time_command) -> dict:
    """``emseat derive`` on an empty cache, then ``repeat`` runs with a new m_s and
    ``repeat`` with a new ζ on that cache.

    Returns
    -------
    dict
        ``{"command", "first", "plant", "design"}``, the last three summaries
        (:func:`~emseat_sym.bench.process_bench.summarise`).
    """
    with tempfile.TemporaryDirectory(prefix="emseat-bench-") as tmp:
        env = {CACHE_ENV_VAR: str(Path(tmp, "cache"))}
        first = [runner(_CLI, env)]
        plant = [runner([*_CLI, "--set", f"m_s={79.0 - 0.5 * k:g}"], env)
                 for k in range(repeat)]
        design = [runner([*_CLI, "--set", f"zeta={0.76 + 0.01 * k:g}"], env)
                  for k in range(repeat)]
    return {"command": "emseat derive --set m_s=... / --set zeta=... after emseat derive",
            "first": summarise(first), "plant": summarise(plant),
            "design": summarise(design)}
