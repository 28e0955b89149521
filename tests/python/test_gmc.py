"""Global Motion Control as the source of the torque WBC's CoM and angular-momentum references
(controller.gmc, --gmc): it regulates the walk's spin, it is selected by the YAML switch and the flag, and a
bad field or a controller it cannot feed is refused naming it."""
import json

import pytest

from poise import cli, config
from poise.sim.stand import run_stand
from poise.sim.walk import run_walk


def test_it_halves_the_swing_legs_pitch_spin_while_walking():
    off = run_walk(0.48, 6.0, sensor_noise=False).summary
    on = run_walk(0.48, 6.0, sensor_noise=False, gmc=True).summary
    assert not off["fell"] and not on["fell"]
    assert on["gmc"] is True and off["gmc"] is False
    # the QP runs GMC's weights: the global motion above its other tasks
    assert on["com_weight"] > 10.0 * off["com_weight"]
    s_on, s_off = on["spin_dimensionless_components_max"], off["spin_dimensionless_components_max"]
    assert s_on[1] < 0.5 * s_off[1]                 # the pitch spin (measured 0.016 against 0.042)
    assert max(s_on) < 0.02
    e_on, e_off = on["angular_excursion_per_cycle_deg"], off["angular_excursion_per_cycle_deg"]
    assert e_on[0] < e_off[0] and e_on[2] < e_off[2]
    assert abs(on["speed_mps"] - off["speed_mps"]) < 0.02
    assert on["zmp_err_max_mm"][0] < 20.0


def test_the_yaml_switch_and_the_flag_select_it(tmp_path):
    on = tmp_path / "gmc.yaml"
    on.write_text("gmc:\n  enabled: true\n  pd: {translation_horizontal_damping: 1.2}\n")
    cfg = config.load_config(on)
    assert cfg.gmc.enabled and cfg.gmc.pd.translation_horizontal_damping == 1.2
    s = run_stand(0.5, config=on, sensor_noise=False).summary
    assert s["gmc"] is True and not s["fell"]
    out = tmp_path / "o"
    assert cli.main(["sim", "stand", "--gmc", "--duration", "0.5", "--no-noise", "--out", str(out)]) == 0
    assert json.loads((out / "summary.json").read_text())["gmc"] is True


@pytest.mark.parametrize("text, expected", [
    ("gmc: {potential: {edge_margin: 0}}", r"gmc\.potential\.edge_margin = 0: expected in \[1e-3, 10\]"),
    ("gmc: {pd: {rotation_horizontal_damping: -1}}", r"gmc\.pd\.rotation_horizontal_damping = -1"),
    ("gmc: {excursion_leak: .nan}", r"gmc\.excursion_leak = \.nan"),
    ("gmc: {wbc_com_wieght: 1}", r"gmc\.wbc_com_wieght: unknown key.*wbc_com_weight"),
])
def test_a_bad_field_is_refused_naming_it(tmp_path, text, expected):
    p = tmp_path / "bad.yaml"
    p.write_text(text)
    with pytest.raises(config.ConfigError, match=expected):
        config.load_config(p)


def test_it_is_refused_with_the_kinematic_controller(tmp_path, capsys):
    with pytest.raises(ValueError, match="gmc"):
        run_stand(0.1, robot="pa45-position", embedded_motion=True, gmc=True)
    assert cli.main(["sim", "stand", "--robot", "pa45-position", "--embedded-motion", "--gmc",
                     "--duration", "0.1", "--out", str(tmp_path / "o")]) == 2
    assert "gmc" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
