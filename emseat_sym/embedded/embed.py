"""Former single module of the embeddable C, kept as a re-export of its public names.

The work is split by job: :mod:`emseat_sym.embedded.lift` (law lifting and checks),
:mod:`emseat_sym.embedded.cprinter` (the C printer and templates),
:mod:`emseat_sym.embedded.writer` (``generated/``); import from
:mod:`emseat_sym.embedded` instead.
"""

from emseat_sym.embedded import *  # noqa: F401,F403
from emseat_sym.embedded import __all__  # noqa: F401
