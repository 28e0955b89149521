"""Simulation figures.

sim.mj_step — one mj_step of the closed-chain pa45 (`poise.robots.pa45_model.generate().mjcf("closed")`)
standing still on both soles, measured through MuJoCo's Python bindings (the
~1 µs call overhead included), 3000 steps. The robot is held at its nominal
stance by a joint PD computed between the steps (outside the timed call), so
every step has the same constraint set as a quiet stand (4 ankle-loop
`connect`s, 21 dof frictions, 8 sole contacts, the elbows at their limit).
Goal: median ≤ 40 µs, so that the closed loop (mj_step + the 1 kHz
BalanceController tick) runs ≥ 10× faster than real time on one core.

Measured in the same run, interleaved in blocks of 100 steps so that a noisy
machine slows every variant alike:
  * peer_serial — the serial MJCF (`mjcf("serial")`: ankle pitch/roll actuated
    directly, no linkage), the same options; ratio_vs_serial = closed / serial;
  * previous_options — the closed MJCF with the solver options it had before
    they were chosen for cost (implicitfast, pyramidal cones, constraint
    islands on, Euler damping implicit), to keep that choice checkable on
    other machines; ratio_vs_previous_options = median / that median.
"""
from __future__ import annotations

import time

import numpy as np

import timing

SAMPLES, BLOCK, SETTLE_STEPS = 3000, 100, 1000
KP, KD = 800.0, 20.0  # joint PD holding the nominal stance (as tests/python/test_sim_robot.py)


class _Standing:
    """An MjModel/MjData pair held standing by a joint PD on its actuated joints."""

    def __init__(self, mujoco, xml: str, previous_options: bool = False):
        self.mujoco = mujoco
        self.m = mujoco.MjModel.from_xml_string(xml)
        if previous_options:
            o = self.m.opt
            o.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
            o.cone = mujoco.mjtCone.mjCONE_PYRAMIDAL
            o.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_ISLAND | mujoco.mjtDisableBit.mjDSBL_EULERDAMP)
        self.d = mujoco.MjData(self.m)
        joints = self.m.actuator_trnid[:, 0]
        self.qadr, self.dadr = self.m.jnt_qposadr[joints], self.m.jnt_dofadr[joints]
        self.limit = self.m.actuator_ctrlrange[:, 1]
        self.samples = []
        for _ in range(SETTLE_STEPS):
            self._hold()
            mujoco.mj_step(self.m, self.d)

    def _hold(self):
        d = self.d
        d.ctrl[:] = np.clip(-KP * d.qpos[self.qadr] - KD * d.qvel[self.dadr], -self.limit, self.limit)

    def time_block(self, n: int):
        step, m, d, clock = self.mujoco.mj_step, self.m, self.d, time.perf_counter_ns
        out = np.empty(n)
        for i in range(n):
            self._hold()
            t0 = clock()
            step(m, d)
            out[i] = (clock() - t0) / 1e3
        self.samples.append(out)


def _mj_step() -> dict:
    import mujoco

    import poise

    desc = poise.robots.pa45_model.generate()
    closed = _Standing(mujoco, desc.mjcf("closed"))
    previous = _Standing(mujoco, desc.mjcf("closed"), previous_options=True)
    serial = _Standing(mujoco, desc.mjcf("serial"))
    for _ in range(SAMPLES // BLOCK):
        for s in (closed, previous, serial):
            s.time_block(BLOCK)
    stats = {k: timing.summarize_us(np.concatenate(s.samples)) for k, s in
             (("closed", closed), ("previous", previous), ("serial", serial))}
    out = dict(stats["closed"])
    m, d = closed.m, closed.d
    out.update({"robot": "pa45", "model": "closed", "nv": int(m.nv), "nefc": int(d.nefc), "ncon": int(d.ncon),
                "peer_serial_median_us": stats["serial"]["median_us"], "peer_serial_p99_us": stats["serial"]["p99_us"],
                "ratio_vs_serial": round(stats["closed"]["median_us"] / stats["serial"]["median_us"], 3),
                "previous_options_median_us": stats["previous"]["median_us"],
                "previous_options_p99_us": stats["previous"]["p99_us"],
                "ratio_vs_previous_options": round(stats["closed"]["median_us"] / stats["previous"]["median_us"], 3),
                "goal_median_us": 40.0})
    return out


FIGURES = {"sim.mj_step": _mj_step}
