"""emseat_sym — symbolic modelling and controller synthesis for an electromagnetic seat.

The user-facing names are re-exported here and loaded on first use, so that
``import emseat_sym`` costs no import of SymPy, CasADi, python-control or matplotlib:

>>> import emseat_sym
>>> p = emseat_sym.Params().with_overrides({"m_s": 75.0})
>>> p.vehicle.m_s
75.0
>>> list(emseat_sym.RUNS)[:4]
['passive', 'sfc', 'sfc_derived', 'ismc']

A study in a notebook::

    d = emseat_sym.derive()                 # model → linearize → design → verify
    study = emseat_sym.run_study(derivation=d)
    results = emseat_sym.study_results(study)
"""

from __future__ import annotations

from emseat_sym._lazy import lazy_exports

__version__ = "0.2.0"

# public name -> module that defines it
_EXPORTS = {
    # parameters and errors
    "Params": "emseat_sym.params",
    "field_info": "emseat_sym.params",
    "EmseatError": "emseat_sym.errors",
    "ParameterError": "emseat_sym.errors",
    "ContactError": "emseat_sym.errors",
    # the registry of runs and cases
    "RUNS": "emseat_sym.runs",
    "CASES": "emseat_sym.runs",
    "GAIN_SOURCES": "emseat_sym.runs",
    "get_run": "emseat_sym.runs",
    "find_run": "emseat_sym.runs",
    # symbolic stages
    "SYM": "emseat_sym.symbolic.symbols",
    "seat_subsystem": "emseat_sym.symbolic.model",
    "plant_rhs": "emseat_sym.symbolic.model",
    "force_law": "emseat_sym.symbolic.model",
    "coefficient_K": "emseat_sym.symbolic.model",
    "gaps": "emseat_sym.symbolic.model",
    "magnet_for_force": "emseat_sym.symbolic.model",
    "equations_of_motion": "emseat_sym.symbolic.model",
    "feedback_linearize": "emseat_sym.symbolic.linearize",
    "relative_degree": "emseat_sym.symbolic.linearize",
    "lie_derivative": "emseat_sym.symbolic.linearize",
    "Specs": "emseat_sym.symbolic.design",
    "spec_bounds": "emseat_sym.symbolic.design",
    "state_feedback": "emseat_sym.symbolic.design",
    "state_feedback_from_gains": "emseat_sym.symbolic.design",
    "second_order_poles": "emseat_sym.symbolic.design",
    "integral_sliding_mode": "emseat_sym.symbolic.design",
    "controller_law": "emseat_sym.symbolic.laws",
    "required_force": "emseat_sym.symbolic.laws",
    # derivation and verification
    "Derivation": "emseat_sym.derivation",
    "derive": "emseat_sym.derivation",
    "derivation_dict": "emseat_sym.derivation",
    "derivation_text": "emseat_sym.derivation",
    "verify": "emseat_sym.verify",
    "ranks": "emseat_sym.verify",
    "check_design": "emseat_sym.verify",
    "check_ismc": "emseat_sym.verify",
    "analytic_step_metrics": "emseat_sym.verify",
    # numbers: closed loop and compiled code
    "closed_loop": "emseat_sym.backends.closed_loop",
    "plant_system": "emseat_sym.backends.control_systems",
    "closed_loop_system": "emseat_sym.backends.control_systems",
    "linearized": "emseat_sym.backends.control_systems",
    "operating_point": "emseat_sym.backends.operating_point",
    "numpy_run": "emseat_sym.backends.closed_loop",
    "OUTPUT_NAMES": "emseat_sym.backends.loop_io",
    "build_function": "emseat_sym.toolchain.build",
    "find_compiler": "emseat_sym.toolchain.compiler",
    "default_cache_dir": "emseat_sym.cache",
    # the study
    "road_from_params": "emseat_sym.study.road",
    "build_simulator": "emseat_sym.study.simulate",
    "run_study": "emseat_sym.study.simulate",
    "study_results": "emseat_sym.study.results",
    "study_traces": "emseat_sym.study.results",
    "reproduce": "emseat_sym.study.reproduce",
    "sweep": "emseat_sym.study.sweep",
    "ensemble": "emseat_sym.study.ensemble",
    "load_sweep_toml": "emseat_sym.study.sweep_grid",
    "results_schema": "emseat_sym.study.schema",
    "mat_traces": "emseat_sym.study.files",
    # evaluation and reporting
    "measure_run": "emseat_sym.evaluation.metrics",
    "weighted_rms": "emseat_sym.evaluation.iso2631",
    "study_figures": "emseat_sym.reporting.plots",
    "save_figures": "emseat_sym.reporting.export",
    "render_report_md": "emseat_sym.reporting.report",
    "MEASURES": "emseat_sym.io.records",
    "comparison_rows": "emseat_sym.reporting.report",
    "figure_caption": "emseat_sym.reporting.names",
    "format_number": "emseat_sym.reporting.text",
    # embeddable C
    "controller_source": "emseat_sym.embedded",
    "write_generated": "emseat_sym.embedded",
}

__all__ = ["__version__", *_EXPORTS]


__getattr__, _ = lazy_exports(__name__, _EXPORTS, globals())


def __dir__():
    return sorted(__all__)
