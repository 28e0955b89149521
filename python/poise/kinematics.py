"""Kinematics helpers in pure Python (the ankle maths itself is in `poise._core`).

`kutzbach_grubler` is the mobility count the seed (000 §2) uses to argue that
the parallel ankle has two degrees of freedom.
"""
from __future__ import annotations

from typing import Iterable

__all__ = ["kutzbach_grubler"]


def kutzbach_grubler(d: int, n: int, p: int, joint_freedoms: Iterable[int], v: int = 0, xi: int = 0) -> int:
    """Mobility F = d (n − p − 1) + Σ f_i + v − ξ of a mechanism.

    d: dimension of the motion space (6 spatial, 3 planar); n: number of links
    INCLUDING the ground (fixed) link; p: number of joints; joint_freedoms: the
    p joint freedoms f_i (R = 1, U = 2, S = 3, ...); v: redundant (over-)
    constraints, added back; xi (ξ): passive/idle freedoms (e.g. a rod spinning
    about its own axis between two ball joints), removed.

    Our ankle (shank as ground, the universal joint split into its cross and
    two revolutes): links {shank, cross, foot, crank a, crank b, rod a, rod b},
    n = 7; joints {ankle pitch R, ankle roll R, crank a R, crank b R, rod-top U
    ×2, rod-bottom S ×2}, p = 8, Σf = 14, so F = 6(7 − 8 − 1) + 14 = 2. Counting
    the universal joint as one 2-DOF joint instead gives n = 6, p = 7, the same
    Σf and the same F = 2 (one link and one joint fewer).

    The seed states d = 6, n = 6, p = 7, v = 4, ξ = 0 and F = 2 without listing
    the f_i. Its n and p match the second count above, but then F = 2 requires
    Σf = 2 − 6(6 − 7 − 1) − 4 = 10, whereas a U–S rod design has Σf = 14 (and
    an S–S design Σf = 16 with ξ = 2 spinning rods). With Σf = 14 the seed's
    v = 4 would give F = 6; its numbers add up only with v = 0. We therefore
    read its "v = 4" as an inconsistency of the text, not of the mechanism.

    >>> kutzbach_grubler(6, 7, 8, [1, 1, 1, 1, 2, 2, 3, 3])
    2
    """
    freedoms = [int(f) for f in joint_freedoms]
    if len(freedoms) != p:
        raise ValueError(f"kutzbach_grubler: {len(freedoms)} joint freedoms given for p = {p} joints")
    if n < 1 or p < 0 or d not in (3, 6):
        raise ValueError(f"kutzbach_grubler: expected d in (3, 6), n >= 1 (incl. ground), p >= 0; got d={d}, n={n}, p={p}")
    if any(f < 1 or f > d for f in freedoms):
        raise ValueError(f"kutzbach_grubler: each joint freedom must be in 1..{d}, got {freedoms}")
    return d * (n - p - 1) + sum(freedoms) + v - xi
