"""The flexible-mode identification (poise.sim.flexible_mode): the FRF fit on a known system, the held robot's
mode identified from a sweep against the simulation model's linearization, and the refusals."""
import json
import math

import numpy as np
import pytest

from poise.cli import main
from poise.sim import flexible_mode as fm


def test_the_fit_recovers_a_known_mode_through_output_noise():
    # H(s) = k s / ((s² + 2ζω s + ω²)(s + p)): the held robot's shape, a rate out of an angle in
    dt, wn, zeta, p = 0.001, 2 * math.pi * 0.8, 0.07, 6.0
    t = np.arange(int(90 / dt)) * dt
    u = 1e-3 * fm.chirp(t, 0.4, 1.6, 60.0)
    f_all = np.fft.rfftfreq(len(u), dt)
    s = 2j * np.pi * f_all
    H_true = 40.0 * s * p / ((s ** 2 + 2 * zeta * wn * s + wn ** 2) * (s + p))
    y = np.fft.irfft(H_true * np.fft.rfft(u), len(u)) + np.random.default_rng(3).normal(0, 2e-3, len(u))
    f, H, U = fm.frequency_response(u, y, dt, (0.4, 1.6))
    band = (f >= 0.6 * 0.8) & (f <= 1.6 * 0.8)
    m = fm.fit_mode(f[band], H[band], U[band], near=0.8)
    assert m["frequency_hz"] == pytest.approx(0.8, rel=0.01)
    assert m["damping_ratio"] == pytest.approx(zeta, rel=0.05)
    # a lone real pole has no mode to report
    with pytest.raises(ValueError, match="no oscillatory"):
        fm.fit_mode(f, 1.0 / (2j * np.pi * f + 3.0), np.ones(len(f)), near=0.8, order=1)


def test_the_held_robots_mode_is_identified_within_ten_percent_of_the_models(tmp_path):
    out = tmp_path / "fm"
    assert main(["sim", "flexible-mode", "--robot", "pa45-position", "--axis", "roll", "--sweep", "30",
                 "--tail", "15", "--out", str(out)]) == 0
    r = json.loads((out / "mode.json").read_text())
    assert (out / "frf.png").stat().st_size > 10_000
    model, ident = r["model"], r["identified"]
    # the model's mode: the body swaying sideways on the legs' servo compliance, lightly damped
    assert 0.5 < model["frequency_hz"] < 3.0 and 0.05 < model["damping_ratio"] < 0.5
    assert abs(r["frequency_error"]) < 0.03 and abs(r["damping_error"]) < 0.10
    assert r["linear"] and r["gyro_noise_rad_s"] == pytest.approx(0.002, rel=0.1)
    assert r["zoom_band_hz"][0] < ident["frequency_hz"] < r["zoom_band_hz"][1]


def test_a_torque_robot_and_bad_arguments_are_refused(capsys):
    with pytest.raises(ValueError, match="drive is 'torque'.*drive: position"):
        fm.run_flexible_mode("pa45")
    with pytest.raises(ValueError, match="axis 'yaw'"):
        fm.run_flexible_mode("pa45-position", "yaw")
    with pytest.raises(ValueError, match="amplitude = -0.001"):
        fm.run_flexible_mode("pa45-position", amplitude=-1e-3)
    assert main(["sim", "flexible-mode", "--robot", "pa45-flexible", "--out", "/tmp/unused"]) == 2
    assert "actuators.drive is 'torque'" in capsys.readouterr().err
