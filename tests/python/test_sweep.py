"""`poise sweep`: the spec's validation, perturbed robots, the process pool's error rows, resume, Ray, the
push replicas."""
import json
import os
import pathlib
import signal
import subprocess
import sys
import time

import mujoco
import numpy as np
import pyarrow.parquet as pq
import pytest

from poise import _core, cli, load_robot
from poise.sim import push
from poise.sweep import ProcessPool, SpecError, SweepMismatch, load_spec, run_sweep
from poise.sweep.perturbation import Perturbation, robot_for, sole_friction

import sweep_faults

STAND = """scenario: stand
duration: {duration}
parameters:
  mass_scale: {masses}
"""


def write(path: pathlib.Path, text: str) -> pathlib.Path:
    path.write_text(text)
    return path


@pytest.mark.parametrize("text, field, expected", [
    ("scenario: sit\n", "scenario = 'sit'", "one of stand, push, push_limit, walk"),
    ("scenario: stand\nduration: 1\nparameters:\n  mass_scal: 1.1\n", "parameters.mass_scal: unknown field",
     "did you mean mass_scale?"),
    ("scenario: stand\nduration: 1\nparameters:\n  mass_scale: [1.0, -2]\n", "parameters.mass_scale[1] = -2",
     "expected a number > 0 and <= 10"),
    ("scenario: stand\nduration: 1\nparameters:\n  friction: {range: [1.2, 0.5], steps: 3}\n",
     "parameters.friction.range = [1.2, 0.5]", "min < max"),
    ("scenario: stand\nduration: 1\nparameters:\n  friction: {range: [0.5, 1.2]}\n",
     "parameters.friction.steps = None", "an integer >= 2"),
    ("scenario: stand\nduration: 1\nparameters:\n  speed: 0.3\n", "parameters.speed: not a parameter of the stand",
     "walk"),
    ("scenario: walk\nduration: 2\n", "parameters.speed: missing", "a number [m/s]"),
    ("scenario: stand\nduration: 1\nsampling: random\n", "samples: missing", "sampling: random"),
    ("scenario: push\nreplicas: 5\nquorum: 6\nparameters:\n  push_impulse: 10\n", "quorum = 6", "at most replicas (5)"),
    ("scenario: stand\nduration: 1\nlinks: [torsoo]\n", "links[0] = 'torsoo'", "did you mean torso?"),
    ("scenario: stand\nduration: 1\nparameters:\n  latency_ms: 2000\n", "parameters.latency_ms = 2000",
     "<= 1000 [ms]"),
    ("scenario: push\nduration: 1.05\nparameters:\n  push_impulse: 10\n", "duration = 1.05", "the latest push's end"),
])
def test_spec_errors_name_the_file_the_field_the_value_and_what_was_expected(tmp_path, text, field, expected):
    path = write(tmp_path / "bad.yaml", text)
    with pytest.raises(SpecError) as err:
        load_spec(path)
    message = str(err.value)
    assert message.startswith(f"{path}: ") and field in message and expected in message, message


def test_the_command_line_prints_the_spec_error(tmp_path, capsys):
    path = write(tmp_path / "bad.yaml", "scenario: stand\nduration: 0\n")
    assert cli.main(["sweep", str(path), "--out", str(tmp_path / "out")]) == 2
    assert f"{path}: duration = 0: expected a number > 0" in capsys.readouterr().err


def test_grid_and_random_sampling_expand_into_runs(tmp_path):
    grid = load_spec(write(tmp_path / "grid.yaml", "scenario: walk\nduration: 3\nparameters:\n  speed: [0.2, 0.4]\n"
                                                   "  friction: {range: [0.5, 1.0], steps: 3}\n  noise_seed: 7\n"))
    runs = grid.runs()
    assert [(r["speed"], r["friction"]) for r in runs] == [(s, f) for s in (0.2, 0.4) for f in (0.5, 0.75, 1.0)]
    assert {r["noise_seed"] for r in runs} == {7} and all(r["mass_scale"] == 1.0 for r in runs)  # held, defaults
    text = ("scenario: push\nsampling: random\nsamples: 6\nseed: {seed}\nparameters:\n"
            "  push_impulse: {{range: [5, 25]}}\n  push_direction: [left, right]\n  noise_seed: {{range: [1, 3]}}\n")
    a = load_spec(write(tmp_path / "a.yaml", text.format(seed=4))).runs()
    assert a == load_spec(write(tmp_path / "b.yaml", text.format(seed=4))).runs()      # the seed decides
    assert a != load_spec(write(tmp_path / "c.yaml", text.format(seed=5))).runs()
    assert all(5 <= r["push_impulse"] <= 25 and r["push_direction"] in ("left", "right")
               and r["noise_seed"] in (1, 2, 3) for r in a)
    assert a[0]["friction"] == sole_friction(load_robot("pa45"))                        # the robot's own


def test_a_perturbed_robot_differs_from_its_model_in_simulation_only(tmp_path):
    base = load_robot("pa45")
    p = Perturbation(mass_scale=1.1, com_offset=(0.02, 0.0, 0.0), friction=0.5, torque_limit_scale=0.5,
                     links=("torso",))
    robot = robot_for("pa45", p, tmp_path)
    assert robot.path == tmp_path / p.key() / "robot.yaml"
    assert robot_for("pa45", Perturbation(), tmp_path) is base                # nothing perturbed: the base
    m0, m1 = (mujoco.MjModel.from_xml_string(r.mjcf()) for r in (base, robot))
    torso = mujoco.mj_name2id(m0, mujoco.mjtObj.mjOBJ_BODY, "torso")
    pelvis = mujoco.mj_name2id(m0, mujoco.mjtObj.mjOBJ_BODY, "pelvis")
    assert m1.body_mass[torso] == pytest.approx(1.1 * m0.body_mass[torso])
    assert m1.body_mass[pelvis] == m0.body_mass[pelvis]                      # not among the links
    assert m1.body_ipos[torso] == pytest.approx(m0.body_ipos[torso] + [0.02, 0, 0])
    assert m1.body_inertia[torso] == pytest.approx(1.1 * m0.body_inertia[torso])
    assert m1.actuator_ctrlrange == pytest.approx(0.5 * m0.actuator_ctrlrange)
    assert sole_friction(robot) == 0.5
    # the controller's side is the base's: model, mass, the friction it plans with
    assert robot.mass == pytest.approx(base.mass)
    assert robot.balance_controller_config().wbc.friction == base.balance_controller_config().wbc.friction


def test_a_sweep_writes_its_table_report_and_figures(tmp_path, capsys):
    spec = write(tmp_path / "s.yaml", STAND.format(duration=1.0, masses="[0.9, 1.1]"))
    assert cli.main(["sweep", str(spec), "--out", str(tmp_path / "out"), "--workers", "2", "--no-progress"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert (result["runs"], result["ok"], result["errors"], result["workers"]) == (2, 2, 0, 2)
    assert result["runs_per_minute"] > 0 and result["wall_s"] > 0
    rows = pq.read_table(tmp_path / "out" / "runs.parquet").to_pylist()
    assert [r["mass_scale"] for r in rows] == [0.9, 1.1] and all(r["fell"] is False for r in rows)
    assert all(r["min_capture_point_margin_m"] > 0 for r in rows)
    for r in rows:  # each run simulated its own perturbed robot file
        m = mujoco.MjModel.from_xml_string(load_robot(r["robot_file"]).mjcf())
        assert m.body_mass.sum() == pytest.approx(r["mass_scale"] * load_robot("pa45").mass, rel=1e-6)
    html = (tmp_path / "out" / "report.html").read_text()
    assert "data:image/png;base64," in html and "Fall rate against each parameter" in html
    assert not any(tag in html for tag in ('src="http', "href=", "<script", "<link"))  # nothing fetched


def test_a_crash_a_hang_and_an_exception_are_error_rows_and_the_sweep_goes_on(tmp_path):
    spec = load_spec(write(tmp_path / "s.yaml", STAND.format(duration=0.3, masses="[0.9, 0.95, 1.0, 1.05, 1.1]")))
    result = run_sweep(spec, tmp_path / "out", ProcessPool(2, timeout=4.0, runner=sweep_faults.faulty),
                       progress=False)
    rows = {r["run_id"]: r for r in pq.read_table(tmp_path / "out" / "runs.parquet").to_pylist()}
    assert [rows[i]["status"] for i in range(5)] == ["ok", "error", "error", "error", "ok"]
    assert "worker died" in rows[sweep_faults.CRASH]["error"]
    assert "timed out after 4 s" in rows[sweep_faults.HANG]["error"]
    assert rows[sweep_faults.RAISE]["error"].startswith("ValueError: a run that raises")
    assert rows[sweep_faults.HANG]["mass_scale"] == 1.0                    # the parameters of the failed run
    assert (result["ok"], result["errors"]) == (2, 3)
    assert [e["run_id"] for e in result["error_runs"]] == [1, 2, 3]


def test_an_interrupted_sweep_resumes_without_redoing_its_finished_runs(tmp_path):
    masses = "[" + ", ".join(f"{m:.2f}" for m in np.linspace(0.9, 1.1, 8)) + "]"
    spec = write(tmp_path / "s.yaml", STAND.format(duration=1.5, masses=masses))
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
    # SIGINT back to its default in the child: under a runner started in the background (`cmd &` without job
    # control) it is inherited ignored, and Python then installs no KeyboardInterrupt for it
    proc = subprocess.Popen([sys.executable, "-m", "poise.cli", "sweep", str(spec), "--out", str(out), "--workers",
                             "1", "--no-progress"], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.time() + 60
    while not (out / "runs.parquet").is_file() and time.time() < deadline:
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err.decode()
    before = {r["run_id"]: r for r in pq.read_table(out / "runs.parquet").to_pylist()}
    assert json.loads((out / "sweep.json").read_text())["interrupted"] is True
    assert 1 <= len(before) < 8
    result = run_sweep(load_spec(spec), out, ProcessPool(1), progress=False)
    after = {r["run_id"]: r for r in pq.read_table(out / "runs.parquet").to_pylist()}
    assert sorted(after) == list(range(8))
    assert (result["resumed_from"], result["executed"]) == (len(before), 8 - len(before))
    for i, row in before.items():  # the finished runs were not run again
        assert after[i]["started_at"] == row["started_at"]
    other = write(tmp_path / "other.yaml", STAND.format(duration=1.5, masses="[1.0]"))
    with pytest.raises(SweepMismatch, match="another sweep"):
        run_sweep(load_spec(other), out, ProcessPool(1), progress=False)


def test_the_same_sweep_on_a_local_ray_instance(tmp_path):
    pytest.importorskip("ray")
    from poise.sweep import RayCluster

    spec = load_spec(write(tmp_path / "s.yaml", STAND.format(duration=0.5, masses="[0.9, 1.1]")))
    ray = RayCluster(None, timeout=120.0, num_cpus=2)
    try:
        result = run_sweep(spec, tmp_path / "out", ray, progress=False)
    finally:
        ray.close()
    rows = pq.read_table(tmp_path / "out" / "runs.parquet").to_pylist()
    assert result["backend"].startswith("Ray") and (result["ok"], result["errors"]) == (2, 0)
    assert [r["mass_scale"] for r in rows] == [0.9, 1.1] and all(r["fell"] is False for r in rows)


def test_an_impulse_counts_as_survived_when_the_quorum_of_its_replicas_survives(monkeypatch):
    calls = []
    limits = [14.0, 12.0, 12.5, 13.0, 12.0]   # per replica: the single run (replica 0) survives the most

    def fake(direction, impulse, *, start=push.PUSH_START, seed, **kw):
        calls.append((round(start, 6), seed))
        k = round((start - push.PUSH_START) / (push.PUSH_DURATION / 5))
        return {"survived": impulse < limits[k], "energy_predicts_fall": False, "capture_point_predicts_fall": False}

    monkeypatch.setattr(push, "trial_outcome", fake)
    r = push.survives_replicas("forward", 12.7, replicas=5, seed=3)
    assert calls == [(round(1.0 + k * 0.02, 6), 3 + 1000 * k) for k in range(5)]   # timing and seed vary
    assert (r["replicas_survived"], r["quorum"], r["survived"], r["single_survived"]) == (2, 4, False, True)
    assert push.survives_replicas("forward", 11.0, replicas=5)["replicas_survived"] == 5
    assert push.survives_replicas("forward", 12.2, replicas=5, quorum=3)["survived"] is True   # 0, 2, 3
    single = push.max_impulse("forward", step=1.0, tolerance=0.5, high=20)
    replica = push.max_impulse("forward", step=1.0, tolerance=0.5, high=20, replicas=5)
    assert (single["max_impulse_Ns"], replica["max_impulse_Ns"]) == (13.5, 11.5)
    assert replica["trials"][-1]["replicas_survived"] == 5 and replica["quorum"] == 4


def test_a_push_limit_sweep_runs_bench_push_search_per_row(tmp_path):
    spec = load_spec(write(tmp_path / "s.yaml", "scenario: push_limit\nsearch: {max_impulse: 40, step: 20, "
                                                "tolerance: 20}\nparameters:\n  push_direction: backward\n"
                                                "  noise_scale: 0\n"))
    run_sweep(spec, tmp_path / "out", ProcessPool(1), progress=False)
    row, = pq.read_table(tmp_path / "out" / "runs.parquet").to_pylist()
    assert row["status"] == "ok" and row["trials"] == 3                         # 0, 20, 40 N·s
    assert (row["max_impulse_Ns"], row["first_fall_Ns"]) == (20.0, 40.0)
    assert "Push limits" in (tmp_path / "out" / "report.html").read_text()


def test_the_report_groups_the_falls_by_parameter():
    from poise.sweep.report import fall_rate_groups, wilson_interval

    rows = [{"status": "ok", "fell": m > 1.0 and k % 2 == 0, "mass_scale": m} for m in (0.9, 1.1) for k in range(4)]
    rows.append({"status": "error", "mass_scale": 1.1})
    assert fall_rate_groups(rows, "mass_scale") == [("0.9", 0, 4), ("1.1", 2, 4)]
    many = [{"status": "ok", "fell": i >= 12, "friction": 0.5 + 0.01 * i} for i in range(16)]
    assert [(k, n) for _, k, n in fall_rate_groups(many, "friction")] == [(0, 4), (0, 4), (0, 4), (4, 4)]
    low, high = wilson_interval(2, 4)
    assert low < 0.5 < high and wilson_interval(0, 4)[0] == 0.0
    # the interval holds the rate itself, at every count (a report's error bars are never negative)
    assert all(lo <= k / n <= hi for n in range(1, 60) for k in range(n + 1) for lo, hi in [wilson_interval(k, n)])


def test_a_strategy_is_a_sweep_parameter_and_arms_its_recovery_modes(tmp_path):
    spec = load_spec(write(tmp_path / "s.yaml", "scenario: push\nduration: 2.2\nparameters:\n  push_impulse: 5\n"
                                                "  push_time: 1.0\n  strategy: [ankle, tilt]\n  noise_scale: 0\n"))
    run_sweep(spec, tmp_path / "out", ProcessPool(2), progress=False, report=False)
    rows = sorted(pq.read_table(tmp_path / "out" / "runs.parquet").to_pylist(), key=lambda r: r["run_id"])
    assert [(r["strategy"], r["hip_strategy_armed"], r["foot_tilt_armed"]) for r in rows] == [
        ("ankle", False, False), ("tilt", False, True)]
    with pytest.raises(SpecError, match=r"parameters.strategy.*expected one of configured, ankle, hip, tilt, auto"):
        load_spec(write(tmp_path / "bad.yaml", "scenario: push\nparameters:\n  push_impulse: 5\n"
                                                "  strategy: [ankle, stepping]\n"))
    with pytest.raises(SpecError, match=r"parameters.strategy: not a parameter of the walk scenario"):
        load_spec(write(tmp_path / "walk.yaml", "scenario: walk\nduration: 2\nparameters:\n  speed: 0.3\n"
                                                 "  strategy: tilt\n"))


def test_a_walking_push_row_says_where_in_the_step_the_push_started(tmp_path):
    from poise.sweep.report import report_html

    spec = load_spec(write(tmp_path / "s.yaml", "scenario: walk\nduration: 3.5\nparameters:\n  speed: 0.3\n"
                                                "  push_impulse: 2\n  push_direction: left\n"
                                                "  push_time: [2.5, 2.62]\n  noise_scale: 0\n"))
    run_sweep(spec, tmp_path / "out", ProcessPool(2), progress=False, report=False)
    rows = sorted(pq.read_table(tmp_path / "out" / "runs.parquet").to_pylist(), key=lambda r: r["run_id"])
    single = int(_core.GaitPhase.single_support.value)
    double = int(_core.GaitPhase.double_support.value)
    assert all(r["push_gait_phase"] in (single, double) and 0.0 <= r["push_step_fraction"] < 1.0 for r in rows)
    # 0.12 s later in the same walk (same noise-free gait until the first push): later in the step, or a new one
    a, b = rows
    assert b["push_step_fraction"] != a["push_step_fraction"]
    html = report_html(spec, rows, {"runs": 2, "finished": 2, "ok": 2, "fell": 0, "errors": 0, "backend": "x",
                                    "wall_s": 1.0, "runs_per_minute": 1.0})
    assert "Fall rate against push_step_fraction" in html


def test_the_real_time_pair_is_a_sweep_scenario(tmp_path):
    spec = load_spec(write(tmp_path / "s.yaml", "scenario: rt_pair\nduration: 3\nparameters:\n"
                                                "  frame_loss: [0.0, 0.05]\n  mass_scale: 1.05\n"))
    result = run_sweep(spec, tmp_path / "out", ProcessPool(2), progress=False, report=False)
    assert (result["ok"], result["errors"]) == (2, 0), result["error_runs"]
    rows = sorted(pq.read_table(tmp_path / "out" / "runs.parquet").to_pylist(), key=lambda r: r["run_id"])
    assert [r["frame_loss"] for r in rows] == [0.0, 0.05] and all(r["bus"] == "can_mit" for r in rows)
    # poise_rt stood the (heavier) virtual robot up and balanced it, through the lost frames
    assert all(r["stood"] and not r["fell"] and r["rt_faults"] == 0 and r["balanced_s"] > 1.0 for r in rows)
    assert rows[0]["bus_lost"] == 0 < rows[1]["bus_lost"]
    assert rows[0]["compute_us_p99"] > 0
    m = mujoco.MjModel.from_xml_string(load_robot(rows[0]["robot_file"]).mjcf())
    assert m.body_mass.sum() == pytest.approx(1.05 * load_robot("pa45").mass, rel=1e-6)
    for text, field, expected in (
            ("scenario: rt_pair\nduration: 3\nconfig: c.yaml\n", "config", "poise rt-config's"),
            ("scenario: rt_pair\nduration: 3\nparameters:\n  noise_scale: 0\n", "parameters.noise_scale",
             "not a parameter of the rt_pair scenario"),
            ("scenario: rt_pair\nduration: 3\nparameters:\n  frame_loss: 0.7\n", "parameters.frame_loss",
             "<= 0.5")):
        (tmp_path / "c.yaml").write_text("{}\n")
        with pytest.raises(SpecError, match=field) as info:
            load_spec(write(tmp_path / "bad.yaml", text))
        assert expected in str(info.value)
