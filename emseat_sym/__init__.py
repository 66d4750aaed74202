"""emseat_sym — from equations to verified, embeddable controllers for an electromagnetic
active seat suspension.

The package reads like the data flow::

    params → model → linearize → design → verify → casadi_bridge → closed_loop/codegen
           → road → simulate → metrics → plots/report

Each stage returns a frozen dataclass; nothing holds hidden mutable state.
"""

__version__ = "0.1.0"
