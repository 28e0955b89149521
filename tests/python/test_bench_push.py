"""`poise bench push`: a scan then a bisection on the pelvis impulse, beside the analytic ankle-only bound."""
import json
import math

import pytest

from poise import cli
from poise.sim import push


def test_ankle_only_bound_is_m_omega_d_edge():
    b = push.ankle_only_bound("forward")
    assert b["d_edge_m"] == pytest.approx(0.14 - 0.02)       # toe − CoM offset
    assert b["impulse_Ns"] == pytest.approx(45.0 * math.sqrt(9.81 / 0.85) * 0.12, rel=1e-6)
    assert push.ankle_only_bound("backward")["d_edge_m"] == pytest.approx(0.08 + 0.02)


def test_scan_and_bisection_bracket_the_first_fall(capsys):
    assert cli.main(["bench", "push", "--direction", "backward", "--max-impulse", "24", "--step", "4",
                     "--tolerance", "1", "--no-noise"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert 0 < r["first_fall_Ns"] - r["max_impulse_Ns"] <= 1.0
    survived = {t["impulse_Ns"]: t["survived"] for t in r["trials"]}
    assert survived[r["max_impulse_Ns"]] is True and survived[r["first_fall_Ns"]] is False
    # every impulse tried below the result was survived (the scan's guarantee)
    assert all(ok for j, ok in survived.items() if j <= r["max_impulse_Ns"])
    scan = [t["impulse_Ns"] for t in r["trials"]][: int(r["first_fall_Ns"] // 4) + 1]
    assert scan == [4.0 * i for i in range(len(scan))]
    assert 0 < r["max_impulse_Ns"] < r["ankle_only_bound_Ns"] * 2


def test_bad_direction_and_bracket_are_rejected():
    with pytest.raises(ValueError, match="'up'"):
        push.max_impulse("up")
    with pytest.raises(ValueError, match="low < high"):
        push.max_impulse("left", low=5, high=1)
    with pytest.raises(ValueError, match="step 0"):
        push.max_impulse("left", step=0)
