"""`poise view RUN` on a desktop: the run replayed in MuJoCo's interactive viewer (mujoco.viewer.launch_passive).

The replay sets each frame's ground-truth qpos and runs mj_forward (no physics step), so the viewer shows the
logged motion; the overlay names the run and its simulated time. Space pauses and plays on.
"""
from __future__ import annotations

import os
import time

from .replay import PlaybackClock, Replay, base_body

_SPACE = 32  # GLFW key code of the space bar
_WALL_PERIOD_S = 1.0 / 60  # wall time between viewer syncs (the screen's rate, not the logged 30 fps)


def has_display(env=None) -> bool:
    """Whether a desktop session can open a window: DISPLAY (X11) or WAYLAND_DISPLAY set."""
    env = os.environ if env is None else env
    return bool(env.get("DISPLAY") or env.get("WAYLAND_DISPLAY"))


def window_problem() -> str | None:
    """None when a window can be opened on this display, else why not in GLFW's words (a DISPLAY that no X
    server answers, e.g. a stale SSH forward): MuJoCo's viewer would end the process on it."""
    import glfw  # a mujoco dependency: the library its viewer opens windows with

    errors = []
    glfw.set_error_callback(lambda code, text: errors.append(text.decode() if isinstance(text, bytes) else text))
    try:
        opened = glfw.init()
    finally:
        glfw.set_error_callback(None)
    if opened:
        glfw.terminate()  # the viewer's own thread initialises GLFW again
        return None
    return "; ".join(errors) or "glfw.init() failed"


def replay_in_mujoco(replay: Replay, *, speed: float = 1.0, loop: bool = True) -> None:
    """Opens MuJoCo's viewer on the replay and plays it at speed × real time until the window is closed."""
    import mujoco
    import mujoco.viewer

    m = replay.model
    d = mujoco.MjData(m)
    clock = PlaybackClock(replay.start, replay.end, speed=speed, loop=loop)

    def key(keycode: int) -> None:
        if keycode == _SPACE:
            clock.pause() if clock.playing else clock.play()

    with mujoco.viewer.launch_passive(m, d, key_callback=key) as viewer:
        with viewer.lock():  # follow the base (a walk leaves the start), from the front-left, a little above
            viewer.cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
            viewer.cam.trackbodyid = base_body(m)
            viewer.cam.distance, viewer.cam.azimuth, viewer.cam.elevation = 3.0, 135.0, -10.0
        wall = time.monotonic()
        try:
            while viewer.is_running():
                now = time.monotonic()
                t = clock.advance(now - wall)
                wall = now
                k = replay.frame_at(t)
                with viewer.lock():
                    d.qpos[:] = replay.qpos[k]
                    d.time = replay.times[k]
                    mujoco.mj_forward(m, d)
                state = "playing" if clock.playing else "paused (space plays)"
                # plain ASCII: the viewer's font has no "×"
                viewer.set_texts((None, mujoco.mjtGridPos.mjGRID_TOPLEFT, replay.name,
                                  f"{replay.times[k]:.3f} s / {replay.end:.3f} s, {state}, speed {clock.speed:g}x"))
                viewer.sync()
                time.sleep(_WALL_PERIOD_S)
        except KeyboardInterrupt:  # Ctrl-C in the terminal closes the window, as closing it does
            pass
        viewer.close()
        _join_render_thread()


def _join_render_thread(timeout_s: float = 5.0) -> None:
    """Waits for the viewer's own thread to close its window: leaving the interpreter under a GL thread still
    drawing fails in X (GLXBadDrawable) and hangs. launch_passive keeps no handle on it, so find it by target."""
    import threading

    for thread in threading.enumerate():
        if "_launch_internal" in thread.name and thread is not threading.current_thread():
            thread.join(timeout_s)
