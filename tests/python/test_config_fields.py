"""The bound C++ reader / writer of the controller configuration and the field table (the C++ field lists):
write → read is the identity, errors name the file and the dotted field, the table lists every field that the
writer writes, with its type, range, unit, default and doc, and the bindings carry the unit and range."""
import re

import pytest
import yaml

from poise import _core, config, rt
from poise.robots import pa45


def _leaves(data, path=""):
    """Dotted paths of the scalar / list leaves of YAML data (lists of mappings as `key[]`)."""
    for k, v in data.items():
        p = f"{path}.{k}" if path else k
        if isinstance(v, dict):
            yield from _leaves(v, p)
        elif isinstance(v, list) and v and isinstance(v[0], dict):
            yield from _leaves(v[0], p + "[]")
        else:
            yield p


def test_write_then_read_gives_the_same_configuration():
    cfg = pa45().balance_controller_config()
    text = _core.controller_config_to_yaml(cfg)
    assert "actuator_names" not in text and "ankle_geometry" not in text
    back = _core.controller_config_from_yaml(text, "written.yaml", _core.BalanceControllerConfig(), "", False)
    assert _core.controller_config_to_yaml(back) == text
    assert back.wbc.knees[1].flexion_at_zero == cfg.wbc.knees[1].flexion_at_zero  # bit for bit
    assert config.to_data(back) == config.to_data(cfg) == yaml.safe_load(text)


def test_the_reader_overrides_only_the_given_keys_and_names_its_errors():
    base = pa45().balance_controller_config()
    c = _core.controller_config_from_yaml("wbc: {friction: 0.5, ankles: [{}, {motor_torque_max: 40}]}", "f.yaml", base)
    assert c.wbc.friction == 0.5 and c.wbc.ankles[1].motor_torque_max == 40.0
    assert c.wbc.ankles[1].roll_joint == base.wbc.ankles[1].roll_joint and c.wbc.kp_com == base.wbc.kp_com
    with pytest.raises(ValueError, match=r"^f\.yaml: controller\.wbc\.friction = -1: expected a finite value > 0$"):
        _core.controller_config_from_yaml("wbc: {friction: -1}", "f.yaml", base, "controller")
    with pytest.raises(ValueError, match=r"^f\.yaml: wbc\.kp_comm: unknown key, .*did you mean 'kp_com'\?"):
        _core.controller_config_from_yaml("wbc: {kp_comm: 1}", "f.yaml", base)
    with pytest.raises(ValueError, match=r"^f\.yaml: momentum\.horizon = 2: expected in \(0, 1\] s$"):
        _core.controller_config_from_yaml("momentum: {horizon: 2}", "f.yaml", base)


def test_the_field_table_lists_every_written_field():
    cfg = pa45().balance_controller_config()
    rows = _core.config_fields(cfg)
    leaves = {r["path"]: r for r in rows if not r["type"].endswith(("mapping", "mappings"))}
    assert set(leaves) == set(_leaves(yaml.safe_load(_core.controller_config_to_yaml(cfg))))
    for r in rows:
        assert set(r) == {"path", "type", "range", "unit", "default", "doc"} and r["doc"], r
    f = leaves["wbc.friction"]
    assert (f["type"], f["range"], f["default"]) == ("float", "> 0", repr(cfg.wbc.friction))
    assert leaves["ekf.contact.dwell_ticks"]["type"] == "int" and leaves["dt"]["unit"] == "s"
    assert leaves["wbc.ankles[].kind"]["type"] == "parallel | serial"
    # the struct defaults differ from pa45's where pa45 tunes them
    struct = {r["path"]: r["default"] for r in _core.config_fields(_core.BalanceControllerConfig())}
    assert struct["wbc.knee_lambda"] != leaves["wbc.knee_lambda"]["default"]
    for table in (_core.config_fields(_core.WalkingReferenceConfig()), _core.config_fields(_core.LipmMpcConfig()),
                  _core.rt_section_fields()):
        assert len(table) > 10 and all(r["doc"] for r in table)


def test_bound_attributes_carry_the_unit_and_range_of_the_list():
    assert re.search(r"\[N\]; range > 0", _core.WbcConfig.max_normal_force.__doc__)
    assert "range (0, 1]" in _core.PushRecoveryConfig.engage_time.__doc__
    assert "range [1, 10000]" in _core.ContactDetectorConfig.dwell_ticks.__doc__
    assert "[m/s²]" in _core.LipmMpcConfig.gravity.__doc__


def test_the_rt_state_and_fault_names_are_the_cpp_ones():
    assert rt.STATES == tuple(_core.RT_STATES) and rt.STATES[0] == "enabling" and {"disabled", "walking"} <= set(rt.STATES)
    assert rt.FAULTS == tuple(_core.RT_FAULTS) and rt.FAULTS[0] == "watchdog" and len(rt.FAULTS) == 8


@pytest.mark.parametrize("bus", ["can_mit", "ethercat"])
def test_the_rt_table_lists_every_key_of_a_written_rt_file(tmp_path, bus):
    """Every key `poise rt-config` writes is a row of the poise_rt table (or of the controller's, the MPC's and
    the walking references' tables), with a doc; the reader refuses any other key, naming the valid ones."""
    table = {r["path"]: r for r in _core.rt_section_fields()}
    assert {"robot.urdf", "bus.kind", "bus.can.motors[].limits.t_max", "bus.ethercat.drives[].scaling.rated_torque",
            "walking.scheduler.period", "commands.schedule[].vx", "safety.watchdog_timeout"} <= set(table)
    assert table["bus.kind"]["type"] == "can_mit | ethercat" and table["bus.ethercat.mode"]["type"] == "cst | csp | csv"
    assert table["bus.can.motors[].can_id"]["range"] == "[1, 255]"
    assert all(r["doc"] for r in table.values())
    data = yaml.safe_load(rt.write_rt_config(tmp_path, bus=bus).read_text())
    named = {p for p, r in table.items() if r["type"].startswith("mapping of")}  # {name: value} leaves

    def leaves(d, path=""):
        for k, v in d.items():
            p = f"{path}.{k}" if path else k
            if p in ("controller", "walking.mpc", "walking.reference"):
                continue  # their own tables
            if isinstance(v, dict) and p not in named:
                yield from leaves(v, p)
            elif isinstance(v, list) and v and isinstance(v[0], dict):
                yield from leaves(v[0], p + "[]")
            else:
                yield p
    written = set(leaves(data))
    assert written and written <= set(table), written - set(table)
    data["bus"]["can" if bus == "can_mit" else "ethercat"]["read_timeout"] = 5
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ValueError, match=r"bad\.yaml: bus\.(can|ethercat)\.read_timeout: unknown key.*read_timeout_us"):
        _core.load_rt_config(str(path))
