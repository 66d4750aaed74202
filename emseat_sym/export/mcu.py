"""``emseat export mcu``: the controller in single precision on a Cortex-M4F.

The target writes the embeddable controller printed in ``float``
(:func:`~emseat_sym.embedded.cprinter.controller_source` with ``precision="single"``,
from the same lifted laws as ``emseat codegen``'s double version), a processor-in-the-loop
program for QEMU's ``mps2-an386`` board (Cortex-M4 with the single-precision FPU; vector
table, reset handler, semihosting files, SysTick clock, linker script) with its host twin,
and a Makefile with the exact commands. Where ``arm-none-eabi-gcc`` is installed it also
cross-compiles the controller and the program (:data:`CPU_FLAGS`, :data:`C_FLAGS`,
warning-free under ``-Werror``) and reports their flash and RAM from
``arm-none-eabi-size`` and the controller's stack from ``-fstack-usage``.

The folder::

    controller/emseat_controller.h, .c   the controller in float
    pil/pil.h, pil.c                     the processor-in-the-loop program (both sides)
    pil/pil_semihost.c, mps2_an386.ld    its bare-metal side
    pil/pil_stdio.c                      its host side
    Makefile                             make [all | host | run | size]
    manifest.json                        files (SHA-256), flags, tools, sizes
    build/                               the objects and pil.elf (when built)

The program reads ``states.bin`` and writes ``currents.bin`` in its working folder
(:func:`write_states`, :func:`read_currents`; the layout is described in ``pil.c``):
blocks of measured states, each with its law, sample period and parameter struct, in,
the two currents (the voltage law: the two coil voltages), the status and the clock
ticks of every control call out. The laws are the two current laws and the coils' two
drives (:data:`LAW_CODES`).
:func:`run_pil` runs it on the host or in QEMU (``-icount shift=0``: one instruction per
nanosecond, :data:`INSNS_PER_TICK` instructions per SysTick tick).

Examples
--------
>>> TARGET.name, "-mfpu=fpv4-sp-d16" in CPU_FLAGS, "-ffp-contract=off" in C_FLAGS
('mcu', True, True)
>>> INSNS_PER_TICK
40.0
>>> record_dtype("single").itemsize, record_dtype("double").itemsize
(16, 24)
"""

from __future__ import annotations

import hashlib
import json
import re
import shutil
import struct
from importlib import resources
from pathlib import Path

from emseat_sym.errors import CodegenError, CompileError, ParameterError
from emseat_sym.export import ExportTarget
from emseat_sym.progress import say
from emseat_sym.runs import DRIVE_BIAS, DRIVE_VOLTAGE, LAW_ISMC, LAW_SFC
from emseat_sym.seat_signals import LAW_STATE, MEASURED

__all__ = ["TARGET", "ARM_CC", "ARM_SIZE", "QEMU", "MACHINE", "CPU_FLAGS", "C_FLAGS",
           "MCU_FLAGS", "LINK_FLAGS", "QEMU_FLAGS", "SYSTICK_HZ", "INSNS_PER_TICK",
           "CPU_HZ", "LAW_CODES", "MEAS_ORDER", "COIL_MEAS_ORDER", "VOLTAGE_LAW",
           "sample_width", "tool", "mcu_sources", "write_mcu",
           "cross_build", "host_build", "write_states", "read_currents", "run_pil",
           "record_dtype", "size_lines"]

ARM_CC, ARM_SIZE, QEMU = "arm-none-eabi-gcc", "arm-none-eabi-size", "qemu-system-arm"
"""The cross compiler, its size tool and the emulator (found on ``PATH``)."""

MACHINE = "mps2-an386"
"""QEMU's board: an ARM MPS2 FPGA image with a Cortex-M4 and its FPv4-SP FPU."""

CPU_FLAGS = ("-mcpu=cortex-m4", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard", "-mthumb")
"""The Cortex-M4F: single-precision FPU, floats passed in FPU registers."""

C_FLAGS = ("-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic",
           "-Wdouble-promotion", "-Wfloat-conversion", "-ffp-contract=off",
           "-fno-math-errno")
"""Both sides, controller and program alike: warnings are errors, any promotion to
double is one, no fused multiply-add (the host and the MCU round each operation alike),
and ``sqrtf`` is the FPU's instruction (no errno path)."""

MCU_FLAGS = ("-ffunction-sections", "-fdata-sections")
"""Bare metal only: one section per function and datum, so the linker keeps what is used
(the builtins stay on: `powf(x, 2)` is `x*x` and `sqrtf` the FPU's VSQRT, as on the host)."""

LINK_FLAGS = ("-nostartfiles", "-T", "pil/mps2_an386.ld", "-Wl,--gc-sections", "-lm",
              "-lc", "-lgcc")
"""The program's link on the MCU: its own start-up code, newlib's ``fminf``/``fmaxf``."""

QEMU_FLAGS = ("-M", MACHINE, "-nographic", "-semihosting", "-icount", "shift=0")
"""QEMU's options (the program follows ``-kernel``): one instruction per nanosecond; the
semihosting console (the program's text) goes to QEMU's stderr."""

SYSTICK_HZ = 25e6
"""The processor clock QEMU's mps2 boards give the SysTick."""

INSNS_PER_TICK = 1e9 / SYSTICK_HZ
"""Instructions per SysTick tick under ``-icount shift=0`` (1 ns each)."""

CPU_HZ = 168e6
"""A Cortex-M4F's clock (STM32F4 class) for the time an instruction count means."""

VOLTAGE_LAW = f"{LAW_SFC}_{DRIVE_VOLTAGE}"
"""The coils' voltage law (``emseat_<key>_control``), the one law that reads the coils."""

LAW_CODES = {LAW_SFC: 0, LAW_ISMC: 1, f"{LAW_ISMC}_{DRIVE_BIAS}": 2, VOLTAGE_LAW: 3}
"""The program's code of each law of the single-precision controller: the current laws
of the two families, then the coil drives (``<family>_<drive>``, the C function
``emseat_<key>_control``): the sliding mode through the bias-current drive, and the
voltage law."""

MEAS_ORDER = (*MEASURED, LAW_STATE.name)
"""A sample in ``states.bin``, as ``pil.c`` reads it: the measured states and the ISMC
integral (read only by a block with ``given_xi``)."""

COIL_MEAS_ORDER = ("psi_upper", "psi_lower", "a_c")
"""What a sample of the voltage law holds after :data:`MEAS_ORDER`: both flux linkages
(V s) and the body acceleration (m/s^2), its ``emseat_coil_meas_t``."""


def sample_width(law: str) -> int:
    """Values per sample of ``law``'s block in ``states.bin``."""
    return len(MEAS_ORDER) + (len(COIL_MEAS_ORDER) if law == VOLTAGE_LAW else 0)

_MAGIC = 0x314D5345
_PIL_FILES = ("pil.h", "pil.c", "pil_semihost.c", "pil_stdio.c", "mps2_an386.ld")
_MANIFEST = "manifest.json"
_MCU_SOURCES = ("controller/emseat_controller.c", "pil/pil.c", "pil/pil_semihost.c")
_TIMEOUT_S = 300.0


def tool(name: str) -> str | None:
    """The path of ``name`` on ``PATH``, or None."""
    return shutil.which(name)


def _makefile() -> str:
    flags = {"@CPU_FLAGS@": " ".join(CPU_FLAGS), "@C_FLAGS@": " ".join(C_FLAGS),
             "@MCU_FLAGS@": " ".join(MCU_FLAGS), "@LINK_FLAGS@": " ".join(LINK_FLAGS),
             "@QEMU_FLAGS@": " ".join(QEMU_FLAGS), "@ARM_CC@": ARM_CC,
             "@ARM_SIZE@": ARM_SIZE, "@QEMU@": QEMU}
    text = _template("Makefile.in")
    for key, value in flags.items():
        text = text.replace(key, value)
    return text


def _template(name: str) -> str:
    return resources.files("emseat_sym.embedded").joinpath(
        "templates", "mcu", name).read_text("utf-8")


def mcu_sources(derivation=None) -> dict:
    """Every source file of the target's folder, by its path in it (nothing is written).

    Raises
    ------
    CodegenError
        If the laws cannot be printed faithfully in single precision.
    """
    from emseat_sym.embedded.cprinter import controller_source
    files = {f"controller/{name}": text for name, text in
             controller_source(derivation, precision="single").items()}
    files.update({f"pil/{name}": _template(name) for name in _PIL_FILES})
    files["Makefile"] = _makefile()
    return files


def _run(argv, what: str, cwd: Path | None = None):
    from emseat_sym.toolchain.subproc import run_tool
    proc = run_tool(argv, _TIMEOUT_S, what, cwd=cwd)
    if proc.returncode != 0:
        raise CompileError(f"{what} failed (exit {proc.returncode}): "
                           f"{(proc.stderr or proc.stdout).strip()[:2000]}")
    return proc


def _sizes(objects, folder: Path) -> dict:
    """``arm-none-eabi-size`` (Berkeley) of each object: text, data, bss in bytes."""
    out = _run([tool(ARM_SIZE) or ARM_SIZE, *map(str, objects)], ARM_SIZE, folder).stdout
    sizes = {}
    for line in out.splitlines()[1:]:
        text, data, bss, _dec, _hex, name = line.split(None, 5)
        sizes[Path(name).name] = {"text": int(text), "data": int(data), "bss": int(bss),
                                  "flash": int(text) + int(data),
                                  "ram": int(data) + int(bss)}
    return sizes


def _stack_usage(su: Path) -> dict:
    """Stack bytes of each public control function (``-fstack-usage``; static)."""
    usage = {}
    for line in su.read_text().splitlines():
        m = re.match(r".*:(\w+)\t(\d+)\t(\w+)", line)
        if m and not m.group(1).endswith("_"):
            usage[m.group(1)] = int(m.group(2))
    return usage


def cross_build(folder) -> dict:
    """Cross-compile the controller and the program in ``folder`` (written by
    :func:`write_mcu`) into ``folder/build``.

    Returns
    -------
    dict
        ``controller`` and ``image`` (``pil.elf``): text, data, bss, flash (text + data)
        and ram (data + bss) in bytes; ``stack`` (bytes per public function of the
        controller); ``commands`` (the command lines run, in ``folder``).

    Raises
    ------
    CompileError
        If ``arm-none-eabi-gcc`` is not installed or a build fails (any warning is one).
    """
    folder = Path(folder)
    cc = tool(ARM_CC)
    if cc is None:
        raise CompileError(f"{ARM_CC} not found on PATH (apt-get install gcc-arm-none-eabi "
                           "libnewlib-arm-none-eabi)")
    (folder / "build").mkdir(exist_ok=True)
    obj = ["-c", "controller/emseat_controller.c", "-fstack-usage",
           "-o", "build/emseat_controller.o"]
    elf = ["-I", "controller", "-I", "pil", *_MCU_SOURCES, *LINK_FLAGS, "-o", "build/pil.elf"]
    commands = [[ARM_CC, *CPU_FLAGS, *C_FLAGS, *MCU_FLAGS, *obj],
                [ARM_CC, *CPU_FLAGS, *C_FLAGS, *MCU_FLAGS, *elf]]
    for argv in commands:
        _run([cc, *argv[1:]], ARM_CC, folder)
    sizes = _sizes(["build/emseat_controller.o", "build/pil.elf"], folder)
    return {"controller": sizes["emseat_controller.o"], "image": sizes["pil.elf"],
            "stack": _stack_usage(folder / "build" / "emseat_controller.su"),
            "commands": [" ".join(argv) for argv in commands]}


def host_build(folder, controller=None, precision: str = "single", out=None) -> Path:
    """The program built for this machine (the system compiler, :data:`C_FLAGS`).

    ``controller``: the folder of the controller to link (default ``folder/controller``;
    ``generated/controller`` with ``precision="double"`` for the double version).
    Returns the executable (``out``, default ``folder/build/pil_host_<precision>``).
    """
    from emseat_sym.embedded.precision import c_type
    from emseat_sym.toolchain.compiler import find_compiler
    folder = Path(folder).resolve()
    cc = find_compiler()
    if cc is None:
        raise CompileError("no C compiler found (set $CC or install cc)")
    controller = folder / "controller" if controller is None else Path(controller).resolve()
    exe = Path(out) if out is not None else folder / "build" / f"pil_host_{precision}"
    exe.parent.mkdir(parents=True, exist_ok=True)
    _run([*cc, *C_FLAGS, f"-DPIL_REAL={c_type(precision)}", "-I", str(controller), "-I",
          str(folder / "pil"), str(controller / "emseat_controller.c"),
          str(folder / "pil" / "pil.c"), str(folder / "pil" / "pil_stdio.c"), "-o",
          str(exe), "-lm"], "the host build of the PIL program")
    return exe


def record_dtype(precision: str):
    """One sample of ``currents.bin`` (a NumPy dtype): i_upper, i_lower (the voltage law:
    u_upper, u_lower in those fields), status, ticks."""
    import numpy as np
    real = "<f4" if precision == "single" else "<f8"
    return np.dtype([("i_upper", real), ("i_lower", real), ("status", "<u4"),
                     ("ticks", "<u4")])


def write_states(path, blocks, precision: str = "single") -> None:
    """Write ``states.bin``: ``blocks`` of ``(law, T_s, params, states, given_xi)``.

    ``law`` a key of :data:`LAW_CODES`; ``T_s`` in s (the voltage law's update period
    h); ``params`` every field of :data:`~emseat_sym.embedded.fields.PARAM_FIELDS` by
    name; ``states`` an (n, 5) array in :data:`MEAS_ORDER` (SI units; the voltage law's
    (n, 8), then :data:`COIL_MEAS_ORDER`), rounded to the precision's real type;
    ``given_xi``: each call starts from the sample's ξ (else the controller integrates
    its own from 0).
    """
    import numpy as np
    from emseat_sym.embedded.fields import PARAM_FIELDS
    real = np.float32 if precision == "single" else np.float64
    parts = [struct.pack("<2I", _MAGIC, len(blocks))]
    for law, T_s, params, states, given_xi in blocks:
        if law not in LAW_CODES:
            raise ParameterError(f"law = {law!r} is not allowed; choose one of "
                                 f"{', '.join(LAW_CODES)}")
        states = np.asarray(states, dtype=float)
        if states.ndim != 2 or states.shape[1] != sample_width(law):
            raise ParameterError(f"states must be (n, {sample_width(law)}); got "
                                 f"{states.shape}")
        parts.append(struct.pack("<4I", LAW_CODES[law], len(states), len(PARAM_FIELDS),
                                 int(bool(given_xi))))
        values = [T_s, *(params[f.name] for f in PARAM_FIELDS)]
        parts.append(np.asarray(values, dtype=real).tobytes())
        parts.append(np.ascontiguousarray(states, dtype=real).tobytes())
    Path(path).write_bytes(b"".join(parts))


def read_currents(path, lengths, precision: str = "single") -> list:
    """The records of ``currents.bin``, one structured array per block of ``lengths``."""
    import numpy as np
    data = np.fromfile(path, dtype=record_dtype(precision))
    if len(data) != sum(lengths):
        raise CompileError(f"the PIL program wrote {len(data)} samples, not {sum(lengths)}")
    return np.split(data, np.cumsum(lengths)[:-1])


def run_pil(program, blocks, workdir, precision: str = "single") -> list:
    """Run the program (a host executable, or ``pil.elf`` in QEMU) on ``blocks``.

    Returns the records of each block (:func:`read_currents`).

    Raises
    ------
    CompileError
        If QEMU is not installed, or the program fails or writes too little.
    """
    program, workdir = Path(program).resolve(), Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    write_states(workdir / "states.bin", blocks, precision)
    if program.suffix == ".elf":
        qemu = tool(QEMU)
        if qemu is None:
            raise CompileError(f"{QEMU} not found on PATH (apt-get install qemu-system-arm)")
        argv = [qemu, *QEMU_FLAGS, "-kernel", str(program)]
    else:
        argv = [str(program)]
    proc = _run(argv, f"the PIL program {program.name}", workdir)
    said = proc.stdout + proc.stderr    # QEMU writes the semihosting console to stderr
    if "pil: done" not in said:
        raise CompileError(f"the PIL program {program.name} did not finish: "
                           f"{said.strip()[:500]}")
    return read_currents(workdir / "currents.bin", [len(b[3]) for b in blocks], precision)


def _manifest(stage: Path, rels, params, build: dict | None) -> str:
    from emseat_sym.embedded.writer import manifest_tool_versions
    return json.dumps({
        "generator": f"{__name__} (emseat export mcu)",
        "precision": "single",
        "tools": manifest_tool_versions(),
        "parameters": params.to_dict(),
        "flags": {"cpu": list(CPU_FLAGS), "c": list(C_FLAGS), "mcu": list(MCU_FLAGS),
                  "link": list(LINK_FLAGS), "qemu": list(QEMU_FLAGS)},
        "build": build,
        "files": {rel: {"sha256": hashlib.sha256((stage / rel).read_bytes()).hexdigest(),
                        "bytes": (stage / rel).stat().st_size} for rel in sorted(rels)},
    }, indent=2, sort_keys=True) + "\n"


def write_mcu(out_dir, params=None, *, derivation=None, build: bool = True,
              progress: bool = False) -> tuple:
    """Write the target's folder ``out_dir`` as one unit; cross-compile it if possible.

    Parameters
    ----------
    out_dir : path
        Replaced as one unit (:func:`~emseat_sym.study.outdir.staged_output`).
    params : Params, optional
        The parameters behind the initialisers (the paper's by default).
    derivation : Derivation, optional
        Reused if given (from the same ``params``).
    build : bool
        Cross-compile when ``arm-none-eabi-gcc`` is found (sources only otherwise).

    Returns
    -------
    files : list of Path
        Every file written (sources, Makefile, manifest, build outputs).
    report : dict or None
        :func:`cross_build`'s result, None when not built.
    """
    from emseat_sym.derivation import derive
    from emseat_sym.params import as_params
    from emseat_sym.study.outdir import staged_output
    params = as_params(params)
    with staged_output(out_dir, "export-mcu", own_manifests=(_MANIFEST,)) as staged:
        say(progress, "export mcu: the single-precision controller ...")
        d = derive(params) if derivation is None else derivation
        if d.params != params:
            raise CodegenError("derivation was computed from other parameters than params")
        stage = staged.stage
        sources = mcu_sources(d)
        for rel, text in sources.items():
            (stage / rel).parent.mkdir(parents=True, exist_ok=True)
            (stage / rel).write_text(text, encoding="utf-8")
        report = None
        if build and tool(ARM_CC) is not None:
            say(progress, f"export mcu: {ARM_CC} for the Cortex-M4F ...")
            report = cross_build(stage)
        elif build:
            say(progress, f"export mcu: {ARM_CC} not found; sources written, not built")
        rels = [p.relative_to(stage).as_posix() for p in stage.rglob("*") if p.is_file()]
        (stage / _MANIFEST).write_text(_manifest(stage, rels, params, report))
        out = staged.commit()
    return sorted(p for p in out.rglob("*") if p.is_file()), report


def size_lines(report: dict | None) -> list:
    """The sizes of a :func:`cross_build` report as text lines."""
    if report is None:
        return [f"not built: {ARM_CC} not found"]
    c, i = report["controller"], report["image"]
    stack = ", ".join(f"{k} {v} B" for k, v in sorted(report["stack"].items()))
    return [f"controller (emseat_controller.o): flash {c['flash']} B (text {c['text']}, "
            f"data {c['data']}), RAM {c['ram']} B static; stack {stack}",
            f"PIL image (pil.elf): flash {i['flash']} B, RAM {i['ram']} B "
            f"(data {i['data']}, bss {i['bss']}) plus the stack"]


def _add_arguments(parser) -> None:
    parser.add_argument("--no-build", action="store_true",
                        help=f"write the sources only (no {ARM_CC} run)")


def _run_target(args, params) -> list:
    from emseat_sym.study.outdir import check_out_path
    check_out_path(args.out, (_MANIFEST,))
    files, report = write_mcu(args.out, params, build=not args.no_build,
                              progress=not args.quiet)
    if not args.no_build:
        for line in size_lines(report):
            print(line)
    return files


TARGET = ExportTarget(
    name="mcu",
    help="the controller in single precision for a Cortex-M4F, with a QEMU "
         "processor-in-the-loop program",
    examples="examples:\n  emseat export mcu --out mcu\n  make -C mcu run   "
             "# in QEMU (mps2-an386), after writing mcu/states.bin\n"
             "  emseat bench --sections mcu   # float against double, in the loop and "
             "in QEMU",
    add_arguments=_add_arguments,
    run=_run_target,
)
