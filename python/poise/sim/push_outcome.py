"""What a standing run's log says about each of its pushes: the fall indicators' verdicts shortly after the
push, and the foot-tilting strategy's figures (Active Control of Under-actuated Foot Tilting for Humanoid
Push Recovery, §IV: tilt angle and rate, time on the edge, back to flat feet).

A verdict is "fall" when the indicator predicts one at any tick from the push's start to PREDICTION_DELAY
after its end: the energy indicator's E > 0 (eqs. 1–5 over the support edge the CoM heads to), the capture
point's margin < 0 (outside the support polygon). Both come from the controller's own (estimated) state.
"""
from __future__ import annotations

import numpy as np

PREDICTION_DELAY = 0.1  # [s] after the push's end: the verdict is read within it


def push_outcomes(arrays: dict, pushes, delay: float = PREDICTION_DELAY) -> list:
    """One dict per push from a run's log arrays (`_core.closed_loop_log_arrays`): the verdicts
    (energy_predicts_fall, capture_point_predicts_fall, prediction_delay_s), the extremes they were read from
    (energy_max_J [J], capture_point_margin_min_m [m]) and, if the feet tilted after the
    push, tilt_max_deg, tilt_rate_max_deg_per_s, time_on_edge_s, flat_again_after_s (from the push's end to
    flat feet; None if still tilting at the run's end)."""
    t = np.asarray(arrays["time"], float)
    energy = np.asarray(arrays["energy"], float)
    margin = np.asarray(arrays["capture_point"], float)[2]
    tilt = np.asarray(arrays["foot_tilt"], float)
    dt = float(t[1] - t[0]) if t.size > 1 else 0.0
    out = []
    for i, p in enumerate(pushes):
        end = p.start + p.duration
        # the window ends at the next push's start at the latest: each verdict is about its own push
        stop = min([end + delay] + [q.start for q in pushes[i + 1:] if q.start > p.start])
        window = (t >= p.start) & (t <= stop)
        row = {"energy_predicts_fall": bool(np.any(energy[window] > 0.0)),
               "capture_point_predicts_fall": bool(np.any(margin[window] < 0.0)),
               "prediction_delay_s": delay,
               # how close each verdict came to the other answer
               "energy_max_J": float(energy[window].max()) if window.any() else None,
               "capture_point_margin_min_m": float(margin[window].min()) if window.any() else None}
        after = t >= p.start
        on_edge = after & (tilt[0] != 0.0)
        if on_edge.any():
            theta = np.where(on_edge, 0.5 * (tilt[1] + tilt[2]), np.nan)
            rate = np.gradient(np.nan_to_num(theta), dt) if t.size > 1 else np.zeros_like(theta)
            rate = np.where(on_edge & np.roll(on_edge, 1) & np.roll(on_edge, -1), rate, np.nan)
            last = int(np.flatnonzero(on_edge)[-1])
            row.update({
                "tilt_max_deg": float(np.degrees(np.nanmax(np.maximum(tilt[1], tilt[2])[on_edge]))),
                "tilt_rate_max_deg_per_s": float(np.degrees(np.nanmax(rate))) if np.isfinite(rate).any() else 0.0,
                "time_on_edge_s": float(on_edge.sum() * dt),
                "flat_again_after_s": None if last == t.size - 1 else float(t[last] + dt - end),
            })
        out.append(row)
    return out


def confusion(trials, verdict: str) -> dict:
    """The verdict `verdict` ("energy_predicts_fall" | "capture_point_predicts_fall") of each trial against its
    outcome: {"predicted_fell", "predicted_survived", "missed_fall", "false_alarm", "trials", "accuracy"}
    (predicted_fell: a fall predicted that happened; missed_fall: a fall not predicted). Trials without the
    verdict (replica-rule trials) are left out."""
    rows = [(bool(t[verdict]), not bool(t["survived"])) for t in trials if verdict in t]
    n = len(rows)
    tp = sum(p and f for p, f in rows)
    tn = sum(not p and not f for p, f in rows)
    fp = sum(p and not f for p, f in rows)
    fn = sum(f and not p for p, f in rows)
    return {"predicted_fell": tp, "predicted_survived": tn, "false_alarm": fp, "missed_fall": fn, "trials": n,
            "accuracy": (tp + tn) / n if n else None}


def predictor_report(result: dict) -> dict:
    """Both verdicts' confusion over every single-run trial of a bench push search result (one seed or many)."""
    trials = list(result.get("trials", []))
    for s in result.get("per_seed", []):
        trials += s.get("trials", [])
    return {"prediction_delay_s": PREDICTION_DELAY,
            "energy": confusion(trials, "energy_predicts_fall"),
            "capture_point": confusion(trials, "capture_point_predicts_fall")}
