"""poise.rt — the real-time executable `poise_rt` from Python: where it is, its
configuration file (`write_rt_config`, `poise rt-config`) and its log
(`read_log`).

    poise rt-config --bus can_mit --out rt/          # rt/rt.yaml + pa45.urdf + pa45.mjcf
    poise virtual-robot --config rt/rt.yaml &        # the MuJoCo robot behind the bus
    poise_rt --config rt/rt.yaml --duration 60       # the controller, as on hardware
    poise rt command --port 47003 --vx 0.3 --for 10  # walk (Commander: the same from Python)
"""
from __future__ import annotations

import os
import pathlib
import sys

import numpy as np

from .._core import RT_FAULTS, RT_STATES
from .commander import Commander  # noqa: F401
from .config import write_rt_config  # noqa: F401

#: RtLoop states by their number in the log's `state` column (the C++ names, poise/rt/rt_loop.hpp)
STATES = tuple(RT_STATES)
#: fault bits of the log's `faults` column, bit i → name (the C++ names)
FAULTS = tuple(RT_FAULTS)


def executable() -> pathlib.Path:
    """Path of the compiled poise_rt (inside the installed package, or the build tree's python/poise/bin)."""
    import poise

    for d in poise.__path__:
        exe = pathlib.Path(d) / "bin" / "poise_rt"
        if exe.is_file() and os.access(exe, os.X_OK):
            return exe
    raise FileNotFoundError("poise_rt executable not found in " + ", ".join(f"{d}/bin" for d in poise.__path__) +
                            " (was poise built with its C++ executables? pip install . builds them)")


#: the flags the console script takes itself (the rest go to the executable): the configuration derived from a
#: robot file instead of --config (robot_rt_config)
ROBOT_FLAGS = {"--robot": None, "--bus": "can_mit", "--port": "47000"}


def _robot_config_args(args: list) -> list:
    """`--robot R [--bus B] [--port P]` → `--config <rt.yaml derived from R>` (with --clock bus: lockstep)."""
    if "--robot" not in args:
        return args
    values, rest, i = dict(ROBOT_FLAGS), [], 0
    while i < len(args):
        if args[i] in ROBOT_FLAGS:
            if i + 1 >= len(args):
                raise SystemExit(f"poise_rt: error: {args[i]} needs a value")
            values[args[i]] = args[i + 1]
            i += 2
        else:
            rest.append(args[i])
            i += 1
    if "--config" in rest:
        raise SystemExit("poise_rt: error: give --robot or --config, not both")
    from .config import robot_rt_config

    lockstep = "--clock" in rest and rest[rest.index("--clock") + 1:rest.index("--clock") + 2] == ["bus"]
    try:
        path = robot_rt_config(values["--robot"], bus=values["--bus"], port=int(values["--port"]), lockstep=lockstep)
    except (ValueError, OSError) as e:
        raise SystemExit(f"poise_rt: error: {e}")
    print(f"poise_rt: {values['--robot']} on {values['--bus']}: {path}", file=sys.stderr)
    return ["--config", str(path), *rest]


def main(argv=None) -> int:
    """Console script `poise_rt`: replaces this process by the C++ executable (signals go straight to it).
    `--robot ROBOT [--bus can_mit|ethercat] [--port P]` stands for the --config derived from that robot file."""
    exe = str(executable())
    args = _robot_config_args(list(sys.argv[1:] if argv is None else argv))
    os.execv(exe, [exe, *args])
    return 127  # not reached


def read_log(path) -> dict:
    """A poise_rt binary log (poise/rt/log_ring.hpp) as {column: numpy array}; `seq` gaps are dropped records.

    Adds `dropped` (records missing from the file, from the seq column)."""
    data = pathlib.Path(path).read_bytes()
    first = data.find(b"\n")
    second = data.find(b"\n", first + 1)
    magic = data[:first].decode().split()
    if len(magic) != 3 or magic[0] != "POISE_RT_LOG" or magic[1] != "1":
        raise ValueError(f"{path}: not a poise_rt log (header {data[:first][:40]!r})")
    ncols = int(magic[2])
    names = data[first + 1:second].decode().split(",")
    if len(names) != ncols:
        raise ValueError(f"{path}: header names {len(names)} columns, expected {ncols}")
    body = data[second + 1:]
    rows = len(body) // (8 * ncols)
    table = np.frombuffer(body[:rows * 8 * ncols], dtype="<f8").reshape(rows, ncols)
    out = {n: table[:, i].copy() for i, n in enumerate(names)}
    seq = out["seq"]
    out["dropped"] = int(seq[-1] + 1 - rows) if rows else 0
    return out
