"""`poise sim torque-tracking`: the torque-tracking experiment of Foot Tilting §IV (Fig. 6) on a robot
with position drives.

The robot stands on its own controller (the torque WBC; its torques reach the position servos through
the admittance, AdmittanceTorqueTracking). After `settle` seconds a sinusoidal torque of `amplitude`
N·m at `frequency` Hz is added to both ankles' pitch (BalanceController.set_excitation: in actuator
space, J_aᵀ [0, τ] for a parallel ankle at its stance crank angles). The reference τ_d is the ankle
pitch torque the admittance is asked for (the WBC's plus the sinusoid); the measured τ is the one it
tracks (the sole F/T's, as the seed's). Over the last `periods` − 2 whole periods, the Fourier
coefficients at the excitation frequency give

    amplitude ratio = |T(f)| / |T_d(f)|,   phase lag = −arg(T(f) / T_d(f))  [deg, > 0: τ lags τ_d]

per foot, and the same against the servo torque MuJoCo applied (ground truth, mapped to the joint).
"""
from __future__ import annotations

import json
import math
import pathlib

import numpy as np

from .. import _core
from ..robots import load_robot
from ..robots.robot_file import SIDES
from .stand import controller_config, make_robot


def _pitch_maps(desc, names: list) -> list:
    """Per side: (actuator indices, 2-vector m) with τ_actuators = m · τ_pitch for a pitch torque and
    τ_pitch = w · τ_actuators (w the row of J_a⁻ᵀ for the pitch), at the stance."""
    stance = dict(zip(desc.control_model().joint_names, desc.stance()))
    maps = []
    for side in SIDES:
        ankle = desc.spec.legs[side].ankle
        if ankle.kind == "parallel":
            pa = _core.ParallelAnkle(desc.ankle_geometry(side))
            q = np.array([stance[ankle.roll], stance[ankle.pitch]])
            J = pa.jacobian(pa.inverse(q), q)  # q̇ = J θ̇, so τ_θ = Jᵀ τ_q and τ_q = J⁻ᵀ τ_θ
            idx = [names.index(m) for m in ankle.motors]
            maps.append((idx, J.T @ np.array([0.0, 1.0]), np.linalg.inv(J.T)[1]))
        else:
            idx = [names.index(ankle.roll), names.index(ankle.pitch)]
            maps.append((idx, np.array([0.0, 1.0]), np.array([0.0, 1.0])))
    return maps


def _response(t: np.ndarray, ref: np.ndarray, out: np.ndarray, f: float) -> tuple:
    """(amplitude ratio, phase lag [deg]) of `out` against `ref` at f [Hz]."""
    e = np.exp(-2j * np.pi * f * t)
    h = np.sum(out * e) / np.sum(ref * e)
    return float(abs(h)), float(-math.degrees(np.angle(h)))


def run_one(desc, frequency: float, amplitude: float, *, periods: int = 10, settle: float = 1.0,
            sensor_noise: bool = True, seed: int = 1, config=None) -> dict:
    """One frequency on a fresh closed loop; the row of run_torque_tracking."""
    robot, _ = make_robot(desc, sensor_noise=sensor_noise, seed=seed)
    cfg, _ = controller_config(desc, robot, config)
    controller = _core.BalanceController(desc.control_model(), cfg)
    sim = desc.closed_loop(robot, controller)
    dt = cfg.dt
    duration = settle + periods / frequency
    if not sim.begin(duration + dt, []):
        return {"frequency_hz": frequency, "fell": True, "error": "the controller did not activate"}
    names = list(robot.actuator_names)
    maps = _pitch_maps(desc, names)
    n = int(round(duration / dt))
    k0 = int(round(settle / dt))
    rows = {"t": [], "ref": [[], []], "measured": [[], []], "applied": [[], []]}
    excitation = np.zeros(len(names))
    fell_at = None
    for k in range(n):
        t = (k - k0) * dt
        tau = amplitude * math.sin(2 * math.pi * frequency * t) if k >= k0 else 0.0
        excitation[:] = 0.0
        for idx, m, _ in maps:
            excitation[idx] += m * tau
        controller.set_excitation(excitation)
        sim.advance(dt)
        if sim.fell:
            fell_at = sim.time()
            break
        if k >= k0:
            td, tm = controller.actuator_torque_desired, controller.actuator_torque_measured
            applied = np.asarray(robot.applied_control())
            rows["t"].append(t)
            for s, (idx, _, w) in enumerate(maps):
                rows["ref"][s].append(float(w @ td[idx]))
                rows["measured"][s].append(float(w @ tm[idx]))
                rows["applied"][s].append(float(w @ applied[idx]))
    row = {"frequency_hz": frequency, "amplitude_Nm": amplitude, "fell": fell_at is not None,
           "fall_time_s": fell_at, "periods": periods}
    if fell_at is None:
        m = int(round((periods - 2) / frequency / dt))  # the last periods − 2 periods (the first two: transient)
        t = np.array(rows["t"])[-m:]
        for s, side in enumerate(SIDES):
            ref = np.array(rows["ref"][s])[-m:]
            for what in ("measured", "applied"):
                ratio, lag = _response(t, ref, np.array(rows[what][s])[-m:], frequency)
                row[f"{side}_{what}"] = {"amplitude_ratio": ratio, "phase_lag_deg": lag}
        row["amplitude_ratio"] = float(np.mean([row[f"{s}_measured"]["amplitude_ratio"] for s in SIDES]))
        row["phase_lag_deg"] = float(np.mean([row[f"{s}_measured"]["phase_lag_deg"] for s in SIDES]))
    row["_series"] = rows
    return row


def run_torque_tracking(robot="pa45-position", frequencies=(0.5, 1.0, 1.5), amplitude: float = 15.0, *,
                        periods: int = 10, settle: float = 1.0, sensor_noise: bool = True, seed: int = 1,
                        config=None) -> dict:
    """The experiment at each frequency [Hz]: {"robot", "rows": [...]} (rows keep their time series under
    "_series" for plotting). config: None (the robot's defaults) or a controller YAML over them. ValueError on
    a bad argument or a robot without position drives."""
    desc = load_robot(robot)
    if desc.spec.drive != "position":
        raise ValueError(f"{desc.path}: actuators.drive is {desc.spec.drive!r}: torque tracking through the "
                         f"admittance needs a robot with drive: position")
    for f in frequencies:
        if not (math.isfinite(f) and 0.0 < f <= 50.0):
            raise ValueError(f"frequency {f}: expected a value in (0, 50] Hz")
    if not (math.isfinite(amplitude) and amplitude > 0):
        raise ValueError(f"amplitude {amplitude}: expected > 0 N·m")
    if periods < 3:
        raise ValueError(f"periods {periods}: expected >= 3 (the first two are the transient)")
    rows = [run_one(desc, f, amplitude, periods=periods, settle=settle, sensor_noise=sensor_noise, seed=seed,
                    config=config) for f in frequencies]
    return {"robot": desc.name, "robot_file": str(desc.path), "config": str(config) if config else "defaults",
            "amplitude_Nm": amplitude, "sensor_noise": sensor_noise, "seed": seed, "rows": rows}


def write_outputs(result: dict, out) -> list:
    """tracking.json (the rows without their series) and tracking.png (desired against measured, left foot)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rows = result["rows"]
    summary = dict(result, rows=[{k: v for k, v in r.items() if k != "_series"} for r in rows])
    (out / "tracking.json").write_text(json.dumps(summary, indent=2) + "\n")
    fig, axes = plt.subplots(len(rows), 1, figsize=(9, 2.6 * len(rows)), squeeze=False)
    for ax, r in zip(axes[:, 0], rows):
        s = r["_series"]
        ax.plot(s["t"], s["ref"][0], label="τ_d (reference)")
        ax.plot(s["t"], s["measured"][0], label="τ (sole F/T)", alpha=0.8)
        title = f"{r['frequency_hz']} Hz"
        if not r["fell"]:
            title += f": amplitude ratio {r['amplitude_ratio']:.2f}, lag {r['phase_lag_deg']:.1f}°"
        ax.set_title(title + " (left ankle pitch)")
        ax.set_ylabel("N·m")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time since the excitation's start [s]")
    axes[0, 0].legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(out / "tracking.png", dpi=110)
    plt.close(fig)
    return [out / "tracking.json", out / "tracking.png"]
