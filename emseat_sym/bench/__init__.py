"""Stage 8 — bench: the generated C against the other ways to run the same closed loop.

:mod:`~emseat_sym.bench.engines` holds the registry of engines,
:mod:`~emseat_sym.bench.batch` the batch of many runs, :mod:`~emseat_sym.bench.runner`
the timing (:func:`run_bench`), :mod:`~emseat_sym.bench.text` the table
(:func:`bench_text`) and :mod:`~emseat_sym.bench.machine` the record of the machine.
:mod:`~emseat_sym.bench.lanes_bench` times the lane engine against the threaded map,
:mod:`~emseat_sym.bench.process_bench` the commands a user waits for as whole
processes, :mod:`~emseat_sym.bench.sections` wires both into :func:`run_bench`, and
:mod:`~emseat_sym.bench.goals` holds the section names and the goals.
"""

from emseat_sym._lazy import lazy_exports

# Public names by the submodule that holds them, loaded on first use: the command line
# reads the section names (goals) for its help without importing the engines, which
# build closed loops from SymPy.
_FROM = {"batch": ("BATCH_OUTPUTS", "summary_function"),
         "engines": ("ENGINES", "FIXED_STEP_ENGINES", "Engine", "parse_engines"),
         "runner": ("AGREEMENT_TOL", "TARGETS", "run_bench"),
         "text": ("bench_text",)}

__all__ = ["ENGINES", "FIXED_STEP_ENGINES", "Engine", "AGREEMENT_TOL", "TARGETS",
           "BATCH_OUTPUTS", "parse_engines", "summary_function", "run_bench", "bench_text"]


__getattr__, __dir__ = lazy_exports(
    __name__, {name: f"{__name__}.{module}" for module, names in _FROM.items() for name in names},
    globals())
