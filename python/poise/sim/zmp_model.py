"""`poise sim zmp-model`: the average ZMP model of Balance Control in Whole Body Coordination Framework for Biped
Humanoid Robot MAHRU-R, §IV-B (eqs. 14–21), identified on the standing robot.

The CoM reference is excited with sinusoids x_Δcr = x₀ sin(ωt) (BalanceController.set_com_excitation, with
their velocity and acceleration), one frequency per run. The measured ZMP (the two soles' F/T wrenches at the
estimated soles) answers with ZMP_Δ. Eq. 18 says that for the LIPM its in-phase amplitude is (1 + ω²/ω_c²) x₀;
the average model of eqs. 20–21,

    ZMP_Δ = a x_Δcr − b ẍ_Δcr,   so   Re(ZMP_Δ(ω) / x_Δcr(ω)) = a + b ω²,

is fitted by least squares over the frequencies: a rigid robot that tracks its reference has a = 1 and
b = 1/ω_c² = z_c/g. (A walk cannot separate a from b: in single support the LIPM's CoM obeys
ẍ = ω_c² (x − p) with p nearly fixed, so x and ẍ are collinear.)
"""
from __future__ import annotations

import json
import math
import pathlib

import numpy as np

from .. import _core
from ..robots import load_robot
from .stand import controller_config, make_robot


def _measured_zmp(a: dict, ft_height: float) -> np.ndarray:
    """(2, ticks) ZMP [m] from the logged F/T wrenches at the estimated soles (feet flat, sole axes = world)."""
    n = a["time"].size
    out = np.full((2, n), np.nan)
    for k in range(n):
        points = np.array([a["foot_est"][0:3, k], a["foot_est"][3:6, k]]) + np.array([0.0, 0.0, ft_height])
        w = a["ft_wrench"][:, k]
        p = _core.zmp_from_wrenches(points, np.array([w[0:3], w[6:9]]), np.array([w[3:6], w[9:12]]),
                                    z0=float(points[:, 2].mean() - ft_height))
        if p is not None:
            out[:, k] = p[:2]
    return out


def run_one(desc, frequency: float, amplitude: float, axis: int, *, periods: int = 4, settle: float = 1.0,
            sensor_noise: bool = True, seed: int = 1, config=None) -> dict:
    """One frequency [Hz]: the in-phase and quadrature response of the ZMP to the CoM excitation."""
    robot, _ = make_robot(desc, sensor_noise=sensor_noise, seed=seed)
    cfg, _ = controller_config(desc, robot, config)
    controller = _core.BalanceController(desc.control_model(), cfg)
    sim = desc.closed_loop(robot, controller)
    log = _core.ClosedLoopLog()
    duration = settle + periods / frequency
    if not sim.begin(duration + cfg.dt, [], log):
        return {"frequency_hz": frequency, "fell": True}
    w = 2.0 * math.pi * frequency
    dt = cfg.dt
    n = int(round(duration / dt))
    k0 = int(round(settle / dt))
    for k in range(n):
        t = (k + 1 - k0) * dt
        e = np.zeros((3, 3))
        if k >= k0:
            e[0, axis], e[1, axis], e[2, axis] = (amplitude * math.sin(w * t), amplitude * w * math.cos(w * t),
                                                  -amplitude * w * w * math.sin(w * t))
        controller.set_com_excitation(e[0], e[1], e[2])
        sim.advance(dt)
        if sim.fell:
            return {"frequency_hz": frequency, "fell": True, "fall_time_s": sim.time()}
    a = _core.closed_loop_log_arrays(log)
    zmp = _measured_zmp(a, desc.ft_sensor_height)[axis]
    t = a["time"] - a["time"][0] - settle
    before = (t > -0.5) & (t < 0.0)
    m = int(round((periods - 1) / frequency / dt))  # the last periods − 1 whole periods
    keep = np.zeros(t.size, bool)
    keep[-m:] = True
    keep &= np.isfinite(zmp)
    ref = amplitude * np.sin(w * t[keep])
    basis = np.exp(-1j * w * t[keep])
    h = np.sum((zmp[keep] - np.nanmean(zmp[before])) * basis) / np.sum(ref * basis)
    com = a["com_true"][axis]
    hc = np.sum((com[keep] - com[before].mean()) * basis) / np.sum(ref * basis)
    return {"frequency_hz": frequency, "fell": False, "in_phase": float(h.real), "quadrature": float(h.imag),
            "com_tracking": {"ratio": float(abs(hc)), "lag_deg": float(-math.degrees(np.angle(hc)))}}


def identify_zmp_model(robot="pa45", frequencies=(0.2, 0.4, 0.6, 0.8, 1.0, 1.2), amplitude: float = 0.01,
                       axis: str = "x", *, periods: int = 4, sensor_noise: bool = True, seed: int = 1,
                       config=None) -> dict:
    """a, b of ZMP_Δ = a x_Δcr − b ẍ_Δcr per the module doc, with the rows per frequency and the LIPM's values
    (a = 1, b = z_c/g). ValueError on a bad argument."""
    if axis not in ("x", "y"):
        raise ValueError(f"axis {axis!r}: expected x or y")
    if not (math.isfinite(amplitude) and 0.0 < amplitude <= 0.05):
        raise ValueError(f"amplitude {amplitude}: expected a value in (0, 0.05] m")
    if len(frequencies) < 2 or not all(math.isfinite(f) and 0.0 < f <= 5.0 for f in frequencies):
        raise ValueError(f"frequencies {list(frequencies)}: expected at least two values in (0, 5] Hz")
    if periods < 2:
        raise ValueError(f"periods {periods}: expected >= 2 (the first is the transient)")
    desc = load_robot(robot)
    i = 0 if axis == "x" else 1
    rows = [run_one(desc, f, amplitude, i, periods=periods, sensor_noise=sensor_noise, seed=seed, config=config)
            for f in frequencies]
    ok = [r for r in rows if not r["fell"]]
    q = desc.quantities
    out = {"robot": desc.name, "axis": axis, "amplitude_m": amplitude, "seed": seed, "rows": rows,
           "lipm": {"a": 1.0, "b_s2": q.com_height / q.gravity}}
    if len(ok) >= 2:
        om2 = np.array([(2 * math.pi * r["frequency_hz"]) ** 2 for r in ok])
        A = np.column_stack([np.ones_like(om2), om2])
        y = np.array([r["in_phase"] for r in ok])
        (a_, b_), *_ = np.linalg.lstsq(A, y, rcond=None)
        resid = y - A @ np.array([a_, b_])
        out.update({"a": float(a_), "b_s2": float(b_), "fit_rms": float(np.sqrt(np.mean(resid ** 2)))})
    return out


def write_outputs(result: dict, out) -> pathlib.Path:
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "zmp_model.json"
    path.write_text(json.dumps(result, indent=2) + "\n")
    return path
