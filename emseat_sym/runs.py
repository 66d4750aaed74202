"""The registry of runs and cases: the one place where their names are spelled.

A *run* is one controller with one source of gains, driven over the study's road; a
*case* is the road with or without the seat's pulse disturbance (Sec. 4.2). Every other
part of the toolkit — the derivation's laws, the closed-loop C, the embeddable C
initialisers, the results file, the report, the figures, the benchmark and the command
line — reads the names, labels, colours and gain sources from here, so that a new run is
one new entry in :data:`RUNS`.

Examples
--------
>>> list(RUNS)[:4]
['passive', 'sfc', 'sfc_derived', 'ismc']
>>> [r.name for r in ideal_runs()][:4]
['passive', 'sfc', 'sfc_derived', 'ismc']
>>> RUNS["sfc"].gains, RUNS["sfc_derived"].gains
('paper', 'derived')
>>> REFERENCE_RUN
'passive'
>>> [r.name for r in paper_runs()]
['passive', 'sfc', 'ismc']
>>> list(CASES)
['clean', 'disturbed']
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

from emseat_sym.errors import registry_entry

__all__ = [
    "WK_OPTIMAL",
    "CONVENTIONAL",
    "LAW_SKYHOOK",
    "LAW_H2",
    "LAW_SFC_INTEGRAL",
    "LAW_ISMC_BOUNDARY",
    "LAW_ISMC_ANTIWINDUP",
    "LAW_SFC_LOWPASS",
    "GainSource",
    "LAW_PASSIVE",
    "LAW_SFC",
    "LAW_ISMC",
    "DERIVED_GAINS",
    "PAPER_GAINS",
    "GAIN_SOURCES",
    "Run",
    "RUNS",
    "REFERENCE_RUN",
    "BENCH_RUN",
    "CONVENTIONAL_RUN",
    "COMFORT_RUNS",
    "TRACKING_RUN",
    "COIL_TRACKING_RUN",
    "Case",
    "CASES",
    "run_names",
    "get_run",
    "find_run",
    "paper_runs",
    "controlled_runs",
    "DRIVE_CURRENT",
    "DRIVE_BIAS",
    "DRIVE_VOLTAGE",
    "ideal_runs",
    "run_cases",
]


def _frozen(d: Mapping) -> Mapping:
    return MappingProxyType({k: _frozen(v) if isinstance(v, Mapping) else v
                             for k, v in d.items()})


@dataclass(frozen=True)
class GainSource:
    """Where a run's design values come from.

    Attributes
    ----------
    name : str
        ``paper`` (the values the paper prints) or ``derived`` (what the toolkit derives
        from the specs, ζ and ωn).
    label : str
        Short description for reports.
    c_initializer : str
        Name of the embeddable C initialiser that carries these values.
    c_doc : str
        Its documentation comment (``{zeta}`` and ``{wn}`` are filled in).
    """

    name: str
    label: str
    c_initializer: str
    c_doc: str = ""


WK_OPTIMAL = "wk_optimal"
"""Plant override value (:attr:`Run.plant`): the Wk-optimal value, found at study time."""

CONVENTIONAL = "conventional"
"""Plant override value (:attr:`Run.plant`): the conventional seat's value (``k_s`` and
``c_s`` of a levelled seat at 1.2 Hz with ζ = 0.65,
:func:`emseat_sym.study.baselines.conventional_seat`)."""

LAW_SKYHOOK = "skyhook_soft"
"""Law family: negative-stiffness softening and skyhook damping from seat sensors."""

LAW_H2 = "h2_lqg"
"""Law family: the frequency-weighted H2 / LQG comfort law from seat sensors."""

LAW_SFC_INTEGRAL = "sfc_integral"
"""Law family: state feedback with the error integral (LQI-like, three poles)."""

LAW_ISMC_BOUNDARY = "ismc_boundary"
"""Law family: integral sliding mode with ε above the disturbance bound and sat(s/φ)."""

LAW_ISMC_ANTIWINDUP = "ismc_antiwindup"
"""Law family: the paper's integral sliding mode with the integral held in saturation."""

LAW_SFC_LOWPASS = "sfc_lowpass"
"""Law family: state feedback towards a low-passed body displacement, y_d = LP(z_c)."""

LAW_PASSIVE = "passive"
"""Law family: no current (Eq. 1)."""

LAW_SFC = "sfc"
"""Law family: state feedback through the linearizing current law (Eq. 26, 27)."""

LAW_ISMC = "ismc"
"""Law family: integral sliding mode through the linearizing current law (Eq. 47, 27)."""

DERIVED_GAINS = "derived"
"""Gain source: what the toolkit derives from the specs, ζ and ωn."""

PAPER_GAINS = "paper"
"""Gain source: the values the paper prints."""

GAIN_SOURCES: Mapping[str, GainSource] = MappingProxyType({
    DERIVED_GAINS: GainSource(
        DERIVED_GAINS, "derived from zeta, wn (Eq. 28-31)", "EMSEAT_PARAMS_DERIVED",
        "Initializer with the paper's parameters and the derived gains (state feedback "
        "from zeta = {zeta:g}, wn = {wn:g} rad/s, Eq. 30-33)."),
    PAPER_GAINS: GainSource(
        PAPER_GAINS, "as printed in Eq. 34", "EMSEAT_PARAMS_PAPER",
        "The same with the state-feedback gains printed in the paper (Eq. 34)."),
})
"""The gain sources, the derived one first (it is the embeddable C's default)."""


@dataclass(frozen=True)
class Run:
    """One entry of the registry.

    Attributes
    ----------
    name : str
        Key in ``results.json``, on the command line, in figure and trace names.
    label : str
        Readable name for tables and legends.
    color : str
        Matplotlib colour of its traces.
    law : str
        Law family: ``passive`` (no current, Eq. 1), ``sfc`` (state feedback, Eq. 26)
        or ``ismc`` (integral sliding mode, Eq. 47). Each family is one function of the
        embeddable C.
    gains : str or None
        Key of :data:`GAIN_SOURCES` for the state-feedback gains, None without gains.
    design : str or None
        Which design of the derivation gives the law's v: ``paper`` or ``derived``
        (state feedback) or ``sliding_mode``; None for the passive seat.
    integral : bool
        Whether the law carries the error integral ξ (Eq. 36).
    paper_figures : mapping of str to mapping of str to int
        The paper's figure numbers this run's traces appear in, by kind and case
        (``{"tracking": {"clean": 12}}``).
    paper_values : mapping
        What the paper prints for this run: case → measure → value (Sec. 5.1, 5.2).
    drive : str
        How the law drives the coils: ``current`` (an ideal current source; on the coil
        plant the same law behind an inner current loop, the cascade), ``bias`` (both
        magnets at i0 ± i_c for the law's force) or ``voltage`` (the relative-degree-3
        voltage law). On the ideal-current plant every run is the current law of its
        family and design (a coil drive reduces to the law it is built on); the drives
        differ on the coil plant.
    plant : mapping of str to float or str
        Overrides of the plant's parameter vector for this run (names of
        :data:`~emseat_sym.params.VECTOR_NAMES`); the value :data:`WK_OPTIMAL` means
        "found at study time" (for ``c_s``: the damping minimising the Wk-weighted RMS on
        the study's road), :data:`CONVENTIONAL` "the conventional seat's". The
        controller keeps the nominal parameters.
    cases : tuple of str
        The cases of :data:`CASES` the study runs it in (empty: every case).
    """

    name: str
    label: str
    color: str
    law: str
    gains: str | None = None
    design: str | None = None
    integral: bool = False
    paper_figures: Mapping = field(default_factory=dict)
    paper_values: Mapping = field(default_factory=dict)
    drive: str = "current"
    plant: Mapping = field(default_factory=dict)
    cases: tuple = ()

    @property
    def in_paper(self) -> bool:
        """Whether the paper shows this run (its figures and numbers)."""
        return bool(self.paper_figures or self.paper_values)

    @property
    def controlled(self) -> bool:
        """Whether the run commands any current."""
        return self.design is not None


RUNS: Mapping[str, Run] = MappingProxyType({r.name: r for r in (
    Run("passive", "passive", "0.55", law=LAW_PASSIVE,
        paper_values=_frozen({"clean": {"acc_rms": 1.438585}})),
    # The paper's state-feedback figures and numbers come from the gains it prints
    # (Eq. 34), so this run uses them and is the one compared with the paper.
    Run("sfc", "state feedback (Eq. 34 gains)", "tab:blue", law=LAW_SFC, gains=PAPER_GAINS,
        design=PAPER_GAINS,
        paper_figures=_frozen({"tracking": {"clean": 12, "disturbed": 15}}),
        paper_values=_frozen({"clean": {
            "acc_rms": 0.426445, "acc_reduction_pct": 70.4, "err_mean": -1.85848e-5,
            "err_var": 4.59371e-6, "energy_J_per_h": 174000.0}})),
    Run("sfc_derived", "state feedback (derived gains)", "tab:purple", law=LAW_SFC,
        gains=DERIVED_GAINS, design=DERIVED_GAINS),
    Run("ismc", "integral sliding mode", "tab:red", law=LAW_ISMC, gains=DERIVED_GAINS,
        design="sliding_mode", integral=True,
        paper_figures=_frozen({"tracking": {"clean": 13, "disturbed": 16}}),
        paper_values=_frozen({"clean": {
            "acc_rms": 0.478052, "acc_reduction_pct": 66.8, "err_mean": -1.5e-5,
            "err_var": 3.04127e-6, "energy_J_per_h": 176640.0}})),
    # Coil-aware drives: they need the coil plant (emseat reproduce --plant coil).
    Run("ismc_bias", "integral sliding mode, bias-current drive", "tab:olive",
        law=LAW_ISMC, gains=DERIVED_GAINS, design="sliding_mode", integral=True,
        drive="bias"),
    Run("sfc_voltage", "state feedback, voltage input (relative degree 3)", "tab:pink",
        law=LAW_SFC, gains=DERIVED_GAINS, design=DERIVED_GAINS, drive="voltage"),
    # Fair baselines and stronger laws (emseat_sym.symbolic.laws_extra); their law
    # families are not the embeddable C's, so the embeddable controller is unchanged.
    Run("passive_tuned", "passive, Wk-optimal damping", "0.3", law=LAW_PASSIVE,
        plant=_frozen({"c_s": WK_OPTIMAL})),
    Run("sfc_integral", "state feedback with integral", "tab:green",
        law=LAW_SFC_INTEGRAL, gains=DERIVED_GAINS, design="integral_state_feedback",
        integral=True),
    Run("ismc_boundary", "sliding mode, boundary layer", "tab:orange",
        law=LAW_ISMC_BOUNDARY, gains=DERIVED_GAINS, design="boundary_layer", integral=True),
    Run("ismc_antiwindup", "sliding mode with anti-windup", "tab:brown",
        law=LAW_ISMC_ANTIWINDUP, gains=DERIVED_GAINS, design="sliding_mode", integral=True),
    Run("sfc_lowpass", "state feedback, low-passed target", "tab:cyan",
        law=LAW_SFC_LOWPASS, gains=DERIVED_GAINS, design=DERIVED_GAINS),
    # A seat as sold (soft, well damped, levelled) and a law from sensors a seat carries.
    Run("conventional", "conventional seat (1.2 Hz, zeta = 0.65)", "0.75", law=LAW_PASSIVE,
        plant=_frozen({"k_s": CONVENTIONAL, "c_s": CONVENTIONAL}),
        # the 800 N pulse on its 4.5 kN/m spring is a 0.18 m deflection: it would sit on
        # a magnet (or, on a real seat, on its end stop); judged on the road alone
        cases=("clean",)),
    Run("skyhook", "softening + skyhook (seat sensors)", "teal", law=LAW_SKYHOOK,
        design="softening_skyhook"),
    # The Wk-weighted H2 / LQG law with a Kalman filter on the same sensors.
    Run("h2_lqg", "H2 / LQG, Wk-weighted (seat sensors)", "darkgoldenrod", law=LAW_H2,
        design="wk_lqg"),
)})
"""Every run, in report order."""

REFERENCE_RUN = "passive"
"""The run that reductions are measured against."""

BENCH_RUN = "ismc"
"""The run ``emseat bench`` times (the paper's preferred controller)."""

CONVENTIONAL_RUN = "conventional"
"""The conventional seat, the second baseline of the sizing's aim."""

COMFORT_RUNS = ("skyhook", "h2_lqg")
"""The comfort laws from the sensors a seat carries, tried on every actuator the sizing
sizes."""

TRACKING_RUN = BENCH_RUN
"""The paper's preferred tracking law, as the sizing tries it on the composed actuators."""

COIL_TRACKING_RUN = "ismc_bias"
"""The paper's tracking law through the reluctance coils' bias-current drive."""


@dataclass(frozen=True)
class Case:
    """One of the study's road cases.

    Attributes
    ----------
    name : str
    label : str
    disturbed : bool
        Whether the pulse force of Sec. 4.2 acts on the seat.
    paper_figures : mapping of str to int
        The paper's figure numbers of this case by kind (``acceleration``, ``currents``).
    """

    name: str
    label: str
    disturbed: bool
    paper_figures: Mapping = field(default_factory=dict)


CASES: Mapping[str, Case] = MappingProxyType({c.name: c for c in (
    Case("clean", "no disturbance", False,
         _frozen({"acceleration": 14, "currents": 18})),
    Case("disturbed", "with disturbance", True, _frozen({"acceleration": 17})),
)})
"""The cases, undisturbed first."""


DRIVE_CURRENT = "current"
"""Drive of the runs whose currents the ideal-current plant carries as they are."""

DRIVE_BIAS = "bias"
"""Drive: both magnets at i0 ± i_c for the law's force (the differential drive)."""

DRIVE_VOLTAGE = "voltage"
"""Drive: the relative-degree-3 law with the coil voltage as input."""


def run_cases(run: Run) -> tuple[str, ...]:
    """The case names a study runs ``run`` in (:attr:`Run.cases`, default every case)."""
    return tuple(run.cases) if run.cases else tuple(CASES)


def ideal_runs() -> tuple[Run, ...]:
    """The runs with the ideal current drive (those the feasibility audit judges)."""
    return tuple(r for r in RUNS.values() if r.drive == DRIVE_CURRENT)


def run_names() -> tuple[str, ...]:
    """All run names in report order."""
    return tuple(RUNS)


def get_run(name: str) -> Run:
    """The registry entry ``name``, or a ParameterError naming the allowed runs."""
    return registry_entry(RUNS, name, "run")


def find_run(law: str, gains: str | None = None) -> Run:
    """The first run of law family ``law`` (with gain source ``gains``, if given)."""
    for r in RUNS.values():
        if r.law == law and (gains is None or r.gains == gains):
            return r
    raise LookupError(f"no run with law {law!r} and gains {gains!r}")


def paper_runs() -> tuple[Run, ...]:
    """The runs the paper shows (the reference first)."""
    return tuple(r for r in RUNS.values() if r.in_paper)


def controlled_runs() -> tuple[Run, ...]:
    """The runs that command current."""
    return tuple(r for r in RUNS.values() if r.controlled)
