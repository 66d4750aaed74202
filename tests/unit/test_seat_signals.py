"""The seat's signals are declared once and every layout reads them from there."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import emseat_sym
from emseat_sym import seat_signals
from emseat_sym.backends import loop_io, plant_outputs
from emseat_sym.errors import ParameterError
from emseat_sym.seat_signals import MEASURED, STATES, position, signal
from emseat_sym.system.actuator import PLANT_OUTPUTS
from emseat_sym.system.actuators import ACTUATORS

PACKAGE = Path(emseat_sym.__file__).resolve().parent


def test_every_layout_begins_with_the_declared_states():
    assert loop_io.STATE_NAMES[:len(STATES)] == STATES
    assert loop_io.COIL_STATE_NAMES[:len(STATES)] == STATES
    assert plant_outputs.PLANT_STATES == STATES
    assert PLANT_OUTPUTS[:len(STATES)] == STATES
    for act in ACTUATORS.values():
        assert set(PLANT_OUTPUTS) <= set(act.output_names), act.name


def test_the_symbolic_state_and_the_seat_plant_carry_the_declared_names_and_units():
    from emseat_sym.symbolic.symbols import PLANT_STATE
    from emseat_sym.symbolic.seat import seat_plant
    assert tuple(str(s) for s in PLANT_STATE) == STATES
    plant = seat_plant()
    assert [(q.name, q.unit) for q in plant.states] == [
        (s.name, s.unit) for s in seat_signals.SEAT_STATES]
    assert [q.name for q in plant.exogenous] == [s.name for s in seat_signals.EXOGENOUS]


def test_the_sampled_law_reads_the_measured_states_by_name():
    from emseat_sym.backends.closed_loop import NumpyClosedLoop
    x = [10.0 * k for k in range(len(loop_io.STATE_NAMES))]
    expect = [x[loop_io.STATE_NAMES.index(n)] for n in (*MEASURED, "xi")]
    assert NumpyClosedLoop.measured(x) == expect
    assert signal("z_s").law_symbol == "x1" and signal("dz_s").law_symbol == "x2"


def test_unknown_names_are_refused_naming_what_there_is():
    with pytest.raises(ParameterError, match="choose one of z_s, dz_s"):
        signal("z_q")
    with pytest.raises(ParameterError, match="holds z_s, xi"):
        position(("z_s", "xi"), "dz_s")


def _spells_the_order(node: ast.AST) -> bool:
    if not isinstance(node, (ast.Tuple, ast.List)):
        return False
    words = [e.value for e in node.elts[:3] if isinstance(e, ast.Constant)]
    return words == ["z_s", "dz_s", "z_c"]


def test_no_other_module_spells_the_state_order():
    """A second spelling of the order in code would drift from the first (examples in
    docstrings show it, and may)."""
    found = [f"{p.relative_to(PACKAGE).as_posix()}:{node.lineno}"
             for p in sorted(PACKAGE.rglob("*.py")) if p.name != "seat_signals.py"
             for node in ast.walk(ast.parse(p.read_text(encoding="utf-8")))
             if _spells_the_order(node)]
    assert not found, f"the seat's state order is spelled outside seat_signals: {found}"
    assert _spells_the_order(ast.parse('("z_s", "dz_s", "z_c", "dz_c")').body[0].value)
