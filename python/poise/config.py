"""Controller configuration from YAML: gains, weights, limits, friction, thresholds.

    cfg = poise.config.load_config("my.yaml", robot.actuator_names)   # → BalanceControllerConfig

The file is a (partial) mapping onto `poise.BalanceControllerConfig` and its
nested objects (`wbc:`, `wbc.sole:`, `wbc.ankles:` (a list of 2), `ekf:`,
`ekf.contact:` …), applied over the robot's defaults
(`poise.load_robot(robot).balance_controller_config(actuator_names)`: poise's
defaults derived from the robot, then its robot file's `controller:` section). The mapping
is walked generically over the bound attributes, so a field added in C++ is
configurable without touching this module. At load time:

* every key must exist — an unknown key names its dotted path, the valid keys
  and the closest one;
* every value must have the default's type: bool, int (not a float), float
  (an int is accepted), str, a list of numbers of the default's shape (vectors,
  matrices), a list of the default's length (lists of objects), a list of
  any length of the default's element type (lists of names or numbers);
* then the C++ `validate()` runs (the field, the value and the valid range),
  and the error is re-raised with the file name and the dotted YAML path.

`poise export-config --out FILE` writes the full defaults (`export_defaults`)
for a user to edit. Robot-description fields (the actuator order, the ankle
geometry) are not configuration: they come from the robot and the simulator.
"""
from __future__ import annotations

import difflib
import math
import pathlib
import re

import numpy as np

#: fields of BalanceControllerConfig that describe the robot, not the controller
NOT_CONFIGURABLE = {"actuator_names": "the actuator order comes from the robot / simulator",
                    "ankle_geometry": "the ankle geometry comes from the robot description"}
_CPP_PREFIX = {"BalanceControllerConfig.": "", "WbcConfig.": "wbc.", "EkfConfig.": "ekf."}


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
    """A config object as plain YAML-able data (dicts, lists, floats, ints, bools, strs)."""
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


def export_defaults(path, actuator_names=None, robot="pa45") -> dict:
    """Writes the robot's full default configuration as YAML to `path`; returns the data."""
    import yaml

    from .robots import load_robot

    robot = load_robot(robot)
    data = to_data(defaults(actuator_names, robot))
    header = (f"# poise BalanceControllerConfig — {robot.name} defaults (poise export-config).\n"
              "# Edit and pass with --config FILE; any subset of these keys may be given.\n"
              "# Units: SI (N, m, s, rad); every field: the documentation's configuration reference.\n")
    pathlib.Path(path).write_text(header + yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=100))
    return data


# ---- from YAML (load) -----------------------------------------------------------------------

def _type_name(v) -> str:
    if isinstance(v, bool):
        return "bool"
    if isinstance(v, (int, np.integer)):
        return "int"
    if isinstance(v, (float, np.floating)):
        return "float"
    if isinstance(v, str):
        return "str"
    if isinstance(v, np.ndarray):
        return f"list of numbers, shape {list(v.shape)}"
    if isinstance(v, (list, tuple)):
        return f"list of {len(v)}"
    if isinstance(v, dict):
        return "mapping"
    if v is None:
        return "null"
    return type(v).__name__


def _coerce(default, value, path: str):
    """`value` (from YAML) converted to the type of `default`, or ConfigError naming `path`."""
    def bad(expected):
        return ConfigError(f"{path} = {value!r}: expected {expected}, got {_type_name(value)}")

    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise bad("a bool (true / false)")
        return value
    if isinstance(default, (int, np.integer)):
        if isinstance(value, bool) or not isinstance(value, int):
            raise bad("an int")
        return value
    if isinstance(default, (float, np.floating)):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise bad("a number (float)")
        return float(value)
    if isinstance(default, str):
        if not isinstance(value, str):
            raise bad("a str")
        return value
    if _is_enum(default):
        members = type(default).__members__
        if not isinstance(value, str) or value not in members:
            raise bad(f"one of {', '.join(members)}")
        return members[value]
    if isinstance(default, np.ndarray):
        try:
            arr = np.array(value, dtype=float)
        except (TypeError, ValueError):
            raise bad(f"a list of numbers of shape {list(default.shape)}") from None
        if arr.shape != default.shape or any(isinstance(x, bool) for x in np.ravel(np.array(value, dtype=object))):
            raise bad(f"a list of numbers of shape {list(default.shape)}")
        return arr
    if isinstance(default, (list, tuple)):
        if default and _is_object(default[0]):  # objects (ankles, knees): one entry per default object
            if not isinstance(value, list) or len(value) != len(default):
                raise bad(f"a list of {len(default)}")
            return [_coerce(d, v, f"{path}[{i}]") for i, (d, v) in enumerate(zip(default, value))]
        if not isinstance(value, list):  # names, numbers: any length, the default's element type
            raise bad("a list")
        proto = default[0] if default else ""
        return [_coerce(proto, v, f"{path}[{i}]") for i, v in enumerate(value)]
    if _is_object(default):
        if not isinstance(value, dict):
            raise bad(f"a mapping with keys {', '.join(_fields(default))}")
        return apply_mapping(default, value, path)
    raise ConfigError(f"{path}: fields of type {type(default).__name__} are not configurable")


def apply_mapping(obj, mapping: dict, path: str = ""):
    """Applies `mapping` onto the pybind11 object `obj` (in place, read-modify-write of nested
    members, which pybind11 returns as copies) and returns obj."""
    valid = _fields(obj)
    if not path:
        valid = [n for n in valid if n not in NOT_CONFIGURABLE]
    for key, value in mapping.items():
        dotted = f"{path}.{key}" if path else str(key)
        if not path and key in NOT_CONFIGURABLE:
            raise ConfigError(f"{dotted}: not configurable ({NOT_CONFIGURABLE[key]})")
        if key not in valid:
            close = difflib.get_close_matches(str(key), valid, n=1)
            hint = f" (did you mean {'.'.join(filter(None, [path, close[0]]))}?)" if close else ""
            raise ConfigError(f"{dotted}: unknown key{hint}; valid keys{' of ' + path if path else ''}: {', '.join(valid)}")
        sub = getattr(obj, key)  # a copy for nested structs / lists / arrays
        setattr(obj, key, _coerce(sub, value, dotted))
    return obj


def _dotted_cpp_message(msg: str) -> str:
    """'WbcConfig.friction = …' → 'wbc.friction = …' (the YAML path), keeping the C++ text."""
    for prefix, dotted in _CPP_PREFIX.items():
        m = re.match(re.escape(prefix) + r"([A-Za-z_][\w\[\]\.]*)", msg)
        if m:
            return dotted + msg[len(prefix):]
    return msg


def load_config(path, actuator_names=None, robot="pa45"):
    """BalanceControllerConfig = the robot's defaults + the YAML file at `path` (see the module doc).

    Raises ConfigError (a ValueError) naming the file, the dotted field, the value and what is valid."""
    import yaml

    path = pathlib.Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read ({exc.strerror})") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML ({exc})") from None
    cfg = defaults(actuator_names, robot)
    if data is None:
        return cfg
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping of BalanceControllerConfig fields at the top, got {_type_name(data)}")
    try:
        apply_mapping(cfg, data)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None
    for name, value in _walk_floats(cfg):
        if not math.isfinite(value):
            raise ConfigError(f"{path}: {name} = {value}: expected a finite number")
    try:
        cfg.validate()
    except ValueError as exc:
        raise ConfigError(f"{path}: {_dotted_cpp_message(str(exc))}") from None
    return cfg


def _walk_floats(obj, path: str = ""):
    """(dotted name, value) of every float field (NaN / inf are never valid configuration)."""
    for n in _fields(obj):
        if not path and n in NOT_CONFIGURABLE:
            continue
        v = getattr(obj, n)
        dotted = f"{path}.{n}" if path else n
        if isinstance(v, float):
            yield dotted, v
        elif isinstance(v, np.ndarray) and v.dtype.kind == "f":
            for x in v.ravel():
                yield dotted, float(x)
        elif isinstance(v, (list, tuple)):
            for i, e in enumerate(v):
                if _is_object(e):
                    yield from _walk_floats(e, f"{dotted}[{i}]")
        elif _is_object(v):
            yield from _walk_floats(v, dotted)
