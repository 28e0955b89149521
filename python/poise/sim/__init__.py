"""The MuJoCo test harness: the C++ controller in closed loop with the simulated
closed-chain robot (all per-tick work in C++), summaries, Parquet logs, plots
and headless videos."""
from .log import read_log, read_log_metadata
from .stand import StandResult, parse_push, run_stand

__all__ = ["StandResult", "parse_push", "read_log", "read_log_metadata", "run_stand"]
