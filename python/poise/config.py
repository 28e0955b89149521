"""Controller configuration from YAML: gains, weights, limits, friction, thresholds.

    cfg = poise.config.load_config("my.yaml", robot.actuator_names)   # → BalanceControllerConfig

The file is a (partial) mapping onto `poise.BalanceControllerConfig` and its
nested objects (`wbc:`, `wbc.sole:`, `wbc.ankles:` (a list of 2), `ekf:`,
`ekf.contact:` …), applied over the robot's defaults
(`poise.load_robot(robot).balance_controller_config(actuator_names)`: poise's
defaults derived from the robot, then its robot file's `controller:` section).
Reading and writing are C++'s: the one YAML reader and writer that `poise_rt`
uses (`_core.controller_config_from_yaml` / `controller_config_to_yaml`, over
each configuration struct's field list), so a field added to a C++ field list
is configurable, exported, bound and documented without touching this module.
At load time:

* every key must exist — an unknown key names its dotted path, the valid keys
  and the closest one;
* every value must have the field's type: bool, int (not a float), float
  (an int is accepted), str, one of an enum's names, a list of numbers of the
  field's shape (vectors, matrices), a list of the field's length (fixed lists
  of objects, read entry by entry over the defaults), a list of any length
  (lists of names, of objects);
* then the C++ `validate()` runs (the field, the value and the valid range).

Every error is a ConfigError naming the file, the dotted YAML path, the value
and what was expected.

`poise export-config --out FILE` writes the full defaults (`export_defaults`)
for a user to edit. Robot-description fields (the actuator order, the ankle
geometry) are not configuration: they come from the robot and the simulator.
"""
from __future__ import annotations

import pathlib

import numpy as np

#: fields of BalanceControllerConfig that describe the robot, not the controller
NOT_CONFIGURABLE = {"actuator_names": "the actuator order comes from the robot / simulator",
                    "ankle_geometry": "the ankle geometry comes from the robot description"}


class ConfigError(ValueError):
    """A configuration file is invalid; the message names the file, the dotted field, the value and what is valid."""


def _fields(obj) -> list:
    """Bound read/write attributes of a pybind11 object (its `def_readwrite` / `def_property` fields)."""
    cls = type(obj)
    return [n for n in dir(cls) if not n.startswith("_") and isinstance(getattr(cls, n, None), property)
            and getattr(cls, n).fset is not None]


def _is_enum(value) -> bool:
    """A pybind11 enum value (written and read as its name)."""
    return hasattr(type(value), "__members__") and not isinstance(value, (bool, int, float, str))


def _is_object(value) -> bool:
    return bool(_fields(value)) if not isinstance(value, (bool, int, float, str, list, tuple, np.ndarray)) else False


def defaults(actuator_names=None, robot="pa45"):
    """The robot's default BalanceControllerConfig (validated); robot: a name, a robot.yaml or a Robot."""
    from .robots import load_robot

    return load_robot(robot).balance_controller_config(actuator_names)


# ---- to plain data (export) ----------------------------------------------------------------

def to_data(obj, *, top: bool = True):
    """A config object as plain YAML-able data (dicts, lists, floats, ints, bools, strs). A
    BalanceControllerConfig goes through the C++ writer (its configurable fields); other bound objects are
    walked over their attributes."""
    from ._core import BalanceControllerConfig

    if isinstance(obj, BalanceControllerConfig) and top:
        import yaml

        from ._core import controller_config_to_yaml

        return yaml.safe_load(controller_config_to_yaml(obj))
    if isinstance(obj, bool):
        return obj
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj)
    if isinstance(obj, str):
        return obj
    if _is_enum(obj):
        return obj.name
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (list, tuple)):
        return [to_data(v, top=False) for v in obj]
    if _is_object(obj):
        return {n: to_data(getattr(obj, n), top=False) for n in _fields(obj) if not (top and n in NOT_CONFIGURABLE)}
    raise TypeError(f"cannot represent {type(obj).__name__} in YAML")


def to_yaml(cfg) -> str:
    """A BalanceControllerConfig's configurable fields as YAML (the C++ writer: what load_config reads)."""
    from ._core import controller_config_to_yaml

    return controller_config_to_yaml(cfg)


def export_defaults(path, actuator_names=None, robot="pa45") -> dict:
    """Writes the robot's full default configuration as YAML to `path` (the C++ writer); returns the data."""
    import yaml

    from .robots import load_robot

    robot = load_robot(robot)
    text = to_yaml(defaults(actuator_names, robot))
    header = (f"# poise BalanceControllerConfig — {robot.name} defaults (poise export-config).\n"
              "# Edit and pass with --config FILE; any subset of these keys may be given.\n"
              "# Units: SI (N, m, s, rad); every field: the documentation's configuration reference.\n")
    pathlib.Path(path).write_text(header + text)
    return yaml.safe_load(text)


# ---- from YAML (load) -----------------------------------------------------------------------

def read_yaml(cfg, text: str, origin: str, *, path: str = "", validate: bool = True):
    """A copy of BalanceControllerConfig `cfg` with the YAML mapping `text` read over it (the C++ reader), then
    validated. origin: the file named in messages; path: the mapping's dotted prefix ("" or "controller").
    Raises ConfigError "<origin>: <path.field> = <value>: expected <what>"."""
    from ._core import controller_config_from_yaml

    try:
        return controller_config_from_yaml(text, str(origin), cfg, path, validate)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None


def read_mapping(cfg, mapping: dict, origin: str, *, path: str = "", validate: bool = True):
    """read_yaml for a mapping already parsed from YAML (a robot file's `controller:` section)."""
    import yaml

    return read_yaml(cfg, yaml.safe_dump(mapping or {}, sort_keys=False), origin, path=path, validate=validate)


def load_config(path, actuator_names=None, robot="pa45"):
    """BalanceControllerConfig = the robot's defaults + the YAML file at `path` (see the module doc).

    Raises ConfigError (a ValueError) naming the file, the dotted field, the value and what is valid."""
    path = pathlib.Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read ({exc.strerror})") from None
    return read_yaml(defaults(actuator_names, robot), text, str(path))
