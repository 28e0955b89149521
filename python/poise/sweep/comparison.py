"""A sweep's arms compared: per arm, the mean of each figure with a 95 % interval and the fall rate; per arm
against a baseline arm, the paired difference (`poise compare DIR`).

    rows, meta = read_sweep("out/sweep")
    tables = compare(rows, by=["momentum_coordination"], baseline={"momentum_coordination": False},
                     metrics=["com_std_y_mm"], parameters=list(meta["units"]))
    print(markdown(tables[0]))

An arm is one combination of the values of the `by` parameters. Two runs of different arms form a pair when
every other parameter (noise seed, push, perturbation, ...) is the same: both arms met the same sensor noise and
the same push, so the pair's difference is the arm's effect without the seed's spread, which is why the
differences' interval is narrower than the arms' own.

Intervals (95 %): percentile bootstrap of the mean, `resamples` draws with a fixed seed (the same table each
time): of an arm's runs for its figures, of the pairs' differences for the paired difference. Fall rates: the
Wilson score interval. A fallen run's figures are left out (its window ends at the fall); a pair where either
run fell is left out of the differences, and counted as discordant when only one of the two fell.
`split` parameters make one table per value (e.g. one per push impulse) instead of pooling them.
"""
from __future__ import annotations

import difflib
import math
import pathlib
from dataclasses import dataclass, field

import numpy as np

from .report import wilson_interval
from .spec import PARAMETERS
from .table import RUNS, read_rows

#: the figures compared when none are named, per scenario
DEFAULT_METRICS = {
    "walk": ("com_std_x_mm", "com_std_y_mm", "zmp_err_max_x_mm", "zmp_err_max_y_mm"),
    "stand": ("com_drift_mm", "min_capture_point_margin_m"),
    "push": ("com_drift_mm", "min_capture_point_margin_m"),
    "push_limit": ("max_impulse_Ns",),
}
RESAMPLES = 10_000
BOOTSTRAP_SEED = 0


@dataclass(frozen=True)
class Estimate:
    """A mean over n values with its 95 % interval [low, high] (NaN when n < 2)."""
    n: int
    mean: float
    low: float
    high: float


@dataclass(frozen=True)
class Arm:
    """One arm: its `by` values, its runs (status ok), falls (None when the scenario has no `fell`), each
    figure's Estimate over the runs that did not fall, and against the baseline (None for the baseline
    itself): the pairs, each figure's paired difference (arm − baseline) and relative difference (its mean
    over the baseline's mean on the same pairs), and the discordant falls."""
    values: tuple
    runs: int
    falls: int | None
    figures: dict
    pairs: int | None = None
    differences: dict | None = None
    relative: dict | None = None
    fell_only_here: int | None = None
    fell_only_in_baseline: int | None = None

    def fall_interval(self) -> tuple:
        return wilson_interval(self.falls, self.runs) if self.falls is not None else (math.nan, math.nan)


@dataclass(frozen=True)
class Comparison:
    """The arms of one table: `split` holds the split parameters' values it covers ({} without split)."""
    by: tuple
    baseline: tuple
    metrics: tuple
    split: dict
    arms: list = field(default_factory=list)


def bootstrap_mean(values, *, resamples: int = RESAMPLES, seed: int = BOOTSTRAP_SEED) -> Estimate:
    """The mean of `values` and its 95 % percentile-bootstrap interval."""
    x = np.asarray([v for v in values if v is not None and math.isfinite(v)], float)
    if x.size == 0:
        return Estimate(0, math.nan, math.nan, math.nan)
    if x.size == 1:
        return Estimate(1, float(x[0]), math.nan, math.nan)
    rng = np.random.default_rng(seed)
    means = x[rng.integers(0, x.size, (resamples, x.size))].mean(axis=1)
    low, high = np.quantile(means, [0.025, 0.975])
    return Estimate(int(x.size), float(x.mean()), float(low), float(high))


def read_sweep(path) -> tuple:
    """(rows, metadata) of a sweep's output folder (or its runs.parquet); ValueError if there is none."""
    path = pathlib.Path(path)
    runs = path / RUNS if path.is_dir() else path
    if not runs.is_file():
        raise ValueError(f"{path}: no {RUNS} (expected a poise sweep output folder)")
    return read_rows(runs)


def _order(key: tuple) -> tuple:
    """Sorts numbers by value (8 before 11), the rest by text."""
    return tuple((0, v, "") if isinstance(v, (int, float)) else (1, 0, str(v)) for v in key)


def _key(row: dict, names) -> tuple:
    return tuple(row.get(n) for n in names)


def _figure(row: dict, metric: str):
    v = row.get(metric)
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) else None


def check_columns(rows: list, names, what: str) -> None:
    """ValueError naming `what` and the first of `names` that no row has (with the closest column)."""
    present = sorted({k for r in rows for k in r})
    for name in names:
        if name not in present:
            close = difflib.get_close_matches(name, present, n=1)
            hint = f" (did you mean {close[0]}?)" if close else ""
            raise ValueError(f"{what} {name!r}: not a column of the runs{hint}; columns: {', '.join(present)}")


def compare(rows: list, *, by, baseline: dict, metrics=None, parameters=None, split=(), scenario=None,
            resamples: int = RESAMPLES) -> list:
    """One Comparison per combination of the `split` parameters' values (one without split).
    rows: runs.parquet's rows (read_sweep); by: the parameters that make an arm; baseline: {by name: value},
    the arm the others are paired against; metrics: figure columns (default DEFAULT_METRICS[scenario]);
    parameters: every parameter column (default: the sweep parameters among the columns); pairs match on the
    ones not in `by` or `split`. ValueError names a missing column, a baseline that is no arm, or runs of one
    arm that cannot be told apart."""
    by, split = tuple(by), tuple(split)
    if resamples < 1:
        raise ValueError(f"resamples = {resamples}: expected >= 1 bootstrap resamples")
    if not by:
        raise ValueError("by: expected at least one parameter that makes the arms")
    ok = [r for r in rows if r.get("status") == "ok"]
    if not ok:
        raise ValueError("no run finished ok: nothing to compare")
    if metrics is None:
        if scenario not in DEFAULT_METRICS:
            raise ValueError(f"metrics: none given and no default for scenario {scenario!r} "
                             f"(defaults for {', '.join(DEFAULT_METRICS)})")
        metrics = DEFAULT_METRICS[scenario]
    metrics = tuple(metrics)
    check_columns(ok, by, "by")
    check_columns(ok, split, "split")
    check_columns(ok, metrics, "metric")
    missing = [n for n in by if n not in baseline] + [n for n in baseline if n not in by]
    if missing:
        raise ValueError(f"baseline: expected a value for each of {', '.join(by)} and nothing else, "
                         f"got {baseline}")
    if parameters is None:
        parameters = [n for n in PARAMETERS if n in ok[0]]
    pair_on = [n for n in parameters if n not in by and n not in split]
    tables = []
    for split_values in sorted({_key(r, split) for r in ok}, key=_order):
        part = [r for r in ok if _key(r, split) == split_values]
        tables.append(_compare_part(part, by, tuple(baseline[n] for n in by), metrics, pair_on, resamples,
                                    dict(zip(split, split_values))))
    return tables


def _compare_part(rows: list, by: tuple, baseline: tuple, metrics: tuple, pair_on: list, resamples: int,
                  split: dict) -> Comparison:
    arms = {}
    for r in rows:
        arms.setdefault(_key(r, by), []).append(r)
    if baseline not in arms:
        raise ValueError(f"baseline {dict(zip(by, baseline))}: not an arm of the runs; arms: "
                         f"{', '.join(str(dict(zip(by, a))) for a in sorted(arms, key=str))}")
    has_fell = all("fell" in r and r["fell"] is not None for r in rows)
    indexed = {}
    for values, runs in arms.items():
        index = {}
        for r in runs:
            k = _key(r, pair_on)
            if k in index:
                raise ValueError(f"arm {dict(zip(by, values))}: runs {index[k]['run_id']} and {r['run_id']} have "
                                 f"the same parameters {dict(zip(pair_on, k))}: cannot pair them (give the "
                                 f"parameter that tells them apart in by or split)")
            index[k] = r
        indexed[values] = index
    base = indexed[baseline]
    out = []
    for values in sorted(arms, key=lambda a: (a != baseline, str(a))):
        runs = arms[values]
        standing = [r for r in runs if not (has_fell and r["fell"])]
        figures = {m: bootstrap_mean([_figure(r, m) for r in standing], resamples=resamples) for m in metrics}
        arm = dict(values=values, runs=len(runs), falls=sum(bool(r["fell"]) for r in runs) if has_fell else None,
                   figures=figures)
        if values != baseline:
            pairs = [(r, base[k]) for k, r in indexed[values].items() if k in base]
            both = [(a, b) for a, b in pairs if not (has_fell and (a["fell"] or b["fell"]))]
            diffs, relative = {}, {}
            for m in metrics:
                d = [(_figure(a, m), _figure(b, m)) for a, b in both]
                d = [(x, y) for x, y in d if x is not None and y is not None]
                diffs[m] = bootstrap_mean([x - y for x, y in d], resamples=resamples)
                base_mean = float(np.mean([y for _, y in d])) if d else math.nan
                relative[m] = diffs[m].mean / base_mean if d and base_mean != 0.0 else math.nan
            arm.update(pairs=len(pairs), differences=diffs, relative=relative,
                       fell_only_here=sum(bool(a["fell"] and not b["fell"]) for a, b in pairs) if has_fell else None,
                       fell_only_in_baseline=sum(bool(b["fell"] and not a["fell"]) for a, b in pairs)
                       if has_fell else None)
        out.append(Arm(**arm))
    return Comparison(by, baseline, metrics, split, out)


# ---- output ---------------------------------------------------------------------------------

def arm_label(comparison: Comparison, values: tuple, labels: dict | None = None) -> str:
    """labels[values] if given, else "name=value, ..."."""
    if labels and values in labels:
        return labels[values]
    return ", ".join(f"{n}={value_text(v)}" for n, v in zip(comparison.by, values))


def value_text(v) -> str:
    """A parameter value as the tables and --baseline write it (flags in lower case)."""
    return str(v).lower() if isinstance(v, bool) else f"{v:g}" if isinstance(v, float) else str(v)


def split_title(comparison: Comparison) -> str:
    """"name = value, ..." of the split parameters the table covers ("" without split)."""
    return ", ".join(f"{k} = {value_text(v)}" for k, v in comparison.split.items())


def _estimate(e: Estimate, digits: int) -> str:
    if e.n == 0:
        return "—"
    if math.isnan(e.low):
        return f"{e.mean:.{digits}f}"
    return f"{e.mean:.{digits}f} [{e.low:.{digits}f}, {e.high:.{digits}f}]"


def _falls(arm: Arm) -> str:
    if arm.falls is None:
        return "—"
    lo, hi = arm.fall_interval()
    return f"{arm.falls}/{arm.runs} ({100 * lo:.0f}–{100 * hi:.0f} %)"


def markdown(comparison: Comparison, *, labels: dict | None = None, digits: int = 2) -> str:
    """Two Markdown tables: each arm's figures (mean [95 % interval]) and fall rate (falls/runs, Wilson
    interval), then each arm against the baseline (paired difference [95 % interval], relative difference,
    discordant falls)."""
    c = comparison
    head = ["| arm | runs | fell | " + " | ".join(c.metrics) + " |", "|---|---|---|" + "---|" * len(c.metrics)]
    body = [f"| {arm_label(c, a.values, labels)} | {a.runs} | {_falls(a)} | "
            + " | ".join(_estimate(a.figures[m], digits) for m in c.metrics) + " |" for a in c.arms]
    base = arm_label(c, c.baseline, labels)
    diff_head = [f"| arm − {base} | pairs | fell only in arm / only in {base} | "
                 + " | ".join(f"Δ {m}" for m in c.metrics) + " |", "|---|---|---|" + "---|" * len(c.metrics)]
    diff_body = []
    for a in c.arms:
        if a.differences is None:
            continue
        cells = []
        for m in c.metrics:
            rel = a.relative[m]
            cells.append(_estimate(a.differences[m], digits) + ("" if math.isnan(rel) else f" ({100 * rel:+.0f} %)"))
        discordant = "—" if a.fell_only_here is None else f"{a.fell_only_here} / {a.fell_only_in_baseline}"
        diff_body.append(f"| {arm_label(c, a.values, labels)} | {a.pairs} | {discordant} | " + " | ".join(cells)
                         + " |")
    return "\n".join(head + body + [""] + diff_head + diff_body) + "\n"


def to_data(comparison: Comparison) -> dict:
    """The comparison as JSON-able data."""
    def est(e: Estimate) -> dict:
        return {"n": e.n, "mean": _finite(e.mean), "low": _finite(e.low), "high": _finite(e.high)}

    arms = []
    for a in comparison.arms:
        lo, hi = a.fall_interval()
        d = {"arm": dict(zip(comparison.by, a.values)), "runs": a.runs, "falls": a.falls,
             "fall_rate_interval": [_finite(lo), _finite(hi)],
             "figures": {m: est(e) for m, e in a.figures.items()}}
        if a.differences is not None:
            d.update(pairs=a.pairs, fell_only_here=a.fell_only_here, fell_only_in_baseline=a.fell_only_in_baseline,
                     differences={m: est(e) for m, e in a.differences.items()},
                     relative={m: _finite(v) for m, v in a.relative.items()})
        arms.append(d)
    return {"by": list(comparison.by), "baseline": dict(zip(comparison.by, comparison.baseline)),
            "split": comparison.split, "metrics": list(comparison.metrics), "arms": arms,
            "interval": "95 %: percentile bootstrap of the mean; fall rate: Wilson"}


def _finite(v):
    return float(v) if v is not None and math.isfinite(v) else None


def parse_value(text: str, name: str, rows: list, *, option: str = "--baseline"):
    """The value of column `name` that `text` names (true/false for flags, a number for numbers, else the
    string), checked against the values the runs hold; ValueError naming the option, the column, the text
    and the values."""
    ok = [r for r in rows if r.get("status") == "ok"]
    check_columns(ok, [name], option)
    values = sorted({r.get(name) for r in ok}, key=str)
    for v in values:
        if isinstance(v, bool):
            if text.lower() == str(v).lower():
                return v
        elif isinstance(v, (int, float)):
            try:
                if float(text) == float(v):
                    return v
            except ValueError:
                pass
        elif text == str(v):
            return v
    raise ValueError(f"{option} {name}={text}: not a value of {name} in the runs; values: "
                     f"{', '.join(value_text(v) for v in values)}")
