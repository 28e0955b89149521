"""The paced closed loop behind bench/run.py controller.tick_paced (poise._bench.run_closed_loop_paced): one
controller tick per period of the wall clock, never ahead of its deadline, with or without a busy-wait; argument
errors."""
import time

import pytest

import poise
import poise._bench
from poise.sim.stand import make_robot


def _stand(seconds):
    desc = poise.load_robot("pa45")
    sim_robot, _ = make_robot(desc, sensor_noise=False)
    config = desc.balance_controller_config(sim_robot.actuator_names)
    sim = desc.closed_loop(sim_robot, poise.BalanceController(desc.control_model(), config))
    log = poise.ClosedLoopLog()
    assert sim.begin(seconds, [], log)
    return sim, log, float(config.dt)


@pytest.mark.parametrize("spin", [0.0, 0.0003])
def test_one_tick_per_period_of_the_wall_clock(spin):
    sim, log, dt = _stand(0.2)
    t0 = time.monotonic()
    assert poise._bench.run_closed_loop_paced(sim, 0.1, dt, spin) == pytest.approx(0.1)
    wall = time.monotonic() - t0
    assert log.size == 100                 # one tick per period
    assert wall >= 0.1 - 1e-4              # the 100th tick waited for its deadline, 100 periods after the start
    assert all(0.0 < t for t in log.tick_us[:100])
    assert poise._bench.run_closed_loop_paced(sim, 0.5, dt) == pytest.approx(0.2)  # capped at begin()'s duration
    assert log.size == 200 and sim.finished


def test_bad_pacing_is_refused():
    sim, _, dt = _stand(0.1)
    for period, spin in ((0.0, 0.0), (dt, dt), (dt, -1e-6)):
        with pytest.raises(ValueError, match="period > 0 and 0 <= spin < period"):
            poise._bench.run_closed_loop_paced(sim, 0.01, period, spin)


def test_the_gmc_solve_loop_converges_on_the_standing_robot_and_refuses_bad_arguments():
    import numpy as np
    import pinocchio as pin

    desc = poise.load_robot("pa45")
    model = desc.control_model()
    q = model.neutral_configuration()
    q[2] = desc.root_height
    q[7:] = desc.stance()
    pm, pd, q_pin = desc.pinocchio_at_stance()
    pin.ccrba(pm, pd, q_pin, np.zeros(pm.nv))
    out = poise._bench.time_gmc_solve(model, desc.wbc_config(), q, np.array(pd.Ig.inertia), 50, 1)
    assert out["converged"] == 50                       # every sample reached the potentials' minimum
    assert np.all(out["total"] > 0.0) and np.all((out["iterations"] >= 1) & (out["iterations"] <= 20))
    with pytest.raises(ValueError, match="samples must be >= 1"):
        poise._bench.time_gmc_solve(model, desc.wbc_config(), q, np.array(pd.Ig.inertia), 0, 1)
    with pytest.raises(ValueError, match="q must have nq entries"):
        poise._bench.time_gmc_solve(model, desc.wbc_config(), q[:-1], np.array(pd.Ig.inertia), 10, 1)
