"""Command line: ``emseat derive | reproduce | codegen | bench``.

A user's mistake (a bad ``--set``, a missing config file, an out-of-range value) prints
one line on stderr and exits with status 2; nothing is half-written on disk.
"""

from __future__ import annotations

import argparse
import json
import sys

from emseat_sym.errors import EmseatError

__all__ = ["main", "build_parser"]


def _add_params_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", metavar="F.toml", help="TOML file of parameter overrides")
    p.add_argument("--set", dest="assignments", action="append", default=[],
                   metavar="NAME=VALUE", help="override one parameter (repeatable)")


def _params(args):
    from emseat_sym.params import Params
    base = Params.from_toml(args.config) if args.config else Params()
    return base.with_assignments(args.assignments)


def _cmd_derive(args) -> int:
    from emseat_sym.derivation import derivation_dict, derivation_text, derive
    d = derive(_params(args))
    if args.json:
        print(json.dumps(derivation_dict(d), indent=2))
    else:
        print(derivation_text(d))
    return 0


def _cmd_reproduce(args) -> int:
    from emseat_sym.study.simulate import reproduce
    overrides = []
    if args.seed is not None:
        overrides.append(f"seed={args.seed}")
    if args.noise_convention is not None:
        overrides.append(f"noise_convention={args.noise_convention}")
    args.assignments = list(args.assignments) + overrides
    reproduce(_params(args), out_dir=args.out, progress=not args.quiet)
    return 0


def _cmd_codegen(args) -> int:
    from emseat_sym.embedded.embed import write_generated
    files = write_generated(args.out, _params(args))
    for f in files:
        print(f)
    return 0


def _cmd_bench(args) -> int:
    from emseat_sym.bench.runner import run_bench, bench_text
    result = run_bench(_params(args), repeat=args.repeat, batch=args.batch,
                       engines=args.engines, progress=not args.quiet)
    print(json.dumps(result, indent=2) if args.json else bench_text(result))
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The ``emseat`` argument parser."""
    parser = argparse.ArgumentParser(
        prog="emseat",
        description="Symbolic modelling and controller synthesis of an electromagnetic "
                    "active seat suspension.")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("derive", help="derive the linearization and designs; verify them")
    _add_params_options(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_derive)

    p = sub.add_parser("reproduce", help="run the paper's C-road study and write the report")
    _add_params_options(p)
    p.add_argument("--out", default="out", help="output folder (default: out/)")
    p.add_argument("--seed", type=int, help="road noise seed")
    p.add_argument("--noise-convention", choices=("iso", "simulink"),
                   help="white-noise scaling of the road (default: iso)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser("codegen", help="write the embeddable controller C and closed-loop C")
    _add_params_options(p)
    p.add_argument("--out", default="generated", help="output folder (default: generated/)")
    p.set_defaults(func=_cmd_codegen)

    p = sub.add_parser("bench", help="time the closed loop on every engine")
    _add_params_options(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--repeat", type=int, default=5, help="repeats per engine (default 5)")
    p.add_argument("--batch", type=int, default=1000, help="runs in the batch (default 1000)")
    p.add_argument("--engines", default=None,
                   help="comma-separated subset of engines (default: all)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=_cmd_bench)
    return parser


def main(argv=None) -> int:
    """Entry point of the ``emseat`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except EmseatError as exc:
        print(f"emseat {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
