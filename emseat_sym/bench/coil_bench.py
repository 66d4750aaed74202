"""The coil closed loop against the ideal one, as a section of ``emseat bench``.

Both are the benchmark's run (:data:`emseat_sym.runs.BENCH_RUN`) as compiled C on the
same road: the ideal current source, and the same law on the coil plant behind the inner
current loop (``params.driver.current_substeps`` RK4 substeps per sample).
"""

from __future__ import annotations

import time

import numpy as np

from emseat_sym.backends.loop_io import coil_initial_state, coil_param_vector
from emseat_sym.params import Params

__all__ = ["coil_bench"]


def coil_bench(params: Params, scenario, repeat: int) -> dict:
    """Median wall time of the coil-plant run against the ideal run of ``scenario``."""
    from emseat_sym.backends.coil_loop import coil_loop
    from emseat_sym.toolchain.build import build_function
    fn = coil_loop(scenario.law, params, "current").run(params.n_steps)
    call = build_function(fn).array_call()
    ideal = scenario.built.array_call()
    x0 = coil_initial_state(params, "current")
    pk = coil_param_vector(params)

    def timed(f):
        f()
        times = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            f()
            times.append(time.perf_counter() - t0)
        return float(np.median(times))

    t_ideal = timed(lambda: ideal(scenario.x0, scenario.W, scenario.p, scenario.pc))
    t_coil = timed(lambda: call(x0, scenario.W, scenario.p, scenario.pc, pk))
    return {"ideal_median_s": t_ideal, "coil_median_s": t_coil,
            "ratio": t_coil / t_ideal, "substeps": params.driver.current_substeps}
