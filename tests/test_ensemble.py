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
    assert row.percentile == pytest.approx(tuple(np.percentile(v, [2.5, 97.5])))
    assert row.inside_ci and row.inside_percentile
    assert not EnsembleRow("r", "c", "m", 2.0, values).inside_percentile
    one = EnsembleRow("r", "c", "m", 1.0, [1.0])
    assert one.ci == (1.0, 1.0) and one.inside_ci


@pytest.fixture(scope="module")
def three_seeds():
    return ensemble(seeds=3, workers=1)


def test_every_paper_number_is_summarised(three_seeds, paper_study):
    from emseat_sym.study.simulate import study_results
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
        p_lo, p_hi = row.percentile
        assert p_lo >= per_seed.min() and p_hi <= per_seed.max()
    assert three_seeds.seeds == (0, 1, 2)


def test_table_has_a_line_per_number(three_seeds):
    text = ensemble_table_md(three_seeds)
    lines = [ln for ln in text.splitlines() if ln.startswith("| ")]
    assert len(lines) == 1 + len(three_seeds.rows)
    assert "mean ± 95 % CI (N = 3)" in lines[0]
    d = three_seeds.to_dict()
    assert len(d["rows"]) == len(three_seeds.rows) and d["level"] == 0.95


def test_ensemble_files(three_seeds, tmp_path):
    import json
    from emseat_sym.study.ensemble import write_ensemble
    files = write_ensemble(tmp_path, three_seeds)
    assert [f.name for f in files] == ["ensemble.json", "ensemble.md"]
    data = json.loads((tmp_path / "ensemble.json").read_text())
    assert len(data["rows"]) == len(three_seeds.rows)
    assert (tmp_path / "ensemble.md").read_text().startswith("## Over 3 road seeds")
