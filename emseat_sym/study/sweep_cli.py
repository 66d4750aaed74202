"""Command-line options of ``emseat sweep`` and ``emseat reproduce --seeds N``.

Only argparse is imported here; the sweep machinery loads when a command runs.
"""

from __future__ import annotations

import argparse
import sys

from emseat_sym.cli_help import PLANT_HELP
from emseat_sym.errors import ParameterError

__all__ = ["add_sweep_arguments", "run_sweep_args", "add_seeds_argument"]


def add_sweep_arguments(p: argparse.ArgumentParser) -> None:
    """Add the sweep's options to ``p`` (besides --config/--set of the nominal values)."""
    p.add_argument("--grid", action="append", default=[], metavar="NAME=SPEC",
                   help="grid axis: name=start:stop:count or name=v1,v2,... (repeatable)")
    p.add_argument("--sweep-config", metavar="F.toml",
                   help="TOML with a [grid] table (and seeds, laws, cases, retune, plant)")
    p.add_argument("--seeds", type=int, default=None, help="road seeds 0..N-1 (default 1)")
    p.add_argument("--laws", default=None, help="comma-separated runs (default: all)")
    p.add_argument("--cases", default=None, help="comma-separated cases (default: all)")
    p.add_argument("--plant", default=None, metavar="ACTUATOR",
                   help=PLANT_HELP)
    p.add_argument("--retune", action="store_true",
                   help="design the controllers for each grid point")
    p.add_argument("--workers", type=int, default=None,
                   help="local worker processes (default: the usable cores)")
    p.add_argument("--dask", metavar="ADDRESS|local:N", default=None,
                   help="run the chunks on a Dask scheduler, or on N local Dask workers")
    p.add_argument("--dask-timeout", type=float, default=10.0,
                   help="seconds to wait for the scheduler (default 10)")
    p.add_argument("--chunk", type=int, default=None,
                   help="scenarios per task (default: up to 8, fewer for a small sweep)")
    p.add_argument("--traces", nargs="?", const=True, default=False, metavar="SIGNALS",
                   help="keep full traces (all, or comma-separated signals)")
    p.add_argument("--measures", default="loop", metavar="loop|traces",
                   help="loop: measures accumulated in the compiled loop, on the lane "
                        "engine from 500 runs of a law (default; where the plant, engine "
                        "and --traces allow), traces: NumPy over each run's traces")
    p.add_argument("--out", default="out/sweep", help="output folder (default out/sweep)")
    p.add_argument("--resume", action="store_true",
                   help="skip the chunks an interrupted run of the same sweep finished")
    p.add_argument("--no-plots", action="store_true", help="write no figures")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def run_sweep_args(args: argparse.Namespace, params) -> int:
    """Run ``emseat sweep`` from parsed ``args`` and the nominal ``params``."""
    from emseat_sym.study.sweep import sweep
    from emseat_sym.study.sweep_grid import load_sweep_toml, parse_axis
    conf = load_sweep_toml(args.sweep_config) if args.sweep_config else {"grid": {}}
    if conf.get("params"):
        params = params.with_overrides(conf["params"])
    given = [parse_axis(g) for g in args.grid]
    names = [name for name, _ in given]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ParameterError(f"--grid names axis {twice[0]} twice; give each axis once, "
                             f"with all its values (name=v1,v2,...)")
    grid = dict(conf["grid"])
    grid.update(given)                 # the command line's axes replace the file's
    if not grid:
        raise ParameterError("no grid to sweep; give --grid NAME=SPEC (repeatable) or "
                             "--sweep-config F.toml with a [grid] table")
    try:
        ds = sweep(params, grid, seeds=args.seeds if args.seeds is not None
                   else conf.get("seeds", 1),
                   laws=args.laws if args.laws is not None else conf.get("laws"),
                   cases=args.cases if args.cases is not None else conf.get("cases"),
                   retune=args.retune or conf.get("retune", False),
                   workers=args.workers, dask=args.dask, chunk=args.chunk,
                   traces=args.traces, out=args.out, resume=args.resume,
                   progress=not args.quiet, plots=not args.no_plots,
                   allow_implausible=getattr(args, "allow_implausible", False),
                   dask_timeout=args.dask_timeout, measures=args.measures,
                   plant=args.plant if args.plant is not None else conf.get("plant", "ideal"))
    except KeyboardInterrupt:
        print("emseat sweep: interrupted; finished chunks are kept, re-run with --resume",
              file=sys.stderr)
        return 130
    if not args.quiet:
        print(f"wrote {args.out}/sweep.nc, sweep.csv and sweep.mat "
              f"({ds.attrs['n_runs']} runs)", file=sys.stderr)
    return 0


def add_seeds_argument(p: argparse.ArgumentParser) -> None:
    """``--seeds N`` for ``emseat reproduce``."""
    p.add_argument("--seeds", type=int, default=None, metavar="N",
                   help="also run road seeds 0..N-1 and report every paper number as "
                        "mean ± 95 %% CI of the mean, and the 95 %% prediction interval "
                        "of one seed")
