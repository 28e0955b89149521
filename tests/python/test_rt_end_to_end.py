"""poise_rt against the virtual robot: two processes over loopback UDP, in
lockstep (deterministic, fast). The robot stands on both buses, rides
through 10 % frame loss, and every fault ends in damping — within 2 ticks of
the 5 ms watchdog for silence — with no NaN or over-limit torque on a motor."""
import json

import numpy as np
import pytest
import yaml

from poise import _core
from poise.rt import STATES, read_log, write_rt_config
from poise.rt.pair import run_pair
from conftest import free_udp_port_blocks

_ports = free_udp_port_blocks(47400)
DAMPING = STATES.index("damping")
BALANCING = STATES.index("balancing")
NO_DATA = 2  # BusReadStatus::kNoData


def _config(tmp_path, bus):
    path = write_rt_config(tmp_path / "cfg", bus=bus, port=next(_ports), lockstep=True, log=str(tmp_path / "rt.log"))
    data = yaml.safe_load(path.read_text())
    data["loop"].update(stand_up=0.3, stand_hold=0.3)  # balancing from ≈ 0.65 s
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path, data


def _torque_limit(data):
    motors = data["bus"]["can"]["motors"]
    return max(m["channel"]["torque_limit"] for m in motors)


@pytest.mark.parametrize("bus", ["can_mit", "ethercat"])
def test_poise_rt_keeps_the_virtual_robot_standing(tmp_path, bus):
    cfg, data = _config(tmp_path, bus)
    r = run_pair(cfg, 3.0, tmp_path / "pair", timeout=120)
    rt, vr = r["rt"], r["vr"]
    assert r["stood"], (rt["faults"], vr["fall_reason"])
    assert rt["faults"] == {} and rt["final_state"] == "disabled" and r["rt_returncode"] == 0
    assert list(rt["states"]) == list(STATES[1:7])  # every state in order (enabling is the start; no walk)
    assert r["balanced_s"] > 2.2
    assert rt["counters"]["controller_fallbacks"] == 0
    # the log: every tick, nothing dropped, readable by the analysis tools
    log = read_log(tmp_path / "rt.log")
    assert log["dropped"] == 0 and len(log["t"]) == rt["ticks"] == rt["log"]["records"]
    bal = log["state"] == BALANCING
    assert np.max(log["tilt"][bal]) < 0.05
    assert np.all(np.isfinite(log[f"tau_{data['robot']['actuator_names'][0]}"]))
    assert np.all(log["wbc_limit_violation"] == 0.0)  # the QP's limits are hard (solver jerk logs its excess)
    # the motors never saw NaN or more than their limit
    assert vr["counters"]["non_finite_torques"] == 0
    assert vr["max_abs_torque_Nm"] <= _torque_limit(data) + 1e-9
    assert vr["counters"]["rejected"] == 0


# CAN: 10 % of the command frames (one per motor) and 10 % of the reply datagrams.
# EtherCAT: one LRW frame per cycle carries every device, so 10 % of the cycles
# (5 % lost on the way out, 5 % on the way back). Five lost cycles in a row (5 ms
# of silence) happen about once per 100 s at 10 % cycle loss, so EtherCAT's
# watchdog is sized from its loss: 11 cycles (poise.rt.config.silence_budget:
# one false trip in ~3 years at 10 %, a real silence caught in 11 ms).
@pytest.mark.parametrize("bus, loss", [("can_mit", ["--loss", "0.1"]),
                                       ("ethercat", ["--loss-to-robot", "0.05", "--loss-to-controller", "0.05"])])
def test_ten_percent_random_frame_loss_keeps_the_robot_standing(tmp_path, bus, loss):
    cfg, data = _config(tmp_path, bus)
    r = run_pair(cfg, 3.0, tmp_path / "pair", vr_args=[*loss, "--seed", "3"], timeout=120)
    rt, vr = r["rt"], r["vr"]
    assert r["stood"], (rt["faults"], vr["fall_reason"])
    assert rt["faults"] == {}
    dropped = vr["counters"]["to_robot"]["dropped"] + vr["counters"]["to_controller"]["dropped"]
    units = vr["counters"]["to_robot"]["units"] + vr["counters"]["to_controller"]["units"]
    expected = 0.1 if bus == "can_mit" else 0.05
    assert 0.7 * expected < dropped / units < 1.3 * expected
    # the controller saw it: missing replies / empty reads counted, in its summary and log
    assert rt["bus_counters"]["actuator_missing"] > 0
    log = read_log(tmp_path / "rt.log")
    assert log["bus_actuator_missing"][-1] == rt["bus_counters"]["actuator_missing"]
    assert vr["max_abs_torque_Nm"] <= _torque_limit(data) + 1e-9


@pytest.mark.parametrize("bus, ticks", [("can_mit", 5), ("ethercat", 11)])
def test_silence_puts_poise_rt_in_damping_within_two_ticks_of_the_watchdog(tmp_path, bus, ticks):
    cfg, data = _config(tmp_path, bus)
    # the robot stops answering (its process ends) 1.5 s after the first command
    r = run_pair(cfg, 3.0, tmp_path / "pair", vr_args=["--duration", "1.5"], timeout=120)
    rt = r["rt"]
    assert "watchdog" in rt["faults"]
    log = read_log(tmp_path / "rt.log")
    heard = np.flatnonzero(log["read_status"] != NO_DATA)
    damping = np.flatnonzero(log["state"] == DAMPING)
    last_heard = heard[heard < damping[0]][-1]
    timeout_ticks = round(data["safety"]["watchdog_timeout"] / data["loop"]["period"])
    assert timeout_ticks == ticks
    assert timeout_ticks <= damping[0] - last_heard <= timeout_ticks + 2
    assert log["state"][damping[0] - 1] == BALANCING  # it was balancing until then
    # damping commands: no feed-forward, no stiffness
    names = data["robot"]["actuator_names"]
    for n in names:
        assert np.all(log[f"tau_{n}"][damping] == 0.0)
        assert np.all(np.isnan(log[f"qdes_{n}"][damping]))  # kp = 0


@pytest.mark.parametrize("fault, expected", [(["--motor-fault", "3@1.2"], "motor_fault"),
                                             (["--sensor-nan", "0@1.2"], "sensor_fault")])
def test_device_faults_put_poise_rt_in_damping(tmp_path, fault, expected):
    cfg, data = _config(tmp_path, "can_mit")
    r = run_pair(cfg, 2.0, tmp_path / "pair", vr_args=fault, timeout=120)
    rt, vr = r["rt"], r["vr"]
    assert list(rt["faults"]) == [expected]
    assert abs(rt["faults"][expected] - 1.2) < 0.01  # the robot's clock starts with the first command
    assert rt["states"]["damping"] == rt["faults"][expected]  # the same tick
    assert vr["counters"]["device_faults_started"] == 1
    assert vr["counters"]["non_finite_torques"] == 0
    assert vr["max_abs_torque_Nm"] <= _torque_limit(data) + 1e-9


def test_corrupted_and_duplicated_frames_are_counted_not_obeyed(tmp_path):
    cfg, data = _config(tmp_path, "can_mit")
    r = run_pair(cfg, 2.0, tmp_path / "pair", vr_args=["--corrupt", "0.02", "--duplicate", "0.02"], timeout=120)
    rt, vr = r["rt"], r["vr"]
    assert r["stood"], (rt["faults"], vr["fall_reason"])
    assert vr["counters"]["to_controller"]["corrupted"] > 0 and vr["counters"]["to_robot"]["corrupted"] > 0
    assert rt["bus_counters"]["malformed"] > 0 or rt["bus_counters"]["duplicate"] > 0
    assert vr["counters"]["rejected"] > 0  # the robot's decoders rejected the corrupted commands
    assert vr["counters"]["non_finite_torques"] == 0
