"""A MuJoCo rig that lets the simulated closed-chain ankle settle with its cranks held.

Used to check the kinematics against physics: the robot is loaded from the
closed-chain MJCF with its base fixed and gravity off, the two crank joints of
one ankle are driven (kinematically) to the requested angles along a ramp, and
MuJoCo's loop-closure constraints and the joints' damping carry the foot to
wherever the linkage puts it. The foot's universal-joint angles are then read
from the simulator's joint state.
"""
from __future__ import annotations

import mujoco
import numpy as np


class ClosedAnkleRig:
    """Hold the cranks of one ankle at θ and read the settled foot (roll, pitch)."""

    def __init__(self, description, side: str = "left"):
        if side not in ("left", "right"):
            raise ValueError(f"ClosedAnkleRig(side={side!r}): expected 'left' or 'right'")
        self.model = mujoco.MjModel.from_xml_string(description.mjcf("closed", fixed_base=True))
        self.model.opt.gravity[:] = 0.0
        self.data = mujoco.MjData(self.model)
        jnt = lambda n: mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, f"{side}_{n}")
        ids = [jnt("ankle_crank_a"), jnt("ankle_crank_b")]
        self._crank_qpos = [int(self.model.jnt_qposadr[i]) for i in ids]
        self._crank_dof = [int(self.model.jnt_dofadr[i]) for i in ids]
        self._roll_qpos = int(self.model.jnt_qposadr[jnt("ankle_roll")])
        self._pitch_qpos = int(self.model.jnt_qposadr[jnt("ankle_pitch")])
        self._theta = np.zeros(2)
        mujoco.mj_forward(self.model, self.data)

    def settle(self, theta, ramp_steps: int = 200, hold_steps: int = 300) -> np.ndarray:
        """Drive the cranks from their current angles to θ = [crank_a, crank_b] [rad]
        over `ramp_steps` steps, hold for `hold_steps`, return [roll, pitch] [rad]."""
        theta = np.asarray(theta, dtype=float)
        start = self._theta.copy()
        for k in range(ramp_steps + hold_steps):
            a = min(1.0, (k + 1) / ramp_steps)
            self.data.qpos[self._crank_qpos] = start + a * (theta - start)
            self.data.qvel[self._crank_dof] = 0.0
            mujoco.mj_step(self.model, self.data)
        self._theta = theta
        return np.array([self.data.qpos[self._roll_qpos], self.data.qpos[self._pitch_qpos]])

    def closure_violation(self) -> float:
        """Largest distance between the two sites of any loop closure [m]."""
        m, d = self.model, self.data
        worst = 0.0
        for e in range(m.neq):
            if m.eq_type[e] != mujoco.mjtEq.mjEQ_CONNECT:
                continue
            a, b = int(m.eq_obj1id[e]), int(m.eq_obj2id[e])
            worst = max(worst, float(np.linalg.norm(d.site_xpos[a] - d.site_xpos[b])))
        return worst
