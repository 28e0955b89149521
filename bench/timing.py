"""Shared statistics for bench/figures_*.py: medians and p99 from samples."""
from __future__ import annotations

import time

import numpy as np


def summarize_us(samples_us) -> dict:
    """median / p99 / n of per-call times given in microseconds."""
    a = np.asarray(samples_us, dtype=float)
    return {"median_us": round(float(np.median(a)), 4), "p99_us": round(float(np.percentile(a, 99)), 4), "n": int(a.size)}


def time_python_call(fn, samples: int = 2000, batch: int = 20) -> np.ndarray:
    """Per-call time [µs] of a Python callable, `samples` batches of `batch` calls."""
    out = np.empty(samples)
    for _ in range(50):
        fn()
    for i in range(samples):
        t0 = time.perf_counter_ns()
        for _ in range(batch):
            fn()
        out[i] = (time.perf_counter_ns() - t0) / batch / 1e3
    return out
