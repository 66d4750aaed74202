"""The README's python-control snippet ("From Python") runs and prints what it says."""

import contextlib
import io
from pathlib import Path

import matplotlib
import numpy as np
import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def _snippet() -> str:
    section = README.read_text(encoding="utf-8").split("## From Python")[1].split("\n## ")[0]
    blocks = section.split("```python\n")
    code = [c for c in (b.split("```")[0] for b in blocks[1:]) if "operating_point" in c]
    assert len(code) == 1, "one python-control snippet in From Python"
    return code[0]


def test_readme_python_control_snippet_runs():
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    names: dict = {}
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(_snippet(), str(README), "exec"), names)
    plt.close("all")
    lines = out.getvalue().splitlines()
    op, at, lin = names["op"], names["at"], names["lin"]
    # the numbers the README states after the snippet
    assert 1e3 * np.array(op.gaps) == pytest.approx([221.51, 178.49], abs=0.01)
    assert op.current_gain == pytest.approx((-489.1, 1130.0), abs=0.1)
    assert lines[0] == f"{op.gaps} {op.current_gain}"
    peak = float(lines[1].split()[1])
    assert peak == pytest.approx(0.244, abs=0.001)
    assert abs(float(lines[1].split()[-2])) < 1e-3 * peak      # taken back by the integral
    assert at.input_labels == ["z_r", "d", "di_upper", "di_lower"] and at.nstates == 7
    assert lin.input_labels == ["z_r", "d"]
    mag = np.asarray(names["resp"].magnitude).ravel()
    assert mag.shape == (3,) and np.all(np.diff(mag) > 0)    # rises toward the seat's mode
