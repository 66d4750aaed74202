"""The embeddable C controller and the committed ``generated/`` tree.

The derived current laws and the coil-aware drives become standalone C99 in three steps:

* :mod:`~emseat_sym.embedded.lift` rebuilds the current laws with the gains as symbols,
  stages them as the paper does and checks them against the derivation;
  :mod:`~emseat_sym.embedded.coil_lift` does the same for the bias-current and the
  voltage drive, against the expressions of the coil plant's closed loop;
* :mod:`~emseat_sym.embedded.cprinter` prints them into the header, source and example
  (fixed C text from ``templates/``), with the struct layout of
  :mod:`~emseat_sym.embedded.fields`;
* :mod:`~emseat_sym.embedded.writer` writes ``generated/``: the controller, the CasADi
  C of every run's closed loop and the manifest.

Examples
--------
>>> from emseat_sym.embedded import CONTROLLER_FILES, COIL_MEAS_FIELDS, PARAM_FIELDS
>>> CONTROLLER_FILES
('emseat_controller.h', 'emseat_controller.c', 'example/main.c')
>>> len(PARAM_FIELDS), len(COIL_MEAS_FIELDS)
(23, 3)
"""

from emseat_sym.embedded.cprinter import (CONTROLLER_FILES, EXAMPLE_ISMC_STEPS, EXAMPLE_MEAS,
                                          STRICT_CFLAGS, controller_source)
from emseat_sym.embedded.coil_lift import check_coil_laws, coil_laws, param_defaults
from emseat_sym.embedded.fields import CField, COIL_MEAS_FIELDS, MEAS_FIELDS, PARAM_FIELDS
from emseat_sym.embedded.lift import EmbeddedLaw, Stage, check_lifted_laws, embedded_laws
from emseat_sym.embedded.writer import (CLOSED_LOOP_LAWS, manifest_tool_versions,
                                        write_generated)
from emseat_sym.symbolic.symbols import GAIN_SYMBOLS

__all__ = [
    "CField",
    "PARAM_FIELDS",
    "MEAS_FIELDS",
    "COIL_MEAS_FIELDS",
    "GAIN_SYMBOLS",
    "STRICT_CFLAGS",
    "CONTROLLER_FILES",
    "CLOSED_LOOP_LAWS",
    "EXAMPLE_MEAS",
    "EXAMPLE_ISMC_STEPS",
    "Stage",
    "EmbeddedLaw",
    "embedded_laws",
    "param_defaults",
    "check_lifted_laws",
    "coil_laws",
    "check_coil_laws",
    "controller_source",
    "manifest_tool_versions",
    "write_generated",
]
