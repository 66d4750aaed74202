"""Ensembles: the paper's numbers over many road realisations instead of one.

The paper reports each number for one road. :func:`ensemble` runs the study for road
seeds 0 .. N-1 (a sweep without grid axes) and gives, for every value of
:attr:`emseat_sym.runs.Run.paper_values`,

* the mean over the seeds and the 95 % confidence interval of that mean (Student's t
  with N-1 degrees of freedom) — the interval the report quotes as "mean ± half-width";
* the 2.5 % – 97.5 % percentile interval of the seeds' values — where one road
  realisation's number falls, which is the fair test of a number the paper got from a
  single road;
* whether the paper's value lies inside each.

Examples
--------
>>> row = EnsembleRow("r", "c", "acc_rms", 1.0, [0.9, 1.0, 1.1], 1.0)
>>> round(row.mean, 6), row.inside_ci, row.inside_percentile
(1.0, True, True)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from emseat_sym.params import Params
from emseat_sym.paramspec import shown
from emseat_sym.runs import RUNS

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
        """95 % t-interval of the mean (a point when n = 1)."""
        from scipy import stats
        if self.n < 2:
            return (self.mean, self.mean)
        half = float(stats.t.ppf(0.5 + LEVEL / 2, self.n - 1)
                     * np.std(self.finite, ddof=1) / np.sqrt(self.n))
        return (self.mean - half, self.mean + half)

    @property
    def percentile(self) -> tuple[float, float]:
        """2.5 % and 97.5 % percentiles of the seeds' values (linear interpolation)."""
        if not self.n:
            return (float("nan"), float("nan"))
        lo, hi = np.percentile(self.finite, [50 * (1 - LEVEL), 50 * (1 + LEVEL)])
        return (float(lo), float(hi))

    @property
    def inside_ci(self) -> bool:
        """Whether the paper's value lies in :attr:`ci`."""
        lo, hi = self.ci
        return bool(lo <= self.paper_value <= hi)

    @property
    def inside_percentile(self) -> bool:
        """Whether the paper's value lies in :attr:`percentile`."""
        lo, hi = self.percentile
        return bool(lo <= self.paper_value <= hi)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict for results files."""
        return {"run": self.run, "case": self.case, "measure": self.measure,
                "paper_value": self.paper_value, "n": self.n, "mean": self.mean,
                "ci95": list(self.ci), "percentile95": list(self.percentile),
                "inside_ci95": self.inside_ci, "inside_percentile95": self.inside_percentile,
                "seed0": self.seed0}


@dataclass(frozen=True)
class Ensemble:
    """The paper numbers over N seeds, and the sweep Dataset they come from."""

    seeds: tuple
    rows: tuple
    dataset: Any = field(repr=False, default=None)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict: seeds, level, interval definitions and every row."""
        return {"seeds": list(self.seeds), "level": LEVEL,
                "ci": "Student-t interval of the mean over seeds",
                "percentile": "2.5-97.5 % percentiles of the per-seed values",
                "rows": [r.to_dict() for r in self.rows]}


def ensemble(params: Params | None = None, seeds: Any = 20, workers: int | None = None,
             dask: Any = None, progress: bool = False, engine: str = "c") -> Ensemble:
    """Run the study for ``seeds`` (N means 0 .. N-1) and summarise every paper number.

    The controllers are those of ``params`` and each seed's road is ``params``' road
    with that seed, so seed 0 reproduces the single-seed study.
    """
    from emseat_sym.study.sweep import sweep
    ds = sweep(_seedless(params), grid={}, seeds=seeds, workers=workers, dask=dask,
               progress=progress, plots=False, engine=engine)
    seed_list = tuple(int(s) for s in ds["seed"].values)
    rows = []
    for run in RUNS.values():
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


def check_ensemble(params: Params | None, seeds: Any):
    """The sweep plan of :func:`ensemble`, checked (its seeds, its work against the
    limits) without running anything; a command calls it before its other work.

    Raises
    ------
    ParameterError
        On bad seeds; :class:`~emseat_sym.limits.WorkLimitError` on too much work.
    """
    from emseat_sym.limits import usable_cores
    from emseat_sym.study.sweep_grid import sweep_plan
    return sweep_plan(_seedless(params), {}, seeds=seeds, workers=usable_cores(),
                      what=f"seeds = {shown(seeds)}")


def _fmt(x: float | None) -> str:
    if x is None or not np.isfinite(x):
        return "—"
    return f"{x:.4g}"


def ensemble_table_md(ens: Ensemble) -> str:
    """The Markdown table of an ensemble for the report."""
    n = len(ens.seeds)
    head = ["run", "case", "measure", "paper value", "seed 0", f"mean ± 95 % CI (N = {n})",
            "paper in CI", "2.5–97.5 % of seeds", "paper in range"]
    lines = ["| " + " | ".join(head) + " |",
             "|" + "|".join(["---"] * 3 + ["---:"] * 3 + [":---:", "---:", ":---:"]) + "|"]
    for r in ens.rows:
        lo, hi = r.ci
        p_lo, p_hi = r.percentile
        cells = [RUNS[r.run].label, r.case, r.measure, _fmt(r.paper_value), _fmt(r.seed0),
                 f"{_fmt(r.mean)} ± {_fmt((hi - lo) / 2)}", "yes" if r.inside_ci else "no",
                 f"{_fmt(p_lo)} … {_fmt(p_hi)}", "yes" if r.inside_percentile else "no"]
        lines.append("| " + " | ".join(cells) + " |")
    note = (f"Mean over road seeds {ens.seeds[0]}–{ens.seeds[-1]} with the 95 % Student-t "
            f"interval of the mean, and the 2.5–97.5 % percentile range of the single "
            f"seeds (where one road's number falls).")
    return "\n".join(lines) + "\n\n" + note + "\n"


def write_ensemble(out_dir, ens: Ensemble) -> list:
    """Write ``ensemble.json`` and ``ensemble.md`` into ``out_dir``, each atomically."""
    import json
    from pathlib import Path

    from emseat_sym._atomic import atomic_write_bytes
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
