"""Robots poise's authors did not tune: pa45's variants (derived defaults) and vendor humanoids from a public
description package (example-robot-data: Unitree G1, PAL TALOS), each from `poise robot init` with no hand edits:
init → check → stand with a forward push of 0.5 × its ankle-only bound → walk at 0.3 m/s. The runs here are short
(10 s stands, 20 s walks, as the figures of the issue)."""
import pathlib

import numpy as np
import pytest

import poise
from poise.cli import main as cli
from poise.sim.stand import run_stand
from poise.sim.walk import mpc_config, run_walk
from poise.sim.walk import walking_reference_config as walk_config

def _erd_robots() -> pathlib.Path:
    """example-robot-data's robots folder (a cmeel wheel: data files under the cmeel prefix, no Python module)."""
    from importlib.metadata import distribution

    dist = distribution("example-robot-data")  # requirements-dev.txt: a missing package fails, never skips
    return pathlib.Path(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))


VENDOR = {"g1": "g1_description/urdf/g1_29dof_rev_1_0.urdf", "talos": "talos_data/robots/talos_reduced.urdf"}


@pytest.fixture(scope="module")
def vendor_robots(tmp_path_factory):
    out = {}
    for name, rel in VENDOR.items():
        folder = tmp_path_factory.mktemp(name)
        assert cli(["robot", "init", "--urdf", str(_erd_robots() / rel), "--name", name, "--out", str(folder)]) == 0
        out[name] = folder / "robot.yaml"
    return out


def _pushed_stand(robot, duration=10.0):
    r = poise.load_robot(robot)
    impulse = 0.5 * r.ankle_only_bound()["forward"]
    push = poise.Push(np.array([impulse / 0.1, 0.0, 0.0]), 1.0, 0.1)
    return run_stand(duration, [push], robot=robot, seed=1).summary, impulse


@pytest.mark.parametrize("name", sorted(VENDOR))
def test_a_vendor_humanoid_goes_from_its_urdf_to_standing_pushed(vendor_robots, name, capsys):
    path = vendor_robots[name]
    assert cli(["robot", "check", str(path)]) == 0
    assert "ok" in capsys.readouterr().out
    text = path.read_text()
    assert "kind: serial" in text and "# inferred" in text
    r = poise.load_robot(path)
    q = r.quantities
    assert q.mass > 20 and 0.4 < q.com_height < 1.2 and q.leg_length > 0.3
    # its walking configuration validates (derived from the robot: e.g. G1's hips yaw ±2.75 rad, the step's
    # yaw stays within the MPC's range)
    params = r.walking_parameters()
    wcfg = walk_config(r, r.balance_controller_config(), params)
    poise.LipmMpc(mpc_config(r, wcfg, params))
    poise.WalkingReference(wcfg, poise.PlanMailbox(10))
    s, impulse = _pushed_stand(path)
    assert not s["fell"], (name, impulse, s["fall_reason"])
    assert s["qp_failures"] == 0 and s["damping_ticks"] == 0
    assert s["estimator_orientation_rmse_deg"] < 1.0


@pytest.mark.parametrize("name", ["pa45-serial", "pa45-small"])
def test_pa45_variants_stand_pushed_on_derived_defaults(name):
    s, _ = _pushed_stand(name)
    assert not s["fell"], s["fall_reason"]
    assert s["qp_failures"] == 0


# Each walks 20 s on noise seeds 1–4. G1's waist pitches and rolls: its pelvis stays within a few degrees of its
# torso only through the waist's posture while walking (walking_waist_posture_weight_scale), 30° off without it.
@pytest.mark.parametrize("robot, duration", [("pa45-serial", 20.0), ("pa45-small", 20.0), ("g1", 20.0),
                                             ("talos", 20.0)])
def test_untuned_robots_walk(vendor_robots, robot, duration):
    path = vendor_robots.get(robot, robot)
    result = run_walk(0.3, duration, robot=path)
    s = result.summary
    assert not s["fell"], s["fall_reason"]
    assert s["speed_mps"] == pytest.approx(0.3, abs=0.06)
    assert s["walking_weight_scales"]["waist_posture"] == 1.0  # the derived default
    if robot == "g1":  # the pelvis held upright: measured within ±5°, -30° with the waist's posture soft
        w, x, y, z = np.asarray(poise._core.closed_loop_log_arrays(result.log)["base_quat_true"])
        pitch = np.degrees(np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0)))
        assert np.abs(pitch).max() < 10.0
