"""Planning figures.

mpc.solve — one LipmMpc.solve with the default configuration (the Parallel Ankle Kinematics and Momentum Coordination paper's
table: N = 10 steps of T_s = 0.4 s; 20 QP variables, 20 inequality rows),
warm-started as in the closed loop: a LIPM walker at 0.48 m/s re-planned at
100 Hz, so the state changes slowly between solves and the stance foot
switches every 0.4 s (the warm start is then shifted by one step). The CoM
velocity gets a N(0, (0.002 m/s)²) disturbance per axis each period: with the
plant exactly the model, the warm start would already be the optimum (0 QP
iterations). Timed in C++ (bench.time_mpc_solve). Goal (issue 4): median ≤ 100 µs.
"""
from __future__ import annotations

import numpy as np

import timing

SAMPLES = 3000
NOISE_MPS = 0.002


def _mpc_solve() -> dict:
    import poise
    import poise._bench

    config = poise.LipmMpcConfig()
    r = poise._bench.time_mpc_solve(config, 0.48, 100.0, SAMPLES, NOISE_MPS, 1)
    out = timing.summarize_us(r["total"])
    iterations = np.asarray(r["iterations"])
    status = np.asarray(r["status"])
    out.update({"horizon_steps": config.horizon_steps, "qp_variables": int(r["qp_variables"]),
                "qp_inequalities": int(r["qp_inequalities"]), "speed_mps": 0.48, "rate_hz": 100.0, "noise_mps": NOISE_MPS,
                "iterations_median": float(np.median(iterations)), "iterations_p99": float(np.percentile(iterations, 99)),
                "iterations_max": int(iterations.max()),
                "not_solved": int(np.count_nonzero(status)), "goal_median_us": 100.0})
    return out


FIGURES = {"mpc.solve": _mpc_solve}
