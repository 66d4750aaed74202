"""Names of the study's figures and readable labels of runs and cases, from the registry.

A figure file is named ``fig{n}_{kind}[_{run}][_{case}].png`` with ``n`` the paper's
figure number, or ``X`` for a figure the paper does not have; run and case names and the
paper's figure numbers come from :mod:`emseat_sym.runs`.

Examples
--------
>>> figure_name(10, "road")
'fig10_road.png'
>>> figure_name(None, "acc_psd", case="clean")
'figX_acc_psd_clean.png'
>>> sorted(FIGURE_SUFFIX.values())
['acc_s-acc_c', 'acc_s-dz_r', 'z_s-z_r']
>>> figure_caption("figX_acc_psd_clean.png")
'Seat acceleration PSD (Welch), 4–8 Hz band shaded, no disturbance (no counterpart in the paper)'
"""

from __future__ import annotations

import re
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

import emseat_sym.runs as registry
from emseat_sym.evaluation.frequency import TRANSMISSIBILITIES

__all__ = ["FIGURE_KINDS", "ROAD_FIGURE", "FIGURE_SUFFIX", "TRADEOFF_FIGURE", "COIL_TRACE",
           "COIL_FIGURE_KINDS", "actuator_figure_names",
           "run_label", "case_label", "figure_name", "bode_figure_name", "coil_figure_name",
           "is_paper_figure", "figure_caption"]

FIGURE_KINDS = ("road", "tracking", "acceleration", "currents", "acc_psd")
"""What a figure shows: the road, one run's tracking, the runs' accelerations, their
magnet currents, the acceleration spectra."""

ROAD_FIGURE = 10
"""The paper's figure number of the road excitation."""

FIGURE_SUFFIX: Mapping[str, str] = MappingProxyType({
    "acc_s/acc_c": "acc_s-acc_c", "z_s/z_r": "z_s-z_r", "acc_s/dz_r": "acc_s-dz_r"})
"""Transmissibility → part of its Bode figure's file name (``figX_bode_<suffix>``)."""

TRADEOFF_FIGURE = "figX_comfort_tradeoff.png"
"""The file name of the comfort trade-off figure."""

COIL_TRACE = "u_upper"
"""The trace that marks a run on coils (its upper coil's voltage, V): the runs that have
it get the coil figures."""

COIL_FIGURE_KINDS = ("currents", "voltages")
"""What the coil plant's own figures show per case (the counterpart of the paper's
Fig. 18 on R-L coils): the coil currents and the coil voltages."""


def run_label(name: str) -> str:
    """The registry label of run ``name``, or the name itself for a run not registered."""
    r = registry.RUNS.get(name)
    return name if r is None else r.label


def case_label(name: str) -> str:
    """The registry label of case ``name``, or the name itself."""
    c = registry.CASES.get(name)
    return name if c is None else c.label


def figure_name(number: int | None, kind: str, run: str | None = None,
                case: str | None = None) -> str:
    """The file name of a figure; ``number`` None for one the paper does not have.

    Examples
    --------
    >>> figure_name(18, "currents", case="clean")
    'fig18_currents_clean.png'
    """
    if kind not in FIGURE_KINDS:
        raise ValueError(f"figure kind {kind!r} is not one of {', '.join(FIGURE_KINDS)}")
    parts = [f"fig{'X' if number is None else int(number)}", kind]
    parts += [p for p in (run, case) if p]
    return "_".join(parts) + ".png"


def bode_figure_name(kind: str) -> str:
    """The file name of the Bode figure of transmissibility ``kind`` (``"z_s/z_r"``)."""
    return f"figX_bode_{FIGURE_SUFFIX[kind]}.png"


def coil_figure_name(kind: str, case: str) -> str:
    """The file name of the coil plant's figure of ``kind`` (:data:`COIL_FIGURE_KINDS`)
    in ``case``, numbered as the paper's currents figure (Fig. 18), whose currents it
    shows on the coils.

    Examples
    --------
    >>> coil_figure_name("voltages", "clean")
    'fig18_voltages_coil_clean.png'
    """
    if kind not in COIL_FIGURE_KINDS:
        raise ValueError(f"coil figure kind {kind!r} is not one of "
                         f"{', '.join(COIL_FIGURE_KINDS)}")
    number = next(c.paper_figures["currents"] for c in registry.CASES.values()
                  if "currents" in c.paper_figures)
    return f"fig{number}_{kind}_coil_{case}.png"


def actuator_figure_names(actuator) -> tuple[str, ...]:
    """The file names of the figures of a study on ``actuator``
    (:class:`~emseat_sym.system.actuator.Actuator`) beyond the common ones: per case, the
    coil currents and voltages when its traces hold coil voltages."""
    if COIL_TRACE not in actuator.trace_units:
        return ()
    return tuple(coil_figure_name(kind, case) for case in registry.CASES
                 for kind in COIL_FIGURE_KINDS)


_PAPER_RE = re.compile(r"^fig\d+_")


def is_paper_figure(name: str) -> bool:
    """Whether figure file ``name`` carries a paper figure number (``fig14_...``), that is,
    whether it redraws a figure of the paper; ``figX_...`` figures have no counterpart.

    Examples
    --------
    >>> is_paper_figure("fig14_acceleration_clean.png"), is_paper_figure(TRADEOFF_FIGURE)
    (True, False)
    """
    return bool(_PAPER_RE.match(Path(name).name))


def _figure_re() -> re.Pattern:
    # longest names first, so that a run whose name extends another's is matched whole
    def names(mapping):
        return "|".join(re.escape(n) for n in sorted(mapping, key=len, reverse=True))
    return re.compile(
        rf"^fig(?P<num>\d+|X)_(?P<what>{'|'.join(FIGURE_KINDS)})"
        rf"(?:_(?P<run>{names(registry.RUNS)}))?(?:_(?P<case>{names(registry.CASES)}))?$")


def _comfort_captions() -> dict:
    """Captions of the comfort figures (Bode plots, trade-off), by file stem."""
    clean = next(c for c in registry.CASES.values() if not c.disturbed)
    out = {Path(bode_figure_name(kind)).stem: (
        f"Bode magnitude and phase, {what.replace(' (1/s)', '')}: every run's sampled "
        "loop linearized about the equilibrium (lines), the H1 estimate from the traces "
        f"({clean.label}; dots, with its 95 % band), the ISO 2631-1 Wk weighting beneath")
        for kind, what in TRANSMISSIBILITIES.items()}
    out[Path(TRADEOFF_FIGURE).stem] = (
        "Comfort against suspension travel used and against tire dynamic load RMS, one "
        f"marker per run, {clean.label}")
    return out


def figure_caption(name: str) -> str:
    """A caption for a figure file named by :func:`figure_name` or a comfort figure.

    Unknown names are captioned by their stem, so any extra figure still gets a link.

    Examples
    --------
    >>> figure_caption("fig14_acceleration_clean.png")
    'Seat acceleration, passive and controlled, no disturbance (cf. paper Fig. 14)'
    >>> figure_caption("figX_comfort_tradeoff.png")[:46]
    'Comfort against suspension travel used and aga'
    """
    stem = Path(name).stem
    comfort = _comfort_captions()
    if stem in comfort:
        return comfort[stem] + " (no counterpart in the paper)"
    m = _figure_re().match(stem)
    if not m:
        return stem
    run = run_label(m["run"]) if m["run"] else None
    case = case_label(m["case"]) if m["case"] else None
    what = {
        "road": "Road excitation",
        "tracking": f"Seat displacement and target, {run}",
        "acceleration": f"Seat acceleration, {run_label(registry.REFERENCE_RUN)} and "
                        "controlled",
        "currents": "Magnet currents, upper and lower, per controller",
        "acc_psd": "Seat acceleration PSD (Welch), 4–8 Hz band shaded",
    }[m["what"]]
    text = what + (f", {case}" if case else "")
    ref = " (no counterpart in the paper)" if m["num"] == "X" else f" (cf. paper Fig. {m['num']})"
    return text + ref
