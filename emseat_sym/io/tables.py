"""CSV files as bytes: one header row, then rows of cells, units in ASCII.

The study's ``measures.csv``, the sizing's tables and the Bode data beside the report's
figures are all written through :func:`csv_bytes`, so that every CSV file of a study has
the same dialect (UTF-8, ``\\n`` line ends, the standard library's quoting).

Examples
--------
>>> csv_unit("m/s²"), csv_unit("m^2")
('m/s^2', 'm^2')
>>> csv_bytes(["run", "acc_rms [m/s^2]"], [["passive", 0.5]])
b'run,acc_rms [m/s^2]\\npassive,0.5\\n'
"""

from __future__ import annotations

import csv
import io

__all__ = ["csv_unit", "csv_bytes"]

_SUPERSCRIPTS = str.maketrans({"²": "^2", "³": "^3", "−": "-"})


def csv_unit(unit: str) -> str:
    """A unit in ASCII for a CSV header (``m/s²`` → ``m/s^2``)."""
    return unit.translate(_SUPERSCRIPTS)


def csv_bytes(header, rows) -> bytes:
    """A CSV file's bytes (UTF-8, ``\\n`` line ends) of a header and rows of cells."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows(rows)
    return buf.getvalue().encode("utf-8")
