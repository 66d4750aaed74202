"""NumPy functions printed from SymPy once and compiled again without it."""

import subprocess
import sys

import numpy as np

from emseat_sym.backends.printed import printed_function


def _build():
    import sympy as sp
    x, y = sp.symbols("x y", positive=True)
    return [x, [y]], [sp.sqrt(x) / (1 + y) ** 2, sp.Abs(x - y), sp.exp(-x) * y], ("x", "y")


def test_the_found_function_is_the_printed_one(tmp_path):
    import sympy as sp
    f, info = printed_function("t_found", _build, root=tmp_path)   # printed and kept
    args, exprs, _ = _build()
    lam = sp.lambdify(args, exprs, "numpy")
    x = np.linspace(0.1, 3.0, 50)
    y = np.linspace(2.0, 0.2, 50)
    assert info == ("x", "y") and len(list((tmp_path / "printed_functions").iterdir())) == 1
    # in a fresh process the kept source is compiled without SymPy: the same numbers
    code = ("import sys, numpy as np\n"
            "from emseat_sym.backends.printed import printed_function\n"
            "def build():\n    raise AssertionError('printed again')\n"
            f"f, info = printed_function('t_found', build, root={str(tmp_path)!r})\n"
            "x = np.linspace(0.1, 3.0, 50); y = np.linspace(2.0, 0.2, 50)\n"
            "np.save(sys.argv[1], np.array(f(x, [y])))\n"
            "print(info, 'sympy' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code, str(tmp_path / "v.npy")],
                         capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "('x', 'y') False", out.stderr
    again = np.load(tmp_path / "v.npy")
    assert np.array_equal(again, np.array(lam(x, [y]))) and np.array_equal(again, f(x, [y]))


def test_a_damaged_entry_is_printed_again(tmp_path):
    from emseat_sym.backends import printed
    printed_function("t_damaged", _build, root=tmp_path)
    (entry,) = (tmp_path / "printed_functions").iterdir()
    entry.write_bytes(entry.read_bytes()[:-5])
    printed._printed.cache_clear()
    f, _ = printed_function("t_damaged", _build, root=tmp_path)
    assert np.allclose(f(4.0, [1.0]), [0.5, 3.0, np.exp(-4.0)])
    assert printed._compiled("def f(x):\n    return nonesuch(x)\n", {"nonesuch": "nonesuch"}) is None


def test_the_plant_outputs_and_gaps_match_their_expressions():
    import sympy as sp

    from emseat_sym.backends.loop_io import gap_values
    from emseat_sym.backends.plant_outputs import _outputs_expressions, plant_outputs
    from emseat_sym.params import Params
    rng = np.random.default_rng(3)
    st = rng.normal(scale=1e-3, size=(6, 40))
    iu, il, zr, d = rng.uniform(0, 2, 40), rng.uniform(0, 2, 40), st[4] * 0.5, st[0] * 10
    p = Params()
    args, exprs, names = _outputs_expressions()
    lam = sp.lambdify(args, exprs, "numpy")
    want = lam(list(st), [iu, il, zr, d], [float(p.value(n)) for n in names])
    got = plant_outputs(p, st, iu, il, zr, d)
    assert np.array_equal(got["acc_s"], want[0]) and np.array_equal(got["tire_load"], want[2])
    up, lo = gap_values(st[0], st[2], p.magnet.z0, p.magnet.gap_total)
    assert np.allclose(up + lo, p.magnet.gap_total, rtol=0, atol=1e-15)
