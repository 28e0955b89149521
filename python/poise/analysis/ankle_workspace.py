"""Parallel-ankle workspace sweep: what a designer or controller engineer wants to see.

Over a (roll, pitch) grid covering the ankle's range, for one ankle of a robot
description: the actuator angles from the closed-form IK, whether they stay in
the actuator range, the FK round-trip error, the conditioning of J_a, and the
ankle torque the two motors can deliver about each axis — the torque limits
live in actuator space (|J_aᵀ τ_q|_i ≤ τ_max), so the available ankle torque is
a parallelogram that changes over the workspace.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _core


@dataclass
class AnkleSweep:
    roll: np.ndarray            # (n_roll,) [rad]
    pitch: np.ndarray           # (n_pitch,) [rad]
    theta: np.ndarray           # (n_roll, n_pitch, 2) crank angles [rad], NaN where IK fails
    status: np.ndarray          # (n_roll, n_pitch) AnkleStatus names
    roundtrip_err: np.ndarray   # (n_roll, n_pitch) |forward(inverse(q)) − q|∞ [rad]
    jacobian_cond: np.ndarray   # (n_roll, n_pitch) condition number of J_a
    max_roll_torque: np.ndarray   # (n_roll, n_pitch) pure roll torque available [N·m]
    max_pitch_torque: np.ndarray  # (n_roll, n_pitch) pure pitch torque available [N·m]
    tau_motor_max: float

    def summary(self) -> dict:
        ok = np.isfinite(self.theta[..., 0])
        deg = np.degrees
        return {
            "grid": [int(self.roll.size), int(self.pitch.size)],
            "ik_solved_fraction": float(ok.mean()),
            "in_actuator_range_fraction": float((self.status == "ok").mean()),
            "crank_a_range_deg": [float(deg(np.nanmin(self.theta[..., 0]))), float(deg(np.nanmax(self.theta[..., 0])))],
            "crank_b_range_deg": [float(deg(np.nanmin(self.theta[..., 1]))), float(deg(np.nanmax(self.theta[..., 1])))],
            "fk_roundtrip_err_max_rad": float(np.nanmax(self.roundtrip_err)),
            "jacobian_cond_max": float(np.nanmax(self.jacobian_cond)),
            "max_pitch_torque_Nm": {"nominal": float(self._at_zero(self.max_pitch_torque)),
                                    "worst": float(np.nanmin(self.max_pitch_torque))},
            "max_roll_torque_Nm": {"nominal": float(self._at_zero(self.max_roll_torque)),
                                   "worst": float(np.nanmin(self.max_roll_torque))},
        }

    def _at_zero(self, field):
        i = int(np.argmin(np.abs(self.roll)))
        j = int(np.argmin(np.abs(self.pitch)))
        return field[i, j]


def axis_torque_capacity(J_a: np.ndarray, tau_motor_max: float) -> tuple:
    """Largest pure roll and pure pitch torque [N·m] with |(J_aᵀ τ_q)_i| ≤ τ_max.

    τ_q = t·e_k gives τ_θ = t·J_a[k, :]ᵀ, so t_max = τ_max / max_i |J_a[k, i]|.
    """
    return (tau_motor_max / np.abs(J_a[0, :]).max(), tau_motor_max / np.abs(J_a[1, :]).max())


def sweep(description, side: str = "left", n_roll: int = 41, n_pitch: int = 31) -> AnkleSweep:
    geometry = description.ankle_geometry(side)
    ankle = _core.ParallelAnkle(geometry)
    tau_max = description.params.ankle_actuator[0]
    roll = np.linspace(geometry.roll_min, geometry.roll_max, n_roll)
    pitch = np.linspace(geometry.pitch_min, geometry.pitch_max, n_pitch)
    theta = np.full((n_roll, n_pitch, 2), np.nan)
    status = np.empty((n_roll, n_pitch), dtype=object)
    err = np.full((n_roll, n_pitch), np.nan)
    cond = np.full((n_roll, n_pitch), np.nan)
    t_roll = np.full((n_roll, n_pitch), np.nan)
    t_pitch = np.full((n_roll, n_pitch), np.nan)
    for i, r in enumerate(roll):
        for j, p in enumerate(pitch):
            q = np.array([r, p])
            th, st = ankle.try_inverse(q)
            status[i, j] = st.name
            if st.name not in ("ok", "out_of_range"):
                continue
            theta[i, j] = th
            q_back, st_fk = ankle.try_forward(th, q)
            if st_fk.name in ("ok", "out_of_range"):
                err[i, j] = np.abs(q_back - q).max()
            J = ankle.jacobian(th, q)
            cond[i, j] = np.linalg.cond(J)
            t_roll[i, j], t_pitch[i, j] = axis_torque_capacity(J, tau_max)
    return AnkleSweep(roll, pitch, theta, status, err, cond, t_roll, t_pitch, tau_max)


def crank_datum_angle(chain) -> float:
    """Angle ψ [rad] in the crank plane (e1, e2) of the line from the motor axis to the ankle centre.

    A crank zero calibrated against that line (a jig through the ankle centre)
    reads θ − ψ instead of θ."""
    A = np.asarray(chain.axis_point_shank, float)
    u = np.asarray(chain.axis_dir_shank, float)
    u = u / np.linalg.norm(u)
    e1 = np.asarray(chain.crank_zero_dir_shank, float)
    e1 = e1 - e1.dot(u) * u
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(u, e1)
    return float(np.arctan2(-A.dot(e2), -A.dot(e1)))


def actuator_offset_along_pitch(description, side: str = "left", n: int = 61) -> dict:
    """The actuator-angle offset θ_a − θ_b at roll = 0 over the pitch range (Parallel Ankle Kinematics and Momentum Coordination §2).

    The paper sees a constant ≈ 1.68° offset between its two actuator angles
    "due to the non-coaxial layout". Two parts make it up:
      * `geometric` — θ_a − θ_b with both cranks zeroed at the nominal pose:
        the two chains have different lever geometry (heights, rod angles), so
        pitch moves them by slightly different amounts; for pa45 this part stays
        within ~0.15° over the whole pitch range;
      * the datum part ψ_b − ψ_a — with the encoders zeroed against the lines
        from each motor axis to the ankle centre, non-coaxial axes see the
        ankle under different angles; this part is constant by construction.
    `calibrated` = geometric + (ψ_b − ψ_a) is what such encoders read: nearly
    constant, ≈ 1.69° for pa45 (motor b 50 mm lower, 4.9 mm forward).
    """
    geometry = description.ankle_geometry(side)
    ankle = _core.ParallelAnkle(geometry)
    pitch = np.linspace(geometry.pitch_min, geometry.pitch_max, n)
    geometric = np.array([np.subtract(*ankle.inverse(np.array([0.0, p]))) for p in pitch])
    datum = crank_datum_angle(geometry.chain_b) - crank_datum_angle(geometry.chain_a)
    return {"pitch": pitch, "geometric": geometric, "datum": datum, "calibrated": geometric + datum}


def torque_polygon(J_a: np.ndarray, tau_motor_max: float) -> np.ndarray:
    """Vertices (4×2, [τ_roll, τ_pitch]) of the ankle-torque parallelogram τ_q = J_a⁻ᵀ τ_θ, |τ_θ|∞ ≤ τ_max."""
    corners = tau_motor_max * np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]], dtype=float)
    return corners @ np.linalg.inv(J_a)  # rows: (J_a⁻ᵀ τ_θ)ᵀ = τ_θᵀ J_a⁻¹


def plot(sweep_result: AnkleSweep, description, side: str, path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = sweep_result
    R, P = np.meshgrid(np.degrees(s.roll), np.degrees(s.pitch), indexing="ij")
    fig, ax = plt.subplots(2, 3, figsize=(15, 8.5), constrained_layout=True)
    for k, name in enumerate(("crank_a", "crank_b")):
        c = ax[0, k].contourf(R, P, np.degrees(s.theta[..., k]), levels=24, cmap="coolwarm")
        fig.colorbar(c, ax=ax[0, k], label="deg")
        ax[0, k].set_title(f"{side} {name} angle θ (IK)")
    c = ax[0, 2].contourf(R, P, s.jacobian_cond, levels=24, cmap="viridis")
    fig.colorbar(c, ax=ax[0, 2])
    ax[0, 2].set_title("condition number of J_a")
    c = ax[1, 0].contourf(R, P, s.max_pitch_torque, levels=24, cmap="magma")
    fig.colorbar(c, ax=ax[1, 0], label="N·m")
    ax[1, 0].set_title(f"pure pitch torque available (|τ_motor| ≤ {s.tau_motor_max:g} N·m)")
    c = ax[1, 1].contourf(R, P, s.max_roll_torque, levels=24, cmap="magma")
    fig.colorbar(c, ax=ax[1, 1], label="N·m")
    ax[1, 1].set_title("pure roll torque available")
    for a in list(ax[0]) + list(ax[1, :2]):
        a.set_xlabel("roll [deg]")
        a.set_ylabel("pitch [deg]")
    ankle = _core.ParallelAnkle(description.ankle_geometry(side))
    for q_deg, color in (((0, 0), "k"), ((30, -30), "tab:red"), ((-30, 15), "tab:blue")):
        q = np.radians(q_deg)
        th = ankle.inverse(q)
        poly = torque_polygon(ankle.jacobian(th, q), s.tau_motor_max)
        poly = np.vstack([poly, poly[:1]])
        ax[1, 2].plot(poly[:, 0], poly[:, 1], color=color, label=f"roll {q_deg[0]}°, pitch {q_deg[1]}°")
    ax[1, 2].set_xlabel("τ_roll [N·m]")
    ax[1, 2].set_ylabel("τ_pitch [N·m]")
    ax[1, 2].set_title("ankle torque polytope (actuator-space limits)")
    ax[1, 2].axhline(0, color="0.8", lw=0.5)
    ax[1, 2].axvline(0, color="0.8", lw=0.5)
    ax[1, 2].legend(fontsize=8)
    fig.suptitle(f"pa45 {side} parallel ankle workspace")
    fig.savefig(path, dpi=110)
    plt.close(fig)
