"""A run as a replay: the simulated robot's MuJoCo model, its ground-truth qpos frames (qpos_frames.parquet,
30 per simulated second) and the playback clock that maps wall time to simulated time."""
from __future__ import annotations

import dataclasses

import numpy as np

from ..sim.log import qpos_frames, run_files, run_model_xml


@dataclasses.dataclass
class Replay:
    """A run's model and frames. times [s]: simulated time of each frame (frame k is qpos[k], model.nq wide)."""

    name: str
    model: object  # mujoco.MjModel
    times: np.ndarray
    qpos: np.ndarray
    fps: float

    @property
    def start(self) -> float:
        """Simulated time of the first frame [s]."""
        return float(self.times[0])

    @property
    def end(self) -> float:
        """Simulated time of the last frame [s]."""
        return float(self.times[-1])

    def frame_at(self, t: float) -> int:
        """Index of the frame shown at simulated time t [s]: the last frame at or before t (the first before
        the start, the last after the end)."""
        k = int(np.searchsorted(self.times, t, side="right")) - 1
        return min(max(k, 0), len(self.times) - 1)


def load_replay(run, robot=None) -> Replay:
    """The replay of a run folder of `poise sim stand / walk` (or its log.parquet). robot: the model when the
    log does not hold its MJCF (older logs). Raises FileNotFoundError / ValueError naming the file, the field,
    the value and what was expected."""
    import mujoco

    log_path, frames_path = run_files(run)
    if not frames_path.is_file():
        raise FileNotFoundError(f"{frames_path}: no such file (the run's ground-truth qpos frames, written by "
                                f"poise sim stand / walk next to log.parquet)")
    xml = run_model_xml(log_path, robot)
    try:
        model = mujoco.MjModel.from_xml_string(xml)
    except ValueError as exc:
        raise ValueError(f"{log_path}: the run's model (metadata 'mjcf' or its robot) does not load in MuJoCo: "
                         f"{exc}") from exc
    ticks, qpos, fps = qpos_frames(frames_path)
    if len(ticks) == 0:
        raise ValueError(f"{frames_path}: 0 frames: expected at least one")
    if qpos.shape[1] != model.nq:
        raise ValueError(f"{frames_path}: qpos_0 … qpos_{qpos.shape[1] - 1}: {qpos.shape[1]} columns, expected "
                         f"the model's nq = {model.nq} (frames of another robot?)")
    times = ticks.astype(float) * 1e-3  # the log's ticks are 1 kHz
    return Replay(log_path.resolve().parent.name, model, times, np.ascontiguousarray(qpos, float), fps)


def base_body(model) -> int:
    """Body id of the robot's floating base (the free joint's body), else the first body after the world."""
    import mujoco

    free = [j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
    return int(model.jnt_bodyid[free[0]]) if free else min(1, model.nbody - 1)


class PlaybackClock:
    """Simulated time [s] between start and end, advanced by speed × wall seconds while playing; at the end it
    wraps to the start (loop) or stops there."""

    def __init__(self, start: float, end: float, *, speed: float = 1.0, loop: bool = True):
        if not speed > 0:
            raise ValueError(f"speed = {speed}: expected > 0 (1 = real time)")
        self.start, self.end = float(start), float(end)
        self.speed, self.loop = float(speed), bool(loop)
        self.time = self.start
        self.playing = True

    def advance(self, wall_dt: float) -> float:
        """Moves on by wall_dt wall-clock seconds; returns the simulated time."""
        if not self.playing:
            return self.time
        span = self.end - self.start
        t = self.time + self.speed * wall_dt
        if t <= self.end:
            self.time = t
        elif self.loop and span > 0:
            self.time = self.start + (t - self.start) % span
        else:
            self.time, self.playing = self.end, False
        return self.time

    def seek(self, t: float) -> None:
        """Jumps to simulated time t [s] (clamped to the run)."""
        self.time = min(max(float(t), self.start), self.end)

    def play(self) -> None:
        """Plays on; from the start again when stopped at the end."""
        if self.time >= self.end:
            self.time = self.start
        self.playing = True

    def pause(self) -> None:
        self.playing = False
