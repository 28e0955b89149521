"""`poise view RUN`: a run's ground-truth motion replayed, in MuJoCo's interactive viewer where a display
exists (mujoco_viewer) and otherwise in a web viewer served over HTTP (web, viser). Both read the run
through replay.load_replay and advance through it with replay.PlaybackClock."""
from .replay import PlaybackClock, Replay, load_replay

__all__ = ["PlaybackClock", "Replay", "load_replay"]
