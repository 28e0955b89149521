"""poise_rt figures: the walking pair, poise_rt against `poise virtual-robot`
(two processes on UDP loopback, real time, poise_rt under SCHED_FIFO where
permitted), one figure per bus.

rt.pair.can_udp, rt.pair.ethercat_udp (and rt.pair_spin.*: busy-waiting 30 % of each period instead of sleeping
until the deadline) — poise_rt's compute time per tick (the
frame's arrival to the command being ready; the bus I/O is timed apart) while
it walks pa45 at 0.48 m/s for 20 s: median / p99 / max over the walking ticks,
beside four in-process peers measured in the same run, before and after the
pair (their mean): controller.tick and controller.tick_paced (standing, ticks
back to back and one per ms) and controller.walk_tick and
controller.walk_tick_paced (the same controller walking in-process at the same
0.48 m/s, back to back and one tick per ms). ratio_median / ratio_p99 are over
controller.tick's, ratio_*_paced over controller.tick_paced's, ratio_*_walk
and ratio_*_walk_paced over the walking peers' (the same problem as the pair's:
goal ratio_p99_walk ≤ 1.5). Differences that remain against the walking
peers: the pair's robot is the virtual robot's MuJoCo in another process (its
physics step on the other core at the same time, not between the ticks), the
commands come over the command channel, and the MPC runs on poise_rt's own
thread instead of between the ticks' chunks.
With them: the controller update (part of the compute time), the bus write and
read, the wake-up latency, what the RT thread met (CPU migrations, page faults,
preemptions, the hypervisor's steal), the walk (walked, speed, ZMP error) and
the load average before and after: on a shared machine the figures move from
run to run, so compare the ratios of one run and repeat.
"""
from __future__ import annotations

import os
import pathlib
import tempfile

import numpy as np

import figures_control

SECONDS = 20.0
SPEED = 0.48
PORTS = {"can_mit": 47940, "ethercat": 47950}  # port .. port + 3 on 127.0.0.1


def _q(values) -> dict:
    a = np.asarray(values, dtype=float)
    if a.size == 0:
        return {"median_us": None, "p99_us": None, "max_us": None}
    return {"median_us": round(float(np.median(a)), 1), "p99_us": round(float(np.percentile(a, 99)), 1),
            "max_us": round(float(a.max()), 1)}


def _pair(bus: str, busy_wait: float = 0.0) -> dict:
    """busy_wait: loop.busy_wait as a share of the period (0: poise_rt sleeps until each deadline)."""
    import yaml

    from poise.rt import STATES, read_log, write_rt_config
    from poise.rt.pair import run_pair

    load = [os.getloadavg()]
    # (output name, ratio suffix, figure)
    peers = (("controller_tick", "", figures_control._controller_tick),
             ("controller_tick_paced", "_paced", figures_control._controller_tick_paced),
             ("controller_walk_tick", "_walk", figures_control._controller_walk_tick),
             ("controller_walk_tick_paced", "_walk_paced", lambda: figures_control._controller_walk_tick(paced=True)))
    before = [f() for _, _, f in peers]
    with tempfile.TemporaryDirectory(prefix=f"poise_rt_pair_{bus}_") as tmp:
        tmp = pathlib.Path(tmp)
        cfg = write_rt_config(tmp / "cfg", bus=bus, port=PORTS[bus], lockstep=False, log=str(tmp / "rt.log"))
        data = yaml.safe_load(cfg.read_text())
        data["loop"]["busy_wait"] = busy_wait * data["loop"]["period"]
        cfg.write_text(yaml.safe_dump(data, sort_keys=False))
        r = run_pair(cfg, SECONDS, tmp / "pair", realtime=True, walk=SPEED, timeout=SECONDS + 120)
        log = read_log(tmp / "rt.log")
    after = [f() for _, _, f in peers]
    load.append(os.getloadavg())
    walking = log["state"] == STATES.index("walking")
    out = {"bus": bus, "seconds": SECONDS, "speed_cmd_mps": SPEED, "walking_ticks": int(walking.sum()),
           "busy_wait_share": busy_wait}
    out.update(_q(log["compute_us"][walking]))
    for name, col in (("controller_update", "controller_us"), ("bus_write", "write_us"), ("bus_read", "read_wait_us"),
                      ("wake", "wake_us")):
        out.update({f"{name}_{k}": v for k, v in _q(log[col][walking]).items()})
    for i, (name, suffix, _) in enumerate(peers):
        peer = {k: float(np.mean([b[k] for b in (before[i], after[i])])) for k in ("median_us", "p99_us")}
        out.update({f"{name}_median_us": round(peer["median_us"], 1), f"{name}_p99_us": round(peer["p99_us"], 1)})
        if out["p99_us"] is not None:
            out[f"ratio_median{suffix}"] = round(out["median_us"] / peer["median_us"], 3)
            out[f"ratio_p99{suffix}"] = round(out["p99_us"] / peer["p99_us"], 3)
    out["goal_ratio_p99"] = 1.5
    rt, w = r["rt"], r["walking"]
    rtm = rt["realtime"]
    out.update({"sched_fifo": rtm["sched_fifo"], "cpus_used": rtm["cpus_used"], "cpu_migrations": rtm["cpu_migrations"],
                "minor_faults": rtm["minor_faults"], "involuntary_switches": rtm["involuntary_switches"],
                "steal_ms": rtm["steal_ms"], "overruns": rt["overruns"], "faults": rt["faults"],
                "walked": w["walked"], "speed_mps": w["speed_mps"], "zmp_err_max_mm": w["zmp_err_max_mm"],
                "loadavg_before": [round(v, 2) for v in load[0]], "loadavg_after": [round(v, 2) for v in load[1]]})
    return out


#: the same walks with poise_rt busy-waiting the last 30 % of each period (awake before the tick: does the
#: sleep itself cost the compute time?)
SPIN = 0.3
FIGURES = {"rt.pair.can_udp": lambda: _pair("can_mit"), "rt.pair.ethercat_udp": lambda: _pair("ethercat"),
           "rt.pair_spin.can_udp": lambda: _pair("can_mit", SPIN),
           "rt.pair_spin.ethercat_udp": lambda: _pair("ethercat", SPIN)}
