"""A sweep's specification (`poise sweep SPEC.yaml`): load, validate, expand into runs.

    spec = load_spec("sweep.yaml")        # SpecError (a ValueError) names the file, the dotted field,
    runs = spec.runs()                    # the value and what was expected; [{parameter: value}, ...]

The format (docs/howto/sweep.md):

    scenario: push              # stand | push | push_limit | walk | rt_pair (SCENARIOS)
    robot: pa45                 # a built-in robot or a robot.yaml / its folder, relative to this file
    duration: 4.1               # simulated seconds per run (stand, walk; push: default the push + 3 s)
    timeout: 600                # wall seconds before a run is recorded as an error (default 600)
    sampling: grid              # grid: every combination; random: `samples` draws with `seed`
    replicas: 5                 # push, push_limit: replicas per impulse, ...
    quorum: 4                   # ... of which this many must survive (default ⌈0.8 replicas⌉)
    links: [torso]              # the MJCF bodies mass_scale / com_offset_* / inertia_scale act on (default all)
    config: my.yaml             # controller configuration over the robot's defaults (optional)
    search: {step: 1}           # push_limit: poise.sim.push.max_impulse's max_impulse / step / tolerance
    parameters:
      mass_scale: [0.85, 1.0, 1.15]          # a list: these values
      friction: {range: [0.5, 1.2], steps: 3}  # a range: grid → `steps` evenly spaced, random → uniform
      noise_scale: 1.0                        # a single value: held for every run

Every parameter is listed in PARAMETERS (name, unit, scenarios, valid values); the ones not given take their
default, so every run's row carries every parameter of its scenario.
"""
from __future__ import annotations

import difflib
import hashlib
import itertools
import json
import math
import pathlib
from dataclasses import dataclass, field

import numpy as np

from ..sim.strategy import STRATEGIES

#: scenario → what one run does
SCENARIOS = {
    "stand": "stand still for `duration` seconds",
    "push": "stand, pushed once at push_time for 0.1 s (push_impulse, push_direction); with replicas, the push "
            "counts as survived when `quorum` of the replicas survive",
    "push_limit": "the largest push survived (poise bench push's scan and bisection, with replicas)",
    "walk": "walk at `speed` for `duration` seconds (optionally pushed: push_impulse at push_time)",
    "rt_pair": "poise_rt against `poise virtual-robot` in lockstep over `bus` (UDP on 127.0.0.1) for `duration` "
               "seconds: standing, or walking at `speed` through the command channel; frames lost at "
               "`frame_loss`; optionally pushed (push_impulse at push_time, the robot's simulated time)",
}
ALL = tuple(SCENARIOS)
SIMULATED = ("stand", "push", "push_limit", "walk")  # in-process runs (the sensor model, the latency, the WBC)
DIRECTIONS = ("forward", "backward", "left", "right")
GRID, RANDOM = "grid", "random"


class SpecError(ValueError):
    """A sweep specification is invalid: the message names the file, the dotted field, the value and what was
    expected."""


@dataclass(frozen=True)
class Parameter:
    """One thing a sweep varies. kind: number, integer, choice (one of `choices`) or flag (true / false)."""
    name: str
    kind: str
    unit: str
    doc: str
    scenarios: tuple = ALL
    low: float = -math.inf          # valid range (numbers, integers)
    high: float = math.inf
    low_open: bool = False          # low itself invalid
    choices: tuple = ()

    def expected(self) -> str:
        if self.kind == "flag":
            return "true or false"
        if self.kind == "choice":
            return "one of " + ", ".join(self.choices)
        what = "an integer" if self.kind == "integer" else "a number"
        lo = "" if self.low == -math.inf else f"{'>' if self.low_open else '>='} {self.low:g}"
        hi = "" if self.high == math.inf else f"<= {self.high:g}"
        bounds = " and ".join(b for b in (lo, hi) if b)
        return f"{what}{' ' + bounds if bounds else ''}" + (f" [{self.unit}]" if self.unit else "")

    def normal(self, v):
        """A valid value in its kind's type (numbers as float, integers as int), so a Parquet column has one."""
        return float(v) if self.kind == "number" else int(v) if self.kind == "integer" else v

    def valid(self, v) -> bool:
        if self.kind == "flag":
            return isinstance(v, bool)
        if self.kind == "choice":
            return v in self.choices
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            return False
        if self.kind == "integer" and not float(v).is_integer():
            return False
        return (v > self.low if self.low_open else v >= self.low) and v <= self.high


_LINKS = "of the perturbed links (`links`, default every link with mass), in the simulated robot only"
#: every parameter a sweep can vary
PARAMETERS = {p.name: p for p in (
    Parameter("mass_scale", "number", "", f"factor on the mass {_LINKS}; their inertia scales with it",
              low=0.0, low_open=True, high=10.0),
    Parameter("com_offset_x", "number", "m", f"shift of the centre of mass {_LINKS}, along the link frame's x"),
    Parameter("com_offset_y", "number", "m", f"the same along y"),
    Parameter("com_offset_z", "number", "m", f"the same along z"),
    Parameter("inertia_scale", "number", "", f"factor on the rotational inertia {_LINKS}, beyond mass_scale",
              low=0.0, low_open=True, high=10.0),
    Parameter("friction", "number", "", "sliding friction of the soles on the floor, simulated robot only "
              "(default: the robot's)", low=0.0, low_open=True, high=10.0),
    Parameter("torque_limit_scale", "number", "", "factor on every actuator's torque limit, simulated robot only",
              low=0.0, low_open=True, high=10.0),
    Parameter("noise_scale", "number", "", "factor on every sensor noise's standard deviation (0: ideal sensors)",
              SIMULATED, low=0.0, high=100.0),
    Parameter("latency_ms", "number", "ms", "sensor-to-command latency, rounded to the simulation's tick",
              SIMULATED, low=0.0),
    Parameter("noise_seed", "integer", "", "the sensor noise's seed (rt_pair: the virtual robot's frame-loss seed)",
              low=0),
    Parameter("momentum_coordination", "flag", "", "momentum coordination on (true) or off (false: damping only)"),
    Parameter("angular_momentum_weight_scale", "number", "", "factor on the WBC's angular-momentum task weight, "
              "the one it runs with (wbc.w_angular_momentum; momentum.wbc_angular_momentum_weight while momentum "
              "coordination is on); 0: the task off", SIMULATED, low=0.0, high=100.0),
    Parameter("strategy", "choice", "", "the standing push-recovery strategy (poise.sim.strategy: which recovery "
              "modes are armed); configured: the configuration's own", ("stand", "push", "push_limit"),
              choices=("configured", *STRATEGIES)),
    Parameter("push_impulse", "number", "N·s", "the pelvis push's impulse (a 0.1 s push)", ("push", "walk", "rt_pair"),
              low=0.0),
    Parameter("push_direction", "choice", "", "the push's direction", ("push", "push_limit", "walk", "rt_pair"),
              choices=DIRECTIONS),
    Parameter("push_time", "number", "s", "the push's start (default: poise bench push's)", ("push", "walk", "rt_pair"),
              low=0.0),
    Parameter("speed", "number", "m/s", "the forward speed command (rt_pair: 0 stands)", ("walk", "rt_pair")),
    Parameter("bus", "choice", "", "the field bus poise_rt and the virtual robot talk over", ("rt_pair",),
              choices=("can_mit", "ethercat")),
    Parameter("frame_loss", "number", "", "share of frames lost at random, both directions (the virtual robot's "
              "--loss)", ("rt_pair",), low=0.0, high=0.5),
)}
REQUIRED = {"push": ("push_impulse",), "walk": ("speed",)}
KNOWN_TOP = ("scenario", "robot", "duration", "timeout", "sampling", "samples", "seed", "replicas", "quorum",
             "links", "config", "search", "parameters")
SEARCH_KEYS = ("max_impulse", "step", "tolerance")
LINK_PARAMETERS = ("mass_scale", "com_offset_x", "com_offset_y", "com_offset_z", "inertia_scale")
DEFAULT_TIMEOUT_S = 600.0


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep specification. parameters: name → ("fixed", value) | ("values", [v, ...]) |
    ("range", low, high, steps) (steps None for random sampling and integers)."""
    path: str
    scenario: str
    robot: str
    duration: float | None
    timeout: float
    sampling: str
    samples: int
    seed: int
    replicas: int
    quorum: int
    links: tuple
    config: str | None
    search: dict
    parameters: dict
    defaults: dict = field(default_factory=dict)

    def varied(self) -> list:
        """Names of the parameters that change between runs, in the file's order."""
        return [n for n, p in self.parameters.items() if p[0] != "fixed"]

    def runs(self) -> list:
        """Every run's parameters ({name: value}, each scenario parameter set), in a fixed order."""
        names = [n for n, p in PARAMETERS.items() if self.scenario in p.scenarios]
        fixed = dict(self.defaults)
        fixed.update({n: p[1] for n, p in self.parameters.items() if p[0] == "fixed"})
        varied = self.varied()
        if self.sampling == GRID:
            axes = [self._grid_values(n) for n in varied]
            combos = itertools.product(*axes) if axes else [()]
            draws = [dict(zip(varied, c)) for c in combos]
        else:
            rng = np.random.default_rng(self.seed)
            draws = [{n: self._draw(n, rng) for n in varied} for _ in range(self.samples)]
        return [{n: {**fixed, **d}[n] for n in names} for d in draws]

    def _grid_values(self, name: str) -> list:
        p = self.parameters[name]
        if p[0] == "values":
            return list(p[1])
        _, low, high, steps = p
        if PARAMETERS[name].kind == "integer":
            return list(range(int(low), int(high) + 1))
        return [float(v) for v in np.linspace(low, high, steps)]

    def _draw(self, name: str, rng):
        p = self.parameters[name]
        if p[0] == "values":
            v = p[1][int(rng.integers(len(p[1])))]
            return v
        _, low, high, _ = p
        if PARAMETERS[name].kind == "integer":
            return int(rng.integers(int(low), int(high) + 1))
        return float(rng.uniform(low, high))

    def digest(self) -> str:
        """A hash of everything that decides the runs and their results (not the path, not the timeout): a
        resumed sweep must be the same sweep."""
        keep = {k: v for k, v in self.__dict__.items() if k not in ("path", "timeout")}
        return hashlib.sha1(json.dumps(keep, sort_keys=True, default=str).encode()).hexdigest()[:16]

    def duration_of(self, run: dict) -> float | None:
        """Simulated seconds of a run: `duration`, or for a push the push plus poise bench push's settling time."""
        if self.duration is not None or self.scenario != "push":
            return self.duration
        from ..sim import push
        return run["push_time"] + push.PUSH_DURATION + push.SETTLE_AFTER


class _Reader:
    def __init__(self, path: pathlib.Path):
        self.path = path

    def fail(self, dotted: str, value, expected: str):
        raise SpecError(f"{self.path}: {dotted} = {value!r}: expected {expected}")

    def unknown(self, dotted: str, key, known):
        close = difflib.get_close_matches(str(key), list(known), n=1)
        hint = f" (did you mean {close[0]}?)" if close else ""
        where = f"{dotted}.{key}" if dotted else str(key)
        raise SpecError(f"{self.path}: {where}: unknown field{hint}; valid: {', '.join(known)}")

    def mapping(self, data, dotted: str, known) -> dict:
        if not isinstance(data, dict):
            self.fail(dotted or "(the file)", data, "a mapping")
        for key in data:
            if key not in known:
                self.unknown(dotted, key, known)
        return data

    def number(self, data: dict, key: str, *, low: float, low_open: bool = True, default=None, integer=False):
        if key not in data:
            return default
        v = data[key]
        ok = not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v)
        ok = ok and (v > low if low_open else v >= low) and (not integer or float(v).is_integer())
        if not ok:
            self.fail(key, v, f"{'an integer' if integer else 'a number'} {'>' if low_open else '>='} {low:g}")
        return int(v) if integer else float(v)


def load_spec(path) -> SweepSpec:
    """The validated SweepSpec of a YAML file (SpecError naming the file, the dotted field, the value and what
    was expected)."""
    import yaml

    path = pathlib.Path(path)
    if not path.is_file():
        raise SpecError(f"{path}: no such file (expected a sweep specification, YAML)")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise SpecError(f"{path}: not valid YAML ({exc})") from None
    return parse_spec(data, path)


def parse_spec(data, path) -> SweepSpec:
    """A SweepSpec from the YAML's data; `path` names the file in errors and anchors relative paths."""
    path = pathlib.Path(path)
    r = _Reader(path)
    data = r.mapping(data if data is not None else {}, "", KNOWN_TOP)
    scenario = data.get("scenario")
    if scenario not in SCENARIOS:
        r.fail("scenario", scenario, "one of " + ", ".join(SCENARIOS))
    robot_name, robot = _robot(r, data, path)

    sampling = data.get("sampling", GRID)
    if sampling not in (GRID, RANDOM):
        r.fail("sampling", sampling, f"{GRID} or {RANDOM}")
    samples = r.number(data, "samples", low=1, low_open=False, integer=True)
    if sampling == RANDOM and samples is None:
        raise SpecError(f"{path}: samples: missing (expected the number of runs to draw with sampling: random)")
    if sampling == GRID and samples is not None:
        r.fail("samples", samples, "nothing with sampling: grid (the grid's size is the product of the values)")
    seed = r.number(data, "seed", low=0, low_open=False, integer=True, default=0)

    duration = r.number(data, "duration", low=0.0)
    if scenario == "rt_pair" and "config" in data:
        r.fail("config", data["config"], "nothing: an rt_pair run's controller is poise rt-config's for the robot")
    if scenario in ("stand", "walk", "rt_pair") and duration is None:
        raise SpecError(f"{path}: duration: missing (expected the simulated seconds of a {scenario} run, > 0)")
    if scenario == "push_limit" and duration is not None:
        r.fail("duration", duration, "nothing for push_limit (each trial runs poise bench push's 4.1 s)")
    timeout = r.number(data, "timeout", low=0.0, default=DEFAULT_TIMEOUT_S)

    pushed = scenario in ("push", "push_limit")
    replicas = r.number(data, "replicas", low=1, low_open=False, integer=True, default=1)
    if replicas != 1 and not pushed:
        r.fail("replicas", replicas, "nothing: replicas are for the push and push_limit scenarios")
    quorum = r.number(data, "quorum", low=1, low_open=False, integer=True, default=math.ceil(0.8 * replicas))
    if quorum > replicas:
        r.fail("quorum", quorum, f"at most replicas ({replicas})")

    search = r.mapping(data.get("search", {}), "search", SEARCH_KEYS)
    if search and scenario != "push_limit":
        r.fail("search", search, "nothing: the search settings are for the push_limit scenario")
    search = {k: r.number(search, k, low=0.0) for k in search}
    search = {("high" if k == "max_impulse" else k): v for k, v in search.items()}  # max_impulse()'s names

    links = data.get("links", [])
    if not isinstance(links, list) or not all(isinstance(x, str) and x for x in links):
        r.fail("links", links, "a list of link (MJCF body) names")
    if links:
        from .perturbation import massive_bodies
        valid = massive_bodies(robot)
        for i, name in enumerate(links):
            if name not in valid:
                close = difflib.get_close_matches(name, valid, n=1)
                hint = f" (did you mean {close[0]}?)" if close else ""
                r.fail(f"links[{i}]", name, f"a body with mass of {robot.name}'s simulation model{hint}")

    config = _config(r, data, path, robot)
    defaults = parameter_defaults(robot, scenario)
    params = _parameters(r, data.get("parameters", {}), scenario, sampling, robot)
    for name in REQUIRED.get(scenario, ()):
        if name not in params:
            raise SpecError(f"{path}: parameters.{name}: missing (the {scenario} scenario needs it: "
                            f"{PARAMETERS[name].expected()})")
    _check_push_times(r, scenario, duration, params, defaults)
    return SweepSpec(str(path), scenario, robot_name, duration, timeout, sampling, samples or 0, seed, replicas,
                     quorum, tuple(links), config, search, params, defaults)


def _robot(r: _Reader, data: dict, path: pathlib.Path) -> tuple:
    """(the robot as the runs name it, its Robot): a path relative to the spec, else a built-in name."""
    from ..robots import RobotFileError, load_robot

    name = data.get("robot", "pa45")
    if not isinstance(name, str) or not name:
        r.fail("robot", name, "a built-in robot or a robot.yaml path")
    local = (path.parent / name)
    resolved = str(local.resolve()) if local.exists() else name
    try:
        return resolved, load_robot(resolved)
    except RobotFileError as exc:
        raise SpecError(f"{path}: robot = {name!r}: {exc}") from None


def _config(r: _Reader, data: dict, path: pathlib.Path, robot) -> str | None:
    if "config" not in data:
        return None
    from ..config import ConfigError, load_config

    name = data["config"]
    if not isinstance(name, str) or not (path.parent / name).is_file():
        r.fail("config", name, f"a controller configuration YAML relative to {path.parent}")
    resolved = str((path.parent / name).resolve())
    try:
        load_config(resolved, robot=robot)
    except ConfigError as exc:
        raise SpecError(f"{path}: config = {name!r}: {exc}") from None
    return resolved


def parameter_defaults(robot, scenario: str) -> dict:
    """Each parameter's value when the spec does not give it (some derived from the robot)."""
    from ..sim import push
    from .perturbation import sole_friction

    d = {"mass_scale": 1.0, "com_offset_x": 0.0, "com_offset_y": 0.0, "com_offset_z": 0.0, "inertia_scale": 1.0,
         "friction": sole_friction(robot), "torque_limit_scale": 1.0, "noise_scale": 1.0, "latency_ms": 0.0,
         "noise_seed": 1, "momentum_coordination": True, "angular_momentum_weight_scale": 1.0, "push_impulse": 0.0, "push_direction": DIRECTIONS[0],
         "push_time": push.PUSH_START, "speed": 0.0, "strategy": "configured", "bus": "can_mit", "frame_loss": 0.0}
    return {n: v for n, v in d.items() if scenario in PARAMETERS[n].scenarios}


def _parameters(r: _Reader, data, scenario: str, sampling: str, robot) -> dict:
    data = r.mapping(data, "parameters", PARAMETERS)
    out = {}
    tick_ms = 1e3 * robot.sim_timestep
    for name, value in data.items():
        p = PARAMETERS[name]
        dotted = f"parameters.{name}"
        if scenario not in p.scenarios:
            raise SpecError(f"{r.path}: {dotted}: not a parameter of the {scenario} scenario (it is for "
                            f"{', '.join(p.scenarios)})")
        check = p
        if name == "latency_ms":  # MujocoRobotOptions holds at most 1000 ticks of latency
            check = Parameter(p.name, p.kind, p.unit, p.doc, p.scenarios, 0.0, 1000 * tick_ms)
        if isinstance(value, list):
            if not value:
                r.fail(dotted, value, "a non-empty list of values")
            for i, v in enumerate(value):
                if not check.valid(v):
                    r.fail(f"{dotted}[{i}]", v, check.expected())
            out[name] = ("values", tuple(p.normal(v) for v in value))
        elif isinstance(value, dict):
            out[name] = _range(r, dotted, value, check, sampling)
        else:
            if not check.valid(value):
                r.fail(dotted, value, check.expected() + ", a list of values or {range: [min, max]"
                       + (", steps: N}" if sampling == GRID else "}"))
            out[name] = ("fixed", p.normal(value))
    return out


def _range(r: _Reader, dotted: str, value: dict, p: Parameter, sampling: str) -> tuple:
    if p.kind not in ("number", "integer"):
        r.fail(dotted, value, f"a value or a list of values ({p.expected()}): a range is for numbers")
    value = r.mapping(value, dotted, ("range", "steps"))
    rng = value.get("range")
    if not (isinstance(rng, list) and len(rng) == 2 and all(p.valid(v) for v in rng)):
        r.fail(f"{dotted}.range", rng, f"[min, max], each {p.expected()}")
    low, high = (p.normal(v) for v in rng)
    if not low < high:
        r.fail(f"{dotted}.range", rng, "[min, max] with min < max")
    steps = value.get("steps")
    if sampling == RANDOM or p.kind == "integer":
        if steps is not None:
            why = ("draws are uniform in the range" if sampling == RANDOM else "an integer range is every integer "
                   "in it")
            r.fail(f"{dotted}.steps", steps, f"nothing ({why})")
        return ("range", low, high, None)
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 2:
        r.fail(f"{dotted}.steps", steps, "an integer >= 2 (grid sampling: the number of evenly spaced values)")
    return ("range", float(low), float(high), steps)


def _check_push_times(r: _Reader, scenario: str, duration, params: dict, defaults: dict) -> None:
    """A push must end within the run."""
    if scenario not in ("push", "walk", "rt_pair") or duration is None or "push_impulse" not in params:
        return
    from ..sim import push

    p = params.get("push_time", ("fixed", defaults["push_time"]))
    latest = max(p[1]) if p[0] == "values" else (p[2] if p[0] == "range" else p[1])
    if latest + push.PUSH_DURATION > duration:
        r.fail("duration", duration, f"> the latest push's end ({latest:g} s + {push.PUSH_DURATION:g} s)")
