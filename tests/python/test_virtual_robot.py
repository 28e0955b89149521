"""poise.VirtualRobot: the Python API of the MuJoCo robot behind the real bus
protocols (options, fault options, validation errors naming the field). The
behaviour over the buses is tested in C++ (tests/cpp/sim/virtual_robot_test.cpp);
the bus section comes from an RtConfig (VirtualRobotOptions.from_config)."""
import math

import pytest

import poise
from poise import robots


def test_fault_options_round_trip():
    f = poise.FaultOptions()
    f.seed = 7
    rates = poise.LinkFaultRates()
    rates.loss = 0.1
    rates.delay = 0.05
    rates.delay_ticks = 3
    f.to_robot = rates
    f.device_faults = [poise.DeviceFault(poise.DeviceFaultKind.MOTOR_FAULT, index=3, start=0.2, duration=0.1),
                       poise.DeviceFault(poise.DeviceFaultKind.SENSOR_STOP, start=0.5)]
    assert f.to_robot.loss == pytest.approx(0.1)
    assert f.to_robot.delay_ticks == 3
    assert f.device_faults[0].index == 3
    assert f.device_faults[0].code == 0x2310
    assert math.isinf(f.device_faults[1].duration)


def test_options_defaults():
    o = poise.VirtualRobotOptions()
    assert o.mode == poise.VirtualRobotMode.REALTIME
    assert o.bind_address == "127.0.0.1"
    assert o.duration == 0.0
    assert o.stop_on_fall
    o.mode = poise.VirtualRobotMode.LOCKSTEP
    o.pushes = [poise.Push([30.0, 0.0, 0.0], 1.0, 0.1)]
    assert o.mode == poise.VirtualRobotMode.LOCKSTEP
    assert len(o.pushes) == 1


def test_bad_options_name_the_field():
    o = poise.VirtualRobotOptions()
    with pytest.raises(ValueError, match=r"robot\.xml"):
        o.validate()
    o.robot = poise.MujocoRobotOptions(xml=robots.pa45().mjcf())
    with pytest.raises(ValueError, match=r"bus\.can_udp\.local_port = 0: expected"):
        poise.VirtualRobot(o)  # the default bus section has no controller port
    f = poise.FaultOptions()
    rates = poise.LinkFaultRates()
    rates.loss = 2.0
    f.to_controller = rates
    with pytest.raises(ValueError, match=r"FaultOptions\.to_controller\.loss = 2: expected"):
        f.validate(21)
    f.to_controller = poise.LinkFaultRates()
    f.device_faults = [poise.DeviceFault(poise.DeviceFaultKind.SENSOR_INVALID, index=5)]
    with pytest.raises(ValueError, match=r"device_faults\[0\]\.index = 5: expected"):
        f.validate(21)
