"""`poise compare`: a sweep's arms, their intervals and their paired differences, on a synthetic runs.parquet
(no simulation); and the sweep parameter that switches the WBC's angular-momentum task off."""
import json
import math

import numpy as np
import pytest

from poise import _core, cli, load_robot
from poise.sim.stand import controller_config, make_robot
from poise.sweep import SpecError, load_spec
from poise.sweep.comparison import bootstrap_mean, compare, markdown, read_sweep
from poise.sweep.report import wilson_interval
from poise.sweep.table import write_rows

SEEDS = 16
EFFECT = -0.5  # the "on" arm's figure less the "off" arm's, same seed [mm]


def synthetic_rows(impulses=(0.0,)) -> list:
    """Two arms × SEEDS seeds × impulses: a seed effect of 3 mm spread (what a noise seed does), the arm
    effect EFFECT, 0.05 mm of run-to-run noise; seed 3 falls with the arm on, seed 5 with it off. Shuffled, so
    pairing by position would be wrong."""
    rng = np.random.default_rng(7)
    seed_effect = rng.normal(10.0, 3.0, SEEDS + 1)
    rows = []
    for impulse in impulses:
        for on in (True, False):
            for seed in range(1, SEEDS + 1):
                fell = (on and seed == 3) or (not on and seed == 5)
                y = seed_effect[seed] + (EFFECT if on else 0.0) + rng.normal(0.0, 0.05) + impulse
                rows.append({"status": "ok", "error": None, "noise_seed": seed, "momentum_coordination": on,
                             "push_impulse": impulse, "com_std_y_mm": y, "fell": fell})
    rows.append({"status": "error", "error": "boom", "noise_seed": 99, "momentum_coordination": True,
                 "push_impulse": impulses[0], "com_std_y_mm": None, "fell": None})
    order = rng.permutation(len(rows))
    return [dict(rows[i], run_id=int(k)) for k, i in enumerate(order)]


def write_sweep(tmp_path, rows):
    units = {"noise_seed": "", "momentum_coordination": "", "push_impulse": "N·s"}
    write_rows(tmp_path / "runs.parquet", rows, {"scenario": "walk", "units": units})
    return tmp_path


def test_the_paired_difference_sees_the_arm_effect_the_seed_spread_hides(tmp_path):
    rows, meta = read_sweep(write_sweep(tmp_path, synthetic_rows()))
    (table,) = compare(rows, by=["momentum_coordination"], baseline={"momentum_coordination": False},
                       metrics=["com_std_y_mm"], parameters=list(meta["units"]))
    off, on = table.arms  # the baseline first
    assert off.values == (False,) and on.values == (True,)
    assert (off.runs, off.falls, on.runs, on.falls) == (SEEDS, 1, SEEDS, 1)  # the error row is not a run
    assert off.figures["com_std_y_mm"].n == SEEDS - 1  # a fallen run's figures are left out
    # the arms' own intervals overlap (the seeds' 3 mm spread) ...
    assert on.figures["com_std_y_mm"].high > off.figures["com_std_y_mm"].low
    # ... the paired one is narrow around the effect and excludes 0
    d = on.differences["com_std_y_mm"]
    assert d.n == SEEDS - 2 and on.pairs == SEEDS  # pairs where either fell are left out of the differences
    assert abs(d.mean - EFFECT) < 0.05 and d.high < 0.0 and d.high - d.low < 0.15
    assert (on.fell_only_here, on.fell_only_in_baseline) == (1, 1)
    base_mean = np.mean([r["com_std_y_mm"] for r in rows if r["status"] == "ok" and not r["momentum_coordination"]
                         and r["noise_seed"] not in (3, 5)])
    assert on.relative["com_std_y_mm"] == pytest.approx(d.mean / base_mean)
    assert on.fall_interval() == wilson_interval(1, SEEDS)
    text = markdown(table, labels={(True,): "on", (False,): "off"})
    assert "| on | 16 | 1/16 (" in text and "| arm − off | pairs |" in text


def test_the_bootstrap_interval_matches_the_normal_one_for_a_plain_sample():
    x = np.arange(1.0, 11.0)
    e = bootstrap_mean(x)
    half = 1.96 * x.std() / math.sqrt(x.size)  # the bootstrap resamples with the plug-in variance
    assert e.mean == 5.5 and e.low == pytest.approx(5.5 - half, abs=0.15) and e.high == pytest.approx(5.5 + half,
                                                                                                      abs=0.15)
    assert bootstrap_mean(x) == e  # a fixed seed: the same table every time
    assert math.isnan(bootstrap_mean([2.0]).low) and bootstrap_mean([]).n == 0


def test_split_gives_one_table_per_value_and_the_command_line_prints_json(tmp_path, capsys):
    folder = write_sweep(tmp_path, synthetic_rows(impulses=(8.0, 11.0)))
    assert cli.main(["compare", str(folder), "--by", "momentum_coordination", "--baseline",
                     "momentum_coordination=false", "--metric", "com_std_y_mm", "--split", "push_impulse",
                     "--json"]) == 0
    tables = json.loads(capsys.readouterr().out)
    assert [t["split"] for t in tables] == [{"push_impulse": 8.0}, {"push_impulse": 11.0}]  # by value, not text
    for t in tables:
        on = t["arms"][1]
        assert on["arm"] == {"momentum_coordination": True} and on["pairs"] == SEEDS
        assert on["differences"]["com_std_y_mm"]["mean"] == pytest.approx(EFFECT, abs=0.05)
    assert cli.main(["compare", str(folder), "--by", "momentum_coordination", "--baseline",
                     "momentum_coordination=false", "--metric", "com_std_y_mm", "--split", "push_impulse",
                     "--label", "true=on", "--label", "false=off"]) == 0
    text = capsys.readouterr().out
    assert "### push_impulse = 11\n" in text and "| arm − off | pairs |" in text and "\n| on | 16 | 1/16" in text
    # pooled, the pairs still match on the impulse
    assert cli.main(["compare", str(folder), "--by", "momentum_coordination", "--baseline",
                     "momentum_coordination=false", "--metric", "com_std_y_mm", "--json"]) == 0
    (pooled,) = json.loads(capsys.readouterr().out)
    assert pooled["split"] == {} and pooled["arms"][1]["pairs"] == 2 * SEEDS


@pytest.mark.parametrize("argv, message", [
    (["--by", "momentum_coordinaton", "--baseline", "momentum_coordinaton=false"],
     "by 'momentum_coordinaton': not a column of the runs (did you mean momentum_coordination?)"),
    (["--by", "momentum_coordination", "--baseline", "momentum_coordination=maybe"],
     "--baseline momentum_coordination=maybe: not a value of momentum_coordination in the runs; values: false, "
     "true"),
    (["--by", "momentum_coordination", "--baseline", "momentum_coordination=false", "--label", "true,1=on"],
     "--label true,1=on: expected VALUE[,VALUE...]=NAME, one value per --by (momentum_coordination)"),
    (["--by", "momentum_coordination", "--baseline", "momentum_coordination=false", "--metric", "zmp"],
     "metric 'zmp': not a column of the runs"),
    (["--by", "momentum_coordination", "--baseline", "momentum_coordination=false", "--metric", "com_std_y_mm"],
     "have the same parameters {'noise_seed': 1, 'push_impulse': 0.0}: cannot pair them"),
])
def test_bad_arguments_name_the_option_the_value_and_what_was_expected(tmp_path, capsys, argv, message):
    rows = synthetic_rows()
    if "cannot pair them" in message:  # a run twice (e.g. a random sample drawn twice)
        first = next(r for r in rows if r["noise_seed"] == 1 and r["momentum_coordination"])
        rows.append(dict(first, run_id=len(rows)))
    folder = write_sweep(tmp_path, rows)
    assert cli.main(["compare", str(folder), *argv]) == 2
    assert message in capsys.readouterr().err


def test_a_folder_without_runs_is_an_error(tmp_path, capsys):
    assert cli.main(["compare", str(tmp_path), "--by", "x", "--baseline", "x=1"]) == 2
    assert f"{tmp_path}: no runs.parquet (expected a poise sweep output folder)" in capsys.readouterr().err


def test_the_angular_momentum_weight_scale_switches_the_wbc_task_off_in_either_arm(tmp_path):
    robot = load_robot("pa45")
    sim, _ = make_robot(robot, sensor_noise=False)
    base = robot.balance_controller_config(sim.actuator_names)
    model = robot.control_model()

    def angular_momentum_weight(cfg):  # the weight the controller runs its QP with
        return _core.BalanceController(model, cfg).wbc_config.w_angular_momentum

    for on in (True, False):
        cfg, _ = controller_config(robot, sim, None, momentum_coordination=on, angular_momentum_weight_scale=0.0)
        assert cfg.momentum.enabled == on and angular_momentum_weight(cfg) == 0.0
        cfg, _ = controller_config(robot, sim, None, momentum_coordination=on, angular_momentum_weight_scale=2.0)
        expected = base.momentum.wbc_angular_momentum_weight if on else base.wbc.w_angular_momentum
        assert angular_momentum_weight(cfg) == 2.0 * expected
    # a configuration object is copied, not scaled in place (a push search hands one object to every trial)
    before = angular_momentum_weight(base)
    cfg, _ = controller_config(robot, sim, base, angular_momentum_weight_scale=2.0)
    assert angular_momentum_weight(cfg) == 2.0 * before and angular_momentum_weight(base) == before > 0.0
    spec = tmp_path / "bad.yaml"
    spec.write_text("scenario: stand\nduration: 1\nparameters:\n  angular_momentum_weight_scale: -1\n")
    with pytest.raises(SpecError, match=r"parameters.angular_momentum_weight_scale = -1: expected a number >= 0"):
        load_spec(spec)
