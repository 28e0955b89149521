"""Dynamics figures on pa45's control model (free flyer + 21 joints, nv = 27).

dynamics.rnea       pinocchio::rnea(q, v, a) called from C++ (poise._bench)
dynamics.crba       pinocchio::crba(q) (upper triangle, armature included)
dynamics.centroidal FloatingBaseDynamics::updateCentroidal: A_G, h_G, Ȧ_G v, CoM, J_com
dynamics.update     FloatingBaseDynamics::update: M, nle, g, CoM, centroidal, 2 contact
                    frames (placement, Jacobian, drift)

The poise figures are timed in C++ over 256 precomputed random states (a few-µs
cost cannot be measured through Python calls). Peers measured in the same run:
  * peer_pinocchio_python — the same Pinocchio algorithm(s) through Pinocchio's own
    Python bindings on the same URDF, timed with timing.time_python_call: this
    INCLUDES the Python call overhead (~0.1–0.3 µs per call, plus numpy
    conversions of the results), one fixed random state;
  * peer_mujoco_python — MuJoCo's equivalent on the serial MJCF (same tree, same
    inertias), through MuJoCo's Python bindings (Python overhead included too).
ratio_vs_<peer> = poise median / peer median (< 1: poise faster).
"""
from __future__ import annotations

import functools

import numpy as np

import timing

SAMPLES, BATCH, SEED = 2000, 20, 0
PEER_SAMPLES, PEER_BATCH = 1000, 20


@functools.lru_cache(maxsize=None)
def _robot():
    import poise
    d = poise.robots.pa45()
    return d, d.control_model()


def _random_state(model, seed=SEED):
    rng = np.random.default_rng(seed)
    q = np.empty(model.nq)
    q[0:3] = rng.uniform(-0.5, 0.5, 3)
    quat = rng.normal(size=4)
    q[3:7] = quat / np.linalg.norm(quat)
    q[7:] = rng.uniform(np.maximum(model.joint_lower_limits, -np.pi), np.minimum(model.joint_upper_limits, np.pi))
    return q, rng.uniform(-2, 2, model.nv), rng.uniform(-2, 2, model.nv)


@functools.lru_cache(maxsize=None)
def _pinocchio_peer():
    """(pin module, model, data, q xyzw, v, a) or None when Pinocchio's Python bindings are absent."""
    try:
        import pinocchio as pin
    except ImportError:
        return None
    d, model = _robot()
    pm = pin.buildModelFromXML(d.urdf(), pin.JointModelFreeFlyer())
    armature = np.array(pm.armature)  # same armature as the control model
    for name, value in d.armature().items():
        armature[pm.joints[pm.getJointId(name)].idx_v] = value
    pm.armature = armature
    q, v, a = _random_state(model)
    return pin, pm, pm.createData(), q, v, a


@functools.lru_cache(maxsize=None)
def _mujoco_peer():
    """(mujoco module, MjModel, MjData) on the serial MJCF at a random state, or None."""
    try:
        import mujoco
    except ImportError:
        return None
    d, model = _robot()
    m = mujoco.MjModel.from_xml_string(d.mjcf(ankle="serial"))
    data = mujoco.MjData(m)
    rng = np.random.default_rng(SEED)
    data.qpos[:] = m.qpos0
    quat = rng.normal(size=4)
    data.qpos[3:7] = quat / np.linalg.norm(quat)
    for j in range(m.njnt):
        if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE and m.jnt_limited[j]:
            lo, hi = m.jnt_range[j]
            data.qpos[m.jnt_qposadr[j]] = rng.uniform(lo, hi)
    data.qvel[:] = rng.uniform(-2, 2, m.nv)
    data.qacc[:] = rng.uniform(-2, 2, m.nv)
    return mujoco, m, data


def _poise(which: str) -> dict:
    import poise._core as core
    import poise._bench
    _, model = _robot()
    out = timing.summarize_us(poise._bench.time_dynamics(model, which, SAMPLES, BATCH, SEED))
    out.update({"robot": "pa45", "nv": model.nv, "batch": BATCH})
    return out


def _add_peer(out: dict, key: str, fn, what: str) -> None:
    samples = timing.time_python_call(fn, PEER_SAMPLES, PEER_BATCH)
    med = round(float(np.median(samples)), 4)
    out[f"peer_{key}_median_us"] = med
    out[f"ratio_vs_peer_{key}"] = round(out["median_us"] / med, 3)
    out[f"peer_{key}_note"] = what


def rnea() -> dict:
    out = _poise("rnea")
    pp = _pinocchio_peer()
    if pp is not None:
        pin, pm, pd, q, v, a = pp
        _add_peer(out, "pinocchio_python", lambda: pin.rnea(pm, pd, q, v, a),
                  "pin.rnea(q, v, a), includes Python call overhead")
    mp = _mujoco_peer()
    if mp is not None:
        mujoco, m, d = mp
        res = np.zeros(m.nv)

        def mj_rnea():
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            mujoco.mj_comVel(m, d)
            mujoco.mj_rne(m, d, 1, res)
        _add_peer(out, "mujoco_python", mj_rnea,
                  "mj_kinematics + mj_comPos + mj_comVel + mj_rne(flg_acc=1) on the serial MJCF "
                  "(4 Python calls)")
    return out


def crba() -> dict:
    out = _poise("crba")
    pp = _pinocchio_peer()
    if pp is not None:
        pin, pm, pd, q, _, _ = pp
        _add_peer(out, "pinocchio_python", lambda: pin.crba(pm, pd, q),
                  "pin.crba(q), includes Python call overhead and the copy of M to numpy")
    mp = _mujoco_peer()
    if mp is not None:
        mujoco, m, d = mp
        M = np.zeros((m.nv, m.nv))

        def mj_crba():
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            mujoco.mj_crb(m, d)
            mujoco.mj_fullM(m, d, M)
        _add_peer(out, "mujoco_python", mj_crba,
                  "mj_kinematics + mj_comPos + mj_crb + mj_fullM (dense M) on the serial MJCF (4 Python calls)")
    return out


def centroidal() -> dict:
    out = _poise("centroidal")
    pp = _pinocchio_peer()
    if pp is not None:
        pin, pm, pd, q, v, _ = pp
        zero = np.zeros(pm.nv)

        def pin_centroidal():
            pin.computeCentroidalMap(pm, pd, q)
            pin.computeCentroidalMomentumTimeVariation(pm, pd, q, v, zero)
        _add_peer(out, "pinocchio_python", pin_centroidal,
                  "pin.computeCentroidalMap + pin.computeCentroidalMomentumTimeVariation(q, v, 0) "
                  "(the calls poise makes), includes Python call overhead")
    return out


def update() -> dict:
    out = _poise("update")
    pp = _pinocchio_peer()
    if pp is not None:
        pin, pm, pd, q, v, _ = pp
        fids = [pm.getFrameId(n) for n in ("left_sole", "right_sole")]
        lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

        def pin_update():
            pin.crba(pm, pd, q, pin.Convention.WORLD)
            pin.nonLinearEffects(pm, pd, q, v)
            for f in fids:
                pin.updateFramePlacement(pm, pd, f)
                pin.getFrameJacobian(pm, pd, f, lwa)
                pin.getFrameClassicalAcceleration(pm, pd, f, lwa)
        _add_peer(out, "pinocchio_python", pin_update,
                  "the Pinocchio calls of FloatingBaseDynamics.update through pin's Python bindings "
                  "(8 calls; not its C++ post-processing: h_G, Ȧ_G v, the bias accelerations), "
                  "includes Python call overhead")
    return out


FIGURES = {
    "dynamics.rnea": rnea,
    "dynamics.crba": crba,
    "dynamics.centroidal": centroidal,
    "dynamics.update": update,
}
