"""emseat size: the search, its frontiers against gap, supply and copper, and --out."""

import contextlib
import csv
import io
import json

import pytest

from emseat_sym.cli import main
from emseat_sym.errors import ParameterError
from emseat_sym.params import Params
from emseat_sym.study.outdir import MARKER
from emseat_sym.study.sizing import size, winding_of
from emseat_sym.study.sizing_files import (candidate_header, candidate_rows, frontier_header,
                                           frontier_rows, parse_cell)

# More supply or copper cannot make the best reachable reduction worse; the search may
# miss the best design by its grid spacing (a fraction of a percentage point here).
RESOLUTION_PCT = 1.0

FILES = {"sizing.json", "sizing_candidates.csv", "sizing_frontier.csv", "sizing.md",
         "sizing_frontier_gap.png", "sizing_frontier_supply.png", MARKER}


@pytest.fixture(scope="module")
def sized(tmp_path_factory):
    """One quick search with both axes, written with --out; (stdout JSON, folder)."""
    out = tmp_path_factory.mktemp("size") / "sizing"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["size", "--quick", "--json", "--quiet", "--out", str(out)]) == 0
    return json.loads(buf.getvalue()), out


def _read_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], [[parse_cell(c) for c in r] for r in rows[1:]]


def test_search_respects_the_supply_current_and_budget(sized):
    r, _ = sized
    assert r["candidates"] and r["best"]["binds"] in ("voltage", "current", "gap", "none")
    assert r["budget_kg"] == 5.0 and r["V_bat_V"] == 48.0
    for row in r["candidates"] + r["axis_candidates"]:
        if row["feasible"]:
            assert row["voltage_max_V"] <= row["V_bat_V"] * (1 + 1e-9)
            assert row["current_max_A"] <= 5.0 + 1e-6
    assert r["best"] == r["candidates"][0] and not r["aim_met"]


def test_out_writes_every_file_and_the_manifest(sized):
    r, out = sized
    assert {p.name for p in out.iterdir()} == FILES
    manifest = json.loads((out / MARKER).read_text())
    assert set(manifest["files"]) == FILES - {MARKER} and manifest["run_id"] == r["run_id"]
    assert set(r["files"]) == FILES - {MARKER}
    on_disk = json.loads((out / "sizing.json").read_text())
    assert on_disk == {k: v for k, v in r.items() if k != "files"}
    for png in ("sizing_frontier_gap.png", "sizing_frontier_supply.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_tables_read_back_equal_to_the_json(sized):
    _, out = sized
    j = json.loads((out / "sizing.json").read_text())
    head, rows = _read_csv(out / "sizing_candidates.csv")
    assert head == candidate_header() and "gap_m [m]" in head and "R_ohm [ohm]" in head
    assert rows == candidate_rows(j)
    assert len(rows) == len(j["candidates"]) + len(j["axis_candidates"])
    head, rows = _read_csv(out / "sizing_frontier.csv")
    assert head == frontier_header() and "reduction_pct [%]" in head
    assert rows == frontier_rows(j)
    assert {r[0] for r in rows} == {"gap", "supply", "budget", "combined"}


def test_frontier_is_monotone_in_supply_and_copper(sized):
    r, _ = sized
    for key, level in (("supply_frontier", "V_bat_V"), ("budget_frontier", "budget_kg")):
        front = r[key]
        assert [f[level] for f in front] == sorted(f[level] for f in front)
        assert len(front) >= 2 and front[0][level] == r[level]
        red = [f["reduction_pct"] for f in front]
        assert None not in red
        for lo, hi in zip(red, red[1:]):
            assert hi >= lo - RESOLUTION_PCT, (key, red)
    everything = [f["reduction_pct"] for f in r["supply_frontier"] + r["budget_frontier"]]
    assert r["combined"]["reduction_pct"] >= max(everything) - RESOLUTION_PCT
    # the point at the search's own supply and budget is the search itself
    assert r["supply_frontier"][0]["reduction_pct"] == r["best"]["reduction_pct"]


def test_verdict_names_what_reaches_the_aim(sized):
    r, out = sized
    w = r["what_it_takes"]
    supplies = [f["V_bat_V"] for f in r["supply_frontier"]]
    reaching = [f["V_bat_V"] for f in r["supply_frontier"] if f["reduction_pct"] >= 50.0]
    assert w["supply_V"] == (min(reaching) if reaching else None)
    assert w["supply_V"] is None or w["supply_V"] in supplies[1:]
    md = (out / "sizing.md").read_text()
    assert w["verdict"] in md and "50 % aim" in md
    assert f"{r['best']['reduction_pct']:.1f} %" in w["verdict"]
    assert "![sizing_frontier_supply](sizing_frontier_supply.png)" in md


@pytest.mark.parametrize("bad, word", [
    (["--budget", "-1"], "--budget"), (["--budget", "lots"], "--budget"),
    (["--supplies", "48,-96"], "--supplies"), (["--supplies", "48,x"], "--supplies"),
    (["--budgets", "0"], "--budgets"), (["--format", "gif"], "--format"),
    (["--dpi", "many"], "--dpi"), (["--dpi", "5"], "--dpi"), (["--set", "V_bat=-1"], "V_bat"),
])
def test_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path, capsys, bad, word):
    out = tmp_path / "s"
    assert main(["size", "--quick", "--out", str(out), *bad]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and word in err
    assert list(tmp_path.iterdir()) == []


def test_out_refuses_a_folder_it_did_not_write(tmp_path, capsys):
    (tmp_path / "proj" / "src").mkdir(parents=True)
    assert main(["size", "--quick", "--out", str(tmp_path / "proj")]) == 2
    assert "was not written by emseat" in capsys.readouterr().err
    assert [p.name for p in tmp_path.iterdir()] == ["proj"]


def test_python_api_checks_before_writing(tmp_path):
    with pytest.raises(ParameterError, match="budget"):
        size(Params(), quick=True, budget=0.0)
    with pytest.raises(ParameterError, match="--supplies"):
        size(Params(), quick=True, supplies=[48.0, float("nan")], out_dir=tmp_path / "s")
    assert list(tmp_path.iterdir()) == []


def test_the_budget_and_the_axes_follow_the_arguments():
    r = size(Params(), quick=True, budget=7.5, supplies=(), budgets="10")
    assert r["budget_kg"] == 7.5 and r["best"]["copper_kg"] == 7.5
    assert r["supply_frontier"] == [] and r["combined"] is None
    front = r["budget_frontier"]
    assert [f["budget_kg"] for f in front] == [7.5, 10.0]
    assert front[1]["reduction_pct"] >= front[0]["reduction_pct"] - RESOLUTION_PCT
    assert all(c["copper_kg"] <= c["budget_kg"] for c in r["axis_candidates"])


def test_winding_scales_with_copper():
    w5, w10 = winding_of(0.01, Params(), 5.0), winding_of(0.01, Params(), 10.0)
    assert w10["R_ohm"] == pytest.approx(w5["R_ohm"] / 2)
