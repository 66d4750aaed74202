"""An actuator written outside the package, in one class: a voice coil (Lorentz force
k_f i, R–L coil with back-EMF, a current-loop driver on a 48 V supply) runs the
registry's laws through the same study, files and report as the built-in actuators."""

import json

import numpy as np
import pytest
import sympy as sp

from emseat_sym.params import Params
from emseat_sym.system.actuators.composed import ComposedActuator
from emseat_sym.symbolic.plant import Quantity as Q

SHORT = {"t_end": 3.0}


@pytest.fixture(scope="module", autouse=True)
def _registry_as_it_was():
    """An actuator made known here is forgotten after these tests (the registry is
    process-wide, and later tests list the built-in actuators)."""
    from emseat_sym.system import actuators
    saved = dict(actuators._REGISTRY)
    yield
    actuators._REGISTRY.clear()
    actuators._REGISTRY.update(saved)


class VoiceCoil(ComposedActuator):
    """F = k_f i on the seat; L di/dt = u − R i − k_f (ż_c − ż_s); the driver sets
    u = R i* + e + (L/τ)(i* − i) for the current i* = F/k_f the law asks for."""

    name = "voice_coil_test"
    label = "voice coil (test)"
    states = (Q("i", "A", "coil current"),)
    inputs = (Q("u", "V", "coil voltage"),)
    parameters = (Q("k_f", "N/A", "force constant B l N", 60.0, positive=True),
                  Q("R_vc", "ohm", "coil resistance", 4.0, positive=True),
                  Q("L_vc", "H", "coil inductance", 0.01, positive=True),
                  Q("tau_c", "s", "current-loop time constant", 2e-3, positive=True))
    limits = {"u": (-48.0, 48.0)}

    def force(self, s):
        return s("k_f") * s("i")

    def rhs(self, s):
        emf = s("k_f") * (s("dz_c") - s("dz_s"))
        return [(s("u") - s("R_vc") * s("i") - emf) / s("L_vc")]

    def commands(self, s, force):
        i_cmd = force / s("k_f")
        emf = s("k_f") * (s("dz_c") - s("dz_s"))
        return {"u": s("R_vc") * i_cmd + emf + s("L_vc") / s("tau_c") * (i_cmd - s("i"))}

    def currents(self, s):
        return (sp.Max(-s("i"), 0), sp.Max(s("i"), 0))


@pytest.fixture(scope="module")
def studies():
    from emseat_sym.study.simulate import run_study
    p = Params().with_overrides(SHORT)
    return run_study(p, actuator=VoiceCoil()), run_study(p)


@pytest.mark.needs_cc
def test_the_voice_coil_runs_every_current_law(studies):
    vc, ideal = studies
    assert set(vc.results) == set(ideal.results)
    r = vc.results[("sfc", "clean")]
    assert r.actuator == "voice_coil_test" and "i" in r.outputs and "u" in r.outputs
    assert np.max(np.abs(r["u"])) <= 48.0
    # the force the coil carries is the law's: k_f i follows F = K i_l^2/d_l^2 - ... of
    # the ideal run within the current loop's lag
    a_vc = np.sqrt(np.mean(r["acc"] ** 2))
    a_id = np.sqrt(np.mean(ideal.results[("sfc", "clean")]["acc"] ** 2))
    a_pass = np.sqrt(np.mean(ideal.results[("passive", "clean")]["acc"] ** 2))
    assert a_vc < 0.6 * a_pass and a_vc == pytest.approx(a_id, rel=0.15)
    # passive: no force asked; the driver cancels the back-EMF as sampled at t_k, so
    # only the EMF's change within a sample drives a small current
    zs_vc = vc.results[("passive", "clean")]["z_s"]
    zs_id = ideal.results[("passive", "clean")]["z_s"]
    assert 0 < np.max(np.abs(zs_vc - zs_id)) < 2e-3 * np.max(np.abs(zs_id))
    assert np.max(np.abs(vc.results[("passive", "clean")]["i"])) < 0.05


@pytest.mark.needs_cc
def test_the_voice_coil_study_writes_the_full_file_set(tmp_path):
    from emseat_sym.study.reproduce import reproduce
    out = tmp_path / "vc"
    res = reproduce(Params().with_overrides(SHORT), out_dir=out, progress=False,
                    plant=VoiceCoil())
    assert res["plant"] == "voice_coil_test" and res["plant_info"]["k_f"] == 60.0
    names = {p.name for p in out.iterdir()}
    assert {"results.json", "results.schema.json", "measures.csv", "traces.npz",
            "traces.mat", "report.md", "report.html", "emseat-output.json"} <= names
    tr = np.load(out / "traces.npz")
    assert "sfc/clean/u" in tr and "ismc/disturbed/i" in tr
    import jsonschema
    jsonschema.validate(json.loads((out / "results.json").read_text()),
                        json.loads((out / "results.schema.json").read_text()))
    from scipy.io import loadmat
    mat = loadmat(out / "traces.mat", squeeze_me=True, struct_as_record=False)
    assert mat["units"].u == "V" and mat["units"].i == "A"
    # the actuator's own parameters travel with the traces
    assert mat["plant"] == "voice_coil_test" and mat["plant_info"].k_f == 60.0
    assert mat["plant_info"].L_vc == 0.01
