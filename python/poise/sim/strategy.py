"""Standing push-recovery strategies by name (`--strategy` of `poise sim stand` and `poise bench push`).

Each names which of the standing controller's recovery modes are armed over the configuration; the torso
attitude law stays on in all of them:

- ``ankle``: neither: the feet stay flat, the CoP within the soles (the WBC's ankle strategy alone);
- ``hip``: the hip strategy (``push_recovery``: the WBC's weights blended toward the torso's rotation while the
  capture point is at the support polygon's edge);
- ``tilt``: active foot tilting (``foot_tilt``: both feet pivot on their toe or heel edge, the CoM law's
  impedance scheduled, the virtual stoppers; Active Control of Under-actuated Foot Tilting for Humanoid Push
  Recovery, §III);
- ``auto``: both armed; the controller engages each from its indicators (the capture point and the energy
  fall indicator): tilting when the capture point leaves over the soles' front or back, the hip strategy
  whenever the capture point reaches the polygon's edge.
"""
from __future__ import annotations

STRATEGIES = ("ankle", "hip", "tilt", "auto")
_ARMED = {"ankle": (False, False), "hip": (True, False), "tilt": (False, True), "auto": (True, True)}


def apply_strategy(cfg, strategy: str | None):
    """Arms `strategy`'s recovery modes in the BalanceControllerConfig `cfg` (in place, and returned);
    None leaves the configuration's own choice."""
    if strategy is None:
        return cfg
    if strategy not in _ARMED:
        raise ValueError(f"strategy {strategy!r}: expected one of {', '.join(STRATEGIES)}")
    hip, tilt = _ARMED[strategy]
    pr, ft = cfg.push_recovery, cfg.foot_tilt
    pr.enabled, ft.enabled = hip, tilt
    cfg.push_recovery, cfg.foot_tilt = pr, ft
    return cfg


def parse_strategies(text: str) -> list:
    """"hip,tilt" → ["hip", "tilt"]: distinct names of STRATEGIES (ValueError naming the bad one)."""
    names = [t.strip() for t in text.split(",") if t.strip()]
    bad = [n for n in names if n not in _ARMED]
    if not names or bad or len(set(names)) != len(names):
        raise ValueError(f"--strategy {text!r}: expected distinct names from {', '.join(STRATEGIES)}, comma-separated")
    return names
