"""Sweeps as users run them: the Dask path with an output folder, staged output, kept
chunks that were damaged, the figures of small grids."""

import json
import os

import numpy as np
import pytest

from emseat_sym.cli import main
from emseat_sym.params import Params
from emseat_sym.runs import CASES, REFERENCE_RUN
from emseat_sym.study import outdir
from emseat_sym.study import sweep as sweep_mod
from emseat_sym.study.sweep import sweep
from emseat_sym.study.outdir import PARTS_DIR
from emseat_sym.study.sweep_results import SWEEP_CSV, SWEEP_MAT, SWEEP_NC

xr = pytest.importorskip("xarray")

SHORT = ["--set", "t_end=2"]               # 2 s of road: every test here runs few steps
PARAMS = Params().with_assignments(["t_end=2"])


def _cli_sweep(out, *extra):
    return main(["sweep", "--grid", "m_s=70,80", "--laws", REFERENCE_RUN, *SHORT,
                 "--quiet", "--out", str(out), *extra])


def _files(folder):
    return sorted(p.name for p in folder.iterdir())


# --------------------------------------------------------------------------- Dask + --out
def test_dask_sweep_writes_the_files_of_a_local_sweep(tmp_path):
    """The distributed path as users run it: the CLI starts a LocalCluster and writes a
    folder; its files hold the numbers a sweep in this process writes."""
    pytest.importorskip("distributed")
    local, dask = tmp_path / "local", tmp_path / "dask"
    assert _cli_sweep(local, "--workers", "1", "--chunk", "1") == 0
    assert _cli_sweep(dask, "--dask", "local:2", "--chunk", "1") == 0
    assert _files(dask) == _files(local)
    assert {SWEEP_NC, SWEEP_CSV, outdir.MARKER} <= set(_files(dask))
    assert (dask / SWEEP_CSV).read_bytes() == (local / SWEEP_CSV).read_bytes()
    on_dask = xr.open_dataset(dask / SWEEP_NC, engine="h5netcdf").load()
    here = xr.open_dataset(local / SWEEP_NC, engine="h5netcdf").load()
    xr.testing.assert_identical(on_dask, here)
    assert np.isfinite(here["acc_rms"].values).all()


# --------------------------------------------------------------------------- staging
def test_a_second_sweep_replaces_the_first_set(tmp_path):
    out = tmp_path / "s"
    assert main(["sweep", "--grid", "m_s=70,80", "--grid", "k_s=30000,40000", "--laws",
                 REFERENCE_RUN, *SHORT, "--quiet", "--out", str(out)]) == 0
    assert "sweep_heatmap_m_s_k_s.png" in _files(out)
    (out / "mine.txt").write_text("kept")
    assert _cli_sweep(out, "--no-plots") == 0
    assert _files(out) == sorted([SWEEP_NC, SWEEP_CSV, SWEEP_MAT, outdir.MARKER, "mine.txt"])
    assert (out / "mine.txt").read_text() == "kept"


def test_a_bad_out_is_refused_before_any_work(tmp_path, monkeypatch, capsys):
    def no_work(task):
        raise AssertionError("a chunk ran")
    monkeypatch.setattr(sweep_mod, "evaluate_chunk", no_work)
    (tmp_path / "file").write_text("x")
    monkeypatch.chdir(tmp_path)
    for out in ("", str(tmp_path / "file"), str(tmp_path / "file" / "below")):
        assert _cli_sweep(out, "--workers", "1") == 2, out
        err = capsys.readouterr().err.strip()
        assert err.startswith("emseat sweep: error: --out") and "\n" not in err, err
    assert _files(tmp_path) == ["file"]


def test_reproduce_accepts_the_folder_the_default_sweep_wrote_into(tmp_path):
    """``emseat sweep`` writes into out/sweep by default; out then holds emseat's own
    folder, which ``emseat reproduce --out out`` keeps."""
    out = tmp_path / "out"
    sweep(PARAMS, grid={"m_s": "70,80"}, laws=[REFERENCE_RUN], workers=1, plots=False,
          out=out / "sweep", progress=False)
    assert outdir.check_out_path(out) == out
    with outdir.staged_output(out, "rid") as staged:
        (staged.stage / "report.md").write_text("r")
        staged.commit()
    assert _files(out) == sorted(["report.md", "sweep", outdir.MARKER])
    assert SWEEP_NC in _files(out / "sweep")
    (out / "src").mkdir()
    (out / outdir.MARKER).unlink()
    with pytest.raises(outdir.ParameterError, match="holds folders .src."):
        outdir.check_out_path(out)


def test_stale_staging_cleanup_takes_the_folder_name_literally(tmp_path):
    """``--out 'g/o?'`` must not take over the orphaned previous set of ``g/oX``."""
    dead = 2 ** 22 + 12345               # above pid_max's default: no such process
    with pytest.raises(ProcessLookupError):
        os.kill(dead, 0)
    orphan = tmp_path / f".oX.emseat-old-{dead}-abcdef12"
    orphan.mkdir()
    (orphan / "results.json").write_text("{}")
    with outdir.staged_output(tmp_path / "o?", "rid") as staged:
        staged.commit()
    assert orphan.is_dir() and not (tmp_path / "oX").exists()
    assert _files(tmp_path / "o?") == [outdir.MARKER]


# --------------------------------------------------------------------------- kept chunks
def _interrupted(tmp_path, chunks, **first):
    """The arguments of a sweep of three chunks, run (with ``first`` too) and stopped as
    its third chunk started."""
    args = dict(params=PARAMS, grid={"m_s": "70,80,90"}, laws=[REFERENCE_RUN], workers=1,
                chunk=1, out=tmp_path, progress=False, plots=False)
    chunks.stop_at = 3
    with pytest.raises(KeyboardInterrupt):
        sweep(**args, **first)
    chunks.started.clear()
    return args


def _parts(tmp_path):
    return sorted((tmp_path / PARTS_DIR).rglob("chunk-*.npz"))


def _zeroed(path):
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))


def _without_contact(path):
    with np.load(path) as z:
        kept = {k: z[k] for k in z.files if k != "contact_t"}
    import hashlib
    import io
    buf = io.BytesIO()
    np.savez(buf, **kept)
    data = buf.getvalue()
    path.unlink()
    stem = path.name.rsplit("-", 1)[0]
    path.with_name(f"{stem}-{hashlib.sha256(data).hexdigest()[:16]}.npz").write_bytes(data)


@pytest.mark.parametrize("damage", [
    lambda p: p.write_bytes(p.read_bytes()[:100]),           # cut short
    _zeroed,                                                 # a bad CRC
    _without_contact,                                        # an array missing
])
def test_a_damaged_chunk_is_computed_again(tmp_path, sweep_chunks, damage):
    args = _interrupted(tmp_path, sweep_chunks)
    parts = _parts(tmp_path)
    assert len(parts) == 2
    damage(parts[0])
    (parts[0].parent / "chunk-abc.npz").write_bytes(b"not mine")
    with pytest.warns(UserWarning, match="damaged.*computing it again"):
        resumed = sweep(resume=True, **args)
    assert sweep_chunks.started == [0, 2]
    fresh = sweep(**{**args, "out": tmp_path / "fresh"})
    xr.testing.assert_identical(resumed.drop_attrs(), fresh.drop_attrs())
    assert not (tmp_path / PARTS_DIR).exists()


def test_resuming_with_other_traces_computes_every_chunk(tmp_path, sweep_chunks):
    args = _interrupted(tmp_path, sweep_chunks, traces=["z_s"])
    ds = sweep(resume=True, traces=["acc"], **args)
    assert sweep_chunks.started == [0, 1, 2]
    assert np.isfinite(ds["trace_acc"].values).all()


def test_parts_of_an_earlier_chunking_are_removed(tmp_path, sweep_chunks):
    args = _interrupted(tmp_path, sweep_chunks)
    sweep(**{**args, "chunk": 2})
    assert not (tmp_path / PARTS_DIR).exists()


# --------------------------------------------------------------------------- figures
def test_two_by_two_grid_of_the_reference_law_draws_its_heat_map(tmp_path):
    from emseat_sym.reporting.sweep_plots import heatmap_figure
    ds = sweep(PARAMS, grid={"m_s": "70,90", "k_s": "30000,40000"}, laws=[REFERENCE_RUN],
               workers=1, progress=False)
    fig = heatmap_figure(ds, "m_s", "k_s")
    image = fig.axes[0].images[0].get_array()
    mean = ds["acc_wk_rms"].sel(law=REFERENCE_RUN, case=list(CASES)[0]).mean("seed")
    np.testing.assert_allclose(image, mean.transpose("k_s", "m_s").values, rtol=1e-12)
    assert fig._suptitle.get_text().startswith("acc_wk_rms")


# --------------------------------------------------------------------------- Dask peers
def _guarded(call):
    """``call()``'s exception, or a failure if it is still waiting after a minute."""
    import threading
    caught = []

    def run():
        try:
            call()
        except BaseException as exc:  # noqa: BLE001 - inspected by the test
            caught.append(exc)
    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    thread.join(60)
    assert not thread.is_alive(), "still waiting for the peer"
    assert caught, "no error"
    return caught[0]


def test_a_peer_that_never_answers_is_given_up_after_the_timeout(tmp_path):
    import socket
    pytest.importorskip("distributed")
    with socket.socket() as server:
        server.bind(("127.0.0.1", 0))
        server.listen(4)       # the kernel accepts; nobody ever reads or answers
        port = server.getsockname()[1]
        exc = _guarded(lambda: sweep(PARAMS, grid={"m_s": "70,90"}, laws=[REFERENCE_RUN],
                                     dask=f"tcp://127.0.0.1:{port}", dask_timeout=1.0,
                                     out=tmp_path / "o", progress=False))
    assert isinstance(exc, outdir.ParameterError), repr(exc)
    assert str(exc).startswith(f"Dask scheduler 'tcp://127.0.0.1:{port}' is unreachable "
                               "within 1 s")
    assert _files(tmp_path) == []


def test_a_scheduler_without_workers_is_named_not_waited_for(tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=0, processes=False, protocol="tcp",
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        address = cluster.scheduler_address
        exc = _guarded(lambda: sweep(PARAMS, grid={"m_s": "70,90"}, laws=[REFERENCE_RUN],
                                     dask=address, dask_timeout=1.0, out=tmp_path / "o",
                                     progress=False))
    assert isinstance(exc, outdir.ParameterError), repr(exc)
    assert str(exc).startswith(f"Dask scheduler {address!r} has no workers")
    assert _files(tmp_path) == []


def test_a_sweep_without_a_grid_is_refused(tmp_path, capsys):
    assert main(["sweep", "--laws", REFERENCE_RUN, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert err == ("emseat sweep: error: no grid to sweep; give --grid NAME=SPEC "
                   "(repeatable) or --sweep-config F.toml with a [grid] table")
    assert _files(tmp_path) == []


# --------------------------------------------------------------------------- workers
ORPHANED_POOL = """
import os, sys, time
from emseat_sym.params import Params
from emseat_sym.runs import REFERENCE_RUN
from emseat_sym.study import sweep as sweep_mod
from emseat_sym.study.sweep_grid import sweep_plan
plan = sweep_plan(Params().with_assignments(["t_end=2"]), {"m_s": "70,90"}, seeds=1,
                  laws=[REFERENCE_RUN])
pool = sweep_mod._local_pool(2, plan, "c", n_tasks=2)
pids = set()
while len(pids) < 2:
    pids |= {pool.submit(os.getpid).result() for _ in range(4)}
print(*sorted(pids), flush=True)
time.sleep(600)
"""


def _alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie nobody reaps has ended)."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def test_workers_end_when_the_sweep_is_killed():
    """``kill -9`` of a sweep gives its pool no chance to stop the workers; they notice
    their parent's death themselves."""
    import signal
    import subprocess
    import sys
    import time
    if not os.path.isdir("/proc/self"):
        pytest.skip("needs /proc to follow the workers")
    proc = subprocess.Popen([sys.executable, "-c", ORPHANED_POOL], stdout=subprocess.PIPE,
                            text=True)
    try:
        workers = [int(w) for w in proc.stdout.readline().split()]
        assert len(workers) == 2 and all(_alive(w) for w in workers)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    for _ in range(600):                     # a hang guard, not a timing claim
        if not any(_alive(w) for w in workers):
            break
        time.sleep(0.1)
    left = [w for w in workers if _alive(w)]
    for w in left:
        os.kill(w, signal.SIGKILL)
    assert not left, "the workers outlived the sweep"


# --------------------------------------------------------------------------- streams
def test_a_sweep_with_stderr_closed_still_writes_its_folder(tmp_path):
    import subprocess
    import sys
    out = tmp_path / "o"
    proc = subprocess.run(
        [sys.executable, "-c", "import sys; from emseat_sym.cli import main; "
                               "sys.exit(main(sys.argv[1:]))",
         "sweep", "--grid", "m_s=70,80", "--laws", REFERENCE_RUN, *SHORT, "--workers", "1",
         "--no-plots", "--out", str(out)],
        stdout=subprocess.PIPE, text=True, preexec_fn=lambda: os.close(2))
    assert proc.returncode == 0 and proc.stdout == ""
    assert {SWEEP_NC, SWEEP_CSV} <= set(_files(out))


def test_the_sweep_says_it_builds_and_moves_at_each_chunk(capfd):
    stats = {}
    sweep(PARAMS, grid={"m_s": "70,80,90"}, laws=[REFERENCE_RUN], workers=1, stats=stats)
    err = capfd.readouterr().err
    assert err.startswith("sweep: deriving and compiling the closed loops")
    assert stats["chunks_run"] == 3                    # one scenario each: 3 steps
    assert "6/6" in err
