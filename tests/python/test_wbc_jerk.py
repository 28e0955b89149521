"""The jerk-level WBC solve (wbc.solver: jerk, "Global Motion Control and Support Base Planning" §III-C):
selectable from the configuration, the API and the CLI, named in the summary and the log, bad values named;
the robot stands and walks with it."""
import json

import numpy as np
import pytest

from poise import _core, cli, config
from poise.sim.stand import run_stand
from poise.sim.walk import run_walk


def test_the_configuration_selects_the_solver_and_names_a_bad_one(tmp_path):
    p = tmp_path / "cfg.yaml"
    p.write_text("wbc:\n  solver: jerk\n  jerk: {limit_weight: 1.0e+5, max_passes: 6}\n")
    cfg = config.load_config(p)
    assert cfg.wbc.solver == _core.WbcSolver.jerk
    assert cfg.wbc.jerk.limit_weight == 1e5 and cfg.wbc.jerk.max_passes == 6
    assert config.load_config(write_empty(tmp_path)).wbc.solver == _core.WbcSolver.qp
    for text, pattern in (("wbc: {solver: fast}", r"wbc\.solver = fast"),
                          ("wbc: {jerk: {max_passes: 0}}", r"wbc\.jerk\.max_passes = 0"),
                          ("wbc: {jerk: {limit_weight: -1}}", r"wbc\.jerk\.limit_weight = -1")):
        p.write_text(text)
        with pytest.raises(config.ConfigError, match=pattern):
            config.load_config(p)


def write_empty(tmp_path):
    p = tmp_path / "empty.yaml"
    p.write_text("")
    return p


def test_standing_with_the_jerk_level_solve_logs_its_penalties():
    result = run_stand(1.5, wbc_solver="jerk", sensor_noise=False)
    assert not result.summary["fell"]
    assert result.summary["wbc_solver"] == "jerk"
    log = _core.closed_loop_log_arrays(result.log)
    violation = np.asarray(log["wbc_limit_violation"])
    assert violation.shape[0] > 1000 and np.all(np.isfinite(violation)) and np.all(violation >= 0.0)
    passes = np.asarray(log["qp_iterations"])
    assert passes.min() >= 1 and passes.max() <= 4  # Newton passes, within jerk.max_passes
    with pytest.raises(ValueError, match="wbc_solver = 'fast': expected one of qp, jerk"):
        run_stand(0.1, wbc_solver="fast")


def test_walking_with_the_jerk_level_solve_tracks_like_the_qp():
    """5 s at 0.48 m/s, noise off: the jerk-level solve walks with a ZMP error within 1.5 × the QP's."""
    qp = run_walk(speed=0.48, duration=5.0, sensor_noise=False)
    jerk = run_walk(speed=0.48, duration=5.0, sensor_noise=False, wbc_solver="jerk")
    assert not qp.summary["fell"] and not jerk.summary["fell"]
    assert jerk.summary["wbc_solver"] == "jerk" and qp.summary["wbc_solver"] == "qp"
    for axis in range(2):
        assert jerk.summary["zmp_err_max_mm"][axis] <= 1.5 * qp.summary["zmp_err_max_mm"][axis] + 2.0
    assert abs(jerk.summary["speed_mps"] - qp.summary["speed_mps"]) < 0.03


def test_the_cli_option_reaches_the_summary(tmp_path, capsys):
    out = tmp_path / "stand"
    assert cli.main(["sim", "stand", "--duration", "0.5", "--no-noise", "--wbc-solver", "jerk", "--out", str(out)]) == 0
    assert json.loads((out / "summary.json").read_text())["wbc_solver"] == "jerk"
