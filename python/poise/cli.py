"""The `poise` command line.

`build_parser()` builds the whole argparse tree (commands, sub-commands and
flags); `main()` parses and dispatches. Every command and flag is listed by
`poise --help` / `poise COMMAND --help`, and in the documentation's CLI
reference, which docs/gen_reference.py generates from `build_parser()`.
"""
from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys
import time

import numpy as np


def _demo(args) -> int:
    import mujoco

    from . import robots
    from .analysis import ankle_workspace as aw
    from .robots.ankle_rig import ClosedAnkleRig

    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    desc = robots.pa45_model.generate()
    model = desc.control_model()
    m = mujoco.MjModel.from_xml_string(desc.mjcf("closed"))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    robot = {
        "mass_kg": desc.mass,
        "standing_height_m": desc.standing_height,
        "com_nominal_m": [float(x) for x in d.subtree_com[0]],
        "control_model": {"nq": model.nq, "nv": model.nv, "joints": model.num_joints},
        "closed_mjcf": {"nq": int(m.nq), "nv": int(m.nv), "actuators": int(m.nu), "loop_closures": int(m.neq)},
        "sole_m": {"toe": desc.params.toe_length, "heel": desc.params.heel_length,
                   "width": 2 * desc.params.sole_half_width, "ankle_height": desc.params.ankle_height},
    }
    print(f"pa45: {robot['mass_kg']:.2f} kg, {robot['standing_height_m']:.3f} m tall, "
          f"CoM {np.round(robot['com_nominal_m'], 3).tolist()} m; control model nq={model.nq} nv={model.nv}; "
          f"closed-chain MJCF nv={m.nv} with {m.neq} loop closures and {m.nu} motors")

    summary = {"robot": robot, "ankles": {}}
    for side in ("left", "right"):
        t0 = time.perf_counter()
        s = aw.sweep(desc, side, *args.grid)
        sweep_s = time.perf_counter() - t0
        aw.plot(s, desc, side, out / f"ankle_workspace_{side}.png")
        info = s.summary()
        # physics cross-check: cranks held at θ, linkage settled by MuJoCo
        rig = ClosedAnkleRig(desc, side)
        ankle = __import__("poise")._core.ParallelAnkle(desc.ankle_geometry(side))
        worst = 0.0
        for r in np.linspace(s.roll[0], s.roll[-1], 5):
            for p in np.linspace(s.pitch[0], s.pitch[-1], 4):
                th = ankle.inverse(np.array([r, p]))
                worst = max(worst, float(np.abs(rig.settle(th) - ankle.forward(th)).max()))
        info["mujoco_linkage_vs_forward_max_err_rad"] = worst
        off = aw.actuator_offset_along_pitch(desc, side)
        info["crank_offset_at_roll0_deg"] = {
            "geometric": [float(np.degrees(off["geometric"].min())), float(np.degrees(off["geometric"].max()))],
            "calibrated": [float(np.degrees(off["calibrated"].min())), float(np.degrees(off["calibrated"].max()))]}
        info["sweep_seconds"] = sweep_s
        summary["ankles"][side] = info
        print(f"{side} ankle: IK solved on {100 * info['ik_solved_fraction']:.0f}% of the "
              f"{info['grid'][0]}×{info['grid'][1]} grid, in actuator range on {100 * info['in_actuator_range_fraction']:.0f}%; "
              f"cranks a {np.round(info['crank_a_range_deg'], 1).tolist()}° b {np.round(info['crank_b_range_deg'], 1).tolist()}°; "
              f"FK round trip ≤ {info['fk_roundtrip_err_max_rad']:.1e} rad; MuJoCo linkage vs FK ≤ {worst:.1e} rad; "
              f"cond(J_a) ≤ {info['jacobian_cond_max']:.2f}; pitch torque {info['max_pitch_torque_Nm']['nominal']:.0f} N·m "
              f"(worst {info['max_pitch_torque_Nm']['worst']:.0f}), roll {info['max_roll_torque_Nm']['nominal']:.0f} N·m "
              f"(worst {info['max_roll_torque_Nm']['worst']:.0f}); θa−θb over the pitch range at roll 0: "
              f"{'…'.join(f'{v:.2f}' for v in info['crank_offset_at_roll0_deg']['geometric'])}° (zeroed at nominal), "
              f"{'…'.join(f'{v:.2f}' for v in info['crank_offset_at_roll0_deg']['calibrated'])}° (zeroed on the axis→ankle lines)")
    summary["renders"] = _render_snapshots(m, out)
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    print(f"wrote {out / 'summary.json'}, {out / 'ankle_workspace_left.png'}, {out / 'ankle_workspace_right.png'}")
    return 0


def _render_snapshots(m, out: pathlib.Path) -> list:
    """Headless PNGs of the closed-chain robot in its nominal stance (skipped without GL)."""
    import mujoco

    try:
        renderer = mujoco.Renderer(m, 720, 960)
    except Exception as exc:  # no EGL/OSMesa on this machine: the demo still runs
        print(f"rendering skipped ({exc.__class__.__name__}: {exc}); set MUJOCO_GL=egl or osmesa")
        return []
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    written = []
    for name, lookat, distance, azimuth, elevation in (("pa45_stance.png", (0, 0, 0.8), 2.8, 140, -10),
                                                       ("pa45_ankle.png", (0, 0.09, 0.2), 0.75, 120, -5)):
        cam = mujoco.MjvCamera()
        cam.lookat[:] = lookat
        cam.distance, cam.azimuth, cam.elevation = distance, azimuth, elevation
        renderer.update_scene(d, cam)
        plt.imsave(out / name, renderer.render())
        written.append(name)
    renderer.close()
    print(f"rendered {', '.join(str(out / n) for n in written)}")
    return written


def _ankle_geometry_text(desc) -> str:
    """Both ankles' geometry as plain numbers (for C++ tests and tools), one line per chain:
    side chain  A(3) u(3) e1(3) r l c(3); then per side: roll_min roll_max pitch_min pitch_max crank_min crank_max."""
    lines = ["# poise ankle geometry: side chain Ax Ay Az ux uy uz e1x e1y e1z r l cx cy cz | side limits rmin rmax pmin pmax cmin cmax"]
    for side in ("left", "right"):
        g = desc.ankle_geometry(side)
        for name in ("a", "b"):
            ch = getattr(g, f"chain_{name}")
            nums = [*ch.axis_point_shank, *ch.axis_dir_shank, *ch.crank_zero_dir_shank, ch.crank_radius, ch.rod_length,
                    *ch.ball_point_foot]
            lines.append(f"{side} {name} " + " ".join(repr(float(x)) for x in nums))
        lines.append(f"{side} limits " + " ".join(repr(float(x)) for x in (g.roll_min, g.roll_max, g.pitch_min, g.pitch_max,
                                                                           g.crank_min, g.crank_max)))
    return "\n".join(lines) + "\n"


def _export_robot(args) -> int:
    from .robots import RobotFileError, load_robot

    name = args.robot
    if args.ankle == "serial":  # pa45's serial-ankle MJCF is the pa45-serial robot's
        if name != "pa45":
            print("poise export-robot: --ankle serial is pa45's variant (pa45-serial); give --robot alone",
                  file=sys.stderr)
            return 2
        name = "pa45-serial"
    try:
        desc = load_robot(name)
        if args.urdf:
            pathlib.Path(args.urdf).write_text(desc.urdf())
        if args.mjcf:
            pathlib.Path(args.mjcf).write_text(desc.mjcf())
        if args.ankle_geometry:
            pathlib.Path(args.ankle_geometry).write_text(_ankle_geometry_text(desc))
    except RobotFileError as exc:
        print(f"poise export-robot: {exc}", file=sys.stderr)
        return 2
    if not (args.urdf or args.mjcf or args.ankle_geometry):
        print("poise export-robot: nothing to do; give --urdf, --mjcf and/or --ankle-geometry PATH", file=sys.stderr)
        return 2
    return 0


def _check_config(args, command: str) -> bool:
    """Validates --config FILE before a run (the run loads it again with the simulator's actuator order);
    prints the error (file, dotted field, value, valid range) and returns False if invalid."""
    if not getattr(args, "config", None):
        return True
    from . import config

    try:
        config.load_config(args.config, robot=args.robot)
    except config.ConfigError as exc:
        print(f"poise {command}: {exc}", file=sys.stderr)
        return False
    return True


def _closed_loop_inputs(args, command: str):
    """The pushes of --push, after the --config check; None (error printed) if either is invalid."""
    from .sim import stand

    try:
        pushes = [stand.parse_push(p) for p in args.push]
    except ValueError as exc:
        print(f"poise {command}: {exc}", file=sys.stderr)
        return None
    return pushes if _check_config(args, command) else None


def _write_closed_loop_outputs(write_outputs, result, args, command: str) -> int:
    """Writes a run's outputs to --out, prints its summary as JSON; 3 if --video has no headless GL backend."""
    try:
        written = write_outputs(result, pathlib.Path(args.out), video=args.video)
    except RuntimeError as exc:  # no headless GL backend for --video
        print(f"poise {command}: {exc}", file=sys.stderr)
        return 3
    print(json.dumps(result.summary))
    print(f"wrote {', '.join(str(pathlib.Path(args.out) / w) for w in written)}", file=sys.stderr)
    return 0


def _sim_stand(args) -> int:
    from .sim import stand

    pushes = _closed_loop_inputs(args, "sim stand")
    if pushes is None:
        return 2
    from .sim.strategy import STRATEGIES

    if args.strategy is not None and args.strategy not in STRATEGIES:
        print(f"poise sim stand: --strategy {args.strategy!r}: expected one of {', '.join(STRATEGIES)}",
              file=sys.stderr)
        return 2
    try:
        result = stand.run_stand(args.duration, pushes, robot=args.robot, sensor_noise=not args.no_noise,
                                 latency_ticks=args.latency_ticks,
                                 seed=args.seed, config=args.config,
                                 momentum_coordination=not args.no_momentum_coordination, strategy=args.strategy,
                                 embedded_motion=args.embedded_motion, posture_wave=_posture_wave(args),
                                 vibration_damping=_vibration_damping(args), gmc=args.gmc,
                                 allow_step=args.allow_step, wbc_solver=args.wbc_solver)
    except ValueError as exc:
        print(f"poise sim stand: {exc}", file=sys.stderr)
        return 2
    return _write_closed_loop_outputs(stand.write_outputs, result, args, "sim stand")


def _sim_torque_tracking(args) -> int:
    from .config import ConfigError
    from .robots.robot_file import RobotFileError
    from .sim import torque_tracking

    try:
        freqs = [float(f) for f in args.frequency.split(",")]
    except ValueError:
        print(f"poise sim torque-tracking: --frequency {args.frequency!r}: expected comma-separated numbers [Hz]",
              file=sys.stderr)
        return 2
    try:
        result = torque_tracking.run_torque_tracking(args.robot, freqs, args.amplitude, periods=args.periods,
                                                     sensor_noise=not args.no_noise, seed=args.seed,
                                                     config=args.config)
    except (ValueError, RobotFileError, ConfigError) as exc:
        print(f"poise sim torque-tracking: {exc}", file=sys.stderr)
        return 2
    paths = torque_tracking.write_outputs(result, args.out)
    for r in result["rows"]:
        text = "fell" if r["fell"] else (f"amplitude ratio {r['amplitude_ratio']:.3f}, "
                                         f"lag {r['phase_lag_deg']:.1f} deg")
        print(f"{r['frequency_hz']} Hz: {text}")
    print("wrote " + ", ".join(str(p) for p in paths))
    return 0


def _sim_zmp_model(args) -> int:
    from .config import ConfigError
    from .robots.robot_file import RobotFileError
    from .sim import zmp_model

    try:
        freqs = [float(f) for f in args.frequency.split(",")]
        result = zmp_model.identify_zmp_model(args.robot, freqs, args.amplitude, args.axis, periods=args.periods,
                                              sensor_noise=not args.no_noise, seed=args.seed, config=args.config)
    except (ValueError, RobotFileError, ConfigError) as exc:
        print(f"poise sim zmp-model: {exc}", file=sys.stderr)
        return 2
    path = zmp_model.write_outputs(result, args.out)
    if "a" in result:
        print(f"{result['robot']} {result['axis']}: a = {result['a']:.3f}, b = {result['b_s2']:.4f} s² "
              f"(LIPM: 1, {result['lipm']['b_s2']:.4f} s²)")
    else:
        print(f"{result['robot']}: fewer than two frequencies stood: no fit", file=sys.stderr)
    print(f"wrote {path}")
    return 0 if "a" in result else 1


def _gain_pair(flag: str):
    """argparse type for "KP,KD": two finite numbers (the range is checked by WalkingReferenceConfig)."""
    def parse(text: str) -> tuple:
        parts = text.split(",")
        try:
            values = tuple(float(x) for x in parts)
        except ValueError:
            values = ()
        if len(values) != 2 or not all(math.isfinite(v) for v in values):
            raise argparse.ArgumentTypeError(f"{flag} {text!r}: expected two numbers KP,KD (e.g. 0.25,0.3)")
        return values
    return parse


def _sim_walk(args) -> int:
    from .sim import walk

    pushes = _closed_loop_inputs(args, "sim walk")
    if pushes is None:
        return 2
    try:
        result = walk.run_walk(args.speed, args.duration, robot=args.robot, lateral=args.lateral,
                               yaw_rate=args.yaw_rate, pushes=pushes, sensor_noise=not args.no_noise, seed=args.seed,
                               config=args.config, momentum_coordination=not args.no_momentum_coordination,
                               mpc_period=args.mpc_period, stop_at=args.stop_at,
                               state_feedback=args.state_feedback, liftoff_feedback=args.liftoff_feedback,
                               zmp_compensation=args.zmp_compensation, zmp_model=_zmp_model(args.zmp_model),
                               command_acceleration=args.command_acceleration,
                               max_step_length=args.max_step_length, single_support=args.single_support,
                               double_support=args.double_support, arm_swing=args.arm_swing,
                               com_weight_scale=args.com_weight_scale,
                               com_gain_scale_sagittal=args.com_gain_scale_sagittal,
                               com_gain_scale_lateral=args.com_gain_scale_lateral,
                               embedded_motion=args.embedded_motion, posture_wave=_posture_wave(args),
                               vibration_damping=_vibration_damping(args), gmc=args.gmc,
                               support_base=args.support_base, wbc_solver=args.wbc_solver)
    except ValueError as exc:
        print(f"poise sim walk: {exc}", file=sys.stderr)
        return 2
    return _write_closed_loop_outputs(walk.write_outputs, result, args, "sim walk")


def _zmp_model(text: str | None) -> tuple | None:
    """--zmp-model "A_X,B_X,A_Y,B_Y" → WalkingParameters.zmp_model; None without the option."""
    if text is None:
        return None
    try:
        values = tuple(float(x) for x in text.split(","))
    except ValueError:
        values = ()
    if len(values) != 4 or not all(math.isfinite(x) for x in values) or not (
            0.0 < values[0] <= 3.0 and 0.0 < values[2] <= 3.0 and 0.0 <= values[1] <= 1.0 and 0.0 <= values[3] <= 1.0):
        raise ValueError(f"--zmp-model {text!r}: expected A_X,B_X,A_Y,B_Y with each a in (0, 3] and each b in [0, 1] s², "
                         f"e.g. 1.036,0.0857,1.036,0.0853")
    return values


def _parse_seeds(text: str) -> list:
    """--seeds "1,2,3" → [1, 2, 3]; ValueError naming the option otherwise."""
    try:
        seeds = [int(x) for x in text.split(",")]
    except ValueError:
        raise ValueError(f"--seeds {text!r}: expected comma-separated integers, e.g. 1,2,3,4") from None
    if len(set(seeds)) != len(seeds) or any(s < 0 for s in seeds):
        raise ValueError(f"--seeds {text!r}: expected distinct non-negative integers")
    return seeds


def _bench_push(args) -> int:
    from .sim import push
    from .sim.push_outcome import predictor_report
    from .sim.strategy import parse_strategies

    if not _check_config(args, "bench push"):
        return 2
    try:
        seeds = _parse_seeds(args.seeds)
        strategies = [None] if args.strategy is None else parse_strategies(args.strategy)
        search = dict(robot=args.robot, high=args.max_impulse, step=args.step, tolerance=args.tolerance,
                      sensor_noise=not args.no_noise,
                      config=args.config, momentum_coordination=not args.no_momentum_coordination,
                      embedded_motion=args.embedded_motion, gmc=args.gmc, allow_step=args.allow_step,
                      wbc_solver=args.wbc_solver)
        if args.replicas < 1 or args.quorum is not None and not 1 <= args.quorum <= args.replicas:
            raise ValueError(f"--replicas {args.replicas} --quorum {args.quorum}: expected replicas >= 1 and "
                             f"1 <= quorum <= replicas")

        def limit(**rule):
            if len(seeds) == 1:
                return push.max_impulse(args.direction, seed=seeds[0], **search, **rule)
            return push.max_impulse_over_seeds(args.direction, seeds, **search, **rule)

        def strategy_limit(strategy):
            result = limit(strategy=strategy)
            if args.replicas > 1:  # the replica rule's limit beside the single run's
                quorum = args.quorum or push.default_quorum(args.replicas)
                replica = limit(replicas=args.replicas, quorum=quorum, strategy=strategy)
                result["replica_rule"] = {"replicas": args.replicas, "quorum": quorum, **{
                    k: replica[k] for k in ("max_impulse_Ns", "max_impulse_min_Ns", "max_impulse_max_Ns",
                                            "first_fall_Ns", "ratio_to_bound", "trials", "per_seed") if k in replica}}
            result["strategy"] = strategy or "configured"
            result["predictor"] = predictor_report(result)
            return result

        if len(strategies) == 1:
            result = strategy_limit(strategies[0])
        else:  # each strategy's limit, same seeds and search
            per = {s: strategy_limit(s) for s in strategies}
            first = per[strategies[0]]
            result = {"direction": args.direction, "ankle_only_bound_Ns": first["ankle_only_bound_Ns"],
                      "strategies": per,
                      "summary": {s: {**{k: r[k] for k in ("max_impulse_Ns", "ratio_to_bound", "max_impulse_min_Ns")
                                         if k in r}, "energy_accuracy": r["predictor"]["energy"]["accuracy"]}
                                  for s, r in per.items()}}
    except (ValueError, RuntimeError) as exc:
        print(f"poise bench push: {exc}", file=sys.stderr)
        return 2
    result["config"] = args.config or f"{args.robot} defaults"
    result["robot"] = args.robot
    print(json.dumps(result))
    return 0


def _bench_walk_push(args) -> int:
    from .sim import walk_push

    try:
        seeds = _parse_seeds(args.seeds)
        if args.jobs < 1:
            raise ValueError(f"--jobs {args.jobs}: expected >= 1")
        result = walk_push.compare(args.direction, args.phase, seeds, jobs=args.jobs, robot=args.robot,
                                   speed=args.speed, high=args.max_impulse, step=args.step, tolerance=args.tolerance)
    except (ValueError, RuntimeError) as exc:
        print(f"poise bench walk-push: {exc}", file=sys.stderr)
        return 2
    result["robot"] = args.robot
    print(json.dumps(result))
    return 0


def _bench_fall_prediction(args) -> int:
    from .sim import fall_prediction
    from .sim.strategy import parse_strategies

    if not _check_config(args, "bench fall-prediction"):
        return 2
    try:
        seeds = _parse_seeds(args.seeds)
        directions = [d.strip() for d in args.direction.split(",") if d.strip()]
        try:
            low, high, step = (float(x) for x in args.ratios.split(":"))
        except ValueError:
            raise ValueError(f"--ratios {args.ratios!r}: expected LOW:HIGH:STEP, e.g. 0.5:2.0:0.1") from None
        result = fall_prediction.sweep(directions, parse_strategies(args.strategy), seeds,
                                       fall_prediction.ratio_grid(low, high, step), robot=args.robot,
                                       jobs=args.jobs, config=args.config, wbc_solver=args.wbc_solver)
    except (ValueError, RuntimeError) as exc:
        print(f"poise bench fall-prediction: {exc}", file=sys.stderr)
        return 2
    result["config"] = args.config or f"{args.robot} defaults"
    print(json.dumps(result))
    return 0


def _compare(args) -> int:
    from .sweep import comparison

    try:
        rows, meta = comparison.read_sweep(args.dir)
        comparison.check_columns([r for r in rows if r.get("status") == "ok"], args.by, "by")
        baseline = {}
        for item in args.baseline:
            name, sep, text = item.partition("=")
            if not sep:
                raise ValueError(f"--baseline {item}: expected NAME=VALUE")
            baseline[name] = comparison.parse_value(text, name, rows, option="--baseline")
        labels = {}
        for item in args.label:
            values, sep, name = item.partition("=")
            texts = values.split(",")
            if not sep or not name or len(texts) != len(args.by):
                raise ValueError(f"--label {item}: expected VALUE[,VALUE...]=NAME, one value per --by "
                                 f"({', '.join(args.by)})")
            labels[tuple(comparison.parse_value(t, n, rows, option="--label") for t, n in zip(texts, args.by))] = name
        tables = comparison.compare(rows, by=args.by, baseline=baseline, metrics=args.metric or None,
                                    parameters=list(meta.get("units", {})) or None, split=args.split,
                                    scenario=meta.get("scenario"), resamples=args.resamples)
    except ValueError as exc:
        print(f"poise compare: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps([comparison.to_data(t) for t in tables]))
        return 0
    for t in tables:
        if t.split:
            print(f"### {comparison.split_title(t)}\n")
        print(comparison.markdown(t, labels=labels))
    return 0


def _sweep(args) -> int:
    from . import sweep

    try:
        spec = sweep.load_spec(args.spec)
    except sweep.SpecError as exc:
        print(f"poise sweep: {exc}", file=sys.stderr)
        return 2
    if args.ray is not None and args.workers is not None:
        print("poise sweep: --workers is the process pool's; a Ray cluster runs one run per CPU", file=sys.stderr)
        return 2
    try:
        if args.ray is not None:
            backend = sweep.RayCluster(args.ray or None, timeout=spec.timeout)
        else:
            backend = sweep.ProcessPool(args.workers, timeout=spec.timeout)
    except (ValueError, ImportError, ConnectionError) as exc:
        print(f"poise sweep: {exc}", file=sys.stderr)
        return 2
    try:
        result = sweep.run_sweep(spec, args.out, backend, retry_errors=args.retry_errors,
                                 progress=not args.no_progress)
    except sweep.SweepMismatch as exc:
        print(f"poise sweep: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"poise sweep: interrupted; the finished runs are in {pathlib.Path(args.out) / 'runs.parquet'}, "
              f"the same command resumes", file=sys.stderr)
        return 130
    finally:
        backend.close()
    print(json.dumps(result))
    out = pathlib.Path(args.out)
    print(f"wrote {out / 'runs.parquet'}, {out / 'report.html'}, {out / 'sweep.json'}", file=sys.stderr)
    return 0


def _log_export(args) -> int:
    from .rt.mcap_export import export_rt_mcap, is_rt_log
    from .sim.mcap_export import export_mcap

    if not args.mcap:
        print("poise log export: nothing to do; give --mcap", file=sys.stderr)
        return 2
    try:
        if is_rt_log(args.run):
            result = export_rt_mcap(args.run, args.config, args.out, rate=args.rate, progress=not args.no_progress)
        else:
            result = export_mcap(args.run, args.out, rate=args.rate, robot=args.robot, progress=not args.no_progress)
    except (FileNotFoundError, ValueError) as exc:
        print(f"poise log export: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(result))
    return 0


def _view(args) -> int:
    from .view import load_replay
    from .view.mujoco_viewer import has_display

    if not args.speed > 0:
        print(f"poise view: --speed {args.speed}: expected > 0 (1 = real time)", file=sys.stderr)
        return 2
    if not 0 <= args.port <= 65535:
        print(f"poise view: --port {args.port}: expected 0–65535 (0: any free port)", file=sys.stderr)
        return 2
    try:
        replay = load_replay(args.run, robot=args.robot)
    except (FileNotFoundError, ValueError) as exc:
        print(f"poise view: {exc}", file=sys.stderr)
        return 2
    loop = not args.no_loop
    if not args.web and has_display():
        from .view.mujoco_viewer import replay_in_mujoco, window_problem

        problem = window_problem()
        if problem is None:
            replay_in_mujoco(replay, speed=args.speed, loop=loop)
            return 0
        print(f"poise view: no window on this display ({problem}); serving the web viewer instead", file=sys.stderr)
    from .view.web import WebViewer

    try:
        viewer = WebViewer(replay, host=args.host, port=args.port, speed=args.speed, loop=loop)
    except OSError as exc:
        print(f"poise view: {exc.strerror or exc}", file=sys.stderr)
        return 2
    try:
        print(f"poise view: {replay.name} ({replay.end - replay.start:.2f} s) at {viewer.url} (Ctrl-C stops)",
              flush=True)
        viewer.wait()
    except KeyboardInterrupt:  # Ctrl-C before wait() took it over
        viewer.stop()
    return 0


def _export_config(args) -> int:
    from . import config

    config.export_defaults(args.out, robot=args.robot)
    print(f"wrote {args.out} ({args.robot}'s BalanceControllerConfig defaults; pass an edited copy with --config)",
          file=sys.stderr)
    return 0


def _rt_command(args) -> int:
    from .rt.commander import main_from_args

    return main_from_args(args)


def _rt_config(args) -> int:
    from .rt import write_rt_config

    path = write_rt_config(args.out, robot=args.robot, bus=args.bus, port=args.port, lockstep=args.lockstep,
                           log=args.log, momentum_coordination=not args.no_momentum_coordination,
                           walking=not args.no_walking)
    print(f"wrote {path} (+ the robot's URDF and MJCF): poise virtual-robot --config {path} & "
          f"poise_rt --config {path}", file=sys.stderr)
    return 0


def _robot_init(args) -> int:
    from .robots.init import InitError, init_robot
    from .robots.robot_file import RobotFileError

    try:
        result = init_robot(args.urdf, args.out, mjcf=args.mjcf, name=args.name)
    except (InitError, RobotFileError) as exc:
        print(f"poise robot init: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {result['path']}; inferred: {'; '.join(result['guessed'])}", file=sys.stderr)
    for note in result["notes"]:
        print(f"note: {note}", file=sys.stderr)
    print(f"next: poise robot check {result['path']}", file=sys.stderr)
    return 0


def _robot_check(args) -> int:
    from .robots import RobotFileError, load_robot

    try:
        robot = load_robot(args.robot)
        robot.balance_controller_config()
        robot.walking_parameters()
    except RobotFileError as exc:
        print(f"poise robot check: {exc}", file=sys.stderr)
        return 2
    print(f"{robot.path}: ok ({robot.name}, {robot.mass:.2f} kg, ankles {robot.ankle_kinds['left']}/"
          f"{robot.ankle_kinds['right']}, {len(robot.actuator_order())} actuators)")
    return 0


def _robot_show(args) -> int:
    from .robots import RobotFileError, load_robot

    try:
        robot = load_robot(args.robot)
        summary = robot.summary()
    except RobotFileError as exc:
        print(f"poise robot show: {exc}", file=sys.stderr)
        return 2
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    summary["stance_picture"] = _render_stance(robot, out / "stance.png")
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    print(json.dumps(summary))
    print(f"wrote {out / 'summary.json'}" + (f", {out / 'stance.png'}" if summary["stance_picture"] else ""),
          file=sys.stderr)
    return 0


def _render_stance(robot, path: pathlib.Path):
    """A headless PNG of the robot's simulation model at its nominal pose (None without GL)."""
    import mujoco

    m = mujoco.MjModel.from_xml_string(robot.mjcf())
    d = mujoco.MjData(m)
    key = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "stance")
    if key >= 0:
        mujoco.mj_resetDataKeyframe(m, d, key)
    mujoco.mj_forward(m, d)
    try:
        renderer = mujoco.Renderer(m, 720, 720)
    except Exception as exc:  # no EGL / OSMesa: the summary is still written
        print(f"stance picture skipped ({exc.__class__.__name__}: {exc}); set MUJOCO_GL=egl or osmesa",
              file=sys.stderr)
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    h = robot.standing_height
    cam = mujoco.MjvCamera()
    cam.lookat[:] = (0.0, 0.0, 0.5 * h)
    cam.distance, cam.azimuth, cam.elevation = 1.9 * h, 140, -10
    renderer.update_scene(d, cam)
    plt.imsave(path, renderer.render())
    renderer.close()
    return path.name


def _virtual_robot(args) -> int:
    from .rt.virtual_robot import main_from_args

    return main_from_args(args)


def _add_robot_option(p: argparse.ArgumentParser, default: str = "pa45") -> None:
    from .robots import builtin_names

    p.add_argument("--robot", default=default, metavar="ROBOT",
                   help=f"a robot.yaml (or its folder) or a built-in robot ({', '.join(builtin_names())}); "
                        f"default {default}")


def _add_controller_options(p: argparse.ArgumentParser) -> None:
    """Options shared by the closed-loop commands (sim stand, bench push): the controller and the sensors."""
    _add_robot_option(p)
    p.add_argument("--config", metavar="FILE", help="controller configuration YAML over the robot's defaults "
                                                    "(poise export-config writes them)")
    p.add_argument("--no-noise", action="store_true", help="ideal sensors")
    p.add_argument("--no-momentum-coordination", action="store_true",
                   help="switch momentum coordination off (l̇_ref = −K_l·l only): the comparison baseline")
    p.add_argument("--gmc", action="store_true",
                   help="Global Motion Control: its final global forcing becomes the torque WBC's CoM acceleration "
                        "and angular-momentum rate (controller.gmc.enabled)")
    p.add_argument("--wbc-solver", choices=("qp", "jerk"), default=None,
                   help="what solves the torque WBC each tick: qp (ProxQP, hard limits) or jerk (the analytic "
                        "jerk-level solution of Global Motion Control §III-C, the limits as penalties); default: "
                        "the configuration's wbc.solver")
    _add_embedded_motion_option(p)


def _add_embedded_motion_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--embedded-motion", action="store_true",
                   help="the kinematic controller with the embedded-motion CoM Jacobian instead of the torque WBC "
                        "(a robot with position drives; controller.embedded_motion.enabled)")


def _add_wave_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--wave", action="append", default=[], metavar="JOINT=OFFSET,AMPLITUDE",
                   help="a joint waving about its posture + OFFSET with AMPLITUDE [rad], from 1 s on "
                        "(controller.posture_wave); repeatable, e.g. pa45's greeting: --wave left_shoulder_roll=1.2,0.3 "
                        "--wave left_elbow=-1.0,0.4")
    p.add_argument("--wave-frequency", type=float, default=1.0, help="the --wave motion's frequency [Hz] (default 1)")
    p.add_argument("--vibration-damping", metavar="ROLL,PITCH", default=None,
                   help="with --embedded-motion: the loaded ankles' references damp the base's sway, gains [s] "
                        "about roll and pitch (controller.vibration_damping; poise sim flexible-mode suggests them)")


def _vibration_damping(args) -> tuple | None:
    """--vibration-damping "ROLL,PITCH" → run_stand's / run_walk's vibration_damping (None without it)."""
    if args.vibration_damping is None:
        return None
    try:
        gains = tuple(float(x) for x in args.vibration_damping.split(","))
    except ValueError:
        gains = ()
    if len(gains) != 2:
        raise ValueError(f"--vibration-damping {args.vibration_damping!r}: expected ROLL,PITCH gains [s], e.g. 0.2,0.5")
    return gains


def _posture_wave(args) -> dict | None:
    """--wave JOINT=OFFSET,AMPLITUDE … → run_stand's / run_walk's posture_wave (None without --wave)."""
    if not args.wave:
        return None
    joints, offset, amplitude = [], [], []
    for text in args.wave:
        name, _, values = text.partition("=")
        parts = values.split(",")
        try:
            o, a = (float(x) for x in parts) if len(parts) == 2 else (None, None)
        except ValueError:
            o = None
        if not name or o is None:
            raise ValueError(f"--wave {text!r}: expected JOINT=OFFSET,AMPLITUDE, e.g. left_elbow=-1.0,0.4")
        joints.append(name)
        offset.append(o)
        amplitude.append(a)
    return {"joints": joints, "offset": np.array(offset), "amplitude": np.array(amplitude),
            "frequency": args.wave_frequency}


def _sim_flexible_mode(args) -> int:
    from .robots.robot_file import RobotFileError
    from .sim import flexible_mode

    try:
        result = flexible_mode.run_flexible_mode(args.robot, args.axis, args.amplitude, sweep_duration=args.sweep,
                                                 tail=args.tail, sensor_noise=not args.no_noise, seed=args.seed,
                                                 target_damping=args.target_damping)
    except (ValueError, RobotFileError) as exc:
        print(f"poise sim flexible-mode: {exc}", file=sys.stderr)
        return 2
    paths = flexible_mode.write_outputs(result, args.out)
    ident, model = result["identified"], result["model"]
    print(f"{result['robot']} ankle {result['axis']}: identified {ident['frequency_hz']:.4f} Hz, "
          f"ζ {ident['damping_ratio']:.4f}; model {model['frequency_hz']:.4f} Hz, ζ {model['damping_ratio']:.4f} "
          f"(errors {100 * result['frequency_error']:+.2f} %, {100 * result['damping_error']:+.2f} %)"
          + ("" if result["linear"] else "; NOT linear at this amplitude (see double_amplitude): try a smaller one"))
    vd = result["vibration_damping"]
    print(f"vibration damping for ζ' = {vd['target_damping_ratio']}: controller.vibration_damping.gain_{result['axis']}: "
          f"{vd['gain_s']:.3f} s (single support: {vd['single_support_frequency_hz']:.2f} Hz, "
          f"ζ {vd['single_support_damping_ratio']:.3f})")
    print("wrote " + ", ".join(str(p) for p in paths))
    return 0


def _add_excitation_options(p: argparse.ArgumentParser, config_note: str, frequencies: str, amplitude_help: str,
                            amplitude: float, periods: int, periods_note: str, outputs: str,
                            robot: str = "pa45") -> None:
    """Options of the standing identification experiments (sim torque-tracking, sim zmp-model)."""
    _add_robot_option(p, robot)
    p.add_argument("--config", metavar="FILE", help="controller configuration YAML over the robot's defaults"
                                                    + (f" {config_note}" if config_note else ""))
    p.add_argument("--frequency", default=frequencies, help="comma-separated excitation frequencies [Hz]")
    p.add_argument("--amplitude", type=float, default=amplitude, help=amplitude_help)
    p.add_argument("--periods", type=int, default=periods, help=f"periods per frequency {periods_note}")
    p.add_argument("--no-noise", action="store_true", help="ideal sensors")
    p.add_argument("--seed", type=int, default=1, help="sensor-noise seed")
    p.add_argument("--out", required=True, help=f"output directory ({outputs})")


def _add_strategy_option(p: argparse.ArgumentParser, many: bool) -> None:
    """--strategy of the standing commands (poise.sim.strategy); `many`: a comma-separated list (bench push)."""
    p.add_argument("--strategy", default=None, metavar="ankle,hip,tilt,auto" if many else "ankle|hip|tilt|auto",
                   help="standing push recovery armed over the configuration: ankle (flat feet only), hip (the hip "
                        "strategy), tilt (active foot tilting), auto (both; the controller engages them from its "
                        "indicators)" + (". A comma-separated list: each searched and reported" if many else "")
                        + " (default: the configuration's)")
    p.add_argument("--allow-step", action="store_true",
                   help="a recovery step when the capture point leaves the support polygon: support-base planning "
                        "(GMC §IV-A) places and times it (controller.recovery_step.enabled)")


def build_parser() -> argparse.ArgumentParser:
    """The `poise` parser: every command, sub-command and flag (each sub-parser's `func` default is its handler)."""
    parser = argparse.ArgumentParser(prog="poise", description="poise: balance and walking control for parallel-ankle humanoids")
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="build pa45, sweep its parallel-ankle workspace, write plots and summary.json")
    demo.add_argument("--out", default="demo_out", help="output directory (default: demo_out)")
    demo.add_argument("--grid", nargs=2, type=int, default=(41, 31), metavar=("N_ROLL", "N_PITCH"),
                      help="sweep grid size (default: 41 31)")
    demo.set_defaults(func=_demo)
    export = sub.add_parser("export-robot", help="write a robot's URDF (control model) and/or MJCF (simulation) to files")
    _add_robot_option(export)
    export.add_argument("--urdf", help="path of the URDF to write (locked joints fixed)")
    export.add_argument("--mjcf", help="path of the MJCF to write (built from the URDF if the robot has none)")
    export.add_argument("--ankle", choices=("closed", "serial"), default="closed",
                        help="pa45 only: its closed-chain MJCF or its serial-ankle variant's (pa45-serial)")
    export.add_argument("--ankle-geometry", help="path of a text file with both ankles' geometry (numbers)")
    export.set_defaults(func=_export_robot)
    ec = sub.add_parser("export-config", help="write the robot's controller configuration defaults as YAML")
    ec.add_argument("--out", required=True, help="path of the YAML file to write")
    _add_robot_option(ec)
    ec.set_defaults(func=_export_config)
    rc = sub.add_parser("rt-config", help="write a poise_rt / virtual-robot configuration for a robot (rt.yaml, "
                                          "<robot>.urdf, <robot>.mjcf)")
    rc.add_argument("--out", required=True, help="output directory")
    _add_robot_option(rc)
    rc.add_argument("--bus", choices=("can_mit", "ethercat"), default="can_mit", help="field bus (default: can_mit)")
    rc.add_argument("--port", type=int, default=47000, help="first UDP port on 127.0.0.1 (uses port .. port + 2)")
    rc.add_argument("--lockstep", action="store_true",
                    help="loop.clock: bus — poise_rt paced by the robot (deterministic runs with a lockstep virtual robot)")
    rc.add_argument("--log", default="poise_rt.log", help="loop.log: poise_rt's binary log path (default: poise_rt.log)")
    rc.add_argument("--no-momentum-coordination", action="store_true", help="controller.momentum.enabled: false")
    rc.add_argument("--no-walking", action="store_true",
                    help="walking.enabled: false (poise_rt only stands; the walking section is written anyway)")
    rc.set_defaults(func=_rt_config)
    rt = sub.add_parser("rt", help="talk to a running poise_rt")
    rt_sub = rt.add_subparsers(dest="rt_command", required=True)
    rcmd = rt_sub.add_parser("command", help="send walking commands (UDP datagrams) to poise_rt's command channel")
    from .rt.commander import add_arguments as _command_arguments

    _command_arguments(rcmd)
    rcmd.set_defaults(func=_rt_command)
    vr = sub.add_parser("virtual-robot", help="a robot in MuJoCo behind the real CAN / EtherCAT protocols, for "
                                              "poise_rt (same YAML or robot file), with fault injection")
    from .rt.virtual_robot import add_arguments as _vr_arguments

    _vr_arguments(vr)
    vr.set_defaults(func=_virtual_robot)
    rb = sub.add_parser("robot", help="robot files: write one from a URDF, check one, show its figures")
    rb_sub = rb.add_subparsers(dest="robot_command", required=True)
    rinit = rb_sub.add_parser("init", help="write a first robot.yaml inferred from a URDF (every guess commented)")
    rinit.add_argument("--urdf", required=True, help="the robot's URDF (the control model)")
    rinit.add_argument("--mjcf", default=None, help="its MJCF, if it has one (else poise builds it from the URDF)")
    rinit.add_argument("--name", default=None, help="the robot's name (default: the URDF's file name)")
    rinit.add_argument("--out", required=True, help="output directory (robot.yaml)")
    rinit.set_defaults(func=_robot_init)
    rcheck = rb_sub.add_parser("check", help="validate a robot file (every field, every name against the URDF)")
    rcheck.add_argument("robot", metavar="ROBOT", help="a robot.yaml, its folder, or a built-in robot")
    rcheck.set_defaults(func=_robot_check)
    rshow = rb_sub.add_parser("show", help="a robot's figures (summary.json) and a stance picture (stance.png)")
    rshow.add_argument("robot", metavar="ROBOT", help="a robot.yaml, its folder, or a built-in robot")
    rshow.add_argument("--out", required=True, help="output directory")
    rshow.set_defaults(func=_robot_show)
    sim = sub.add_parser("sim", help="closed-loop MuJoCo runs of the C++ controller")
    sim_sub = sim.add_subparsers(dest="scenario", required=True)
    st = sim_sub.add_parser("stand", help="stand (optionally pushed) on the robot's own estimator")
    st.add_argument("--duration", type=float, required=True, help="simulated seconds")
    st.add_argument("--push", action="append", default=[], metavar="FX,FY,START,DURATION",
                    help="force on the pelvis [N, N, s, s]; repeatable")
    _add_controller_options(st)
    _add_wave_options(st)
    _add_strategy_option(st, many=False)
    st.add_argument("--latency-ticks", type=int, default=0, help="sensor-to-command latency [ticks]")
    st.add_argument("--seed", type=int, default=1, help="sensor-noise seed")
    st.add_argument("--video", action="store_true",
                    help="also render stand.mp4 headless (MUJOCO_GL=egl, OSMesa fallback), 30 fps")
    st.add_argument("--out", required=True, help="output directory (summary.json, log.parquet, qpos_frames.parquet, "
                                                 "stand.png, wrench.png[, stand.mp4])")
    st.set_defaults(func=_sim_stand)
    tt = sim_sub.add_parser("torque-tracking", help="a position-drive robot standing, a sinusoidal torque added to "
                                                    "both ankle pitches: how the admittance tracks it (Foot "
                                                    "Tilting §IV, Fig. 6)")
    _add_excitation_options(tt, "(e.g. admittance: {feedforward: false} for eq. 9 alone)",
                            "0.5,1.0,1.5", "excitation amplitude [N·m] (default 15)", 15.0,
                            10, "(the first two not measured)", "tracking.json, tracking.png", "pa45-position")
    tt.set_defaults(func=_sim_torque_tracking)
    zm = sim_sub.add_parser("zmp-model", help="identify the average ZMP model ZMP = a x_cr − b ẍ_cr standing, from "
                                              "sinusoidal CoM excitation (MAHRU-R §IV-B)")
    zm.add_argument("--axis", choices=("x", "y"), default="x", help="the excited axis (default x)")
    _add_excitation_options(zm, "", "0.2,0.4,0.6,0.8,1.0,1.2", "CoM excitation amplitude [m] (default 0.01)", 0.01,
                            4, "(the first not measured)", "zmp_model.json")
    zm.set_defaults(func=_sim_zmp_model)
    fm = sim_sub.add_parser("flexible-mode", help="a position-drive robot standing on held servos, a frequency "
                                                  "sweep on both ankles: its flexible mode identified against the "
                                                  "simulation model's linearization (MAHRU-R §IV-A)")
    _add_robot_option(fm, "pa45-harmonic")
    fm.add_argument("--axis", choices=("pitch", "roll"), default="pitch", help="the ankles' excited axis "
                                                                             "(default pitch)")
    fm.add_argument("--amplitude", type=float, default=1e-3, help="sweep amplitude on the ankle references [rad] "
                                                                  "(default 0.001)")
    fm.add_argument("--sweep", type=float, default=60.0, help="duration of each sweep [s] (default 60)")
    fm.add_argument("--tail", type=float, default=30.0, help="rest after each sweep, for the mode to ring down [s] "
                                                             "(default 30)")
    fm.add_argument("--target-damping", type=float, default=1.0, help="the damping ratio the suggested vibration "
                                                                        "damping gain aims at in single support "
                                                                        "(default 1: critically damped)")
    fm.add_argument("--no-noise", action="store_true", help="ideal sensors")
    fm.add_argument("--seed", type=int, default=1, help="sensor-noise seed")
    fm.add_argument("--out", required=True, help="output directory (mode.json, frf.png)")
    fm.set_defaults(func=_sim_flexible_mode)
    wk = sim_sub.add_parser("walk", help="walk (LIPM MPC + gait scheduler + WBC) on the robot's own estimator")
    wk.add_argument("--speed", type=float, required=True, help="forward speed command [m/s]")
    wk.add_argument("--lateral", type=float, default=0.0, help="lateral speed command [m/s] (left > 0)")
    wk.add_argument("--yaw-rate", type=float, default=0.0, help="turning rate command [rad/s]")
    wk.add_argument("--duration", type=float, required=True, help="simulated seconds (the walk starts at 0.5 s)")
    wk.add_argument("--stop-at", type=float, default=None, help="request a stop at this time [s]")
    wk.add_argument("--push", action="append", default=[], metavar="FX,FY,START,DURATION",
                    help="pelvis push (N, N, s, s); repeatable")
    wk.add_argument("--support-base", action="store_true",
                    help="support-base planning: a swing whose MPC footstep cannot catch the robot (a push) lands "
                         "where the planner puts it, sooner if the ZMP reaches the toe (walking.support_base)")
    wk.add_argument("--mpc-period", type=float, default=0.01, help="MPC update period [s] (default 0.01)")
    wk.add_argument("--state-feedback", type=float, default=0.0,
                    help="MPC initial state x_ref + k (x_est − x_ref), k in [0, 1] (default 0, see poise.mpc)")
    wk.add_argument("--liftoff-feedback", type=float, default=None,
                    help="the same k, on the first MPC solve of each single support only (default: the robot's "
                         "walking.liftoff_feedback)")
    wk.add_argument("--max-step-length", type=float, default=None,
                    help="the MPC's L_max [m] (default: the robot's walking.max_step_length; the speed command "
                         "saturates at 0.8 L_max / T_s)")
    wk.add_argument("--command-acceleration", type=float, default=None,
                    help="lowers the forward/lateral command's rate limit [m/s²] (default: the rate derived from "
                         "the step limits and timing, docs/concepts/walking_commands.md)")
    wk.add_argument("--single-support", type=float, default=None, help="T_ss [s] (default: the robot's)")
    wk.add_argument("--double-support", type=float, default=None,
                    help="T_ds [s] (default: the robot's; T_s = T_ss + T_ds)")
    wk.add_argument("--zmp-compensation", type=float, default=0.0,
                    help="multi-body ZMP compensation gain in [0, 1]: the CoM reference follows the WBC's "
                         "L̇/(m h) above 0.2 Hz (default 0; 1 lowers the CoM std but raises the ZMP error: docs, concepts/walking)")
    wk.add_argument("--zmp-model", default=None, metavar="A_X,B_X,A_Y,B_Y",
                    help="the feedforward ZMP compensator's average ZMP model ZMP = a x − b ẍ along and across the "
                         "heading (b [s²]; `poise sim zmp-model` identifies it; B = 0 leaves an axis on the LIPM; "
                         "default: the robot's walking.zmp_model, off)")
    wk.add_argument("--arm-swing", type=float, default=None,
                    help="shoulder-pitch swing against the legs [rad per m of foot lead] (default: the robot's "
                         "walking.arm_swing; 0: arms held)")
    wk.add_argument("--com-weight-scale", type=float, default=None,
                    help="factor on the WBC's w_com while walking, [1, 10] (default: the robot's "
                         "walking.com_weight_scale)")
    wk.add_argument("--com-gain-scale-sagittal", type=_gain_pair("--com-gain-scale-sagittal"), default=None,
                    metavar="KP,KD",
                    help="factors on the WBC's CoM gains (kp_com, kd_com) along the heading while walking, each "
                         "in (0, 4] (default: the robot's walking.com_gain_scale_sagittal; 1,1: the standing gains)")
    wk.add_argument("--com-gain-scale-lateral", type=_gain_pair("--com-gain-scale-lateral"), default=None,
                    metavar="KP,KD",
                    help="the same across the heading (default: the robot's walking.com_gain_scale_lateral)")
    wk.add_argument("--seed", type=int, default=1, help="sensor-noise seed")
    wk.add_argument("--video", action="store_true", help="also render walk.mp4 headless, 30 fps")
    wk.add_argument("--out", required=True, help="output directory (summary.json, log.parquet, qpos_frames.parquet, "
                                                 "walk.png, torques.png[, walk.mp4])")
    _add_controller_options(wk)
    _add_wave_options(wk)
    wk.set_defaults(func=_sim_walk)
    bench = sub.add_parser("bench", help="closed-loop benchmarks")
    bench_sub = bench.add_subparsers(dest="benchmark", required=True)
    bp = bench_sub.add_parser("push", help="largest 0.1 s pelvis impulse survived (without stepping unless --allow-step; scan + bisection)")
    bp.add_argument("--direction", required=True, choices=("forward", "backward", "left", "right"))
    bp.add_argument("--max-impulse", type=float, default=40.0, help="upper end of the scan [N·s] (must fall)")
    bp.add_argument("--step", type=float, default=1.0, help="scan step [N·s] up to the first fall")
    bp.add_argument("--tolerance", type=float, default=0.25, help="bisection resolution [N·s]")
    bp.add_argument("--seeds", default="1", metavar="S1,S2,...",
                    help="sensor-noise seeds: one search per seed, the median and range printed (default 1)")
    bp.add_argument("--replicas", type=int, default=1, metavar="N",
                    help="also search with N replicas per impulse (the push's start spread over 0.1 s, the noise "
                         "seed + 1000 k): survived when --quorum of them survive; printed as replica_rule beside the "
                         "single-run limit (default 1: the single run only)")
    bp.add_argument("--quorum", type=int, default=None, metavar="K",
                    help="replicas that must survive (default ⌈0.8 N⌉: 4 of 5)")
    _add_controller_options(bp)
    _add_strategy_option(bp, many=True)
    bp.set_defaults(func=_bench_push)
    bw = bench_sub.add_parser("walk-push", help="largest 0.1 s pelvis impulse survived while walking, pushed at a "
                                                "stated phase of the gait, with and without support-base planning")
    bw.add_argument("--direction", required=True, choices=("forward", "backward", "left", "right"))
    bw.add_argument("--phase", required=True, choices=("liftoff", "midswing", "touchdown"),
                    help="when in the left foot's first swing after 6 s the push starts")
    bw.add_argument("--speed", type=float, default=0.48, help="walking speed command [m/s] (default 0.48)")
    bw.add_argument("--max-impulse", type=float, default=60.0, help="upper end of the scan [N·s] (must fall)")
    bw.add_argument("--step", type=float, default=2.0, help="scan step [N·s] up to the first fall (default 2)")
    bw.add_argument("--tolerance", type=float, default=0.5, help="bisection resolution [N·s] (default 0.5)")
    bw.add_argument("--seeds", default="1,2,3,4,5,6,7,8", metavar="S1,S2,...",
                    help="sensor-noise seeds: one search per seed and mode (default 1–8)")
    bw.add_argument("--jobs", type=int, default=1, help="searches run in parallel processes (default 1)")
    _add_robot_option(bw)
    bw.set_defaults(func=_bench_walk_push)
    bf = bench_sub.add_parser("fall-prediction", help="the energy and capture-point fall indicators as predictors: "
                                                      "every impulse of a grid × noise seed × strategy, standing; "
                                                      "confusion matrices per direction and strategy")
    bf.add_argument("--direction", default="forward,backward", metavar="D1,D2,...",
                    help="push directions (forward, backward, left, right), comma-separated (default forward,backward)")
    bf.add_argument("--strategy", default="ankle,hip,tilt,auto", metavar="ankle,hip,tilt,auto",
                    help="standing push recovery strategies, comma-separated (default all four)")
    bf.add_argument("--ratios", default="0.5:2.0:0.1", metavar="LOW:HIGH:STEP",
                    help="the impulse grid as multiples of each direction's LIPM ankle-only bound (default 0.5:2.0:0.1)")
    bf.add_argument("--seeds", default="1,2,3,4,5,6,7,8", metavar="S1,S2,...",
                    help="sensor-noise seeds: every impulse once per seed (default 1–8)")
    bf.add_argument("--jobs", type=int, default=1, help="trials run in parallel processes (default 1)")
    _add_robot_option(bf)
    bf.add_argument("--config", metavar="FILE", help="controller configuration YAML over the robot's defaults")
    bf.add_argument("--wbc-solver", choices=("qp", "jerk"), default=None,
                    help="what solves the torque WBC (default: the configuration's wbc.solver)")
    bf.set_defaults(func=_bench_fall_prediction)
    sw = sub.add_parser("sweep", help="many closed-loop runs over perturbed robots, sensors and pushes (a spec "
                                      "file): runs.parquet, report.html, sweep.json")
    sw.add_argument("spec", metavar="SPEC.yaml", help="the sweep's specification (docs: how-to, sweep)")
    sw.add_argument("--out", required=True, help="output directory; a sweep interrupted there resumes")
    sw.add_argument("--workers", type=int, default=None, help="local worker processes (default: every core)")
    sw.add_argument("--ray", nargs="?", const="", default=None, metavar="ADDRESS",
                    help="run on a Ray cluster (ray.init(address=ADDRESS)); without ADDRESS a local Ray instance")
    sw.add_argument("--retry-errors", action="store_true", help="on resume, run the error rows again")
    sw.add_argument("--no-progress", action="store_true", help="no progress bar")
    sw.set_defaults(func=_sweep)
    cmp_ = sub.add_parser("compare", help="a sweep's arms compared: per arm the mean and 95 % interval of its "
                                          "figures and its fall rate, and the paired difference against a "
                                          "baseline arm (runs matched on every other parameter)")
    cmp_.add_argument("dir", metavar="DIR", help="a poise sweep output folder (its runs.parquet)")
    cmp_.add_argument("--by", action="append", required=True, metavar="NAME",
                      help="a parameter whose values make the arms; repeatable (the arms: their combinations)")
    cmp_.add_argument("--baseline", action="append", required=True, metavar="NAME=VALUE",
                      help="the baseline arm's value of each --by parameter; repeatable")
    cmp_.add_argument("--metric", action="append", default=[], metavar="COLUMN",
                      help="a figure to compare; repeatable (default: the scenario's, e.g. a walk's com_std_*_mm "
                           "and zmp_err_max_*_mm)")
    cmp_.add_argument("--split", action="append", default=[], metavar="NAME",
                      help="one table per value of this parameter instead of pooling them; repeatable")
    cmp_.add_argument("--label", action="append", default=[], metavar="VALUE[,VALUE...]=NAME",
                      help="a name for the arm with these --by values (in --by order) in the tables; repeatable")
    cmp_.add_argument("--resamples", type=int, default=10_000,
                      help="bootstrap resamples of each interval (default 10000, fixed seed)")
    cmp_.add_argument("--json", action="store_true", help="JSON instead of Markdown tables")
    cmp_.set_defaults(func=_compare)
    lg = sub.add_parser("log", help="a run's log in other formats")
    lg_sub = lg.add_subparsers(dest="log_command", required=True)
    lx = lg_sub.add_parser("export", help="export a poise sim stand / walk run (its log.parquet and "
                                          "qpos_frames.parquet) or a poise_rt log for Foxglove and PlotJuggler")
    lx.add_argument("run", metavar="RUN", help="the run's output folder (or its log.parquet), or poise_rt's log file")
    lx.add_argument("--mcap", action="store_true", help="write MCAP: /tf (foxglove.FrameTransforms), "
                                                        "/joint_states, /log/<group> with units (a poise_rt log: "
                                                        "also /actuators)")
    lx.add_argument("--out", default=None, help="the file to write (default RUN/log.mcap; a poise_rt log: "
                                                "beside it, .mcap)")
    lx.add_argument("--config", default=None, metavar="RT_YAML",
                    help="a poise_rt log: the configuration poise_rt ran with (its model, actuators, ankles)")
    lx.add_argument("--rate", type=float, default=None, metavar="HZ",
                    help="the /log channels' rate (default: every tick; a poise_rt log: every channel's)")
    lx.add_argument("--robot", default=None, metavar="ROBOT",
                    help="the model for /tf when the log does not hold its MJCF (older logs)")
    lx.add_argument("--no-progress", action="store_true", help="no progress bar")
    lx.set_defaults(func=_log_export)
    vw = sub.add_parser("view", help="replay a poise sim stand / walk run: MuJoCo's viewer where a display "
                                     "exists (DISPLAY / WAYLAND_DISPLAY), else a web viewer (viser)")
    vw.add_argument("run", metavar="RUN", help="the run's output folder (log.parquet and qpos_frames.parquet)")
    vw.add_argument("--web", action="store_true", help="serve the web viewer even where a display exists")
    vw.add_argument("--host", default="127.0.0.1",
                    help="the web viewer's address (default 127.0.0.1: this machine only; 0.0.0.0: every interface)")
    vw.add_argument("--port", type=int, default=8080, help="the web viewer's port (default 8080; 0: any free port)")
    vw.add_argument("--speed", type=float, default=1.0, help="playback speed, × real time (default 1)")
    vw.add_argument("--no-loop", action="store_true", help="stop at the end instead of playing from the start again")
    vw.add_argument("--robot", default=None, metavar="ROBOT",
                    help="the model when the log does not hold its MJCF (older logs)")
    vw.set_defaults(func=_view)
    return parser


def main(argv=None) -> int:
    import os

    os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering for the demo
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
