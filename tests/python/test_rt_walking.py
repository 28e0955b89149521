"""poise_rt walks: the MPC scheduler on poise_rt's MPC thread, commands over the UDP channel (poise.rt.Commander)
or from the YAML script, against the virtual robot in lockstep. The walk starts on command, walks at the
commanded speed with the ZMP on its plan, ends standing on a stand command, ends standing when the command
goes stale, and a motor fault while walking sends poise_rt to damping; bad datagrams are counted, never obeyed."""
import struct

import numpy as np
import pytest
import yaml

from poise import _core
from poise.rt import STATES, read_log, write_rt_config
from poise.rt.commander import encode
from poise.rt.pair import run_pair
from conftest import free_udp_port_blocks

_ports = free_udp_port_blocks(47800)
WALKING = STATES.index("walking")
STANDING = int(_core.GaitPhase.standing.value)


def _config(tmp_path, bus="can_mit", **commands):
    path = write_rt_config(tmp_path / "cfg", bus=bus, port=next(_ports), lockstep=True, log=str(tmp_path / "rt.log"))
    data = yaml.safe_load(path.read_text())
    data["loop"].update(stand_up=0.3, stand_hold=0.3)  # balancing from ≈ 0.65 s, walking from ≈ 1.15 s
    data["commands"].update(commands)
    # lockstep runs faster than real time, so 50 ms of the robot's clock can be 20 ms of a loaded machine's,
    # in which the (non-real-time) MPC thread may not get a CPU; the stale-plan stop has its own test (C++)
    data["walking"]["max_plan_age"] = 0.3
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path, data


def _events(rt):
    return [e["kind"] for e in rt["walking"]["events"]]


@pytest.mark.parametrize("bus", ["can_mit", "ethercat"])
def test_poise_rt_walks_the_virtual_robot_at_the_commanded_speed(tmp_path, bus):
    cfg, data = _config(tmp_path, bus)
    r = run_pair(cfg, 6.0, tmp_path / "pair", walk=0.48, steady_after=2.0, timeout=240)
    rt, w = r["rt"], r["walking"]
    assert rt["faults"] == {} and r["stood"], (rt["faults"], r["vr"]["fall_reason"])
    # walking until the shutdown, which stops the walk into balancing, then damps (a robot out of its
    # gantry sinks and falls after that)
    assert w["walked"] and not w["fell_while_walking"]
    assert abs(rt["states"]["walking"] - 1.15) < 0.05       # balancing + walking.min_balancing
    assert _events(rt) == ["start", "stop_shutdown"]         # the shutdown came while walking
    assert rt["walking"]["events"][1]["t"] == pytest.approx(6.0, abs=0.05)  # the MPC's 10 ms grid + its wake-up
    assert rt["walking"]["shutdown_walk_stops"] == 1 and rt["walking"]["shutdown_walk_timeouts"] == 0
    assert rt["walking"]["final_gait_phase"] == STANDING
    walk_end = rt["walking"]["last_walk_end_s"]
    assert 6.0 < walk_end < 6.0 + data["loop"]["walk_stop_timeout"]
    assert rt["states"]["damping"] == pytest.approx(walk_end + 0.001, abs=1e-6)  # the tick after the walk's end
    assert 0.40 < w["speed_mps"] < 0.55                      # steady part, the true CoM
    assert max(w["zmp_err_max_mm"]) < 40.0                   # in single support, measured − planned
    assert w["steps"] >= 8
    m = rt["walking"]["mpc"]
    assert m["not_converged"] == 0 and m["solves"] > 300 and rt["walking"]["plan_timeouts"] == 0
    assert rt["walking"]["max_plan_age_s"] < data["walking"]["max_plan_age"]
    assert r["vr"]["counters"]["non_finite_torques"] == 0
    log = read_log(tmp_path / "rt.log")
    assert (log["state"] == WALKING).sum() * 0.001 == pytest.approx(w["walking_s"], abs=0.002)


def test_a_commanded_stop_ends_standing_and_bad_datagrams_are_counted_not_obeyed(tmp_path):
    cfg, data = _config(tmp_path)
    port = data["commands"]["port"]
    # before the walk: junk of every kind (nothing of it may start the robot), then the walk, then stand

    def junk(c):
        good = encode(1000, True, 0.3)
        c.send_raw(good[:20])                                            # short: malformed
        c.send_raw(good + b"\0" * 8)                                     # oversized
        c.send_raw(good[:28] + struct.pack("<I", 0))                     # bad CRC: malformed
        c.send_raw(encode(1001, True, 0.3, version=2))                   # wrong version
        c.send_raw(encode(1002, True, float("nan")))                     # non-finite: malformed
        c.send_raw(encode(5, False))                                     # valid: stand (sequence 5)
        c.send_raw(encode(4, True, 0.3))                                 # out of order: rejected
    r = run_pair(cfg, 7.0, tmp_path / "pair", walk=0.3, stand_after=2.5, timeout=240, prelude=junk)
    rt, w = r["rt"], r["walking"]
    cmd = rt["walking"]["commands"]
    assert cmd["malformed"] == 3 and cmd["oversized"] == 1 and cmd["wrong_version"] == 1
    assert cmd["out_of_order"] >= 1 and cmd["rejected"] == cmd["malformed"] + cmd["oversized"] + cmd["wrong_version"] \
        + cmd["out_of_order"]
    assert cmd["accepted"] > 20
    assert rt["faults"] == {} and r["stood"]
    assert _events(rt) == ["start", "stop_commanded"]
    assert rt["walking"]["walks"] == 1 and rt["walking"]["walks_ended"] == 1
    assert rt["walking"]["final_gait_phase"] == STANDING
    # the stop: the ramp to rest, then the gait's stop; standing (balancing) well before the shutdown
    stop_t = rt["walking"]["events"][1]["t"]
    assert stop_t < rt["walking"]["last_walk_end_s"] < stop_t + 3.0 < 7.0
    log = read_log(tmp_path / "rt.log")
    after = (log["t"] > rt["walking"]["last_walk_end_s"] + 0.5) & (log["t"] < 6.9)
    assert np.all(log["state"][after] == STATES.index("balancing"))
    assert np.all(log["gait_phase"][after] == STANDING)


def test_a_stale_command_stops_the_walk_into_balancing(tmp_path):
    cfg, data = _config(tmp_path)
    r = run_pair(cfg, 6.0, tmp_path / "pair", walk=0.3, pause_after=1.5, timeout=240)
    rt = r["rt"]
    cmd = rt["walking"]["commands"]
    assert rt["faults"] == {} and r["stood"]
    assert _events(rt) == ["start", "stop_stale_command"]
    stale_t = rt["walking"]["events"][1]["t"]
    timeout = data["commands"]["timeout"]
    period = data["walking"]["scheduler"]["period"]
    assert timeout < stale_t - cmd["last_accepted_s"] <= timeout + period + 0.002
    assert cmd["stale_stops"] == 1
    assert rt["walking"]["walks_ended"] == 1 and rt["walking"]["final_gait_phase"] == STANDING


def test_a_motor_fault_while_walking_goes_to_damping(tmp_path):
    cfg, data = _config(tmp_path)
    r = run_pair(cfg, 4.0, tmp_path / "pair", walk=0.3, vr_args=["--motor-fault", "3@2.5"], timeout=240)
    rt, vr = r["rt"], r["vr"]
    assert list(rt["faults"]) == ["motor_fault"]
    assert abs(rt["faults"]["motor_fault"] - 2.5) < 0.01
    assert rt["states"]["walking"] < 2.5 and rt["states"]["damping"] == rt["faults"]["motor_fault"]
    assert _events(rt) == ["start", "left_control"]
    assert vr["counters"]["non_finite_torques"] == 0
    log = read_log(tmp_path / "rt.log")
    k = int(np.flatnonzero(log["state"] == STATES.index("damping"))[0])
    assert log["state"][k - 1] == WALKING                      # walking until the fault's tick
    for n in data["robot"]["actuator_names"]:
        assert np.all(log[f"tau_{n}"][k:] == 0.0)               # damping: no feed-forward


def test_a_scripted_schedule_walks_and_stops_unattended(tmp_path):
    cfg, data = _config(tmp_path, port=0, schedule=[{"t": 1.5, "vx": 0.3}, {"t": 4.0, "walk": False}])
    r = run_pair(cfg, 7.0, tmp_path / "pair", timeout=240)
    rt = r["rt"]
    assert rt["faults"] == {} and r["stood"]
    assert [(e["kind"], e["t"]) for e in rt["walking"]["events"]] == [("start", pytest.approx(1.5, abs=0.011)),
                                                                     ("stop_commanded", pytest.approx(4.0, abs=0.011))]
    assert rt["walking"]["commands"]["script_applied"] == 2
    assert rt["walking"]["final_gait_phase"] == STANDING and rt["walking"]["walks_ended"] == 1
