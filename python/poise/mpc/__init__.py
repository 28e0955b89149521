"""poise.mpc — the LIPM MPC scheduled between chunks of the simulation.

The C++ MpcScheduler (the one poise_rt runs on its MPC thread) solves the
LipmMpc every `period` seconds from the tick's MpcRequest (the estimated CoM
state, the foot holding the ZMP and the time τ until it moves — never ground
truth); the plan goes to the 1 kHz tick through the PlanMailbox.
Walking commands (forward, lateral, yaw rate; start, stop) change at run time.
"""
from .scheduler import MpcScheduler, WalkCommand

__all__ = ["MpcScheduler", "WalkCommand"]
