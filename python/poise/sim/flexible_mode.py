"""`poise sim flexible-mode`: the support legs' flexible mode (seed 002 §IV-A), identified from a frequency
sweep and checked against the simulation model's own linearization.

The robot stands on both feet with its position servos holding their stance references: no balance
controller, the passive structure of servos, springs and links, as a vibration test is run on a real robot.
The body sways on the legs' compliance (the servos' stiffness, and a harmonic drive's spring where the robot
file has one) in a lightly damped mode. A swept sine of `amplitude` rad is added to both ankles' pitch (or
roll) references; the response is the IMU's rate about the same axis.

1. A broad logarithmic sweep over [0.2, 8] × the LIPM's frequency √(g/z_com)/2π finds the resonance: the
   peak of |H(f)| − 3σ_H(f), where σ_H = σ_y √N / |U(f)| is the FRF's noise (σ_y the gyro's, measured at rest
   before the sweep), so that a band the sweep excites weakly cannot pass for the mode.
2. A zoom sweep over [0.5, 2] × the resonance's frequency measures it; its FRF H(f) = Y(f)/U(f) (the record
   starts and ends at rest, so the ratio of the spectra is the frequency response) is fitted over
   [0.6, 1.6] × the peak with a rational B(s)/A(s), A = (s² + 2ζω_n s + ω_n²)(s + p): the mode and one real
   pole for the other modes' share (see fit_mode).
3. The zoom sweep again at twice the amplitude: a linear mode gives the same ω_n and ζ (twice, not half: the
   check must not drown in the gyro's noise).

The truth is the simulation model's: the tick map x⁺ = f(x, u) of the held robot (MujocoRobot's servo law,
its physics sub-steps, the contacts) is differentiated by central differences at its equilibrium (found by
Newton's method on the same map); the mode of the discrete A that dominates the FRF from the ankle reference
to the gyro (the largest residue over distance to the unit circle) is the model's flexible mode, λ = ln(z)/dt.

Not RT-safe: an offline experiment (a few minutes of simulated time).
"""
from __future__ import annotations

import json
import math
import pathlib

import numpy as np

from .. import _core
from ..robots import load_robot
from ..robots.robot_file import SIDES
from .stand import make_robot

AXES = {"roll": 0, "pitch": 1}
# The fit's band around the FRF's peak and the zoom sweep's, as factors of the peak's frequency.
FIT_BAND, ZOOM_BAND = (0.6, 1.6), (0.5, 2.0)
# A mode counts as linear when the double-amplitude fit agrees within these (relative) on f_n and ζ.
LINEARITY_TOLERANCE = {"frequency": 0.02, "damping": 0.10}
# The fit's denominator degree: the mode's pair and one real pole, for the other modes' share in the band.
FIT_ORDER = 3
FD_STEP = 1e-6  # [rad], [m], [rad/s], [m/s]: central differences of the tick map


class HeldRobot:
    """A robot standing with every position servo holding its stance reference, at the equilibrium of its
    tick map. ref_per_rad: the actuators' reference offsets for 1 rad of both ankles about `axis`."""

    def __init__(self, desc, axis: str, *, sensor_noise: bool, seed: int, settle: float):
        import mujoco

        self.robot, _ = make_robot(desc, sensor_noise=sensor_noise, seed=seed)
        self.model = mujoco.MjModel.from_xml_string(desc.mjcf())
        self.dt = float(desc.balance_controller_config(self.robot.actuator_names).dt)
        self.robot.reset()
        names = list(self.robot.actuator_names)
        self.hold = np.array(self.robot.read_sensors().encoder_position)
        self.cmd = _core.ActuatorCommand(len(names))
        self.cmd.position, self.cmd.velocity = self.hold.copy(), np.zeros(len(names))
        self.robot.apply_command(self.cmd)
        self.robot.step(int(round(settle / self.dt)))
        self.ref_per_rad = _ankle_reference_map(desc, names, self.hold, AXES[axis])
        self.axis = AXES[axis]

    def tick(self, u: float = 0.0) -> None:
        """One tick with the ankle references offset by u [rad]."""
        self.cmd.position = self.hold + u * self.ref_per_rad
        self.robot.apply_command(self.cmd)
        self.robot.step(1)

    def gyro(self) -> float:
        return float(self.robot.read_sensors().imu_gyro[self.axis])

    def _map(self, q, v, u=0.0):
        """The tick map from (q, v) with the ankle offset u: (q⁺, v⁺, gyro⁺)."""
        self.robot.set_state(q, v)
        self.tick(u)
        return np.array(self.robot.qpos()), np.array(self.robot.qvel()), self.gyro()

    def linearize(self, q, v):
        """(A, B, G, D) of the tick map at (q, v, u = 0) in MuJoCo's tangent coordinates [δq, δv]:
        x⁺ = A x + B u, gyro⁺ = G x + D u."""
        import mujoco

        m, nv, h = self.model, self.model.nv, FD_STEP

        def point(dx, du):
            qp = q.copy()
            mujoco.mj_integratePos(m, qp, dx[:nv], 1.0)
            q1, v1, g = self._map(qp, v + dx[nv:], du)
            dq = np.zeros(nv)
            mujoco.mj_differentiatePos(m, dq, 1.0, q, q1)
            return np.concatenate([dq, v1]), g

        n = 2 * nv
        A, G = np.zeros((n, n)), np.zeros(n)
        for i in range(n):
            e = np.zeros(n)
            e[i] = h
            (xp, gp), (xm, gm) = point(e, 0.0), point(-e, 0.0)
            A[:, i], G[i] = (xp - xm) / (2 * h), (gp - gm) / (2 * h)
        (xp, gp), (xm, gm) = point(np.zeros(n), h), point(np.zeros(n), -h)
        return A, (xp - xm) / (2 * h), G, (gp - gm) / (2 * h)

    def equilibrium(self, iterations: int = 3):
        """(q, v = 0) where the held robot's tick map is at rest (Newton on the positions from the settled
        state; the free directions — yaw, sliding — by least squares). Leaves the robot there."""
        import mujoco

        m, nv = self.model, self.model.nv
        q = np.array(self.robot.qpos())
        v = np.zeros(nv)
        for _ in range(iterations):
            q1, v1, _ = self._map(q, v)
            dq = np.zeros(nv)
            mujoco.mj_differentiatePos(m, dq, 1.0, q, q1)
            r = np.concatenate([dq, v1])
            A = self.linearize(q, v)[0]
            J = A[:, :nv] - np.vstack([np.eye(nv), np.zeros((nv, nv))])
            step = np.linalg.lstsq(J, -r, rcond=1e-9)[0]
            mujoco.mj_integratePos(m, q, step, 1.0)
        self.robot.set_state(q, v)
        return q, v


def _ankle_reference_map(desc, names: list, hold: np.ndarray, axis: int) -> np.ndarray:
    """Actuator-reference offsets [rad per rad] that turn both ankles by 1 rad about `axis` (0 roll, 1 pitch)
    from the held references: J⁻¹ of a parallel ankle at its held crank angles (q̇ = J θ̇), the joint itself
    for a serial ankle."""
    out = np.zeros(len(names))
    d = np.zeros(2)
    d[axis] = 1.0
    for side in SIDES:
        ankle = desc.spec.legs[side].ankle
        if ankle.kind == "parallel":
            pa = _core.ParallelAnkle(desc.ankle_geometry(side))
            idx = [names.index(mtr) for mtr in ankle.motors]
            theta = hold[idx]
            out[idx] += np.linalg.solve(pa.jacobian(theta, pa.forward(theta)), d)
        else:
            out[names.index((ankle.roll, ankle.pitch)[axis])] += 1.0
    return out


def chirp(t: np.ndarray, f0: float, f1: float, duration: float, ramp: float = 1.0) -> np.ndarray:
    """A unit logarithmic sweep f0 → f1 [Hz] over `duration` [s] (zero after), its ends ramped over `ramp` s."""
    k = math.log(f1 / f0)
    phase = 2 * math.pi * f0 * duration / k * (np.exp(np.clip(t, 0, duration) / duration * k) - 1)
    window = np.clip(np.minimum(t, duration - t) / ramp, 0.0, 1.0)
    return np.where(t < duration, window * np.sin(phase), 0.0)


def sweep(held: HeldRobot, amplitude: float, f0: float, f1: float, duration: float, tail: float) -> tuple:
    """(u, y): the ankle offset [rad] and the gyro [rad/s] per tick of a sweep then `tail` s at rest."""
    t = np.arange(int(round((duration + tail) / held.dt))) * held.dt
    u = amplitude * chirp(t, f0, f1, duration)
    y = np.empty_like(u)
    for k, uk in enumerate(u):
        held.tick(float(uk))
        y[k] = held.gyro()
    return u, y


def gyro_noise(held: HeldRobot, quiet: float = 5.0) -> float:
    """σ_y [rad/s]: the gyro's standard deviation over `quiet` s at rest (the robot moves on by that much)."""
    y = np.empty(int(round(quiet / held.dt)))
    for k in range(len(y)):
        held.tick(0.0)
        y[k] = held.gyro()
    return float(np.std(y))


def frequency_response(u: np.ndarray, y: np.ndarray, dt: float, band: tuple) -> tuple:
    """(f [Hz], H = Y/U, U) over band = (lo, hi) Hz."""
    f = np.fft.rfftfreq(len(u), dt)
    sel = (f >= band[0]) & (f <= band[1])
    U = np.fft.rfft(u)[sel]
    return f[sel], np.fft.rfft(y)[sel] / U, U


def fit_mode(f: np.ndarray, H: np.ndarray, U: np.ndarray, near: float, order: int = FIT_ORDER,
             iterations: int = 20) -> dict:
    """The mode nearest `near` [Hz] of a rational fit B(s)/A(s) of H over f [Hz], A of degree `order`:
    {"frequency_hz", "damping_ratio"}. Sanathanan–Koerner iterations of Levy's linear least squares start it;
    output-error least squares Σ |U|² |H − B/A|² finish it (the gyro's noise is white on Y = H U, and the
    linear fit's regressors carry H's noise, which biases the damping). ValueError when no oscillatory stable
    pole is found."""
    from scipy.optimize import least_squares

    s = 2j * np.pi * f
    powers = np.stack([s ** k for k in range(order + 1)], 1)  # 1, s, …, sᵒ

    def split(x):  # x = (a₀ … a_{o−1}, b₀ … b_o): A = sᵒ + Σ aₖ sᵏ, B = Σ bₖ sᵏ
        return powers[:, :order] @ x[:order] + s ** order, powers @ x[order:]

    w = np.ones(len(s))
    for _ in range(iterations):
        M = np.hstack([-H[:, None] * powers[:, :order], powers]) * w[:, None]
        rhs = H * s ** order * w
        x = np.linalg.lstsq(np.vstack([M.real, M.imag]), np.concatenate([rhs.real, rhs.imag]), rcond=None)[0]
        w = 1.0 / np.maximum(np.abs(split(x)[0]), 1e-12)

    def residual(x):
        den, num = split(x)
        r = (H - num / den) * np.abs(U)
        return np.concatenate([r.real, r.imag])

    x = least_squares(residual, x, x_scale="jac", method="lm").x
    poles = [p for p in np.roots(np.concatenate([[1.0], x[:order][::-1]])) if p.imag > 0 and p.real < 0]
    if not poles:
        raise ValueError(f"the FRF's fit over {f[0]:.3f}–{f[-1]:.3f} Hz has no oscillatory stable pole")
    p = min(poles, key=lambda p: abs(abs(p) / (2 * math.pi) - near))
    return {"frequency_hz": float(abs(p) / (2 * math.pi)), "damping_ratio": float(-p.real / abs(p))}


def model_modes(A, B, G, D, dt: float, band: tuple) -> tuple:
    """(the dominant mode, every oscillatory mode in band [Hz], f ↦ H(f) of the linear model). A mode:
    {"frequency_hz", "damping_ratio", "weight"} with weight = |residue| / (1 − |z|), the mode's peak in the FRF
    from u to the gyro."""
    z, V = np.linalg.eig(A)
    W = np.linalg.inv(V)
    modes = []
    for j in range(len(z)):
        lam = np.log(complex(z[j])) / dt
        wn = abs(lam)
        if lam.imag <= 0 or wn == 0:
            continue
        zeta = -lam.real / wn
        f = wn / (2 * math.pi)
        if zeta < 0.9 and band[0] <= f <= band[1]:
            residue = (G @ V[:, j]) * (W[j] @ B)
            modes.append({"frequency_hz": f, "damping_ratio": zeta,
                          "weight": float(abs(residue) / max(1.0 - abs(z[j]), 1e-12))})
    if not modes:
        raise ValueError(f"the linearized model has no oscillatory mode in {band[0]:.3f}–{band[1]:.3f} Hz")
    modes.sort(key=lambda m: -m["weight"])

    def response(f):
        zf = np.exp(2j * np.pi * np.asarray(f) * dt)
        return np.array([G @ np.linalg.solve(zk * np.eye(len(A)) - A, B) + D for zk in np.atleast_1d(zf)])

    return modes[0], modes, response


def body_about_ankles(desc, axis: str) -> tuple:
    """(I [kg·m²], m g h [N·m]) of the whole body about the line through the ankle pitch joints along `axis`
    (world x for roll, y for pitch) at the stance: the centroidal inertia plus m h², h the CoM's height above
    that line."""
    import pinocchio as pin

    pm, pd, q = desc.pinocchio_at_stance()
    pin.ccrba(pm, pd, q, np.zeros(pm.nv))
    com = pin.centerOfMass(pm, pd, q)
    ankles = [pd.oMi[pm.getJointId(desc.spec.legs[side].ankle.pitch)].translation for side in SIDES]
    h = float(com[2] - np.mean([a[2] for a in ankles]))
    m, g = desc.quantities.mass, desc.quantities.gravity
    return float(pd.Ig.inertia[AXES[axis], AXES[axis]] + m * h * h), m * g * h


def damping_gain(mode: dict, inertia: float, gravity_stiffness: float, target: float = 1.0) -> dict:
    """VibrationDampingConfig's gain [s] for one axis from the mode identified in double support.

    The mode is the body (inertia I about the ankles) on both legs: K_ds = I ω_n² + m g h, c_ds = 2 ζ ω_n I.
    In single support one leg carries it, K_ss = K_ds / 2, c_ss = c_ds / 2, while the CoM/ZMP law holds the
    body's static balance (its reference absorbs m g h θ), leaving the structure's mode ω_s = √(K_ss / I),
    ζ_s = c_ss / (2 I ω_s). The damping u = u₀ − g θ̇ adds K_ss g, so ζ_s' = ζ_s + g ω_s / 2, and
    g = 2 (ζ' − ζ_s) / ω_s for the target ζ' (1: critically damped)."""
    wn = 2 * math.pi * mode["frequency_hz"]
    k_ds = inertia * wn * wn + gravity_stiffness
    k_ss = 0.5 * k_ds
    ws = math.sqrt(k_ss / inertia)
    zs = mode["damping_ratio"] * wn / (2 * ws)  # c_ss / (2 I ω_s), c_ss = ζ ω_n I
    return {"gain_s": max(0.0, 2 * (target - zs) / ws), "target_damping_ratio": target,
            "single_support_stiffness_Nm_rad": k_ss, "single_support_frequency_hz": ws / (2 * math.pi),
            "single_support_damping_ratio": zs, "inertia_kgm2": inertia, "gravity_stiffness_Nm_rad": gravity_stiffness}


def run_flexible_mode(robot="pa45-harmonic", axis: str = "pitch", amplitude: float = 1e-3, *,
                      sweep_duration: float = 60.0, tail: float = 30.0, settle: float = 10.0,
                      sensor_noise: bool = True, seed: int = 1, target_damping: float = 1.0) -> dict:
    """The identification above, and the vibration damping's gain for it (damping_gain, `target_damping`). amplitude [rad] of the ankle sweep; sweep_duration and tail [s] per sweep
    (the tail lets the mode ring down, several of its time constants). Returns the identified mode, the double-
    amplitude one, the model's, their relative errors and the series (under "_series", for plotting).
    ValueError on a bad argument or a robot without position drives."""
    desc = load_robot(robot)
    if desc.spec.drive != "position":
        raise ValueError(f"{desc.path}: actuators.drive is {desc.spec.drive!r}: the held-servo vibration test "
                         f"needs a robot with drive: position")
    if axis not in AXES:
        raise ValueError(f"axis {axis!r}: expected one of {sorted(AXES)}")
    for name, v, lo in (("amplitude", amplitude, 0.0), ("target_damping", target_damping, 0.0), ("sweep_duration", sweep_duration, 5.0), ("tail", tail, 0.0),
                        ("settle", settle, 0.0)):
        if not (math.isfinite(v) and v > lo):
            raise ValueError(f"{name} = {v}: expected a finite value > {lo}")
    qty = desc.quantities
    f_lipm = math.sqrt(qty.gravity / qty.com_height) / (2 * math.pi)
    broad = (0.2 * f_lipm, 8.0 * f_lipm)

    truth_robot = HeldRobot(desc, axis, sensor_noise=False, seed=seed, settle=settle)
    held = HeldRobot(desc, axis, sensor_noise=sensor_noise, seed=seed, settle=0.0)  # put at the equilibrium below
    q, v = truth_robot.equilibrium()
    A, B, G, D = truth_robot.linearize(q, v)
    held.robot.set_state(q, v)
    dt = held.dt

    sigma_y = gyro_noise(held)
    held.robot.set_state(q, v)
    u1, y1 = sweep(held, amplitude, *broad, sweep_duration, tail)
    f1, H1, U1 = frequency_response(u1, y1, dt, broad)
    sigma_h = sigma_y * math.sqrt(len(u1)) / np.maximum(np.abs(U1), 1e-300)
    peak = float(f1[np.argmax(np.abs(H1) - 3.0 * sigma_h)])
    zoom = (max(ZOOM_BAND[0] * peak, broad[0]), min(ZOOM_BAND[1] * peak, broad[1]))
    fits, series = [], {"broad": (f1, H1)}
    for scale in (1.0, 2.0):
        held.robot.set_state(q, v)
        u, y = sweep(held, scale * amplitude, *zoom, sweep_duration, tail)
        f, H, U = frequency_response(u, y, dt, zoom)
        band = (f >= FIT_BAND[0] * peak) & (f <= FIT_BAND[1] * peak)
        fits.append(fit_mode(f[band], H[band], U[band], peak))
        series[f"zoom_{scale}"] = (f, H)
    truth, modes, response = model_modes(A, B, G, D, dt, broad)
    identified, double = fits

    def err(key):
        return (identified[key] - truth[key]) / truth[key]

    linear = all(abs(double[k] - identified[k]) <= tol * identified[k]
                 for k, tol in (("frequency_hz", LINEARITY_TOLERANCE["frequency"]),
                                ("damping_ratio", LINEARITY_TOLERANCE["damping"])))
    f_model = np.geomspace(*broad, 400)
    series["model"] = (f_model, response(f_model))
    return {"robot": desc.name, "robot_file": str(desc.path), "axis": axis, "amplitude_rad": amplitude,
            "sensor_noise": sensor_noise, "seed": seed, "sweep_duration_s": sweep_duration, "tail_s": tail,
            "broad_band_hz": list(broad), "zoom_band_hz": list(zoom), "peak_hz": peak,
            "identified": identified, "double_amplitude": double, "linear": linear, "gyro_noise_rad_s": sigma_y,
            "model": {"frequency_hz": truth["frequency_hz"], "damping_ratio": truth["damping_ratio"]},
            "frequency_error": err("frequency_hz"), "damping_error": err("damping_ratio"),
            "model_modes": [{k: m[k] for k in ("frequency_hz", "damping_ratio")} for m in modes[:5]],
            "vibration_damping": damping_gain(identified, *body_about_ankles(desc, axis), target_damping),
            "_series": series}


def write_outputs(result: dict, out) -> list:
    """mode.json (the result without its series) and frf.png (the measured FRFs, the model's and the fit)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "mode.json").write_text(json.dumps({k: v for k, v in result.items() if k != "_series"}, indent=2) + "\n")
    s = result["_series"]
    fig, (ax_m, ax_p) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    for key, style, label in (("broad", dict(alpha=0.5, lw=0.8), "broad sweep"),
                              ("zoom_1.0", dict(lw=1.2), "zoom sweep"),
                              ("zoom_2.0", dict(lw=0.8, alpha=0.7), "zoom sweep, twice the amplitude"),
                              ("model", dict(color="k", ls="--", lw=1.0), "linearized model")):
        f, H = s[key]
        ax_m.loglog(f, np.abs(H), label=label, **style)
        ax_p.semilogx(f, np.degrees(np.unwrap(np.angle(H))), **style)
    ident, model = result["identified"], result["model"]
    for m, c in ((ident, "tab:red"), (model, "k")):
        ax_m.axvline(m["frequency_hz"], color=c, lw=0.6, ls=":")
    ax_m.set_title(f"{result['robot']}, ankle {result['axis']} → gyro: identified {ident['frequency_hz']:.3f} Hz, "
                   f"ζ {ident['damping_ratio']:.3f}; model {model['frequency_hz']:.3f} Hz, ζ {model['damping_ratio']:.3f}",
                   fontsize=9)
    ax_m.set_ylabel("|H| [(rad/s)/rad]")
    ax_p.set_ylabel("phase [deg]")
    ax_p.set_xlabel("frequency [Hz]")
    for a in (ax_m, ax_p):
        a.grid(alpha=0.3, which="both")
    ax_m.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "frf.png", dpi=110)
    plt.close(fig)
    return [out / "mode.json", out / "frf.png"]
