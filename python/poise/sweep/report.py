"""`DIR/report.html`: a sweep's report, one self-contained HTML file (plots inline as PNG, no scripts, no links
out), so it opens in any browser and travels as one attachment.

Sections: the sweep (counts, wall time, runs per minute), the fall rate against each varied parameter (with a
95 % Wilson interval per bar), the distributions of the ZMP tracking error and of the push limits where the
scenario measures them, and the error rows with their parameters.
"""
from __future__ import annotations

import base64
import html
import io
import math
import re

import numpy as np

from .spec import PARAMETERS, SweepSpec

#: at most this many bars per parameter: a numeric parameter with more distinct values is binned in quantiles,
#: √n bins of n runs (a handful of runs per bin, so each bar's rate means something)
MAX_BARS = 10
ZMP_ERROR = re.compile(r"^zmp_err_(max|rms)_[xy]_mm$")
PUSH_LIMITS = ("max_impulse_Ns", "first_fall_Ns")


#: figures a run measures that the report also plots the fall rate against: name → (unit, meaning)
MEASURED = {"push_step_fraction": ("", "where in the step a walking push started, measured from the run's gait "
                                       "(0: the swing foot's lift-off, then touchdown, 1: the next lift-off)")}


def wilson_interval(k: int, n: int, z: float = 1.96) -> tuple:
    """95 % interval of a rate k / n (Wilson score), (low, high); it holds k / n also where round-off would
    put a bound a hair inside it (k = 0 or k = n)."""
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (min(max(0.0, c - h), p), max(min(1.0, c + h), p))


def fall_rate_groups(rows: list, name: str) -> list:
    """[(label, falls, runs)] of the ok rows grouped by parameter `name` (quantile bins past MAX_BARS values)."""
    ok = [r for r in rows if r["status"] == "ok" and r.get("fell") is not None and _known(r.get(name))]
    values = [r[name] for r in ok]
    distinct = sorted(set(values), key=lambda v: (str(type(v)), v))
    numeric = PARAMETERS[name].kind in ("number", "integer") if name in PARAMETERS else True
    if not numeric or len(distinct) <= MAX_BARS:
        return [(_label(v), sum(1 for r in ok if r[name] == v and r["fell"]), sum(1 for r in ok if r[name] == v))
                for v in distinct]
    bins = max(2, min(MAX_BARS, round(math.sqrt(len(values)))))
    edges = np.unique(np.quantile(values, np.linspace(0, 1, bins + 1)))
    out = []
    for i, (lo, hi) in enumerate(zip(edges[:-1], edges[1:])):
        last = i == len(edges) - 2
        inside = [r for r in ok if lo <= r[name] < hi or (last and r[name] == hi)]
        out.append((f"{lo:.3g}–{hi:.3g}", sum(1 for r in inside if r["fell"]), len(inside)))
    return out


def _known(v) -> bool:
    """A value to group by: not missing, and not NaN (a measured figure the run did not have)."""
    return v is not None and not (isinstance(v, float) and math.isnan(v))


def _label(v) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v).lower() if isinstance(v, bool) else str(v)


def _png(fig) -> str:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=80)
    plt.close(fig)
    return f'<img alt="" src="data:image/png;base64,{base64.b64encode(buf.getvalue()).decode()}">'


def _fall_rate_plot(rows: list, name: str) -> str:
    import matplotlib.pyplot as plt

    groups = fall_rate_groups(rows, name)
    labels = [g[0] for g in groups]
    rate = np.array([k / n if n else math.nan for _, k, n in groups])
    ci = np.array([wilson_interval(k, n) for _, k, n in groups]).reshape(-1, 2)
    fig, ax = plt.subplots(figsize=(5.5, 3.2), constrained_layout=True)
    x = np.arange(len(groups))
    ax.bar(x, rate, color="tab:red", alpha=0.7)
    ax.errorbar(x, rate, yerr=[rate - ci[:, 0], ci[:, 1] - rate], fmt="none", color="k", capsize=3, lw=1)
    for xi, (_, k, n) in zip(x, groups):
        ax.annotate(f"{k}/{n}", (xi, 1.02), ha="center", fontsize=8, annotation_clip=False)
    ax.set_xticks(x, labels, rotation=30 if len(labels) > 5 else 0, fontsize=8)
    ax.set_ylim(0, 1.1)
    unit = PARAMETERS[name].unit if name in PARAMETERS else MEASURED[name][0]
    ax.set_xlabel(f"{name}" + (f" [{unit}]" if unit else ""))
    ax.set_ylabel("fall rate")
    return _png(fig)


def _histograms(rows: list, columns: list, unit: str) -> str:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 3.2), constrained_layout=True)
    for c in columns:
        v = np.array([r[c] for r in rows if r["status"] == "ok" and r.get(c) is not None], float)
        v = v[np.isfinite(v)]
        if v.size:
            ax.hist(v, bins=min(30, max(5, v.size // 2)), alpha=0.5, label=f"{c} (median {np.median(v):.3g})")
    ax.set_xlabel(unit)
    ax.set_ylabel("runs")
    ax.legend(fontsize=8)
    return _png(fig)


def _table(header: list, body: list) -> str:
    head = "".join(f"<th>{html.escape(str(h))}</th>" for h in header)
    rows = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>" for r in body)
    return f"<table><tr>{head}</tr>{rows}</table>"


def report_html(spec: SweepSpec, rows: list, result: dict) -> str:
    """The report's HTML text."""
    import matplotlib
    matplotlib.use("Agg")

    parts = [f"<h1>poise sweep: {html.escape(spec.scenario)} on {html.escape(str(spec.robot))}</h1>",
             f"<p>spec <code>{html.escape(spec.path)}</code> (digest {spec.digest()}), sampling {spec.sampling}"
             + (f", {spec.replicas} replicas, survived when ≥ {spec.quorum} survive" if spec.replicas > 1 else "")
             + "</p>"]
    rpm = result.get("runs_per_minute")
    parts.append(_table(["runs", "finished", "ok", "fell", "errors", "backend", "wall [s]", "runs per minute"],
                        [[result["runs"], result["finished"], result["ok"], result["fell"], result["errors"],
                          result["backend"], f"{result['wall_s']:.1f}", f"{rpm:.2f}" if rpm else "—"]]))
    varied = spec.varied()
    if varied:
        parts.append("<h2>Parameters</h2>")
        parts.append(_table(["parameter", "unit", "values", "meaning"],
                            [[n, PARAMETERS[n].unit or "—", _describe(spec.parameters[n]), PARAMETERS[n].doc]
                             for n in varied]))
    has_fell = any(r["status"] == "ok" and r.get("fell") is not None for r in rows)
    if has_fell and varied:
        parts.append("<h2>Fall rate against each parameter</h2><p>Bars: falls / runs; whiskers: 95 % Wilson "
                     "interval.</p>")
        parts.extend(_fall_rate_plot(rows, n) for n in varied)
    for name, (_, doc) in MEASURED.items():
        if has_fell and any(r["status"] == "ok" and _known(r.get(name)) for r in rows):
            parts.append(f"<h2>Fall rate against {html.escape(name)}</h2><p>{html.escape(doc)}</p>")
            parts.append(_fall_rate_plot(rows, name))
    if any(r.get("fell_single") is not None for r in rows):
        ok = [r for r in rows if r["status"] == "ok"]
        parts.append("<h2>Replica rule against the single run</h2>")
        parts.append(_table(["rule", "fall rate"],
                            [[f"≥ {spec.quorum} of {spec.replicas} replicas survive",
                              f"{sum(bool(r['fell']) for r in ok)}/{len(ok)}"],
                             ["the single run (replica 0)", f"{sum(bool(r['fell_single']) for r in ok)}/{len(ok)}"]]))
    zmp = sorted({c for r in rows for c in r if ZMP_ERROR.match(c)})
    if zmp:
        parts.append("<h2>ZMP tracking error</h2>")
        parts.append(_histograms(rows, zmp, "mm"))
    else:
        parts.append("<h2>ZMP tracking error</h2><p>Not measured by this scenario (the walk's summary has it).</p>")
    limits = [c for c in PUSH_LIMITS if any(c in r for r in rows)]
    if limits:
        parts.append("<h2>Push limits</h2>")
        parts.append(_histograms(rows, limits, "N·s"))
    errors = [r for r in rows if r["status"] == "error"]
    if errors:
        parts.append("<h2>Errors</h2>")
        parts.append(_table(["run", *varied, "error"],
                            [[r["run_id"], *(_label(r[n]) for n in varied), r["error"].splitlines()[0]]
                             for r in errors]))
    style = ("body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}"
             "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 8px;"
             "font-size:90%}img{margin:4px}")
    return (f"<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>poise sweep {html.escape(spec.scenario)}"
            f"</title><style>{style}</style></head><body>{''.join(parts)}</body></html>")


def _describe(p: tuple) -> str:
    if p[0] == "values":
        return ", ".join(_label(v) for v in p[1])
    if p[0] == "range":
        return f"{p[1]:g} … {p[2]:g}" + (f" ({p[3]} steps)" if p[3] else " (uniform)")
    return _label(p[1])


def write_report(path, spec: SweepSpec, rows: list, result: dict) -> None:
    path.write_text(report_html(spec, rows, result))
