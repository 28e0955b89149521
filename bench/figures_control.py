"""Control figures.

wbc.tick — one WholeBodyQp.solve (QP assembly + ProxQP dense solve, warm
started) for pa45 standing in double support, the CoM acceleration demand
varying randomly from tick to tick as under pushes. Timed in C++. Goal (issue
3): median ≤ 40 µs, p99 ≤ 100 µs. The TSID side-by-side figure comes with the
composed controller (TSID builds from source; bench only).
"""
from __future__ import annotations

import numpy as np

import timing

SAMPLES = 3000


def _wbc_tick() -> dict:
    import poise

    desc = poise.robots.pa45()
    model = desc.control_model()
    q = model.neutral_configuration()
    q[2] = desc.root_height
    jac = [poise.ParallelAnkle(desc.ankle_geometry(s)).jacobian(np.zeros(2), np.zeros(2)) for s in ("left", "right")]
    wbc = poise.WholeBodyQp(model, desc.wbc_config())
    samples = poise._core.bench.time_wbc_tick(model, desc.wbc_config(), q, jac, SAMPLES, 1)
    out = timing.summarize_us(samples)
    out.update({"robot": "pa45", "nv": model.nv, "qp_variables": wbc.num_variables, "qp_equalities": 18,
                "qp_inequalities": wbc.num_inequalities, "goal_median_us": 40.0, "goal_p99_us": 100.0})
    return out


FIGURES = {"wbc.tick": _wbc_tick}
