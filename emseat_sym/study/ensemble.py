"""Ensembles: the paper's numbers over many road realisations instead of one.

The paper reports each number for one road. :func:`ensemble` runs the study for road
seeds 0 .. N-1 (a sweep without grid axes) and gives, for every value of
:attr:`emseat_sym.runs.Run.paper_values`,

* the mean over the seeds and the 95 % confidence interval of that mean,
  mean ± t·s/√N (Student's t with N − 1 degrees of freedom, s the seeds' standard
  deviation) — where the model's average over roads lies;
* the 95 % prediction interval for one new seed, mean ± t·s·√(1 + 1/N) — where the
  number of one further road realisation falls. The paper got each number from a single
  road, so this, not the interval of the mean, is the test of whether a paper number is
  consistent with the model;
* whether the paper's value lies inside each, and the smallest and largest seed value.

Examples
--------
>>> row = EnsembleRow("r", "c", "acc_rms", 1.0, [0.9, 1.0, 1.1], 1.0)
>>> round(row.mean, 6), row.inside_ci, row.inside_prediction
(1.0, True, True)
>>> [round(x, 3) for x in row.prediction]
[0.503, 1.497]
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from emseat_sym._atomic import atomic_write_bytes
from emseat_sym.limits import usable_cores
from emseat_sym.params import Params
from emseat_sym.paramspec import shown
from emseat_sym.runs import RUNS
from emseat_sym.study.sweep import sweep
from emseat_sym.study.sweep_grid import sweep_plan

__all__ = ["LEVEL", "EnsembleRow", "Ensemble", "ensemble", "check_ensemble",
           "ensemble_table_md", "write_ensemble"]

LEVEL = 0.95
"""Confidence level of both intervals."""


@dataclass(frozen=True)
class EnsembleRow:
    """One paper number over the seeds.

    Attributes
    ----------
    run, case, measure : str
    paper_value : float
    values : sequence of float
        The measure per seed (NaN where a run ended in contact).
    seed0 : float or None
        The value for seed 0 if it was among the seeds (the single-seed study's number).
    """

    run: str
    case: str
    measure: str
    paper_value: float
    values: Sequence[float]
    seed0: float | None = None

    @property
    def finite(self) -> np.ndarray:
        """The values of the seeds whose runs finished."""
        v = np.asarray(self.values, dtype=float)
        return v[np.isfinite(v)]

    @property
    def n(self) -> int:
        """Number of seeds with a value."""
        return int(self.finite.size)

    @property
    def mean(self) -> float:
        """Mean over the seeds."""
        return float(np.mean(self.finite)) if self.n else float("nan")

    @property
    def ci(self) -> tuple[float, float]:
        """95 % confidence interval of the mean, mean ± t·s/√n (a point when n = 1)."""
        if self.n < 2:
            return (self.mean, self.mean)
        half = self._t_half(1.0 / np.sqrt(self.n))
        return (self.mean - half, self.mean + half)

    def _t_half(self, factor: float) -> float:
        from scipy import stats
        return float(stats.t.ppf(0.5 + LEVEL / 2, self.n - 1)
                     * np.std(self.finite, ddof=1) * factor)

    @property
    def prediction(self) -> tuple[float, float]:
        """95 % prediction interval for one new seed, mean ± t·s·√(1 + 1/n)
        (NaN when n < 2: one value gives no spread)."""
        if self.n < 2:
            return (float("nan"), float("nan"))
        half = self._t_half(np.sqrt(1.0 + 1.0 / self.n))
        return (self.mean - half, self.mean + half)

    @property
    def span(self) -> tuple[float, float]:
        """The smallest and the largest value over the seeds."""
        if not self.n:
            return (float("nan"), float("nan"))
        return (float(self.finite.min()), float(self.finite.max()))

    @property
    def inside_ci(self) -> bool:
        """Whether the paper's value lies in :attr:`ci`."""
        lo, hi = self.ci
        return bool(lo <= self.paper_value <= hi)

    @property
    def inside_prediction(self) -> bool | None:
        """Whether the paper's value lies in :attr:`prediction` (None when n < 2)."""
        if self.n < 2:
            return None
        lo, hi = self.prediction
        return bool(lo <= self.paper_value <= hi)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict for results files."""
        return {"run": self.run, "case": self.case, "measure": self.measure,
                "paper_value": self.paper_value, "n": self.n, "mean": self.mean,
                "ci95": list(self.ci), "prediction95": list(self.prediction),
                "inside_ci95": self.inside_ci, "inside_prediction95": self.inside_prediction,
                "min": self.span[0], "max": self.span[1], "seed0": self.seed0}


@dataclass(frozen=True)
class Ensemble:
    """The paper numbers over N seeds, and the sweep Dataset they come from."""

    seeds: tuple
    rows: tuple
    dataset: Any = field(repr=False, default=None)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict: seeds, level, interval definitions and every row."""
        return {"seeds": list(self.seeds), "level": LEVEL,
                "ci": "confidence interval of the mean over the seeds: mean +- t s / sqrt(n)",
                "prediction": "prediction interval for one new seed: "
                              "mean +- t s sqrt(1 + 1/n)",
                "rows": [r.to_dict() for r in self.rows]}


def ensemble(params: Params | None = None, seeds: Any = 20, workers: int | None = None,
             dask: Any = None, progress: bool = False, engine: str = "c",
             actuator: Any = "ideal") -> Ensemble:
    """Run the study for ``seeds`` (N means 0 .. N-1) and summarise every paper number.

    The controllers are those of ``params`` and each seed's road is ``params``' road
    with that seed, so seed 0 reproduces the single-seed study. ``actuator`` drives every
    run (:func:`~emseat_sym.study.sweep.sweep`'s ``plant``); the paper numbers summarised
    are those of the runs it drives on the nominal plant.
    """
    ds = sweep(_seedless(params), grid={}, seeds=seeds, workers=workers, dask=dask,
               progress="ensemble" if progress else False, plots=False, engine=engine,
               plant=actuator)
    seed_list = tuple(int(s) for s in ds["seed"].values)
    rows = []
    swept = set(ds["law"].values.tolist())
    for run in RUNS.values():
        if run.name not in swept:
            continue
        for case, measures in run.paper_values.items():
            for measure, value in measures.items():
                v = ds[measure].sel(law=run.name, case=case).values.astype(float)
                seed0 = float(v[seed_list.index(0)]) if 0 in seed_list else None
                rows.append(EnsembleRow(run.name, case, measure, float(value),
                                        tuple(float(x) for x in v), seed0))
    return Ensemble(seeds=seed_list, rows=tuple(rows), dataset=ds)


def _seedless(params):
    """``params`` with the default road seed: the ensemble's seeds replace it."""
    if isinstance(params, Params):
        return params.with_overrides({"seed": 0})
    return params                            # the sweep names what is wrong with it


def check_ensemble(params: Params | None, seeds: Any, actuator: Any = "ideal"):
    """The sweep plan of :func:`ensemble`, checked (its seeds, its work against the
    limits) without running anything; a command calls it before its other work.

    Raises
    ------
    ParameterError
        On bad seeds; :class:`~emseat_sym.limits.WorkLimitError` on too much work.
    """
    return sweep_plan(_seedless(params), {}, seeds=seeds, workers=usable_cores(),
                      what=f"seeds = {shown(seeds)}", actuator=actuator)


def _fmt(x: float | None, digits: int = 4) -> str:
    if x is None or not np.isfinite(x):
        return "—"
    return f"{x:.{digits}g}"


def _interval(lo: float, hi: float) -> str:
    return "n/a (one seed)" if not np.isfinite(lo) else f"{_fmt(lo)} … {_fmt(hi)}"


def _yes(inside: bool | None) -> str:
    return "n/a" if inside is None else ("yes" if inside else "no")


def ensemble_table_md(ens: Ensemble) -> str:
    """The Markdown table of an ensemble for the report."""
    n = len(ens.seeds)
    head = ["run", "case", "measure", "paper value", "seed 0", "seeds min … max",
            f"mean ± 95 % CI of the mean (N = {n})", "paper in CI",
            "95 % prediction interval, one seed", "paper in PI"]
    lines = ["| " + " | ".join(head) + " |",
             "|" + "|".join(["---"] * 3 + ["---:"] * 4 + [":---:", "---:", ":---:"]) + "|"]
    for r in ens.rows:
        lo, hi = r.ci
        cells = [RUNS[r.run].label, r.case, r.measure, _fmt(r.paper_value), _fmt(r.seed0),
                 _interval(*r.span), f"{_fmt(r.mean)} ± {_fmt((hi - lo) / 2, 2)}",
                 _yes(r.inside_ci), _interval(*r.prediction), _yes(r.inside_prediction)]
        lines.append("| " + " | ".join(cells) + " |")
    note = (f"Over road seeds {ens.seeds[0]}–{ens.seeds[-1]} (N = {n}), s the seeds' "
            f"standard deviation and t the 97.5 % quantile of Student's t with N − 1 "
            f"degrees of freedom. The CI, mean ± t·s/√N, is where the model's average over "
            f"roads lies; the prediction interval (PI), mean ± t·s·√(1 + 1/N), is where the "
            f"number of one further road falls. The paper's numbers come from a single "
            f"road, so the PI is the test of whether one is consistent with the model; a "
            f"number outside the CI but inside the PI is what a single road's number "
            f"typically is.")
    return "\n".join(lines) + "\n\n" + note + "\n"


def write_ensemble(out_dir, ens: Ensemble) -> list:
    """Write ``ensemble.json`` and ``ensemble.md`` into ``out_dir``, each atomically."""
    import json
    from pathlib import Path

    out = Path(out_dir)
    def clean(x):
        if isinstance(x, dict):
            return {k: clean(v) for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return [clean(v) for v in x]
        return None if isinstance(x, float) and not np.isfinite(x) else x

    text = json.dumps(clean(ens.to_dict()), indent=2, allow_nan=False).encode()
    md = (f"## Over {len(ens.seeds)} road seeds\n\n" + ensemble_table_md(ens)).encode()
    return [atomic_write_bytes(out / "ensemble.json", text),
            atomic_write_bytes(out / "ensemble.md", md)]
