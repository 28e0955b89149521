"""Field-bus figures: the two buses on UDP loopback (127.0.0.1), host and
emulated devices in one process, timed in C++ (poise._bench).

bus.can_udp.roundtrip — CAN over UDP (cannelloni framing) with MIT-mode
motors: `median_us`/`p99_us` are one CanMitBus tick for 12 motors + sensors
(write: 12 command frames in one datagram; read: 12 replies and the 6
IMU/F-T frames, one datagram back); `per_motor_*` is one command frame out
and its reply back. `lockstep`: the device side is stepped in the same thread
(socket + protocol cost); `threaded_*`: it runs in its own thread as the
virtual robot would, which adds a thread wake-up per exchange (on a shared
2-core machine without PREEMPT_RT these tails are scheduler noise).

bus.ethercat_udp.cycle — EtherCAT over UDP: one EthercatBus cycle, the whole
process image (12 CiA 402 drives + IMU + 2 F/T slaves, one LRW frame) out and
back, drives in Operation enabled; lockstep and threaded as above.

Both buses must fit well inside the 1 ms tick next to the controller
(controller.tick, bench/figures_control.py).
"""
from __future__ import annotations

import numpy as np

import timing

SAMPLES = 5000
MOTORS = 12


def _summary(samples, prefix: str = "") -> dict:
    a = np.asarray(samples, dtype=float)
    ok = a[np.isfinite(a)]
    out = timing.summarize_us(ok)
    out["lost"] = int(a.size - ok.size)
    return {f"{prefix}{k}": v for k, v in out.items()}


def _can_udp_roundtrip() -> dict:
    import poise
    import poise._bench

    lock = poise._bench.time_can_udp_roundtrip(MOTORS, SAMPLES, False)
    thr = poise._bench.time_can_udp_roundtrip(MOTORS, SAMPLES, True)
    out = _summary(lock["per_tick"])
    out.update(_summary(lock["per_motor"], "per_motor_"))
    out.update(_summary(thr["per_tick"], "threaded_"))
    out.update(_summary(thr["per_motor"], "threaded_per_motor_"))
    out.update({"motors": MOTORS, "frames_per_tick": int(lock["frames_per_tick"]), "mode": "lockstep",
                "transport": "CAN over UDP, 127.0.0.1"})
    return out


def _ethercat_udp_cycle() -> dict:
    import poise
    import poise._bench

    lock = poise._bench.time_ethercat_udp_cycle(MOTORS, SAMPLES, False)
    thr = poise._bench.time_ethercat_udp_cycle(MOTORS, SAMPLES, True)
    out = _summary(lock["per_cycle"])
    out.update(_summary(thr["per_cycle"], "threaded_"))
    out.update({"drives": MOTORS, "slaves": int(lock["slaves"]), "image_bytes": int(lock["image_bytes"]),
                "all_enabled": bool(lock["all_enabled"] and thr["all_enabled"]), "mode": "lockstep",
                "transport": "EtherCAT over UDP, 127.0.0.1"})
    return out


FIGURES = {"bus.can_udp.roundtrip": _can_udp_roundtrip, "bus.ethercat_udp.cycle": _ethercat_udp_cycle}
