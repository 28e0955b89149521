"""`poise sim stand`: the standing robot, optionally pushed, on its own estimator.

Everything per tick runs in C++ (poise.ClosedLoopSimulation: MuJoCo step +
BalanceController); this module configures the run, then writes the summary
(`summary.json`), the per-tick log (`log.csv`, one row per tick, readable by
any tool) and plots (PNG).
"""
from __future__ import annotations

import json
import pathlib
from dataclasses import dataclass

import numpy as np

from .. import _core
from ..robots import pa45


def parse_push(text: str):
    """'fx,fy,start,duration' (N, N, s, s) → poise.Push. ValueError names the field."""
    parts = text.split(",")
    if len(parts) != 4:
        raise ValueError(f"--push {text!r}: expected 'fx,fy,start,duration' (4 numbers), got {len(parts)}")
    try:
        fx, fy, start, duration = (float(p) for p in parts)
    except ValueError:
        raise ValueError(f"--push {text!r}: every field must be a number (fx N, fy N, start s, duration s)") from None
    if duration <= 0 or start < 0:
        raise ValueError(f"--push {text!r}: expected start >= 0 and duration > 0")
    return _core.Push(np.array([fx, fy, 0.0]), start, duration)


@dataclass
class StandResult:
    summary: dict
    log: object   # poise.ClosedLoopLog


def run_stand(duration: float, pushes=(), *, sensor_noise: bool = True, latency_ticks: int = 0, seed: int = 1) -> StandResult:
    if not duration > 0:
        raise ValueError(f"duration = {duration}: expected > 0 s")
    desc = pa45()
    opts = _core.MujocoRobotOptions(xml=desc.mjcf("closed"))
    if sensor_noise:  # an industrial MEMS IMU, 19-bit encoders, a 6-axis F/T cell
        opts.gyro_noise, opts.accel_noise = 0.002, 0.02
        opts.encoder_position_noise, opts.encoder_velocity_noise = 1e-5, 2e-3
        opts.ft_force_noise, opts.ft_torque_noise = 1.0, 0.05
    opts.latency_ticks = latency_ticks
    opts.seed = seed
    robot = _core.MujocoRobot(opts)
    model = desc.control_model()
    controller = _core.BalanceController(model, desc.balance_controller_config(robot.actuator_names))
    sim = _core.ClosedLoopSimulation(robot, controller)
    log = _core.ClosedLoopLog()
    s = sim.run(duration, list(pushes), log)
    summary = {
        "fell": bool(s.fell),
        "fall_reason": s.fall_reason,
        "fall_criteria": "pelvis below 0.55 m, pelvis tilt > 0.7 rad, or a non-sole body touching the floor",
        "duration_s": s.duration_s,
        "realtime_factor": s.realtime_factor,
        "tick_us": {"median": s.tick_us_median, "p99": s.tick_us_p99},
        "qp_failures": int(s.qp_failures),
        "damping_ticks": int(s.damping_ticks),
        "estimator_velocity_rmse_mps": s.estimator_velocity_rmse_mps,
        "estimator_orientation_rmse_deg": s.estimator_orientation_rmse_deg,
        "com_drift_mm": s.com_drift_mm,
        "min_capture_point_margin_m": s.min_capture_point_margin_m,
        "max_energy_J": s.max_energy_J,
        "fall_predicted_by_energy": bool(s.fall_predicted),
        "pushes": [{"force_N": [float(p.force_world[0]), float(p.force_world[1])], "start_s": p.start,
                    "duration_s": p.duration, "impulse_Ns": float(np.linalg.norm(p.force_world) * p.duration)}
                   for p in pushes],
        "sensor_noise": sensor_noise,
        "latency_ticks": latency_ticks,
    }
    return StandResult(summary, log)


def write_outputs(result: StandResult, out: pathlib.Path) -> list:
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(result.summary, indent=2))
    log = result.log
    n = log.size
    cols = {"t": log.time[:n]}
    for name, arr in (("base_pos_true", log.base_position_true), ("base_pos_est", log.base_position_est),
                      ("base_vel_true", log.base_velocity_true), ("base_vel_est", log.base_velocity_est),
                      ("com", log.com_true), ("com_ref", log.com_ref), ("zmp", log.zmp)):
        for i, axis in enumerate("xyz"):
            cols[f"{name}_{axis}"] = arr[i, :n]
    cols["orientation_error_rad"] = log.orientation_error[:n]
    cols["capture_point_x"], cols["capture_point_y"], cols["capture_point_margin"] = log.capture_point[:, :n]
    cols["energy_J"] = log.energy[:n]
    cols["tick_us"] = log.tick_us[:n]
    cols["qp_iterations"] = log.qp_iterations[:n]
    cols["status"] = log.status[:n]
    header = ",".join(cols)
    np.savetxt(out / "log.csv", np.column_stack(list(cols.values())), delimiter=",", header=header, comments="")
    written = ["summary.json", "log.csv"]
    written.append(_plot(cols, out / "stand.png"))
    return written


def _plot(c: dict, path: pathlib.Path) -> str:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = c["t"]
    fig, ax = plt.subplots(2, 2, figsize=(13, 8), constrained_layout=True)
    for axis, color in (("x", "tab:blue"), ("y", "tab:orange")):
        ax[0, 0].plot(t, 1000 * (c[f"com_{axis}"] - c[f"com_ref_{axis}"]), color=color, label=f"CoM {axis} − ref")
        ax[0, 0].plot(t, 1000 * (c[f"zmp_{axis}"] - c[f"com_ref_{axis}"]), color=color, ls=":", label=f"ZMP {axis} − CoM ref")
    ax[0, 0].set_ylabel("mm")
    ax[0, 0].set_title("CoM and ZMP (WBC wrenches) relative to the CoM reference")
    ax[0, 0].legend(fontsize=8)
    for axis, color in (("x", "tab:blue"), ("y", "tab:orange"), ("z", "tab:green")):
        ax[0, 1].plot(t, c[f"base_vel_true_{axis}"], color=color, label=f"true v{axis}")
        ax[0, 1].plot(t, c[f"base_vel_est_{axis}"], color=color, ls="--", label=f"EKF v{axis}")
    ax[0, 1].set_ylabel("m/s")
    ax[0, 1].set_title("base velocity: EKF vs ground truth")
    ax[0, 1].legend(fontsize=8, ncol=3)
    ax[1, 0].plot(t, np.degrees(c["orientation_error_rad"]))
    ax[1, 0].set_ylabel("deg")
    ax[1, 0].set_title("EKF orientation error")
    ax[1, 1].hist(c["tick_us"], bins=60)
    ax[1, 1].set_xlabel("controller tick [µs]")
    ax[1, 1].set_title("tick compute time")
    for a in (ax[0, 0], ax[0, 1], ax[1, 0]):
        a.set_xlabel("t [s]")
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path.name
