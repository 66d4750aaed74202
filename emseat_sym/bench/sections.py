"""The sections :func:`emseat_sym.bench.runner.run_bench` adds to the engines and the batch.

:func:`process_sections` runs the whole-process timings of
:mod:`~emseat_sym.bench.process_bench` that were selected; :func:`lanes_section` the
single run, threaded ``map`` and lane engine of :mod:`~emseat_sym.bench.lanes_bench` on
the bench's closed loop, at the widths of :data:`LANE_WIDTHS` (the default width only
with ``quick``).
"""

from __future__ import annotations

from emseat_sym.backends.closed_loop import ClosedLoop
from emseat_sym.backends.lanes import DEFAULT_WIDTH
from emseat_sym.bench.derive_bench import changed_section
from emseat_sym.bench.goals import QUICK
from emseat_sym.bench.lanes_bench import lanes_bench
from emseat_sym.bench.process_bench import (codegen_section, cold_section, derive_section,
                                            import_section, retune_section, study_section,
                                            whatif_section)
from emseat_sym.params import Params
from emseat_sym.progress import say

__all__ = ["LANE_WIDTHS", "LANE_RUNS", "DERIVE_REPEAT", "STUDY_COLD", "STUDY_WARM",
           "IMPORT_REPEAT", "WHATIF_REPEAT", "COLD_REPEAT", "RETUNE_REPEAT", "CODEGEN_REPEAT",
           "process_sections", "lanes_section"]

LANE_WIDTHS = (2, 4, 8)
"""Lane widths the default bench compares with the threaded map."""

LANE_RUNS = 256
"""Scenarios per batch in the lanes section (threaded map and lanes alike)."""

DERIVE_REPEAT, STUDY_COLD, STUDY_WARM, IMPORT_REPEAT = 3, 2, 3, 5
"""Whole-process runs of the default bench: derive uncached and cached 3 each, the study
2 cold and 3 warm, the import 5."""

WHATIF_REPEAT, COLD_REPEAT, RETUNE_REPEAT, CODEGEN_REPEAT = 2, 2, 2, 2
"""Whole-process runs of the named sections: 2 each of the exact repeat, the changed
parameter and the new seed after one study; 2 fresh-cache studies, each with its repeat;
2 retuned sweeps over new grid points, each with its repeat; 2 codegens after one
derive."""


def process_sections(chosen, quick: bool, progress: bool) -> dict:
    """``{"import", "derive", "study", "whatif", "cold", "retune", "codegen"}`` results
    for those of
    ``chosen`` (``derive`` with ``changed``:
    :func:`~emseat_sym.bench.derive_bench.changed_section`)."""
    out = {}
    if "import" in chosen:
        n = QUICK["import_repeat"] if quick else IMPORT_REPEAT
        say(progress, f"  import emseat_sym, {n} fresh interpreters ...")
        out["import"] = import_section(n)
    if "derive" in chosen:
        n = QUICK["derive_repeat"] if quick else DERIVE_REPEAT
        say(progress, f"  emseat derive, {n} uncached and {n} cached; then {n} with a new "
                      f"m_s and {n} with a new zeta ...")
        out["derive"] = {**derive_section(n), "changed": changed_section(n)}
    if "study" in chosen:
        cold = QUICK["study_cold"] if quick else STUDY_COLD
        warm = QUICK["study_warm"] if quick else STUDY_WARM
        say(progress, f"  emseat reproduce, {cold} cold and {warm} warm ...")
        out["study"] = study_section(cold, warm)
    if "whatif" in chosen:
        n = QUICK["whatif_repeat"] if quick else WHATIF_REPEAT
        say(progress, f"  emseat reproduce after a study: {n} exact repeats, {n} with a "
                      f"changed parameter, {n} with a new seed ...")
        out["whatif"] = whatif_section(n)
    if "cold" in chosen:
        n = QUICK["cold_repeat"] if quick else COLD_REPEAT
        say(progress, f"  emseat reproduce on a fresh cache and again, {n} each ...")
        out["cold"] = cold_section(n)
    if "retune" in chosen:
        n = QUICK["retune_repeat"] if quick else RETUNE_REPEAT
        say(progress, f"  emseat sweep --retune after one: {n} over two new m_s values, "
                      f"each again ...")
        out["retune"] = retune_section(n)
    if "codegen" in chosen:
        n = QUICK["codegen_repeat"] if quick else CODEGEN_REPEAT
        say(progress, f"  emseat codegen after a derive, {n} times ...")
        out["codegen"] = codegen_section(n)
    return out


def lanes_section(params: Params, cl: ClosedLoop, quick: bool, repeat: int,
                  progress: bool, runs: int = LANE_RUNS) -> dict:
    """:func:`~emseat_sym.bench.lanes_bench.lanes_bench` of ``cl`` at the bench's widths."""
    widths = (DEFAULT_WIDTH,) if quick else LANE_WIDTHS
    return lanes_bench(params, widths=widths, runs=runs,
                       repeat=min(repeat, QUICK["lane_repeat"]) if quick else repeat,
                       progress=progress, cl=cl)
