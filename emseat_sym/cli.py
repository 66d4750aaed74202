"""Command line: ``emseat derive | reproduce | codegen | bench | params``.

Every failure the toolkit expects prints one line on stderr, never a traceback; the exit
status says whose it is (:data:`EXIT_CODES`): 2 for a user's mistake (a bad ``--set``, a
missing or unreadable config file, an out-of-range or implausible value, work beyond
the limits), 1 for a runtime failure (armature contact, a failing or stuck compiler, a
file that cannot be written, a full disk), 130 on Ctrl-C and 143 on SIGTERM (partial
files are removed on the way out), 141 when the reader of stdout went away (``emseat
params | head -1``: the rest is dropped quietly, as ``cat`` would be stopped by SIGPIPE).
Progress lines and warnings go to stderr, so that with ``--json`` stdout holds the JSON
object alone. Output that the terminal's encoding cannot show is escaped, not fatal.
"""

from __future__ import annotations

import argparse
import atexit
import contextlib
import dataclasses
import errno
import gc
import io
import json
import os
import signal
import sys
import threading
import warnings
from pathlib import Path

from emseat_sym import __version__
from emseat_sym.cli_help import EPILOG as _EPILOG
from emseat_sym.cli_help import EXAMPLES as _EXAMPLES
from emseat_sym.cli_help import PLANT_HELP
from emseat_sym.errors import EmseatError, ParameterError
from emseat_sym.limits import (check_work, clear_pending, estimate_work, interrupt_with,
                               study_work, work_limits)
from emseat_sym.progress import finite_or_none, one_line_warning
from emseat_sym.study.sweep_cli import add_seeds_argument, add_sweep_arguments, run_sweep_args

__all__ = ["main", "build_parser", "params_table", "HEADLINE_MEASURES", "EXIT_CODES"]

EXIT_CODES = {"ok": 0, "runtime failure": 1, "user mistake": 2, "output closed": 141,
              "interrupted": 130, "terminated": 143}
"""Exit status of ``emseat`` by outcome."""

HEADLINE_MEASURES = ("acc_rms", "acc_reduction_pct", "acc_wk_rms")
"""Measures of each run and case that ``emseat reproduce --json`` prints: seat
acceleration RMS (m/s²), its reduction against the passive seat (%), and the ISO 2631-1
Wk-weighted RMS (m/s²)."""



def _add_params_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", metavar="F.toml", help="TOML file of parameter overrides")
    p.add_argument("--set", dest="assignments", action="append", default=[],
                   metavar="NAME=VALUE", help="override one parameter (repeatable; "
                                              "`emseat params` lists the names)")
    p.add_argument("--allow-implausible", action="store_true",
                   help="accept values outside the plausible ranges (recorded and warned)")


def _add_limit_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--max-memory", type=float, metavar="GiB", default=None,
                   help="refuse work estimated to need more memory (default 2 GiB, "
                        "or $EMSEAT_MAX_MEMORY_GIB)")
    p.add_argument("--max-seconds", type=float, metavar="S", default=None,
                   help="refuse work estimated to compute longer (default 3600 s, "
                        "or $EMSEAT_MAX_SECONDS)")


def _params(args, plausible: bool = True):
    """The command's parameters; refused if implausible (unless allowed) when ``plausible``."""
    from emseat_sym.params import Params
    base = Params.from_toml(args.config) if args.config else Params()
    params = base.with_assignments(args.assignments)
    if plausible:
        _check_plausible(args, params)
    return params


def _check_plausible(args, params) -> None:
    for sentence in params.check_plausible(allow=args.allow_implausible):
        _warn(args, f"{sentence} (allowed by --allow-implausible)")


def _warn(args, text: str) -> None:
    print(f"emseat {args.command}: warning: {text}", file=sys.stderr, flush=True)


def _cmd_derive(args) -> int:
    # Rendered once per content key: a repeat prints the stored bytes without SymPy.
    from emseat_sym.derive_output import derive_output
    print(derive_output(_params(args), as_json=args.json))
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
    return {run: {case: {k: finite_or_none(m[k]) for k in HEADLINE_MEASURES}
                  for case, m in cases.items()}
            for run, cases in results["runs"].items()}


def _cmd_reproduce(args) -> int:
    overrides = []
    if args.seed is not None:
        overrides.append(f"seed={args.seed}")
    if args.noise_convention is not None:
        overrides.append(f"noise_convention={args.noise_convention}")
    args.assignments = list(args.assignments) + overrides
    params = _params(args, plausible=False)
    design = design_run = None
    if args.design is not None:   # the sized hardware and its law (emseat size --out)
        from emseat_sym.study.design_reproduction import design_claims
        from emseat_sym.study.sizing_design_file import load_design
        if args.plant != "ideal":
            raise ParameterError("--design gives the actuator; leave out --plant")
        args.plant, params, design_run = load_design(args.design, params)
        design = design_claims(args.design)
    from emseat_sym.study.outdir import check_out_path
    check_out_path(args.out)  # before anything reads the folder (it may be "" or "/")
    # Refuse too much work before the heavy libraries are even imported; then the
    # study's own checks (their messages are the more specific), then plausibility.
    import emseat_sym.runs as registry
    from emseat_sym.reporting.figure_sets import prepare_study_drawing, select_figures
    from emseat_sym.system.actuators import get_actuator
    figures = select_figures(args.figures, args.plant)
    study_work(params, len(get_actuator(args.plant).runs()) * len(registry.CASES))
    get_actuator(args.plant).check_params(params)
    if args.seeds is not None:
        from emseat_sym.study.ensemble import check_ensemble
        check_ensemble(params, args.seeds, args.plant)
    from emseat_sym.evaluation.iso2631 import check_measurable
    check_measurable(params)
    _check_plausible(args, params)
    # warms matplotlib up as the study runs, unless its figures were all drawn before
    figure_workers = prepare_study_drawing(params, args.plant, figures, args.format, args.dpi)
    from emseat_sym.study.reproduce import reproduce
    out = Path(args.out)
    before = _snapshot(out)
    # With --json, stdout carries the JSON object only: anything else goes to stderr.
    redirect = contextlib.redirect_stdout(sys.stderr) if args.json else contextlib.nullcontext()
    with redirect:
        derivation = None
        if design_run is not None:     # the law as the sizing ran it
            from emseat_sym.study.comfort import sizing_derivation
            derivation = sizing_derivation(params, design_run)
        results = reproduce(params, out_dir=args.out, progress=not args.quiet,
                            formats=args.format, dpi=args.dpi, plant=args.plant,
                            seeds=args.seeds, figures=figures, design=design,
                            derivation=derivation, figure_workers=figure_workers)
    for flag in results.get("flags", []):
        if not flag.startswith("implausible parameter: "):  # warned about before the run
            _warn(args, flag)
    if args.json:
        after = _snapshot(out)
        written = sorted(rel for rel, st in after.items() if before.get(rel) != st)
        print(json.dumps({
            "out": str(out),
            "files": [str(out / rel) for rel in written],
            "seed": params.road.seed,
            "engine": results["meta"]["engine"],
            "headline": headline(results),
        }, indent=2))
    return 0


def _cmd_audit(args) -> int:
    from emseat_sym.evaluation.actuator import verdict_sentence
    from emseat_sym.study.audit import audit_study
    audit = audit_study(_params(args))
    if args.json:
        print(json.dumps(audit, indent=2))
        return 0
    head = ("run", "case", "p50 V", "p99 V", "max V", "above V_bat", "inductive p50",
            "motional p50", "resistive p50", "field max J", "feasible")
    rows = [(run, case, f"{a['voltage_p50_V']:.4g}", f"{a['voltage_p99_V']:.4g}",
             f"{a['voltage_max_V']:.4g}", f"{100 * a['frac_above_V_bat']:.1f} %",
             f"{a['inductive_p50_V']:.4g}", f"{a['motional_p50_V']:.4g}",
             f"{a['resistive_p50_V']:.4g}", f"{a['field_energy_max_J']:.4g}",
             "yes" if a["feasible"] else "no")
            for run, cases in audit.items() for case, a in cases.items()]
    widths = [max(len(r[k]) for r in [head, *rows]) for k in range(len(head))]
    for r in [head, *rows]:
        print("  ".join(c.ljust(w) for c, w in zip(r, widths)))
    run = next(iter(audit))
    print(verdict_sentence(run, next(iter(audit[run].values()))))
    return 0


def _cmd_size_types(args) -> int:
    from emseat_sym.study.sizing_space import SPACES, check_laws, check_types
    from emseat_sym.study.sizing_types import check_count, size_types, types_text
    for flag in ("budget", "supplies", "budgets"):
        if getattr(args, flag) is not None:
            raise ParameterError(f"--{flag} is an option of the coil's tracking search; "
                                 "add --tracking")
    params = _params(args)
    kinds = None if args.types is None else check_types(args.types)
    laws = None if args.laws is None else check_laws(args.laws, kinds or tuple(SPACES))
    n = check_count(args.check_seeds, args.quick)
    if args.out is not None:
        from emseat_sym.study.outdir import check_out_path
        check_out_path(args.out)  # before any work
    result = size_types(params, quick=args.quick, types=kinds, laws=laws, check_seeds=n,
                        out_dir=args.out, progress=not args.quiet)
    print(json.dumps(result, indent=2) if args.json else types_text(result))
    if args.out is not None and not args.json:
        print(f"wrote {args.out}/: {', '.join(result['files'])}")
    return 0


def _cmd_size(args) -> int:
    if not args.tracking:
        return _cmd_size_types(args)
    if args.types is not None or args.laws is not None:
        raise ParameterError("--types and --laws choose what the search over actuator types "
                             "tries; leave them out with --tracking")
    from emseat_sym.study.sizing import size, sizing_text
    from emseat_sym.study.sizing_design import check_levels
    params = _params(args)
    from emseat_sym.study.sizing_axes import check_copper
    budget = None if args.budget is None else check_copper(
        "--budget", check_levels("--budget", [args.budget], "kg")[0], args.allow_implausible)
    dpi = None
    if args.dpi is not None:
        try:
            dpi = int(args.dpi)
        except ValueError:
            raise ParameterError(f"--dpi {args.dpi!r} is not an integer; allowed: an "
                                 "integer such as 150") from None
    from emseat_sym.reporting.style import DPI_DEFAULT, check_dpi, parse_formats
    parse_formats(args.format)
    check_dpi(DPI_DEFAULT if dpi is None else dpi)
    if args.out is not None:
        from emseat_sym.study.outdir import check_out_path
        check_out_path(args.out)  # before any work
    from emseat_sym.study.sizing_check import check_seed_count
    check_seeds = check_seed_count(args.check_seeds, args.quick)
    result = size(params, quick=args.quick, budget=budget, supplies=args.supplies,
                  budgets=args.budgets, out_dir=args.out, formats=args.format, dpi=dpi,
                  progress=not args.quiet, check_seeds=check_seeds,
                  allow_implausible=args.allow_implausible)
    print(json.dumps(result, indent=2) if args.json else sizing_text(result))
    if args.out is not None and not args.json:
        from emseat_sym.study.sizing_design_file import NO_TRACKING_DESIGN
        print(f"wrote {args.out}/: {', '.join(result['files'])}")
        print(f"({NO_TRACKING_DESIGN}.)")
    return 0


def _cmd_codegen(args) -> int:
    from emseat_sym.embedded.embed import write_generated
    files = write_generated(args.out, _params(args))
    for f in files:
        print(f)
    return 0


def _cmd_bench(args) -> int:
    params = _params(args)
    # The batch's compute time, refused before the heavy libraries are imported
    # (run_bench checks again, with its memory, once they are).
    from emseat_sym.paramspec import shown
    batch = 1000 if args.batch is None else args.batch
    check_work(estimate_work(params.n_steps, max(batch, 1), held_runs=1),
               what=f"--batch {shown(batch)}")
    from emseat_sym.bench.runner import run_bench
    from emseat_sym.bench.text import bench_text
    result = run_bench(params, repeat=args.repeat, batch=args.batch,
                       engines=args.engines, progress=not args.quiet,
                       sections=args.sections, quick=args.quick)
    print(json.dumps(result, indent=2) if args.json else bench_text(result))
    return 0


def _default_text(value) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def params_table(infos) -> str:
    """An aligned plain-text table of :class:`~emseat_sym.paramspec.FieldInfo` rows.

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


def _add_export_parser(sub) -> None:
    """``emseat export TARGET``: one sub-command per target of the export registry."""
    from emseat_sym.export import TARGETS
    p = _sub(sub, "export", "write models and controllers for other tools")
    targets = p.add_subparsers(dest="target", required=True, metavar="TARGET")
    for name, target in TARGETS.items():
        q = targets.add_parser(name, help=target.help,
                               description=target.help[0].upper() + target.help[1:] + ".",
                               epilog=target.examples,
                               formatter_class=argparse.RawDescriptionHelpFormatter)
        _add_params_options(q)
        q.add_argument("--out", required=True, metavar="DIR",
                       help="output folder (replaced as one unit)")
        q.add_argument("--quiet", action="store_true", help="no progress lines")
        target.add_arguments(q)
        q.set_defaults(func=_cmd_export)


def _cmd_export(args) -> int:
    from emseat_sym.export import get_target
    for f in get_target(args.target).run(args, _params(args)):
        print(f)
    return 0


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
    p.add_argument("--format", default="png", metavar="png,pdf,svg",
                   help="figure formats, comma-separated (default: png)")
    p.add_argument("--dpi", type=int, default=None,
                   help="PNG resolution in dots per inch (default: 150)")
    p.add_argument("--figures", default="paper", metavar="paper|all|NAME,...",
                   help="which figures to draw: the paper's (default), all, or figure "
                        "names, comma-separated (the report names the others)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    _add_limit_options(p)
    p.add_argument("--json", action="store_true",
                   help="print one JSON object: the files written and, per run and case, "
                        "the acceleration RMS, its reduction against the passive seat and "
                        "the Wk-weighted RMS")
    p.add_argument("--design", default=None, metavar="FILE",
                   help="run the study on a sized design: the design.json that emseat "
                        "size --out writes (its actuator, hardware, supply and law); the "
                        "report and results.json name the file and set the sizing's "
                        "claims beside this run's seed")
    p.add_argument("--plant", default="ideal", metavar="ACTUATOR",
                   help=PLANT_HELP)
    add_seeds_argument(p)
    p.set_defaults(func=_cmd_reproduce)

    p = _sub(sub, "sweep", "run the laws over a grid of parameters and road seeds")
    _add_params_options(p)
    add_sweep_arguments(p)
    _add_limit_options(p)
    p.set_defaults(func=lambda a: run_sweep_args(a, _params(a)))

    p = _sub(sub, "audit", "the coil voltage each ideal-current run would need")
    _add_params_options(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_audit)

    p = _sub(sub, "size", "search actuator type x geometry x law under V_bat and i_max")
    _add_params_options(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--quick", action="store_true",
                   help="a small grid on 4 s of road (well under a minute)")
    p.add_argument("--types", default=None, metavar="TYPE,...",
                   help="actuator types to size: coil, voice_coil, hybrid (default all)")
    p.add_argument("--laws", default=None, metavar="RUN,...",
                   help="law runs to try (default each type's: skyhook, h2_lqg and its "
                        "tracking law; h2_lqg with --quick)")
    p.add_argument("--tracking", action="store_true",
                   help="the coil's tracking search instead (gap, K, bias and poles of "
                        "ismc_bias, with its supply and copper frontiers), kept for "
                        "comparison: the paper's pole area, a winding of zero thickness, "
                        "no armature-mass or thermal limit, no end stops (armature contact is its verdict; --set "
                        "end_stops=on adds them) and no design.json; --types coil "
                        "--laws ismc_bias sizes that law on buildable coils with end "
                        "stops and writes one")
    p.add_argument("--budget", default=None, metavar="KG",
                   help="copper mass per magnet, kg (default: copper_budget)")
    p.add_argument("--supplies", default=None, metavar="V,V,...",
                   help="supply voltages of the frontier against V_bat (default "
                        "48,96,200,400,800; 48,200,800 with --quick; none to skip)")
    p.add_argument("--budgets", default=None, metavar="KG,KG,...",
                   help="copper budgets of the frontier against copper (default "
                        "5,10,20,40; 5,20 with --quick; none to skip)")
    p.add_argument("--check-seeds", default=None, metavar="N",
                   help="road seeds every frontier design runs on (default 20, 2 with "
                        "--quick; with --tracking: N more seeds, default 4, 1 with --quick)")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="write design.json (the chosen design as a model to re-simulate, "
                        "docs/design_file.md), roads.nc (its check's roads), the frontiers "
                        "and sizing_types.md into DIR (replaced as one unit; with --tracking "
                        "the candidate table, the frontiers, their figures and sizing.md, "
                        "no design.json)")
    p.add_argument("--format", default="png", metavar="png,pdf,svg",
                   help="figure formats with --out, comma-separated (default: png)")
    p.add_argument("--dpi", default=None, help="PNG resolution with --out (default: 150)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=_cmd_size)

    p = _sub(sub, "codegen", "write the embeddable controller C and closed-loop C")
    _add_params_options(p)
    p.add_argument("--out", default="generated", help="output folder (default: generated/)")
    p.set_defaults(func=_cmd_codegen)

    _add_export_parser(sub)

    p = _sub(sub, "bench", "time the closed loop on every engine")
    _add_params_options(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--repeat", type=int, default=None,
                   help="repeats per engine (default 5, 3 with --quick)")
    p.add_argument("--batch", type=int, default=None,
                   help="runs in the batch (default 1000, 200 with --quick)")
    p.add_argument("--engines", default=None,
                   help="comma-separated subset of engines (default: all; c with --quick)")
    from emseat_sym.bench.goals import DEFAULT_SECTIONS, NAMED_ONLY, SECTIONS
    p.add_argument("--sections", default=None,
                   help=f"comma-separated subset of {', '.join(SECTIONS)} (default: "
                        f"{', '.join(DEFAULT_SECTIONS)}; "
                        + "; ".join(f"{s} only when named: {why}"
                                    for s, why in NAMED_ONLY.items()) + ")")
    p.add_argument("--quick", action="store_true",
                   help="a fast subset: fewer repeats, the c engine, one lane width")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    _add_limit_options(p)
    p.set_defaults(func=_cmd_bench)

    p = _sub(sub, "params", "list every parameter with its unit, default and allowed range")
    p.add_argument("--json", action="store_true", help="print one JSON list")
    p.set_defaults(func=_cmd_params)
    return parser


class _Terminated(BaseException):
    """SIGTERM, raised as an exception so that every ``finally`` cleans up."""


def _on_sigterm(signum, frame):
    interrupt_with(_Terminated())


def _on_sigint(signum, frame):
    interrupt_with(KeyboardInterrupt())


class _ClosedOutput(io.TextIOBase):
    """Standard output when it was closed before the start (``emseat params >&-``): a
    write fails as on a closed descriptor, and the command reports it in one line."""

    def writable(self) -> bool:
        return True

    def write(self, text: str) -> int:
        raise OSError(errno.EBADF, "standard output is closed")


# At exit the interpreter's last collection walks every object a command made (tens of
# milliseconds after a study); frozen, they are left to the end of the process.
atexit.register(gc.freeze)


def _prepare_process() -> None:
    """Streams that escape what their encoding cannot show, and one that fails in one line
    in place of a closed stdout; a usable Matplotlib backend."""
    if sys.stdout is None:
        sys.stdout = _ClosedOutput()
    if sys.stderr is None:  # started with stderr closed: messages go nowhere, not to stdout
        sys.stderr = open(os.devnull, "w", encoding="utf-8")
    for stream in (sys.stdout, sys.stderr):
        if hasattr(stream, "reconfigure"):
            with contextlib.suppress(Exception):
                stream.reconfigure(errors="backslashreplace")
    # Figures are drawn through FigureCanvasAgg; an invalid MPLBACKEND would make the
    # import of matplotlib itself fail, so the process uses Agg whatever is set.
    if os.environ.get("MPLBACKEND") and "matplotlib" not in sys.modules:
        os.environ["MPLBACKEND"] = "agg"


def _drop_stdout() -> None:
    """Point stdout at /dev/null, so the interpreter's final flush cannot fail again."""
    with contextlib.suppress(Exception):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)


def _error_text(exc: BaseException) -> str:
    text = str(exc).strip()
    if isinstance(exc, OSError) and exc.strerror:
        where = exc.filename if exc.filename is not None else "the output"
        text = f"cannot write {where}: {exc.strerror}"
    return text.splitlines()[0] if "\n" in text and not isinstance(exc, EmseatError) else text


def main(argv=None) -> int:
    """Entry point of the ``emseat`` console script; returns the exit status
    (:data:`EXIT_CODES`)."""
    _prepare_process()
    parser = build_parser()
    args = parser.parse_args(argv)
    prog = f"emseat {args.command}"
    # Both signals are raised through limits.interrupt_with, which keeps them until they
    # are handled (an ignored Ctrl-C, as in a background job, stays ignored).
    old_term = old_int = None
    if threading.current_thread() is threading.main_thread():
        old_term = signal.signal(signal.SIGTERM, _on_sigterm)
        if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            old_int = signal.signal(signal.SIGINT, _on_sigint)
    old_show = warnings.showwarning
    warnings.showwarning = one_line_warning
    try:
        if args.command != "params":       # every other command may cache or compile
            from emseat_sym.cache import checked_cache_dir
            checked_cache_dir()
        with work_limits(getattr(args, "max_memory", None), getattr(args, "max_seconds", None)):
            status = args.func(args)
        sys.stdout.flush()
        return status
    except ParameterError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    except EmseatError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
    except _Terminated:
        print(f"{prog}: terminated", file=sys.stderr)
        return 143
    except BrokenPipeError:
        _drop_stdout()
        return 141
    except OSError as exc:
        _drop_stdout()
        print(f"{prog}: error: {_error_text(exc)}", file=sys.stderr)
        return 1
    finally:
        warnings.showwarning = old_show
        clear_pending()
        if old_term is not None:
            signal.signal(signal.SIGTERM, old_term)
        if old_int is not None:
            signal.signal(signal.SIGINT, old_int)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
