"""The pulse force on the seat of the study's disturbed case (Sec. 4.2).

Examples
--------
>>> import numpy as np
>>> from emseat_sym.params import Params
>>> p = Params()
>>> d = disturbance_signal(p, np.arange(p.n_steps) * p.sim.dt)
>>> float(d[0]), float(d[750]), int(np.count_nonzero(d))
(800.0, 0.0, 4500)
"""

from __future__ import annotations

import numpy as np

from emseat_sym.params import Params

__all__ = ["disturbance_signal"]


def disturbance_signal(params: Params, t: np.ndarray) -> np.ndarray:
    """The pulse force on the seat at times ``t`` (s), N, positive downward (Sec. 4.2).

    Amplitude ``d_amp`` during the first ``d_width`` of every ``d_period``, from
    ``d_delay`` on, zero otherwise; ``t`` lies on the step grid k·dt and the edges are
    rounded to whole steps.
    """
    dp = params.disturbance
    dt = params.sim.dt
    # Whole samples, so that floating-point remainders cannot move an edge by a step:
    # 0.75 s of a 5 s period is exactly 750 samples at 1 ms.
    k = np.rint(np.asarray(t, dtype=float) / dt).astype(np.int64)
    k_delay = int(round(dp.d_delay / dt))
    k_period = max(1, int(round(dp.d_period / dt)))
    k_width = int(round(dp.d_width * dp.d_period / dt))
    on = (k >= k_delay) & (np.mod(k - k_delay, k_period) < k_width)
    return np.where(on, dp.d_amp, 0.0)
