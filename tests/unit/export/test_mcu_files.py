"""export/mcu.py: the PIL program's file layout, the Makefile's flags, the target."""

from __future__ import annotations

import struct

import numpy as np
import pytest

from emseat_sym.embedded.fields import PARAM_FIELDS
from emseat_sym.errors import CompileError, ParameterError
from emseat_sym.export import TARGETS, get_target
from emseat_sym.export.mcu import (C_FLAGS, COIL_MEAS_ORDER, CPU_FLAGS, LAW_CODES,
                                   LINK_FLAGS, MEAS_ORDER, QEMU_FLAGS, TARGET, VOLTAGE_LAW,
                                   _makefile, read_currents, record_dtype, sample_width,
                                   write_states)
from emseat_sym.runs import DRIVE_BIAS, DRIVE_VOLTAGE, LAW_ISMC, LAW_SFC, RUNS

VALUES = {f.name: float(k + 1) for k, f in enumerate(PARAM_FIELDS)}


def test_the_registry_has_the_target():
    assert get_target("mcu") is TARGET and TARGETS["mcu"].name == "mcu"
    assert LAW_CODES == {LAW_SFC: 0, LAW_ISMC: 1, f"{LAW_ISMC}_{DRIVE_BIAS}": 2,
                         VOLTAGE_LAW: 3}
    # the coil drives' keys are the registry's coil runs, law family and drive
    coil = {f"{r.law}_{r.drive}" for r in RUNS.values()
            if r.drive in (DRIVE_BIAS, DRIVE_VOLTAGE)}
    assert coil == set(LAW_CODES) - {LAW_SFC, LAW_ISMC} and coil <= set(RUNS)


@pytest.mark.parametrize("precision, real, size", [("single", "<f4", 4),
                                                   ("double", "<f8", 8)])
def test_states_file_layout(tmp_path, precision, real, size):
    states = np.arange(15.0).reshape(3, 5) / 7.0
    write_states(tmp_path / "s.bin", [(LAW_ISMC, 1e-3, VALUES, states, True),
                                      (LAW_SFC, 2e-3, VALUES, states[:1], False)], precision)
    data = (tmp_path / "s.bin").read_bytes()
    assert struct.unpack_from("<2I", data) == (0x314D5345, 2)
    assert struct.unpack_from("<4I", data, 8) == (1, 3, len(PARAM_FIELDS), 1)
    off = 24
    head = np.frombuffer(data, real, 1 + len(PARAM_FIELDS), off)
    assert head[0] == np.asarray(1e-3, real) and list(head[1:]) == list(VALUES.values())
    off += size * (1 + len(PARAM_FIELDS))
    got = np.frombuffer(data, real, states.size, off).reshape(states.shape)
    assert np.array_equal(got, states.astype(real))
    off += size * states.size
    assert struct.unpack_from("<4I", data, off) == (0, 1, len(PARAM_FIELDS), 0)
    assert len(data) == off + 16 + size * (1 + len(PARAM_FIELDS) + len(MEAS_ORDER))


def test_the_voltage_laws_samples_carry_the_coils(tmp_path):
    """Its samples have both flux linkages and the body acceleration after the motion."""
    assert COIL_MEAS_ORDER == ("psi_upper", "psi_lower", "a_c")
    assert sample_width(VOLTAGE_LAW) == 8 and sample_width(LAW_SFC) == 5
    states = np.arange(16.0).reshape(2, 8)
    write_states(tmp_path / "s.bin", [(VOLTAGE_LAW, 1e-4, VALUES, states, False)])
    data = (tmp_path / "s.bin").read_bytes()
    assert struct.unpack_from("<4I", data, 8) == (3, 2, len(PARAM_FIELDS), 0)
    off = 24 + 4 * (1 + len(PARAM_FIELDS))
    assert np.array_equal(np.frombuffer(data, "<f4", 16, off).reshape(2, 8), states)
    assert len(data) == off + 4 * 16
    with pytest.raises(ParameterError, match=r"states must be \(n, 8\)"):
        write_states(tmp_path / "s.bin", [(VOLTAGE_LAW, 1e-4, VALUES, states[:, :5], False)])


def test_states_file_refuses_bad_blocks(tmp_path):
    with pytest.raises(ParameterError, match="law = 'passive' is not allowed"):
        write_states(tmp_path / "s.bin", [("passive", 1e-3, VALUES, np.zeros((2, 5)), False)])
    with pytest.raises(ParameterError, match=r"states must be \(n, 5\)"):
        write_states(tmp_path / "s.bin", [(LAW_SFC, 1e-3, VALUES, np.zeros((2, 4)), False)])


def test_currents_file_is_split_per_block(tmp_path):
    rec = np.zeros(5, dtype=record_dtype("single"))
    rec["i_upper"] = np.arange(5)
    rec["ticks"] = 7
    rec.tofile(tmp_path / "c.bin")
    first, second = read_currents(tmp_path / "c.bin", [2, 3])
    assert list(first["i_upper"]) == [0, 1] and list(second["i_upper"]) == [2, 3, 4]
    assert set(second["ticks"]) == {7}
    with pytest.raises(CompileError, match="wrote 5 samples, not 6"):
        read_currents(tmp_path / "c.bin", [3, 3])


def test_makefile_carries_the_flags():
    text = _makefile()
    assert "@" not in text.replace("$@", "")
    for flags in (CPU_FLAGS, C_FLAGS, LINK_FLAGS, QEMU_FLAGS):
        assert " ".join(flags) in text
    recipes = [ln for ln in text.splitlines() if ln.startswith("\t")]
    assert recipes and all(not ln.startswith(" ") for ln in recipes)
