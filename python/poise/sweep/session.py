"""One `poise sweep` invocation: resume from DIR/runs.parquet, run what is left on a backend with a progress bar,
record every row as it finishes, then write DIR/sweep.json and DIR/report.html.

    result = run_sweep(load_spec("sweep.yaml"), "out/sweep", ProcessPool(workers=2))

An interruption (Ctrl-C) writes the rows finished so far and sweep.json (interrupted: true) before it
propagates; running the same command again resumes.
"""
from __future__ import annotations

import json
import pathlib
import sys
import time

from .runner import Task
from .spec import PARAMETERS, SweepSpec
from .table import RUNS, SweepMismatch, finished_ids, read_rows, write_rows

#: seconds between rewrites of runs.parquet while runs finish (and once more at the end)
SAVE_INTERVAL_S = 2.0


def run_sweep(spec: SweepSpec, out, backend, *, retry_errors: bool = False, progress: bool = True,
              report: bool = True) -> dict:
    """Runs the spec's runs not yet in out/runs.parquet on `backend` (backends.ProcessPool / RayCluster).
    Returns sweep.json's content. SweepMismatch if out holds another spec's runs."""
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    runs_path = out / RUNS
    rows, meta = read_rows(runs_path)
    if rows and meta.get("spec_digest") != spec.digest():
        raise SweepMismatch(f"{out}: holds the runs of another sweep (spec digest {meta.get('spec_digest')}, this "
                            f"one {spec.digest()}): give another --out, or the same spec to resume")
    done = finished_ids(rows, retry_errors=retry_errors)
    rows = [r for r in rows if r["run_id"] in done]
    runs = spec.runs()
    tasks = [Task(spec, i, p, str(out)) for i, p in enumerate(runs) if i not in done]
    metadata = {"spec_digest": spec.digest(), "spec": spec.path, "scenario": spec.scenario,
                "units": {n: PARAMETERS[n].unit for n in runs[0]} if runs else {}}
    bar = _progress_bar(len(runs), len(done), progress)
    t0 = time.perf_counter()
    executed, last_save, interrupted = 0, 0.0, False
    try:
        for row in backend.rows(tasks):
            rows.append(row)
            executed += 1
            bar.update(1)
            if row["status"] == "error":
                bar.write(f"run {row['run_id']}: error: {row['error'].splitlines()[0]}", file=sys.stderr)
            if time.perf_counter() - last_save >= SAVE_INTERVAL_S:
                write_rows(runs_path, rows, metadata)
                last_save = time.perf_counter()
    except KeyboardInterrupt:
        interrupted = True
        raise
    finally:
        bar.close()
        wall = time.perf_counter() - t0
        if rows:
            write_rows(runs_path, rows, metadata)
        result = _sweep_json(spec, backend, rows, len(runs), executed, len(done), wall, interrupted)
        (out / "sweep.json").write_text(json.dumps(result, indent=2))
    if report:
        from .report import write_report
        write_report(out / "report.html", spec, rows, result)
        result["report"] = "report.html"
        (out / "sweep.json").write_text(json.dumps(result, indent=2))
    return result


def _progress_bar(total: int, initial: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit="run", desc="poise sweep", file=sys.stderr,
                disable=not enabled, dynamic_ncols=True, smoothing=0.1)


def _sweep_json(spec: SweepSpec, backend, rows: list, total: int, executed: int, resumed: int, wall: float,
                interrupted: bool) -> dict:
    errors = sorted((r for r in rows if r["status"] == "error"), key=lambda r: r["run_id"])
    ok = [r for r in rows if r["status"] == "ok"]
    fell = [r for r in ok if r.get("fell")]
    return {"spec": spec.path, "spec_digest": spec.digest(), "scenario": spec.scenario, "robot": spec.robot,
            "backend": backend.name, "workers": backend.workers, "runs": total, "finished": len(rows),
            "ok": len(ok), "fell": len(fell), "errors": len(errors),
            "error_runs": [{"run_id": r["run_id"], "error": r["error"].splitlines()[0]} for r in errors],
            "resumed_from": resumed, "executed": executed, "wall_s": wall,
            "runs_per_minute": 60.0 * executed / wall if wall > 0 else None, "interrupted": interrupted}
