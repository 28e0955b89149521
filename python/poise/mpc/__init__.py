"""poise.mpc — the LIPM MPC scheduled from Python (simulation).

The C++ LipmMpc is solved every `period` seconds from the tick's MpcRequest
(the estimated CoM state, the foot holding the ZMP and the time τ until it
moves — never ground truth); the plan goes to the 1 kHz tick through the
PlanMailbox, the same interface the real-time executable's MPC thread uses.
Walking commands (forward, lateral, yaw rate; start, stop) change at run time.
"""
from .scheduler import MpcScheduler, WalkCommand

__all__ = ["MpcScheduler", "WalkCommand"]
