"""A writer registered from outside the package adds its file to every study's staged,
manifested output, beside the built-in files."""

import json

import pytest

from emseat_sym.params import Params
from emseat_sym.study import writers as W


@pytest.fixture
def runs_csv_writer():
    def write(path, out):
        rows = [f"{run},{case},{m['acc_rms']!r}" for run, cases in out.results["runs"].items()
                for case, m in cases.items()]
        path.write_text("run,case,acc_rms [m/s^2]\n" + "\n".join(rows) + "\n")
    w = W.register_writer(W.Writer("acc_rms.csv", "RMS seat acceleration per run", write))
    yield w
    W._REGISTRY.pop(w.name)


def test_a_registered_writer_lands_in_the_study_folder(tmp_path, runs_csv_writer):
    from emseat_sym.study.reproduce import reproduce
    out = tmp_path / "study"
    res = reproduce(Params().with_overrides({"t_end": 1.5}), out, progress=False)
    lines = (out / "acc_rms.csv").read_text().splitlines()
    assert lines[0] == "run,case,acc_rms [m/s^2]"
    run, case, value = lines[1].split(",")
    assert float(value) == res["runs"][run][case]["acc_rms"]
    manifest = json.loads((out / "emseat-output.json").read_text())
    assert "acc_rms.csv" in manifest["files"]
    assert {w for w in W.WRITERS} <= {p.name for p in out.iterdir()}
