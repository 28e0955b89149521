"""`DIR/runs.parquet`: one row per finished run (ok or error), rewritten as runs finish, so an interrupted sweep
resumes from it.

Columns: run_id, status ("ok" / "error"), error (the message of an error row), the run's parameters, the
summary's figures (runner.summary_figures), fell, wall_s [s], started_at [s since the epoch], robot_file. The
schema metadata (key `poise_sweep`) holds the spec's digest, so a resumed sweep is checked to be the same sweep,
and each parameter's unit.
"""
from __future__ import annotations

import json
import os
import pathlib

RUNS = "runs.parquet"
FIRST = ("run_id", "status", "error")
LAST = ("wall_s", "started_at", "robot_file")


class SweepMismatch(ValueError):
    """The output folder holds the runs of another sweep."""


def read_rows(path: pathlib.Path) -> tuple:
    """(rows as dicts, metadata) of a runs.parquet; ([], {}) when there is none yet."""
    import pyarrow.parquet as pq

    if not path.is_file():
        return [], {}
    table = pq.read_table(path)
    meta = json.loads((table.schema.metadata or {}).get(b"poise_sweep", b"{}"))
    return table.to_pylist(), meta


def write_rows(path: pathlib.Path, rows: list, metadata: dict) -> None:
    """Writes every row (the union of their columns, missing values null) atomically: a reader or an
    interruption sees the old file or the new one, never half of one."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    names = []
    for row in rows:
        names.extend(k for k in row if k not in names)
    order = [n for n in FIRST if n in names] + [n for n in names if n not in FIRST + LAST] + \
        [n for n in LAST if n in names]
    rows = sorted(rows, key=lambda r: r["run_id"])
    columns = {n: pa.array([r.get(n) for r in rows]) for n in order}
    table = pa.table(columns).replace_schema_metadata({"poise_sweep": json.dumps(metadata)})
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    pq.write_table(table, tmp, compression="zstd")
    os.replace(tmp, path)


def finished_ids(rows: list, *, retry_errors: bool = False) -> set:
    """run_ids a resumed sweep does not run again (error rows too, unless retry_errors)."""
    return {r["run_id"] for r in rows if r["status"] == "ok" or not retry_errors}
