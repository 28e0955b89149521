"""The MuJoCo test harness: the C++ controller in closed loop with the simulated
closed-chain robot (all per-tick work in C++), summaries, logs and plots."""
from .stand import StandResult, parse_push, run_stand

__all__ = ["StandResult", "parse_push", "run_stand"]
