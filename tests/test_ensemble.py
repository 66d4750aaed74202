"""Ensembles: every paper number over road seeds, with intervals and the paper's place."""

import numpy as np
import pytest
from scipy import stats

from emseat_sym.runs import RUNS
from emseat_sym.study.ensemble import EnsembleRow, ensemble, ensemble_table_md

pytest.importorskip("xarray")


def test_row_statistics_by_hand():
    values = [1.2, 1.5, 1.1, 1.4, np.nan]
    row = EnsembleRow("r", "c", "m", 1.25, values, seed0=1.2)
    v = np.array(values[:4])
    half = stats.t.ppf(0.975, 3) * v.std(ddof=1) / 2.0
    assert row.n == 4 and row.mean == pytest.approx(v.mean(), rel=1e-15)
    assert row.ci == pytest.approx((v.mean() - half, v.mean() + half), rel=1e-12)
    # the prediction interval of one new seed: mean ± t s sqrt(1 + 1/n)
    pi = stats.t.ppf(0.975, 3) * v.std(ddof=1) * np.sqrt(1 + 1 / 4)
    assert row.prediction == pytest.approx((v.mean() - pi, v.mean() + pi), rel=1e-12)
    assert row.span == (1.1, 1.5)
    assert row.inside_ci and row.inside_prediction
    # 0.9 is outside the interval of the mean but a plausible single road
    near = EnsembleRow("r", "c", "m", 0.9, values)
    assert not near.inside_ci and near.inside_prediction
    assert not EnsembleRow("r", "c", "m", 2.5, values).inside_prediction
    one = EnsembleRow("r", "c", "m", 1.0, [1.0])
    assert one.ci == (1.0, 1.0) and one.inside_ci and one.inside_prediction is None
    assert all(np.isnan(one.prediction))


@pytest.fixture(scope="module")
def three_seeds_run():
    import contextlib
    import io
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        ens = ensemble(seeds=3, workers=1, progress=True)
    return ens, err.getvalue()


@pytest.fixture(scope="module")
def three_seeds(three_seeds_run):
    return three_seeds_run[0]


def test_progress_names_the_ensemble(three_seeds_run):
    err = three_seeds_run[1]
    assert "ensemble" in err and "sweep" not in err


def test_every_paper_number_is_summarised(three_seeds, paper_study):
    from emseat_sym.study.results import study_results
    single = study_results(paper_study)["runs"]
    expected = [(r.name, c, m) for r in RUNS.values() for c, ms in r.paper_values.items()
                for m in ms]
    assert [(r.run, r.case, r.measure) for r in three_seeds.rows] == expected
    ds = three_seeds.dataset
    for row in three_seeds.rows:
        assert row.paper_value == RUNS[row.run].paper_values[row.case][row.measure]
        # Seed 0 is the single-seed study.
        assert row.seed0 == pytest.approx(single[row.run][row.case][row.measure],
                                          rel=1e-12, abs=1e-15)
        per_seed = ds[row.measure].sel(law=row.run, case=row.case).values
        assert row.mean == pytest.approx(float(np.mean(per_seed)), rel=1e-12)
        lo, hi = row.ci
        assert lo < row.mean < hi
        # three values: the prediction interval is wider than their span and the CI,
        # so it holds seed 0's own value
        p_lo, p_hi = row.prediction
        assert p_lo < min(lo, per_seed.min()) and p_hi > max(hi, per_seed.max())
        assert p_lo <= row.seed0 <= p_hi and row.span == (per_seed.min(), per_seed.max())
    assert three_seeds.seeds == (0, 1, 2)


def test_table_has_a_line_per_number(three_seeds):
    text = ensemble_table_md(three_seeds)
    lines = [ln for ln in text.splitlines() if ln.startswith("| ")]
    assert len(lines) == 1 + len(three_seeds.rows)
    assert "mean ± 95 % CI of the mean (N = 3)" in lines[0]
    assert "95 % prediction interval, one seed" in lines[0]
    assert "prediction interval (PI), mean ± t·s·√(1 + 1/N)" in text
    d = three_seeds.to_dict()
    assert len(d["rows"]) == len(three_seeds.rows) and d["level"] == 0.95


def test_ensemble_files(three_seeds, tmp_path):
    import json
    from emseat_sym.study.ensemble import write_ensemble
    files = write_ensemble(tmp_path, three_seeds)
    assert [f.name for f in files] == ["ensemble.json", "ensemble.md"]
    data = json.loads((tmp_path / "ensemble.json").read_text())
    assert len(data["rows"]) == len(three_seeds.rows)
    assert "sqrt(1 + 1/n)" in data["prediction"] and "sqrt(n)" in data["ci"]
    for row, d in zip(three_seeds.rows, data["rows"]):
        assert d["prediction95"] == pytest.approx(list(row.prediction))
        assert d["inside_prediction95"] == row.inside_prediction
    assert (tmp_path / "ensemble.md").read_text().startswith("## Over 3 road seeds")
