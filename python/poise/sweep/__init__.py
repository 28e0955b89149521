"""`poise sweep`: many closed-loop runs over perturbed robots, sensors and pushes, on a local process pool or a
Ray cluster, into one Parquet table and one HTML report.

    spec.py          the spec file: load, validate (SpecError names the field), expand into runs
    perturbation.py  a perturbed robot: a robot file whose simulated model differs from the controller's
    runner.py        one run → one row (the commands' own run_stand / run_walk / push search)
    backends.py      ProcessPool (default, every core) and RayCluster; crashes and hangs become error rows
    table.py         DIR/runs.parquet, rewritten as runs finish (resume)
    session.py       run_sweep: resume, run with a progress bar, write sweep.json and the report
    report.py        DIR/report.html, self-contained
    comparison.py    poise compare: a sweep's arms, their 95 % intervals, paired differences vs a baseline arm

    from poise.sweep import ProcessPool, load_spec, run_sweep
    run_sweep(load_spec("sweep.yaml"), "out/sweep", ProcessPool(workers=2))
"""
from .backends import ProcessPool, RayCluster
from .session import run_sweep
from .spec import PARAMETERS, SCENARIOS, SpecError, SweepSpec, load_spec
from .table import SweepMismatch

__all__ = ["PARAMETERS", "ProcessPool", "RayCluster", "SCENARIOS", "SpecError", "SweepMismatch", "SweepSpec",
           "load_spec", "run_sweep"]
