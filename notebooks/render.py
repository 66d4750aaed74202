"""Execute the notebooks and write executed copies and HTML pages to a folder.

    python notebooks/render.py --out out/notebooks            # all notebooks
    python notebooks/render.py --out out/notebooks 03_c_road_simulation.ipynb

Each notebook is kept twice: as a jupytext percent script (``NN_name.py``, the file to
edit and review) and as the paired, output-free ``NN_name.ipynb`` (the file to open in
Jupyter). After editing a script, ``jupytext --sync notebooks/[0-9]*.py`` brings its
``.ipynb`` up to date; the test suite checks that both say the same.

This script reads each notebook from its script, runs it in a fresh ``python3`` kernel
with ``notebooks/`` as its working directory and the same time limit per cell as the
test suite, and writes the executed copy (outputs, images and all) and an HTML page of
it (nbconvert, images embedded) to ``--out``, each atomically. The kernel inherits this
process's environment, so ``EMSEAT_CACHE_DIR`` and ``CC`` apply to it as well.

Exit status: 0 when every notebook ran, 1 when a cell raised (the cell and the error are
named on stderr), 2 on a bad command line.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import jupytext
import nbformat
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError, CellTimeoutError, DeadKernelError

from emseat_sym._atomic import atomic_write_bytes

HERE = Path(__file__).resolve().parent

KERNEL_NAME = "python3"
CELL_TIMEOUT = 120
"""Seconds a single cell may run before the execution is abandoned."""

PAIRING = "ipynb,py:percent"
"""The jupytext formats every notebook is kept in."""

NOTEBOOKS = tuple(sorted(p.with_suffix(".ipynb").name for p in HERE.glob("[0-9][0-9]_*.py")))
"""The notebooks in execution order (their names start with a two-digit number)."""


@dataclass(frozen=True)
class Executed:
    """One executed notebook.

    Attributes
    ----------
    path : pathlib.Path
        The source notebook (script or ``.ipynb``).
    notebook : nbformat.NotebookNode
        The notebook with its outputs.
    seconds : float
        Wall time from kernel start to the end of the last cell.
    """

    path: Path
    notebook: nbformat.NotebookNode
    seconds: float


def script_path(name: str) -> Path:
    """The percent script paired with notebook ``name`` (``NN_x.ipynb`` → ``NN_x.py``)."""
    return HERE / Path(name).with_suffix(".py").name


def read(path) -> nbformat.NotebookNode:
    """A notebook from its percent script (``.py``) or its ``.ipynb`` file."""
    path = Path(path)
    if path.suffix == ".py":
        return jupytext.read(path, fmt="py:percent")
    return nbformat.read(path, as_version=4)


def execute(path, timeout: float = CELL_TIMEOUT, kernel_name: str = KERNEL_NAME) -> Executed:
    """Run every cell of the notebook at ``path`` (script or ``.ipynb``) in a fresh kernel.

    Raises
    ------
    nbclient.exceptions.CellExecutionError
        If a cell raises; the message holds the cell's source and traceback.
    nbclient.exceptions.CellTimeoutError
        If a cell runs longer than ``timeout`` seconds.
    """
    path = Path(path).resolve()
    nb = read(path)
    client = NotebookClient(nb, timeout=timeout, kernel_name=kernel_name,
                            resources={"metadata": {"path": str(path.parent)}})
    start = time.perf_counter()
    client.execute()
    return Executed(path=path, notebook=nb, seconds=time.perf_counter() - start)


def write(executed: Executed, out_dir) -> Path:
    """Write the executed notebook into ``out_dir`` as ``NN_name.ipynb``, atomically."""
    text = nbformat.writes(executed.notebook)
    target = Path(out_dir) / executed.path.with_suffix(".ipynb").name
    return atomic_write_bytes(target, (text if text.endswith("\n") else text + "\n")
                              .encode("utf-8"))


def write_html(executed: Executed, out_dir) -> Path:
    """Write an HTML page of the executed notebook (figures embedded), atomically."""
    from nbconvert import HTMLExporter  # imported here: it takes a second to load
    body, _ = HTMLExporter().from_notebook_node(executed.notebook)
    target = Path(out_dir) / executed.path.with_suffix(".html").name
    return atomic_write_bytes(target, body.encode("utf-8"))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        description="Execute the notebooks and write executed copies and HTML pages.")
    parser.add_argument("--out", required=True, help="folder for the executed notebooks")
    parser.add_argument("notebooks", nargs="*", metavar="NOTEBOOK",
                        help=f"notebook file names in {HERE} (default: all)")
    parser.add_argument("--timeout", type=float, default=CELL_TIMEOUT,
                        help=f"seconds per cell (default {CELL_TIMEOUT})")
    parser.add_argument("--no-html", dest="html", action="store_false",
                        help="write the executed notebooks only")
    args = parser.parse_args(argv)
    names = [Path(n).with_suffix(".ipynb").name for n in args.notebooks] or list(NOTEBOOKS)
    unknown = [n for n in names if n not in NOTEBOOKS]
    if unknown:
        parser.error(f"unknown notebook(s): {', '.join(unknown)}; "
                     f"choose from {', '.join(NOTEBOOKS)}")
    for name in names:
        try:
            executed = execute(script_path(name), timeout=args.timeout)
        except (CellExecutionError, CellTimeoutError, DeadKernelError) as exc:
            print(f"{name}: execution failed ({type(exc).__name__})\n{exc}", file=sys.stderr)
            return 1
        targets = [write(executed, args.out)]
        if args.html:
            targets.append(write_html(executed, args.out))
        print(f"{name}: {executed.seconds:.1f} s -> {', '.join(map(str, targets))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
