"""Where a sweep's runs execute: a pool of local worker processes (the default), or a Ray cluster.

Both take runner.Task objects and yield one row per task as the runs finish, in any order. A run that raises is
an error row (error_row: its parameters, the exception); a run that kills its worker (a crash in C++) or
outlives the timeout is an error row too, its worker replaced, and the sweep goes on.

    pool = ProcessPool(workers=2, timeout=600)
    for row in pool.rows(tasks): ...

The runner is a module-level function of a Task (runner.run_one unless a caller gives another), so it can be
sent to another process by reference.
"""
from __future__ import annotations

import collections
import os
import signal
import time
import traceback

from .runner import Task, run_one

# One run is one single-threaded simulation: BLAS threads in each worker would only compete for the cores.
SINGLE_THREADED = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def error_row(task: Task, error: str, started: float | None = None) -> dict:
    """The row of a run that did not finish: its parameters and what went wrong."""
    now = time.time()
    return {"run_id": task.run_id, "status": "error", "error": error, "started_at": started or now,
            "wall_s": now - started if started else None, **task.params}


def _guarded(runner, task: Task) -> dict:
    """runner(task), or the error row of its exception (the last lines of the traceback)."""
    started = time.time()
    try:
        return runner(task)
    except Exception as exc:  # the run's failure, not the worker's: recorded, the sweep goes on
        tail = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__)[-3:]).strip()
        return error_row(task, f"{type(exc).__name__}: {exc}\n{tail}", started)


def _serve(conn, runner) -> None:
    """A pool worker: runs tasks from `conn` until it receives None or the parent goes away."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    while True:
        try:
            task = conn.recv()
        except EOFError:
            return
        if task is None:
            return
        try:
            conn.send(_guarded(runner, task))
        except (BrokenPipeError, EOFError):
            return


class ProcessPool:
    """`workers` local processes (default: every core), each running one task at a time."""

    def __init__(self, workers: int | None = None, timeout: float = 600.0, runner=run_one):
        if workers is not None and workers < 1:
            raise ValueError(f"workers = {workers}: expected >= 1")
        self.workers = workers or os.cpu_count() or 1
        self.timeout = timeout
        self.runner = runner
        self.name = f"process pool ({self.workers} workers)"

    def _start(self, ctx):
        parent, child = ctx.Pipe()
        proc = ctx.Process(target=_serve, args=(child, self.runner), daemon=True)
        saved = {k: os.environ.get(k) for k in SINGLE_THREADED}
        os.environ.update(SINGLE_THREADED)
        try:
            proc.start()
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
        child.close()
        return proc, parent

    def rows(self, tasks):
        """Yields each task's row as it finishes. Closing the generator (or an exception in the caller) stops
        every worker."""
        import multiprocessing as mp
        from multiprocessing.connection import wait

        ctx = mp.get_context("spawn")  # a fresh interpreter: no state forked from the caller's threads
        pending = collections.deque(tasks)
        idle = []
        busy = {}    # conn → (proc, task, started)
        try:
            while pending or busy:
                while pending and len(busy) < self.workers:
                    proc, conn = idle.pop() if idle else self._start(ctx)
                    if not proc.is_alive():  # it died after its last row: its task is recorded, replace it
                        conn.close()
                        proc, conn = self._start(ctx)
                    task = pending.popleft()
                    conn.send(task)
                    busy[conn] = (proc, task, time.time())
                deadline = min(s for _, _, s in busy.values()) + self.timeout
                sentinels = {proc.sentinel: conn for conn, (proc, _, _) in busy.items()}
                ready = wait(list(busy) + list(sentinels), timeout=max(0.0, deadline - time.time()))
                for conn in [r for r in ready if r in busy]:
                    proc, task, started = busy[conn]
                    try:
                        row = conn.recv()
                    except EOFError:  # died mid-send: handled with the sentinels below
                        continue
                    del busy[conn]
                    idle.append((proc, conn))
                    yield row
                for s in [r for r in ready if r in sentinels]:
                    conn = sentinels[s]
                    if conn not in busy:
                        continue
                    proc, task, started = busy.pop(conn)
                    proc.join()
                    conn.close()
                    yield error_row(task, f"the run's worker died (exit code {proc.exitcode}): a crash in the "
                                          f"simulation or the controller", started)
                now = time.time()
                for conn in [c for c, (_, _, s) in busy.items() if now - s >= self.timeout]:
                    proc, task, started = busy.pop(conn)
                    proc.kill()
                    proc.join()
                    conn.close()
                    yield error_row(task, f"timed out after {self.timeout:g} s (the worker was stopped)", started)
        finally:
            for proc, conn in idle:
                try:
                    conn.send(None)
                except (BrokenPipeError, OSError):
                    pass
            for conn, (proc, _, _) in busy.items():
                proc.kill()
            for proc, conn in idle + [(p, c) for c, (p, _, _) in busy.items()]:
                proc.join(timeout=5)
                if proc.is_alive():
                    proc.kill()
                    proc.join()
                conn.close()

    def close(self) -> None:
        """Nothing to release: rows() stops its workers when it ends."""


def _ray_task(runner, task: Task) -> dict:
    return _guarded(runner, task)


class RayCluster:
    """Runs on a Ray cluster: ray.init(address) (None: a local instance over this machine's cores, started for
    the sweep). As many runs in flight as the cluster has CPUs, so a run's wall time starts when it is sent."""

    def __init__(self, address: str | None = None, timeout: float = 600.0, runner=run_one,
                 num_cpus: int | None = None):
        import ray

        env = dict(SINGLE_THREADED)
        if address is None:  # a local instance runs this interpreter's poise, found where this one finds it
            import sys
            env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p)
        ray.init(address=address, num_cpus=num_cpus if address is None else None, include_dashboard=False,
                 log_to_driver=False, configure_logging=False, runtime_env={"env_vars": env})
        self._ray = ray
        self.workers = max(1, int(ray.cluster_resources().get("CPU", 1)))
        self.timeout = timeout
        self.runner = runner
        self._remote = ray.remote(max_retries=0, num_cpus=1)(_ray_task)
        self.name = f"Ray ({address or 'local instance'}, {self.workers} CPUs)"

    def rows(self, tasks):
        ray = self._ray
        pending = collections.deque(tasks)
        flight = {}   # ObjectRef → (task, started)
        try:
            while pending or flight:
                while pending and len(flight) < self.workers:
                    task = pending.popleft()
                    flight[self._remote.remote(self.runner, task)] = (task, time.time())
                deadline = min(s for _, s in flight.values()) + self.timeout
                done, _ = ray.wait(list(flight), num_returns=1, timeout=max(0.0, deadline - time.time()))
                for ref in done:
                    task, started = flight.pop(ref)
                    try:
                        yield ray.get(ref)
                    except ray.exceptions.RayError as exc:  # the worker died: a crash in C++
                        yield error_row(task, f"the run's Ray worker failed: {type(exc).__name__}: "
                                              f"{str(exc).splitlines()[0] if str(exc) else ''}", started)
                now = time.time()
                for ref in [r for r, (_, s) in flight.items() if now - s >= self.timeout]:
                    task, started = flight.pop(ref)
                    ray.cancel(ref, force=True)
                    yield error_row(task, f"timed out after {self.timeout:g} s (the Ray task was cancelled)", started)
        finally:
            for ref in flight:
                ray.cancel(ref, force=True)

    def close(self) -> None:
        self._ray.shutdown()
