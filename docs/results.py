#!/usr/bin/env python3
"""Runs poise's headline scenarios and writes the documentation's results page.

    python docs/results.py --out docs/results.md [--push-step 1.0] [--walk-duration 20] [--studies DIR] [--workers 2]

Runs, one after the other (each a `poise` command or `bench/run.py`, as a user
would type it): a standing run pushed with 20 N·s forward, the forward and backward push
searches under each push-recovery strategy, a 20 s walk at 0.48 m/s, the walking push searches with and without
support-base planning (forward and sideways, at the left foot's lift-off and mid-swing), every other robot's 0.3 m/s walk and pushed
stand (pa45's variants; G1 and TALOS from example-robot-data through `poise
robot init`), the momentum-coordination study (bench/studies/momentum_coordination:
`poise sweep` per spec, `poise compare` per sweep), the robustness sweeps
(bench/studies/robustness: pa45 and pa45-small, standing pushed and walking, over
robots that differ from their model), and the WBC / controller
timing figures. Every number on the page comes from these runs; the page names
each command, the commit and the date. It takes minutes, and about an hour on
2 cores for the study's sweeps when --studies holds none of them yet (they
resume from there): a developer runs it and commits the page (the test command
does not).
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import pathlib
import platform
import shlex
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent


def _git(*args) -> str:
    try:
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


def _run(argv: list, shown: str) -> tuple:
    """Runs argv; returns (the JSON lines it printed on stdout, wall seconds). Raises with its stderr on failure."""
    t0 = time.perf_counter()
    p = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, env={**os.environ, "MUJOCO_GL": "egl"})
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise RuntimeError(f"`{shown}` exited with {p.returncode}:\n{p.stderr[-3000:]}")
    lines = [json.loads(line) for line in p.stdout.splitlines() if line.startswith("{")]
    print(f"results: {shown} ({wall:.0f} s)", file=sys.stderr)
    return lines, wall


def _poise(args: list) -> tuple:
    shown = "poise " + " ".join(shlex.quote(a) for a in args)
    lines, wall = _run([sys.executable, "-m", "poise.cli", *args], shown)
    return lines[-1], wall, shown


def _f(x, digits=1) -> str:
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, (int,)):
        return str(x)
    if isinstance(x, float):
        return f"{x:.{digits}f}"
    if isinstance(x, (list, tuple)):
        return " / ".join(_f(v, digits) for v in x)
    return str(x)


def _cell(text) -> str:
    return str(text).replace("|", "&#124;")


def _table(rows: list) -> list:
    return ["| figure | value |", "|---|---|", *(f"| {_cell(k)} | {_cell(v)} |" for k, v in rows), ""]


def _command(shown: str, wall: float) -> list:
    return ["```bash", shown, "```", "", f"Wall time: {wall:.0f} s.", ""]


def stand_section(tmp: pathlib.Path) -> list:
    args = ["sim", "stand", "--duration", "10", "--push", "200,0,2,0.1", "--out", "OUT/stand"]
    s, wall, shown = _poise([a.replace("OUT", str(tmp)) for a in args])
    shown = shown.replace(str(tmp), "out")
    push = s["pushes"][0]
    bd = s["tick_breakdown_us"]
    rows = [
        ("push", f"{_f(push['impulse_Ns'])} N·s forward at {_f(push['start_s'])} s ({_f(push['force_N'][0], 0)} N "
                 f"for {_f(push['duration_s'])} s)"),
        ("fell", _f(s["fell"]) + (f" ({s['fall_reason']})" if s["fell"] else "")),
        ("smallest capture-point margin", f"{_f(1000 * s['min_capture_point_margin_m'])} mm"),
        ("CoM drift", f"{_f(s['com_drift_mm'])} mm"),
        ("estimator RMSE: velocity / orientation", f"{_f(s['estimator_velocity_rmse_mps'], 4)} m/s / "
                                                   f"{_f(s['estimator_orientation_rmse_deg'], 3)}°"),
        ("WBC fallback ticks / relaxed solves", f"{s['qp_failures']} / {s['qp_relaxed_solves']}"),
        ("controller tick: median / p99", f"{_f(s['tick_us']['median'])} / {_f(s['tick_us']['p99'])} µs"),
        ("tick breakdown (medians)", ", ".join(f"{k} {_f(v)} µs" for k, v in bd.items())),
        ("real-time factor of the closed loop", _f(s["realtime_factor"])),
    ]
    return ["## Standing, pushed", "", *_command(shown, wall),
            "pa45 on its own estimator, sensor noise on, pushed on the pelvis.", "", *_table(rows)]


def push_section(step: float) -> list:
    """Each standing push-recovery strategy's largest forward and backward push (poise.sim.strategy)."""
    out = ["## Push recovery", ""]
    note = ("" if step == 1.0 else f" The scan steps {_f(step, 2)} N·s instead of the default 1 N·s to keep the run "
                                   f"short; the bisection still refines to 0.25 N·s.")
    for direction in ("forward", "backward"):
        args = ["bench", "push", "--direction", direction, "--strategy", "ankle,hip,tilt,auto"] + (
            [] if step == 1.0 else ["--step", _f(step, 2)])
        r, wall, shown = _poise(args)
        rows = ["| strategy | largest impulse survived | ratio to the LIPM ankle-only bound | trials | energy "
                "verdict agrees with the outcome | capture-point verdict agrees |", "|---|---|---|---|---|---|"]
        for name, res in r["strategies"].items():
            pred = res["predictor"]
            rows.append(f"| {name} | {_f(res['max_impulse_Ns'], 2)} N·s | {_f(res['ratio_to_bound'], 2)} | "
                        f"{len(res['trials'])} | {pred['energy']['accuracy']:.0%} | "
                        f"{pred['capture_point']['accuracy']:.0%} |")
        out += [f"### {direction.capitalize()}", "", *_command(shown, wall),
                f"The largest 0.1 s {direction} push survived standing without stepping under each strategy (ankle: "
                f"flat feet only; hip: the hip strategy; tilt: active foot tilting; auto: both armed), one search "
                f"each with sensor-noise seed 1 (near the boundary the seed alone moves it by several N·s: "
                f"`--seeds` gives the spread). LIPM ankle-only bound m·ω·d_edge: "
                f"{_f(r['ankle_only_bound_Ns'], 2)} N·s. A verdict is the indicator's prediction from the push's "
                f"start to {_f(r['strategies']['ankle']['predictor']['prediction_delay_s'], 1)} s after its end, "
                f"over the search's trials (which cluster at the boundary)." + note, "", *rows, ""]
    return out


def fall_prediction_section(seeds: str, jobs: int) -> list:
    """The fall indicators as predictors over a grid of standing pushes (poise bench fall-prediction)."""
    r, wall, shown = _poise(["bench", "fall-prediction", "--seeds", seeds, "--jobs", str(jobs)])
    ratios = r["ratios"]
    rows = ["| direction | strategy | energy: fell & predicted / survived & predicted / false alarms / missed falls | "
            "accuracy | capture point: false alarms / missed falls | accuracy |", "|---|---|---|---|---|---|"]
    for direction, per in r["per_direction"].items():
        for name, rep in per["strategies"].items():
            e, c = rep["energy"], rep["capture_point"]
            rows.append(f"| {direction} | {name} | {e['predicted_fell']} / {e['predicted_survived']} / "
                        f"{e['false_alarm']} / {e['missed_fall']} | {e['accuracy']:.1%} | {c['false_alarm']} / "
                        f"{c['missed_fall']} | {c['accuracy']:.1%} |")
    return ["### The fall indicators as predictors", "", *_command(shown, wall),
            f"Every impulse from {_f(ratios[0])} to {_f(ratios[-1])} × each direction's ankle-only bound in steps of "
            f"{_f(ratios[1] - ratios[0]) if len(ratios) > 1 else '-'}, once per sensor-noise seed ({len(r['seeds'])} "
            f"seeds) and strategy; a verdict is the indicator's prediction from the push's start to "
            f"{_f(r['prediction_delay_s'])} s after its end, against the outcome 3 s after the push.", "", *rows, ""]


def walk_section(tmp: pathlib.Path, duration: float) -> list:
    args = ["sim", "walk", "--speed", "0.48", "--duration", _f(duration, 0), "--out", "OUT/walk"]
    s, wall, shown = _poise([a.replace("OUT", str(tmp)) for a in args])
    shown = shown.replace(str(tmp), "out")
    exc = s.get("angular_excursion_per_cycle_deg", {})
    rows = [
        ("fell", _f(s["fell"]) + (f" ({s['fall_reason']})" if s["fell"] else "")),
        ("speed (true CoM, steady part)", f"{_f(s['speed_mps'], 3)} m/s"),
        ("ZMP error max x / y (single support)", f"{_f(s['zmp_err_max_mm'])} mm"),
        ("ZMP error RMS x / y", f"{_f(s['zmp_err_rms_mm'])} mm"),
        ("CoM − reference std x / y", f"{_f(s['com_std_mm'])} mm"),
        ("spin per component: max |L_CM,i| / (m·H·V), x / y / z (V the body's speed)",
         _f(s["spin_dimensionless_components_max"], 3)),
        ("spin, the norm: max |L_CM| / (m·H·V)", _f(s["spin_dimensionless_max"], 3)),
        ("whole-body angular excursion per cycle: sagittal / coronal / transverse", f"{_f(exc, 2)}°"),
        ("gait period", f"{_f(s['gait_period_s'], 3)} s"),
        ("WBC fallback ticks / relaxed solves", f"{s['qp_failures']} / {s['qp_relaxed_solves']}"),
        ("controller tick: median / p99", f"{_f(s['tick_us']['median'])} / {_f(s['tick_us']['p99'])} µs"),
        ("real-time factor of the closed loop", _f(s["realtime_factor"])),
    ]
    return ["## Walking", "", *_command(shown, wall),
            f"pa45 walking at 0.48 m/s commanded for {_f(duration, 0)} s (the walk starts at 0.5 s), sensor noise on; "
            "figures over the steady part ([what they mean](concepts/walking.md#what-a-walk-reports)).", "",
            *_table(rows)]


def walk_push_section(seeds: str) -> list:
    """The largest push survived while walking, with support-base planning and without (poise.sim.walk_push)."""
    rows = ["| push | phase | without: median [lowest, highest] | with support-base planning | ratio |",
            "|---|---|---|---|---|"]
    commands, wall_total = [], 0.0
    for direction in ("forward", "backward", "left", "right"):
        for phase in ("liftoff", "midswing"):
            r, wall, shown = _poise(["bench", "walk-push", "--direction", direction, "--phase", phase,
                                     "--seeds", seeds, "--jobs", "2"])
            commands.append(shown)
            wall_total += wall
            a, b = r["without"], r["with_support_base"]
            rows.append(f"| {direction} | {phase} | {_f(a['max_impulse_Ns'], 2)} [{_f(a['max_impulse_min_Ns'], 2)}, "
                        f"{_f(a['max_impulse_max_Ns'], 2)}] N·s | {_f(b['max_impulse_Ns'], 2)} "
                        f"[{_f(b['max_impulse_min_Ns'], 2)}, {_f(b['max_impulse_max_Ns'], 2)}] N·s | "
                        f"{_f(r['ratio'], 2)} |")
    return ["## Pushes while walking", "", "```bash", *commands, "```", "", f"Wall time: {wall_total:.0f} s.", "",
            "pa45 walking at 0.48 m/s, sensor noise on, pushed on the pelvis for 0.1 s at the left foot's lift-off "
            "or half its swing (a push to the left is toward the swinging foot); the largest impulse survived 3 s "
            f"after the push, per noise seed ({seeds}), without and with [support-base planning]"
            "(concepts/gmc.md#support-base-planning-while-walking).", "", *rows, ""]


#: vendor humanoids from the example-robot-data package (PyPI, with meshes), as published
VENDOR_URDFS = {"g1": "g1_description/urdf/g1_29dof_rev_1_0.urdf", "talos": "talos_data/robots/talos_reduced.urdf"}


def _vendor_robots(tmp: pathlib.Path) -> list:
    """(name, robot.yaml path, `poise robot init` command) of each vendor robot, its file written by init."""
    from importlib import metadata

    try:
        root = metadata.distribution("example-robot-data").locate_file("cmeel.prefix/share/example-robot-data/robots")
    except metadata.PackageNotFoundError:
        return []
    out = []
    for name, rel in VENDOR_URDFS.items():
        args = ["robot", "init", "--urdf", str(pathlib.Path(root) / rel), "--name", name, "--out", str(tmp / name)]
        _run([sys.executable, "-m", "poise.cli", *args], "poise " + " ".join(args))
        out.append((name, str(tmp / name / "robot.yaml"),
                    f"poise robot init --urdf <example-robot-data>/robots/{rel} --name {name} --out {name}"))
    return out


def robots_section(tmp: pathlib.Path, duration: float) -> list:
    """Every other robot walking 0.3 m/s on its derived defaults, and its pushed stand."""
    robots = [(n, n, None) for n in ("pa45-serial", "pa45-small", "pa45-position", "pa45-flexible")] + _vendor_robots(tmp)
    rows = ["| robot | mass | walk 0.3 m/s: fell | speed | ZMP error max x / y | ZMP error RMS x / y | "
            "pushed stand (0.5 × ankle bound): fell |", "|---|---|---|---|---|---|---|"]
    commands = []
    for name, robot, init in robots:
        show, _, _ = _poise(["robot", "show", robot, "--out", str(tmp / f"show-{name}")])
        bound = show["ankle_only_bound_Ns"]["forward"]
        force = 0.5 * bound / 0.1
        w, _, _ = _poise(["sim", "walk", "--robot", robot, "--speed", "0.3", "--duration", _f(duration, 0),
                          "--out", str(tmp / f"walk-{name}")])
        st, _, _ = _poise(["sim", "stand", "--robot", robot, "--duration", "10", "--push", f"{force:.2f},0,2.0,0.1",
                           "--out", str(tmp / f"stand-{name}")])
        shown_robot = name if init is None else f"{name}/robot.yaml"
        if init:
            commands.append(init)
        commands += [f"poise sim walk --robot {shown_robot} --speed 0.3 --duration {_f(duration, 0)} --out out",
                     f"poise sim stand --robot {shown_robot} --duration 10 --push {force:.2f},0,2.0,0.1 --out out"]
        rows.append(f"| {name} | {_f(show['mass_kg'])} kg | {_f(w['fell'])} | {_f(w['speed_mps'], 3)} m/s | "
                    f"{_f(w['zmp_err_max_mm'])} mm | {_f(w['zmp_err_rms_mm'])} mm | {_f(st['fell'])} |")
    return ["## Other robots", "", "```bash", *commands, "```", "",
            "Each robot on the defaults poise derives from it (no tuning), sensor noise on (seed 1); the vendor "
            "robots' files are what `poise robot init` writes, unedited. The push is 0.1 s forward on the pelvis "
            "at half the robot's ankle-only bound (`poise robot show`).", "", *rows, ""]


def drives_section(tmp: pathlib.Path) -> list:
    """Position drives: the seed's torque-tracking experiment; the average ZMP model of rigid, position-driven and
    flexible pa45."""
    eq9 = tmp / "eq9.yaml"
    eq9.write_text("admittance: {feedforward: false}\n")
    rows = ["| admittance | frequency | amplitude ratio | phase lag |", "|---|---|---|---|"]
    commands = []
    for name, extra in (("feed-forward + eq. 9 (default)", []), ("eq. 9 alone", ["--config", str(eq9)])):
        args = ["sim", "torque-tracking", "--robot", "pa45-position", *extra, "--out", str(tmp / "trk")]
        _run([sys.executable, "-m", "poise.cli", *args], "poise " + " ".join(args))
        data = json.loads((tmp / "trk" / "tracking.json").read_text())
        commands.append("poise sim torque-tracking --robot pa45-position" + (" --config eq9.yaml" if extra else "")
                        + " --out out")
        for r in data["rows"]:
            rows.append(f"| {name} | {_f(r['frequency_hz'])} Hz | "
                        + ("fell |  |" if r["fell"] else f"{_f(r['amplitude_ratio'], 3)} | {_f(r['phase_lag_deg'])}° |"))
    zrows = ["| robot | a | b | LIPM's b = z_c/g |", "|---|---|---|---|"]
    for robot in ("pa45", "pa45-position", "pa45-flexible"):
        args = ["sim", "zmp-model", "--robot", robot, "--out", str(tmp / f"zm-{robot}")]
        _run([sys.executable, "-m", "poise.cli", *args], "poise " + " ".join(args))
        z = json.loads((tmp / f"zm-{robot}" / "zmp_model.json").read_text())
        commands.append(f"poise sim zmp-model --robot {robot} --out out")
        zrows.append(f"| {robot} | {_f(z.get('a'), 3)} | {_f(z.get('b_s2'), 4)} s² | {_f(z['lipm']['b_s2'], 4)} s² |")
    greeting = ["--wave", "left_shoulder_roll=1.2,0.3", "--wave", "left_elbow=-1.0,0.4"]
    wrows = ["| robot | controller | arms | fell | speed | ZMP error max x / y | RMS x / y | tick median |",
             "|---|---|---|---|---|---|---|---|"]
    walks = [("pa45-position", "0.3", "WBC + admittance", [], "still"),
             ("pa45-position", "0.3", "WBC + admittance", greeting, "greeting wave"),
             ("pa45-position", "0.3", "embedded motion", ["--embedded-motion"], "still"),
             ("pa45-position", "0.3", "embedded motion", ["--embedded-motion", *greeting], "greeting wave"),
             ("pa45", "0.48", "WBC", [], "swing"),
             ("pa45-flexible", "0.48", "WBC", [], "swing"),
             ("pa45-flexible", "0.48", "WBC + ZMP feed-forward", ["--zmp-model", "1.037,0.0859,1.039,0.0853"], "swing")]
    for k, (robot, speed, name, extra, arms) in enumerate(walks):
        args = ["sim", "walk", "--robot", robot, "--speed", speed, "--duration", "30", *extra, "--out", str(tmp / f"dw{k}")]
        _run([sys.executable, "-m", "poise.cli", *args], "poise " + " ".join(args))
        w = json.loads((tmp / f"dw{k}" / "summary.json").read_text())
        commands.append("poise " + " ".join(args[:-1]) + " out")
        wrows.append(f"| {robot} | {name} | {arms} | {_f(w['fell'])} | {_f(w['speed_mps'], 3)} m/s | "
                     f"{_f(w['zmp_err_max_mm'])} mm | {_f(w['zmp_err_rms_mm'])} mm | {_f(w['tick_us']['median'])} µs |")
    return ["## Torque and position drives", "", "```bash", *commands, "```", "",
            "pa45-position standing, ±15 N·m added to both ankle pitches; the measured torque is the sole F/T's "
            "(Foot Tilting §IV, Fig. 6). eq9.yaml is `admittance: {feedforward: false}`. Sensor noise on (seed 1).",
            "", *rows, "",
            "The average ZMP model ZMP = a x_cr − b ẍ_cr (MAHRU-R §IV-B), identified standing from 1 cm sinusoidal "
            "CoM excitation at 0.2–1.2 Hz, axis x.", "", *zrows, "",
            "Walking 30 s on each robot's defaults (the ZMP error over single support, F/T against the plan): "
            "pa45-position with the torque WBC through the admittance and with the kinematic controller "
            "(`--embedded-motion`, the CoM Jacobian with embedded motion), the left arm still or waving (pa45's "
            "greeting); pa45-flexible with and without the feedforward ZMP compensator (its model from "
            "`poise sim zmp-model`, axes x and y, seeds 1–2), beside the rigid pa45.", "", *wrows, ""]


#: the momentum-coordination study (issue 26): its sweep specs in the page's order, each with the parameters its
#: tables are split by (the others are pooled, each run paired on them)
MC_STUDY = ROOT / "bench" / "studies" / "momentum_coordination"
MC_SPECS = (("walk_048", ()), ("walk_push_forward", ("push_impulse",)), ("walk_push_left", ("push_impulse",)),
            ("narrow_sole", ()), ("walk_fast", ()), ("stand_push_limit", ("push_direction",)))
#: the arms (momentum_coordination, angular_momentum_weight_scale) and their names; the baseline is today's off
MC_ARMS = {("true", "1"): "on", ("false", "1"): "off (damping only)", ("false", "0"): "angular-momentum task off",
           ("true", "0"): "on, angular-momentum task off"}
MC_BASELINE = ("false", "1")
#: figures where a larger value is better (the rest: smaller is better)
LARGER_IS_BETTER = ("max_impulse_Ns", "min_capture_point_margin_m")


def _spec_comment(path: pathlib.Path) -> str:
    """The spec file's leading comment, as one paragraph."""
    lines = []
    for line in path.read_text().splitlines():
        if not line.startswith("#"):
            break
        lines.append(line.lstrip("#").strip())
    return " ".join(lines)


def _arm_options() -> list:
    out = ["--by", "momentum_coordination", "--by", "angular_momentum_weight_scale",
           "--baseline", f"momentum_coordination={MC_BASELINE[0]}",
           "--baseline", f"angular_momentum_weight_scale={MC_BASELINE[1]}"]
    for values, name in MC_ARMS.items():
        out += ["--label", f"{','.join(values)}={name}"]
    return out


def _verdict(table: dict) -> str:
    """Which arms differ from the baseline where a paired 95 % interval excludes 0, and in which direction."""
    parts = []
    for arm in table["arms"]:
        if "differences" not in arm:
            continue
        key = ("true" if arm["arm"]["momentum_coordination"] else "false",
               f"{arm['arm']['angular_momentum_weight_scale']:g}")
        better, worse = [], []
        for m, d in arm["differences"].items():
            if d["low"] is None or d["high"] is None or d["low"] <= 0.0 <= d["high"]:
                continue
            larger = d["low"] > 0.0
            (better if larger == (m in LARGER_IS_BETTER) else worse).append(m)
        falls = ""
        if arm.get("fell_only_here") is not None and (arm["fell_only_here"] or arm["fell_only_in_baseline"]):
            falls = f"; fell in {arm['fell_only_here']} pairs where the baseline stood, stood in " \
                    f"{arm['fell_only_in_baseline']} where it fell"
        what = (("better in " + ", ".join(better)) if better else "") + \
            ("; " if better and worse else "") + (("worse in " + ", ".join(worse)) if worse else "")
        if not any(d["n"] for d in arm["differences"].values()):
            what = "no pair where both stood"
        parts.append(f"{MC_ARMS[key]}: {what or 'no paired difference excludes 0'}{falls}")
    return "Against " + MC_ARMS[MC_BASELINE] + " — " + "; ".join(parts) + "."


def _run_text(argv: list, shown: str) -> str:
    p = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"`{shown}` exited with {p.returncode}:\n{p.stderr[-3000:]}")
    return p.stdout


def momentum_study_section(studies: pathlib.Path, workers: int) -> list:
    """The momentum-coordination study: each spec swept into studies/<name> (resumed if there), then compared."""
    import pyarrow.parquet as pq

    out = ["## Momentum coordination, measured", "",
           "Protocol (issue 26; the study is data: `bench/studies/momentum_coordination/*.yaml`): each scenario "
           "runs every sensor-noise seed (and push) in four arms — momentum coordination on; off, the damping "
           "only (l̇_ref = −K_l·l, today's comparison baseline); the WBC's angular-momentum task off "
           "(`angular_momentum_weight_scale: 0`, momentum coordination off); and on with the task off (stage 3's "
           "joint-velocity references alone). `poise compare` gives each arm's mean with a 95 % percentile-"
           "bootstrap interval (10 000 resamples, fixed seed) over the runs that did not fall, the fall rate with "
           "a Wilson interval, and the **paired** difference against the off arm: runs with the same seed, push "
           "and phase, so the difference is the arm's and not the seed's. CoM std is the CoM's deviation from its "
           "reference, the ZMP maximum the largest ZMP tracking error in single support, both over the steady "
           "part of the walk including any push ([what they mean](concepts/walking.md#what-a-walk-reports)). "
           "A fallen run's figures are left out; a pair where only one run fell is counted as discordant.", ""]
    for name, split in MC_SPECS:
        spec = MC_STUDY / f"{name}.yaml"
        folder = studies / name
        shown_spec = spec.relative_to(ROOT)
        sweep_args = ["sweep", str(spec), "--out", str(folder), "--workers", str(workers), "--no-progress"]
        result, _, _ = _poise(sweep_args)
        compare_args = ["compare", str(folder), *_arm_options()] + [a for s in split for a in ("--split", s)]
        shown = f"poise sweep {shown_spec} --out out/{name} --workers {workers}"
        shown_compare = "poise compare out/" + name + " " + " ".join(shlex.quote(a) for a in compare_args[2:])
        text = _run_text([sys.executable, "-m", "poise.cli", *compare_args], shown_compare)
        tables = json.loads(_run_text([sys.executable, "-m", "poise.cli", *compare_args, "--json"],
                                      shown_compare + " --json"))
        runs = pq.read_table(folder / "runs.parquet", columns=["wall_s"]).column("wall_s").to_pylist()
        out += [f"### {name}", "", "```bash", shown, shown_compare, "```", "",
                f"{result['ok']} runs ok, {result['errors']} errors; {sum(runs) / 60:.0f} min of run time summed "
                f"over the runs ({workers} workers). {_spec_comment(spec)}", "",
                text.replace("### ", "#### ").strip(), ""]
        for t in tables:
            where = ", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}" for k, v in t["split"].items())
            out += [f"- {where + ': ' if where else ''}{_verdict(t)}"]
        out.append("")
    return out


ROBUSTNESS = ROOT / "bench" / "studies" / "robustness"
ROBUSTNESS_SPECS = ("stand_push_pa45", "walk_pa45", "stand_push_pa45-small", "walk_pa45-small")


def robustness_section(studies: pathlib.Path, workers: int) -> list:
    """Fall rates of robots that differ from their model: each spec swept into studies/<name> (resumed if
    there); the fall rate overall and in the lower and upper half of each varied parameter's samples."""
    from poise.sweep.comparison import read_sweep
    from poise.sweep.report import wilson_interval

    def rate(rows):
        k, n = sum(1 for r in rows if r["fell"]), len(rows)
        lo, hi = wilson_interval(k, n)
        return f"{k}/{n} ({lo:.0%}–{hi:.0%})"

    out = ["## Robustness", "",
           "The simulated robot differs from the model its controller runs on: every link's mass (±15 %, its "
           "inertia with it), CoM (±2 cm in x and y) and inertia (±15 %), the soles' friction (0.5–1.2), the "
           "sensors' noise (0–2 ×) and latency (0–3 ms), the actuators' torque limits (±20 %), drawn at random "
           "(the spec's seed). Fall rates with a 95 % Wilson interval, overall and in the lower / upper half of "
           "each parameter's samples.", ""]
    for name in ROBUSTNESS_SPECS:
        spec = ROBUSTNESS / f"{name}.yaml"
        folder = studies / name
        result, _, _ = _poise(["sweep", str(spec), "--out", str(folder), "--workers", str(workers), "--no-progress"])
        rows, _ = read_sweep(folder)
        ok = [r for r in rows if r["status"] == "ok"]
        varied = [k for k in ("mass_scale", "com_offset_x", "com_offset_y", "inertia_scale", "friction",
                              "noise_scale", "latency_ms", "torque_limit_scale") if k in ok[0]]
        table = ["| parameter | range sampled | falls, lower half | falls, upper half |", "|---|---|---|---|"]
        for k in varied:
            values = sorted(r[k] for r in ok)
            median = values[len(values) // 2]
            table.append(f"| `{k}` | {values[0]:.3g} … {values[-1]:.3g} | "
                         f"{rate([r for r in ok if r[k] < median])} | {rate([r for r in ok if r[k] >= median])} |")
        out += [f"### {name}", "", "```bash", f"poise sweep {spec.relative_to(ROOT)} --out out/{name} --workers {workers}",
                "```", "", f"{_spec_comment(spec)} {result['ok']} runs ok, {result['errors']} errors; falls "
                f"{rate(ok)}.", "", *table, ""]
    return out


def timing_section() -> list:
    shown = "python bench/run.py wbc controller --json"
    lines, wall = _run([sys.executable, str(ROOT / "bench" / "run.py"), "wbc", "controller", "--json"], shown)
    out = ["## Timing", "", *_command(shown, wall), "| figure | median | p99 | n | notes |", "|---|---|---|---|---|"]
    for r in lines:
        if "poise_with_dynamics" in r and "tsid" in r:  # the peer figure: poise's rows against TSID's, same run
            t = r["tsid"]
            for label, p in (("poise, QP alone", r["poise"]), ("poise, dynamics + QP", r["poise_with_dynamics"])):
                out.append(f"| `{r['name']}`: {label} | {_f(p['median_us'], 2)} µs | {_f(p['p99_us'], 2)} µs | "
                           f"{p['n']} | {p['timed']} |")
            out.append(f"| `{r['name']}`: TSID {t['version']} | {_f(t['median_us'], 2)} µs | {_f(t['p99_us'], 2)} µs | "
                       f"{t['n']} | computeProblemData + solve ({t['solver']}); poise / TSID "
                       f"{r['ratio_poise_over_tsid']} (QP alone), {r['ratio_poise_with_dynamics_over_tsid']} "
                       f"(the same work); τ agrees within "
                       f"{r['solution_diff']['a_com_0.3_0.2']['max_abs_tau_diff_Nm']} N·m at a pushed demand |")
            continue
        if "median_us" not in r:
            out.append(f"| `{r['name']}` | — | — | — | {r.get('skipped', r.get('note', 'skipped'))} |")
            continue
        notes = []
        for k in ("assemble_median_us", "qp_update_median_us", "qp_solve_median_us"):
            if k in r:
                notes.append(f"{k.replace('_median_us', '')} {_f(r[k], 2)} µs")
        for k in ("qp_variables", "qp_inequalities", "closed_loop_realtime_factor"):
            if k in r:
                notes.append(f"{k.replace('_', ' ')} {r[k]}")
        out.append(f"| `{r['name']}` | {_f(r['median_us'], 2)} µs | {_f(r['p99_us'], 2)} µs | {r['n']} | "
                   f"{', '.join(notes)} |")
    out.append("")
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default=str(ROOT / "docs" / "results.md"))
    p.add_argument("--push-step", type=float, default=1.0, help="scan step of the push search [N·s] (default 1)")
    p.add_argument("--walk-duration", type=float, default=20.0, help="simulated seconds of the walk (default 20)")
    p.add_argument("--studies", default=str(ROOT / "build" / "studies" / "momentum_coordination"),
                   help="the momentum-coordination study's sweep folders: a sweep there resumes, so a second run "
                        "of this script reuses it (delete it after a controller change; default "
                        "build/studies/momentum_coordination)")
    p.add_argument("--robustness", default=str(ROOT / "build" / "studies" / "robustness"),
                   help="the robustness sweeps' folders (resumed like --studies; default build/studies/robustness)")
    p.add_argument("--workers", type=int, default=2, help="the study's sweep workers (default 2)")
    p.add_argument("--fall-prediction-seeds", default="1,2,3,4,5,6,7,8",
                   help="noise seeds of the fall indicators' grid of standing pushes (default 1–8)")
    p.add_argument("--walk-push-seeds", default="1,2,3,4,5,6,7,8",
                   help="noise seeds of the walking push searches (default 1–8)")
    a = p.parse_args(argv)
    commit = _git("rev-parse", "--short=12", "HEAD") or "unknown"
    dirty = bool(_git("status", "--porcelain", "--untracked-files=no"))
    date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        body = [*stand_section(pathlib.Path(tmp)), *push_section(a.push_step),
                *fall_prediction_section(a.fall_prediction_seeds, a.workers),
                *walk_section(pathlib.Path(tmp), a.walk_duration), *walk_push_section(a.walk_push_seeds),
                *robots_section(pathlib.Path(tmp), a.walk_duration), *drives_section(pathlib.Path(tmp)),
                *momentum_study_section(pathlib.Path(a.studies), a.workers),
                *robustness_section(pathlib.Path(a.robustness), a.workers), *timing_section()]
    total = time.perf_counter() - t0
    cpu = platform.processor() or platform.machine()
    head = ["# Results", "",
            "<!-- Generated by docs/results.py; do not edit: run `python docs/results.py --out docs/results.md`. -->",
            "",
            "!!! note \"Generated page\"",
            f"    Written by `python docs/results.py` on {date} at commit `{commit}`"
            + (" (with uncommitted changes)" if dirty else "") + f", in {total / 60:.1f} min on "
            f"{os.cpu_count()} cores ({cpu}, Python {platform.python_version()}). Every figure comes from the "
            "command shown above it; rerun the script to refresh the page.", "",
            "The robot is pa45 with its robot file's tuning, but under Other robots. Times are wall-clock on the "
            "machine named above.", ""]
    pathlib.Path(a.out).write_text("\n".join(head + body))
    print(f"results: wrote {a.out} ({total:.0f} s)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
