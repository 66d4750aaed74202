"""Command line: ``emseat derive | reproduce | codegen | bench | params``.

A user's mistake (a bad ``--set``, a missing config file, an out-of-range value), and any
other error the toolkit raises on purpose, prints one line on stderr and exits with
status 2; nothing is half-written on disk. An unexpected exception exits with status 1.
Progress lines go to stderr, so that with ``--json`` stdout holds the JSON object alone.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import json
import sys
from pathlib import Path

from emseat_sym import __version__
from emseat_sym.errors import EmseatError

__all__ = ["main", "build_parser", "params_table", "HEADLINE_MEASURES"]

HEADLINE_MEASURES = ("acc_rms", "acc_reduction_pct", "acc_wk_rms")
"""Measures of each run and case that ``emseat reproduce --json`` prints: seat
acceleration RMS (m/s²), its reduction against the passive seat (%), and the ISO 2631-1
Wk-weighted RMS (m/s²)."""

_EPILOG = """\
examples:
  emseat derive                          the derivation and the design verdicts as text
  emseat params                          every parameter with unit, default and range
  emseat reproduce --out out             the paper's C-road study into out/
  emseat codegen --out generated         the embeddable controller C
  emseat bench --engines c,casadi_vm     time two engines only

`emseat COMMAND --help` explains one command. Exit status: 0 on success; 2 on an
error the toolkit reports in one line (a bad parameter or command line, armature
contact, a failing compiler); 1 on any other failure.
"""

_EXAMPLES = {
    "derive": """\
examples:
  emseat derive
  emseat derive --json > derivation.json
  emseat derive --set zeta=0.8 --set wn=50     another design point
  emseat derive --config seat.toml             overrides from a TOML file
""",
    "reproduce": """\
examples:
  emseat reproduce                             into out/, progress on stderr
  emseat reproduce --out run_seed3 --seed 3    another road realization
  emseat reproduce --noise-convention simulink
  emseat reproduce --set m_s=100 --set d_amp=400 --quiet
  emseat reproduce --json > summary.json       files written and headline numbers
""",
    "codegen": """\
examples:
  emseat codegen --out generated               regenerate the committed C
  emseat codegen --out /tmp/c --set K=15       C with other magnet parameters
""",
    "bench": """\
examples:
  emseat bench
  emseat bench --json > bench.json
  emseat bench --engines c,c_ctypes --repeat 21 --batch 200
  emseat bench --quick                         a fast subset of every section
  emseat bench --sections lanes,derive         two sections only
""",
    "params": """\
examples:
  emseat params                                an aligned table
  emseat params --json                         one JSON list, one object per parameter
""",
}


def _add_params_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", metavar="F.toml", help="TOML file of parameter overrides")
    p.add_argument("--set", dest="assignments", action="append", default=[],
                   metavar="NAME=VALUE", help="override one parameter (repeatable; "
                                              "`emseat params` lists the names)")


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


def _snapshot(folder: Path) -> dict[Path, tuple[int, int]]:
    """``{relative path: (inode, mtime_ns)}`` of every regular file under ``folder``.

    Every writer of the toolkit replaces a file by a new one (a new inode), so a file
    that a command wrote differs from its snapshot even within one clock tick.
    """
    if not folder.is_dir():
        return {}
    found = {}
    for path in folder.rglob("*"):
        if path.is_file() and not path.name.startswith("."):
            st = path.stat()
            found[path.relative_to(folder)] = (st.st_ino, st.st_mtime_ns)
    return found


def headline(results) -> dict:
    """``{run: {case: {measure: value}}}`` of :data:`HEADLINE_MEASURES` from a results dict."""
    from emseat_sym.progress import finite_or_none
    return {run: {case: {k: finite_or_none(m[k]) for k in HEADLINE_MEASURES}
                  for case, m in cases.items()}
            for run, cases in results["runs"].items()}


def _cmd_reproduce(args) -> int:
    from emseat_sym.study.simulate import reproduce
    overrides = []
    if args.seed is not None:
        overrides.append(f"seed={args.seed}")
    if args.noise_convention is not None:
        overrides.append(f"noise_convention={args.noise_convention}")
    args.assignments = list(args.assignments) + overrides
    params = _params(args)
    out = Path(args.out)
    before = _snapshot(out)
    # With --json, stdout carries the JSON object only: anything else goes to stderr.
    redirect = contextlib.redirect_stdout(sys.stderr) if args.json else contextlib.nullcontext()
    with redirect:
        results = reproduce(params, out_dir=out, progress=not args.quiet)
    if args.json:
        after = _snapshot(out)
        written = sorted(rel for rel, st in after.items() if before.get(rel) != st)
        print(json.dumps({
            "out": str(out),
            "files": [str(out / rel) for rel in written],
            "seed": results["road"]["seed"],
            "engine": results["meta"]["engine"],
            "headline": headline(results),
        }, indent=2))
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
                       engines=args.engines, progress=not args.quiet,
                       sections=args.sections, quick=args.quick)
    print(json.dumps(result, indent=2) if args.json else bench_text(result))
    return 0


def _default_text(value) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def params_table(infos) -> str:
    """An aligned plain-text table of :class:`~emseat_sym.params.FieldInfo` rows.

    The description comes last and is not padded, so long ones do not widen the table.
    """
    header = ("name", "group", "default", "unit", "allowed", "ref", "description")
    rows = [(fi.name, fi.group, _default_text(fi.default), fi.unit or "-", fi.allowed,
             fi.ref or "-", fi.doc) for fi in infos]
    widths = [max(len(r[k]) for r in [header, *rows]) for k in range(len(header) - 1)]

    def line(cells):
        return "  ".join(c.ljust(w) for c, w in zip(cells, widths)) + "  " + cells[-1]

    rule = tuple("-" * w for w in widths) + ("-" * len(header[-1]),)
    return "\n".join([line(header), line(rule), *(line(r) for r in rows)])


def _cmd_params(args) -> int:
    from emseat_sym.params import Params
    infos = Params.describe()
    if args.json:
        print(json.dumps([dataclasses.asdict(fi) for fi in infos], indent=2))
    else:
        print(params_table(infos))
    return 0


def _sub(sub, name: str, help_text: str) -> argparse.ArgumentParser:
    return sub.add_parser(name, help=help_text, description=help_text[0].upper() + help_text[1:]
                          + ".", epilog=_EXAMPLES[name],
                          formatter_class=argparse.RawDescriptionHelpFormatter)


def build_parser() -> argparse.ArgumentParser:
    """The ``emseat`` argument parser."""
    parser = argparse.ArgumentParser(
        prog="emseat",
        description="Symbolic modelling and controller synthesis of an electromagnetic "
                    "active seat suspension.",
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"emseat {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = _sub(sub, "derive", "derive the linearization and designs; verify them")
    _add_params_options(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_derive)

    p = _sub(sub, "reproduce", "run the paper's C-road study and write the report")
    _add_params_options(p)
    p.add_argument("--out", default="out", help="output folder (default: out/)")
    p.add_argument("--seed", type=int, help="road noise seed")
    p.add_argument("--noise-convention", choices=("iso", "simulink"),
                   help="white-noise scaling of the road (default: iso)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object: the files written and, per run and case, "
                        "the acceleration RMS, its reduction against the passive seat and "
                        "the Wk-weighted RMS")
    p.set_defaults(func=_cmd_reproduce)

    p = _sub(sub, "codegen", "write the embeddable controller C and closed-loop C")
    _add_params_options(p)
    p.add_argument("--out", default="generated", help="output folder (default: generated/)")
    p.set_defaults(func=_cmd_codegen)

    p = _sub(sub, "bench", "time the closed loop on every engine")
    _add_params_options(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--repeat", type=int, default=None,
                   help="repeats per engine (default 5, 3 with --quick)")
    p.add_argument("--batch", type=int, default=None,
                   help="runs in the batch (default 1000, 200 with --quick)")
    p.add_argument("--engines", default=None,
                   help="comma-separated subset of engines (default: all; c with --quick)")
    p.add_argument("--sections", default=None,
                   help="comma-separated subset of import,derive,study,engines,batch,lanes "
                        "(default: all)")
    p.add_argument("--quick", action="store_true",
                   help="a fast subset: fewer repeats, the c engine, one lane width")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=_cmd_bench)

    p = _sub(sub, "params", "list every parameter with its unit, default and allowed range")
    p.add_argument("--json", action="store_true", help="print one JSON list")
    p.set_defaults(func=_cmd_params)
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
