"""The content-keyed cache and the cached derivation."""

import os
import stat

import pytest

from emseat_sym.cache import ContentCache
from emseat_sym.derivation import derivation_dict, derive
from emseat_sym.params import Params


def test_cached_derivation_equals_the_derived_one(tmp_path, monkeypatch):
    monkeypatch.setenv("EMSEAT_CACHE_DIR", str(tmp_path))
    fresh = derive(cache=False)
    first = derive()                    # derives and stores
    files = list((tmp_path / "derivation").glob("*.pickle"))
    assert len(files) == 1
    second = derive()                   # loads
    assert derivation_dict(second) == derivation_dict(fresh) == derivation_dict(first)
    assert second.laws["ismc"].i_lower == fresh.laws["ismc"].i_lower
    # another controller parameter is another entry; the rest of Params is not part of it
    derive(Params().with_overrides({"zeta": 0.8}))
    derive(Params().with_overrides({"seed": 7}))
    assert len(list((tmp_path / "derivation").glob("*.pickle"))) == 2


def test_loaded_derivation_carries_the_callers_params(tmp_path, monkeypatch):
    monkeypatch.setenv("EMSEAT_CACHE_DIR", str(tmp_path))
    derive()
    p = Params().with_overrides({"m_s": 70.0})
    assert derive(p).params is p


def test_a_corrupt_entry_is_rebuilt(tmp_path):
    c = ContentCache("x", root=tmp_path)
    key = c.key("a")
    c.store(key, [1, 2, 3])
    path = c.path(key)
    path.write_bytes(path.read_bytes()[:-3])          # truncated
    assert c.load(key) is None and not path.exists()
    path.write_bytes(b"not a cache entry at all")
    assert c.load(key) is None
    c.store(key, [1, 2, 3])
    assert c.load(key) == [1, 2, 3]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_a_read_only_cache_is_used_as_it_is(tmp_path):
    c = ContentCache("x", root=tmp_path)
    key = c.key("b")
    c.store(key, "kept")
    c.folder.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        assert c.load(key) == "kept"
        assert c.store(c.key("other"), 1) is False
    finally:
        c.folder.chmod(stat.S_IRWXU)


def test_a_read_only_cache_is_used_as_it_is_even_as_root(tmp_path, monkeypatch):
    c = ContentCache("x", root=tmp_path)
    key = c.key("b")
    c.store(key, "kept")

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Read-only file system")
    monkeypatch.setattr("emseat_sym.cache.atomic_write_bytes", refuse)
    assert c.load(key) == "kept"
    assert c.store(c.key("other"), 1) is False


def test_sympy_entries_load_as_stored_without_evaluating_again(tmp_path, monkeypatch):
    import sympy as sp
    from sympy.functions.elementary.miscellaneous import MinMaxBase
    x, y = sp.symbols("x y", real=True)
    f = sp.Function("f")
    exprs = [sp.Min(sp.Piecewise((x ** 2, x > 0), (0, True)), 3 * y + 1),
             sp.Max(x, y, -1), sp.Eq(x, 2 * y), sp.sign(x - y) * sp.Abs(y) / (1 + x),
             f(x) + sp.sqrt(x), sp.Matrix([[x, sp.Min(x, y)]]), sp.Integer(4), x]
    c = ContentCache("sym", root=tmp_path)
    key = c.key("exprs")
    c.store(key, {"exprs": exprs})
    # loading rebuilds the stored forms as they are: no constructor simplifies again
    with monkeypatch.context() as patched:
        patched.setattr(MinMaxBase, "_find_localzeros",
                        classmethod(lambda *a, **k: pytest.fail("Min/Max evaluated again")))
        loaded = c.load(key)["exprs"]
    for a, b in zip(exprs, loaded):
        assert type(a) is type(b) and a == b and sp.srepr(a) == sp.srepr(b)
    assert loaded[0].subs({x: 2, y: 5}) == 4 and loaded[1].subs({x: -3, y: -2}) == -1


def test_cached_derive_output_is_the_uncached_output(tmp_path):
    """`emseat derive` from an empty cache and again: the same bytes; the repeat loads
    neither SymPy, python-control, CasADi nor NumPy."""
    import subprocess
    import sys
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    env = dict(os.environ, EMSEAT_CACHE_DIR=str(tmp_path / "cache"), PYTHONPATH=str(root))
    probe = ("import sys; from emseat_sym.cli import main; status = main(sys.argv[1:]); "
             "print(sorted(m for m in ('sympy', 'control', 'casadi', 'numpy') "
             "if m in sys.modules), file=sys.stderr); sys.exit(status)")

    def run(*argv, cached=False):
        cmd = ["-c", probe, *argv] if cached else ["-m", "emseat_sym.cli", *argv]
        return subprocess.run([sys.executable, *cmd], env=env, capture_output=True,
                              timeout=600, check=True)
    fresh = run("derive")
    again = run("derive", cached=True)
    assert again.stdout == fresh.stdout and b"Actuator: " in fresh.stdout
    assert again.stderr.decode().strip().splitlines()[-1] == "[]"
    fresh_json = run("derive", "--json", cached=True)   # rendered with the text above
    assert fresh_json.stderr.decode().strip().splitlines()[-1] == "[]"
    import json
    data = json.loads(fresh_json.stdout)
    assert {"relative_degree", "designs", "actuator"} <= set(data)


def test_derive_output_with_and_without_the_cache(tmp_path, monkeypatch):
    from emseat_sym.derive_output import OUTPUT_KIND, derive_output
    monkeypatch.setenv("EMSEAT_CACHE_DIR", str(tmp_path))
    p = Params().with_overrides({"t_end": 2.0})
    uncached = {j: derive_output(p, as_json=j, cache=False) for j in (False, True)}
    assert not (tmp_path / OUTPUT_KIND).exists()
    stored = derive_output(p)
    assert len(list((tmp_path / OUTPUT_KIND).glob("*.pickle"))) == 1
    assert stored == uncached[False] and derive_output(p, as_json=True) == uncached[True]
    # every parameter is part of the key (the verdict simulates the whole seat)
    derive_output(p.with_overrides({"seed": 7}))
    assert len(list((tmp_path / OUTPUT_KIND).glob("*.pickle"))) == 2


def test_a_found_derivation_is_read_on_first_use_and_equals_the_derived_one(tmp_path,
                                                                            monkeypatch):
    import dataclasses
    import pickle

    from emseat_sym.derivation import DeferredDerivation
    monkeypatch.setenv("EMSEAT_CACHE_DIR", str(tmp_path))
    fresh = derive(cache=False)
    derive()                                            # derives and stores
    found = derive()
    assert isinstance(found, DeferredDerivation) and "laws" not in vars(found)
    assert found.key == fresh.key and found.params == fresh.params
    sent = pickle.loads(pickle.dumps(found))            # to a worker: still deferred
    assert isinstance(sent, DeferredDerivation) and "laws" not in vars(sent)
    assert found == fresh and fresh == found            # reading loads every field
    assert found.laws["ismc"].i_lower == fresh.laws["ismc"].i_lower
    assert derivation_dict(sent) == derivation_dict(fresh)
    # changed by hand: a whole derivation without the key, also once pickled
    edited = dataclasses.replace(derive(), key=None)
    assert edited.key is None and pickle.loads(pickle.dumps(edited)).key is None
    assert pickle.loads(pickle.dumps(edited)).laws["ismc"].i_lower == fresh.laws["ismc"].i_lower


def test_a_found_derivation_whose_entry_breaks_is_derived_again(tmp_path, monkeypatch):
    monkeypatch.setenv("EMSEAT_CACHE_DIR", str(tmp_path))
    fresh = derive()
    found = derive()
    path = ContentCache("derivation").path(fresh.key)
    path.write_bytes(path.read_bytes()[:100])           # damaged after it was found
    assert found.laws["ismc"].i_lower == fresh.laws["ismc"].i_lower
    assert ContentCache("derivation").load(fresh.key) is not None   # and stored again


def test_memoized_keeps_what_it_computed_under_its_parts(tmp_path):
    import numpy as np

    from emseat_sym.cache import array_digest, memoized
    calls = []

    def compute():
        calls.append(1)
        return {"rms": 0.5}
    parts = ["m", array_digest(np.arange(4.0))]
    assert memoized("m", parts, compute, root=tmp_path) == {"rms": 0.5}
    assert memoized("m", parts, compute, root=tmp_path) == {"rms": 0.5} and len(calls) == 1
    bit = np.arange(4.0)
    bit[3] = np.nextafter(3.0, 4.0)
    other = ["m", array_digest(bit)]
    memoized("m", other, compute, root=tmp_path)       # one bit of one sample: new key
    memoized("m", None, compute, root=tmp_path)        # no parts: never cached
    assert len(calls) == 3 and len(list((tmp_path / "m").glob("*.pickle"))) == 2
    assert array_digest(np.zeros(2)) != array_digest(np.zeros(2, dtype=np.float32))


def test_a_found_derivation_is_read_from_the_folder_it_was_found_in(tmp_path, monkeypatch):
    import pickle

    from emseat_sym import derivation as dv
    monkeypatch.setenv("EMSEAT_CACHE_DIR", str(tmp_path / "a"))
    fresh = derive()
    found = pickle.loads(pickle.dumps(derive()))
    monkeypatch.setenv("EMSEAT_CACHE_DIR", str(tmp_path / "b"))
    monkeypatch.setattr(dv, "_derive", lambda p: pytest.fail("derived again"))
    assert found.laws["ismc"].i_lower == fresh.laws["ismc"].i_lower
    assert not (tmp_path / "b").exists()


# the derivation's key: the parameters it reads
# The controller's parameters, the pulse's amplitude (the boundary layer's), and what the
# H2 / LQG design is computed from: the car, the road's spectrum and the sample time.
_DERIVATION_READS = {f"control.{name}" for name in Params().to_dict()["control"]} | {
    "disturbance.d_amp", "road.road_class", "road.speed_kmh", "road.n0", "road.n00",
    "sim.dt"} | {f"vehicle.{name}" for name in Params().to_dict()["vehicle"]}


def test_the_derivation_key_covers_exactly_what_the_derivation_reads(derivation):
    from emseat_sym import derivation as dv
    assert dv._known_reads(os.environ["EMSEAT_CACHE_DIR"]) == _DERIVATION_READS
    for unread in ({"seed": 5}, {"K": 10.0}, {"t_end": 10.0}, {"i_max": 8.0}):
        assert dv.derivation_key(Params().with_overrides(unread)) == derivation.key, unread


def test_a_design_that_reads_another_parameter_puts_it_in_the_key(tmp_path, monkeypatch):
    from emseat_sym import derivation as dv
    monkeypatch.setenv("EMSEAT_CACHE_DIR", str(tmp_path))
    extra = dv._extra_designs

    def reads_K(p, keep=None):
        assert p.magnet.K > 0
        return extra(p, keep)
    monkeypatch.setattr(dv, "_extra_designs", reads_K)
    d = derive()
    assert dv._known_reads(str(tmp_path)) == _DERIVATION_READS | {"magnet.K"}
    assert dv.derivation_key(Params()) == d.key
    assert dv.derivation_key(Params().with_overrides({"K": 10.0})) != d.key
    # a parameter no design reads keeps the key: a new road seed finds the derivation
    monkeypatch.setattr(dv, "_derive", lambda p: pytest.fail("derived again"))
    seeded = derive(Params().with_overrides({"seed": 5}))
    assert isinstance(seeded, dv.DeferredDerivation) and seeded.key == d.key
    assert seeded.params.road.seed == 5 and seeded.laws["ismc"].i_lower == d.laws["ismc"].i_lower


def test_the_key_follows_the_recorded_names(tmp_path, monkeypatch, derivation):
    """A name once recorded for this code is in every later key; names only grow."""
    from emseat_sym import derivation as dv
    monkeypatch.setenv("EMSEAT_CACHE_DIR", str(tmp_path))
    ContentCache(dv._READS_KIND).store(dv._code_key(), frozenset({"road.seed"}))
    a, b = (dv.derivation_key(Params().with_overrides({"seed": s})) for s in (5, 6))
    assert a != b
    # a derivation adds what it reads to the recorded names, and stores under all of them
    monkeypatch.setattr(dv, "_derive", lambda p: derivation)
    d = derive(Params().with_overrides({"seed": 5}))
    assert dv._known_reads(str(tmp_path)) == {"road.seed"}
    assert d.key == a and d.params.road.seed == 5


def test_reading_a_whole_parameter_set_notes_every_name():
    from emseat_sym.param_reads import parameter_names, record_reads
    p = Params()
    assert record_reads(lambda q: q.to_dict(), p)[1] == parameter_names(p)
    assert record_reads(lambda q: q.value("k_s"), p)[1] == parameter_names(p)
    assert record_reads(lambda q: q.control.zeta, p)[1] == {"control.zeta"}
    with pytest.raises(AttributeError):
        record_reads(lambda q: setattr(q.control, "zeta", 1.0), p)
