"""Runners for the sweep backends' tests, importable by their worker processes: a run that crashes its
worker, one that hangs, one that raises, the others real (poise.sweep.runner.run_one)."""
import os
import time

from poise.sweep.runner import run_one

CRASH, HANG, RAISE = 1, 2, 3


def faulty(task):
    if task.run_id == CRASH:
        os.abort()  # what a segfault in C++ looks like from the parent: the worker is gone
    if task.run_id == HANG:
        time.sleep(3600)
    if task.run_id == RAISE:
        raise ValueError("a run that raises")
    return run_one(task)
