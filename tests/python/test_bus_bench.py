"""The field-bus timing loops behind bench/run.py bus.* (poise._bench):
shapes, every exchange answered on loopback, and argument errors."""
import numpy as np
import pytest

import poise._bench


@pytest.mark.parametrize("threaded", [False, True])
def test_can_udp_roundtrip(threaded):
    d = poise._bench.time_can_udp_roundtrip(3, 50, threaded)
    assert d["frames_per_tick"] == 2 * 3 + 6
    for key in ("per_motor", "per_tick"):
        t = d[key]
        assert t.shape == (50,)
        assert np.all(np.isfinite(t)) and np.all(t > 0), key  # NaN would mark a lost reply
    with pytest.raises(ValueError, match="motors in 1..24"):
        poise._bench.time_can_udp_roundtrip(25, 10)


@pytest.mark.parametrize("threaded", [False, True])
def test_ethercat_udp_cycle(threaded):
    d = poise._bench.time_ethercat_udp_cycle(4, 50, threaded)
    assert d["slaves"] == 4 + 3
    assert d["image_bytes"] == 4 * (19 + 15) + 3 * 28
    assert d["all_enabled"]
    t = d["per_cycle"]
    assert t.shape == (50,) and np.all(np.isfinite(t)) and np.all(t > 0)
    with pytest.raises(ValueError, match="samples must be >= 1"):
        poise._bench.time_ethercat_udp_cycle(4, 0)
