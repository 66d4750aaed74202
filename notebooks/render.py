"""Execute the derivation notebooks and write the executed copies to a folder.

    python notebooks/render.py --out out/notebooks            # all notebooks
    python notebooks/render.py --out out/notebooks 03_c_road_simulation.ipynb

The committed notebooks carry no outputs (see the README); this script is how they get
some. Each notebook runs in a fresh ``python3`` kernel with ``notebooks/`` as its working
directory, with the same time limit per cell as the test suite uses, and the executed
copy (outputs, images and all) is written atomically to ``--out``. The kernel inherits
this process's environment, so ``EMSEAT_CACHE_DIR`` and ``CC`` apply to it as well.

Exit status: 0 when every notebook ran, 1 when a cell raised (the cell and the error are
named on stderr), 2 on a bad command line.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import uuid
from dataclasses import dataclass
from pathlib import Path

import nbformat
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError, CellTimeoutError, DeadKernelError

HERE = Path(__file__).resolve().parent

KERNEL_NAME = "python3"
CELL_TIMEOUT = 120
"""Seconds a single cell may run before the execution is abandoned."""

NOTEBOOKS = tuple(sorted(p.name for p in HERE.glob("[0-9][0-9]_*.ipynb")))
"""The notebooks in execution order (their names start with a two-digit number)."""


@dataclass(frozen=True)
class Executed:
    """One executed notebook.

    Attributes
    ----------
    path : pathlib.Path
        The source notebook.
    notebook : nbformat.NotebookNode
        The notebook with its outputs.
    seconds : float
        Wall time from kernel start to the end of the last cell.
    """

    path: Path
    notebook: nbformat.NotebookNode
    seconds: float


def execute(path, timeout: float = CELL_TIMEOUT, kernel_name: str = KERNEL_NAME) -> Executed:
    """Run every cell of the notebook at ``path`` in a fresh kernel.

    Raises
    ------
    nbclient.exceptions.CellExecutionError
        If a cell raises; the message holds the cell's source and traceback.
    nbclient.exceptions.CellTimeoutError
        If a cell runs longer than ``timeout`` seconds.
    """
    path = Path(path).resolve()
    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(nb, timeout=timeout, kernel_name=kernel_name,
                            resources={"metadata": {"path": str(path.parent)}})
    start = time.perf_counter()
    client.execute()
    return Executed(path=path, notebook=nb, seconds=time.perf_counter() - start)


def write(executed: Executed, out_dir) -> Path:
    """Write the executed notebook into ``out_dir`` under its own name, atomically."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    target = out / executed.path.name
    tmp = target.with_name(f".{target.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")
    try:
        with open(tmp, "x", encoding="utf-8", newline="\n") as fh:
            nbformat.write(executed.notebook, fh)
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return target


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        description="Execute the derivation notebooks and write the executed copies.")
    parser.add_argument("--out", required=True, help="folder for the executed notebooks")
    parser.add_argument("notebooks", nargs="*", metavar="NOTEBOOK",
                        help=f"notebook file names in {HERE} (default: all)")
    parser.add_argument("--timeout", type=float, default=CELL_TIMEOUT,
                        help=f"seconds per cell (default {CELL_TIMEOUT})")
    args = parser.parse_args(argv)
    names = args.notebooks or list(NOTEBOOKS)
    unknown = [n for n in names if n not in NOTEBOOKS]
    if unknown:
        parser.error(f"unknown notebook(s): {', '.join(unknown)}; "
                     f"choose from {', '.join(NOTEBOOKS)}")
    for name in names:
        try:
            executed = execute(HERE / name, timeout=args.timeout)
        except (CellExecutionError, CellTimeoutError, DeadKernelError) as exc:
            print(f"{name}: execution failed ({type(exc).__name__})\n{exc}", file=sys.stderr)
            return 1
        target = write(executed, args.out)
        print(f"{name}: {executed.seconds:.1f} s -> {target}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
