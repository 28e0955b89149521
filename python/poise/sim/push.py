"""`poise bench push`: the largest pelvis impulse the standing robot survives without stepping.

Bisection on the impulse J of a 0.1 s push (force J / 0.1 s) applied at t = 1 s
to the robot standing on its own estimator (C++ closed loop, sensor noise on);
a trial survives if the robot has not fallen 3 s after the push (poise.sim's
fall criteria). Compared with the analytic ankle-only bound of the LIPM: the
capture point ξ = x + v/ω stays inside the support polygon iff the velocity
gained from the push satisfies v ≤ ω·d_edge, i.e. J ≤ m·ω·d_edge, with d_edge
the distance from the CoM projection to the polygon edge in the push
direction and ω = √(g / z_com).
"""
from __future__ import annotations

import math

import numpy as np

from ..robots import pa45
from .stand import run_stand

DIRECTIONS = {"forward": (1.0, 0.0), "backward": (-1.0, 0.0), "left": (0.0, 1.0), "right": (0.0, -1.0)}
PUSH_START, PUSH_DURATION, SETTLE_AFTER = 1.0, 0.1, 3.0


def ankle_only_bound(direction: str, description=None) -> dict:
    """m·ω·d_edge [N·s] for pa45 in its nominal stance (feet side by side, soles flat)."""
    d = description or pa45()
    p = d.params
    com_x, com_z = p.com_forward, p.com_height
    d_edge = {"forward": p.toe_length - com_x, "backward": p.heel_length + com_x,
              "left": p.hip_width + p.sole_half_width, "right": p.hip_width + p.sole_half_width}[direction]
    omega = math.sqrt(9.81 / com_z)
    return {"impulse_Ns": d.mass * omega * d_edge, "d_edge_m": d_edge, "omega_per_s": omega, "mass_kg": d.mass}


def survives(direction: str, impulse: float, *, sensor_noise: bool = True, config=None,
             momentum_coordination: bool = True) -> bool:
    ux, uy = DIRECTIONS[direction]
    force = impulse / PUSH_DURATION
    from .. import _core
    push = _core.Push(np.array([ux * force, uy * force, 0.0]), PUSH_START, PUSH_DURATION)
    result = run_stand(PUSH_START + PUSH_DURATION + SETTLE_AFTER, [push], sensor_noise=sensor_noise, config=config,
                       momentum_coordination=momentum_coordination)
    return not result.summary["fell"]


def max_impulse(direction: str, *, low: float = 0.0, high: float = 40.0, tolerance: float = 0.25,
                sensor_noise: bool = True, config=None, momentum_coordination: bool = True) -> dict:
    """Bisection to `tolerance` N·s; `low` must survive, `high` must not (checked).
    config: None (pa45's defaults), a YAML path or a BalanceControllerConfig (as run_stand)."""
    if direction not in DIRECTIONS:
        raise ValueError(f"--direction {direction!r}: expected one of {', '.join(DIRECTIONS)}")
    if not 0 <= low < high or tolerance <= 0:
        raise ValueError(f"bisection bounds: expected 0 <= low < high and tolerance > 0, got {low}, {high}, {tolerance}")
    trials = []
    for value, expect in ((low, True), (high, False)):
        ok = survives(direction, value, sensor_noise=sensor_noise, config=config,
                      momentum_coordination=momentum_coordination)
        trials.append({"impulse_Ns": value, "survived": ok})
        if ok != expect:
            raise RuntimeError(f"bisection bracket invalid: impulse {value} N·s {'survived' if ok else 'fell'}")
    while high - low > tolerance:
        mid = 0.5 * (low + high)
        ok = survives(direction, mid, sensor_noise=sensor_noise, config=config,
                      momentum_coordination=momentum_coordination)
        trials.append({"impulse_Ns": mid, "survived": ok})
        low, high = (mid, high) if ok else (low, mid)
    bound = ankle_only_bound(direction)
    return {"direction": direction, "max_impulse_Ns": low, "first_fall_Ns": high, "push_duration_s": PUSH_DURATION,
            "ankle_only_bound_Ns": bound["impulse_Ns"], "ratio_to_bound": low / bound["impulse_Ns"],
            "d_edge_m": bound["d_edge_m"], "momentum_coordination": momentum_coordination, "trials": trials}
