"""`poise view RUN --web`: a run replayed in the browser, served by viser (HTTP + a websocket).

The scene: every body of the simulated robot a node at its world pose (mj_kinematics on the frame's qpos:
xpos [m], xquat w-x-y-z, world frame, z up), its visible geoms child meshes at their pose in the body
(geom_mesh); the floor plane a grid. The panel: the run's name, a time slider [s], play / pause, the speed
(× real time) and loop; a playback thread moves the slider and the bodies at real time × speed.
"""
from __future__ import annotations

import errno
import socket
import threading
import time

import numpy as np
import viser

from .geom_mesh import geom_rgba, geom_triangles, is_visible
from .replay import PlaybackClock, Replay, base_body

FRAME_PERIOD_S = 1.0 / 30  # wall time between scene updates: the logged frames are 30 per simulated second
# The first view: from the front-left of the robot's base, a little above it, at this distance [m].
_CAMERA_OFFSET_M = np.array([1.6, -1.6, 0.3])


class PortInUse(OSError):
    """The web viewer's port is taken (viser would silently move to the next one)."""


class WebViewer:
    """A viser server showing a replay. url: where it serves; stop() ends the server and the playback."""

    def __init__(self, replay: Replay, *, host: str = "127.0.0.1", port: int = 8080, speed: float = 1.0,
                 loop: bool = True):
        import mujoco

        self.replay = replay
        self.clock = PlaybackClock(replay.start, replay.end, speed=speed, loop=loop)
        self._mj = mujoco
        self._data = mujoco.MjData(replay.model)
        self._lock = threading.Lock()  # the clock, the MjData and the scene: playback thread vs GUI callbacks
        self._stop = threading.Event()
        _check_port_free(host, port)
        self.server = viser.ViserServer(host=host, port=port, label=f"poise view · {replay.name}", verbose=False)
        bound = self.server.get_port()
        if port != 0 and bound != port:  # taken between the check and the bind: viser moved on
            self.server.stop()
            raise PortInUse(errno.EADDRINUSE, f"{host}:{port}: the port is in use; expected a free port (--port)")
        self.url = f"http://{host}:{bound}"
        self._bodies = self._build_scene()
        self._build_panel()
        self.show(self.clock.time)
        self._look_at_robot()
        self._thread = threading.Thread(target=self._play, name="poise-view-playback", daemon=True)
        self._thread.start()

    def _build_scene(self) -> list:
        m, scene = self.replay.model, self.server.scene
        scene.set_up_direction("+z")
        bodies = []
        for b in range(m.nbody):
            name = _node_name(self._mj.mj_id2name(m, self._mj.mjtObj.mjOBJ_BODY, b) or f"body{b}")
            node = "/world" if b == 0 else f"/robot/{name}"
            bodies.append(scene.add_frame(node, show_axes=False) if b > 0 else None)
            for g in range(int(m.body_geomadr[b]), int(m.body_geomadr[b]) + int(m.body_geomnum[b])):
                if is_visible(m, g):
                    self._add_geom(f"{node}/geom{g}", g)
        return bodies

    def _add_geom(self, node: str, g: int) -> None:
        m, scene = self.replay.model, self.server.scene
        rgba = geom_rgba(m, g)
        if int(m.geom_type[g]) == self._mj.mjtGeom.mjGEOM_PLANE:  # the floor; size: half extents, 0 = infinite
            half = m.geom_size[g][:2]
            scene.add_grid(node, width=2 * float(half[0]) or 10.0, height=2 * float(half[1]) or 10.0,
                           infinite_grid=not half.all(), cell_size=0.25, section_size=1.0,
                           position=m.geom_pos[g], wxyz=m.geom_quat[g])
            return
        shape = geom_triangles(m, g)
        if shape is None:
            return
        scene.add_mesh_simple(node, shape[0], shape[1], color=tuple(rgba[:3]),
                              opacity=None if rgba[3] >= 1 else float(rgba[3]),
                              position=m.geom_pos[g], wxyz=m.geom_quat[g])

    def _build_panel(self) -> None:
        gui, r = self.server.gui, self.replay
        gui.add_text("run", r.name, disabled=True)  # a text field, not markdown: the name is shown as it is
        gui.add_markdown(f"{len(r.times)} frames, {r.end - r.start:.2f} s simulated ({r.fps:g} per s)")
        self._time_text = gui.add_text("time", "", disabled=True)
        step = 1.0 / r.fps if r.fps > 0 else 1e-3
        self._slider = gui.add_slider("time [s]", min=r.start, max=max(r.end, r.start + step), step=step,
                                      initial_value=r.start)
        self._play_button = gui.add_button("Pause", icon=viser.Icon.PLAYER_PAUSE)
        self._speed = gui.add_number("speed [× real time]", self.clock.speed, min=0.01, max=100.0, step=0.05)
        self._loop = gui.add_checkbox("loop", self.clock.loop)

        @self._slider.on_update
        def _(event) -> None:
            if event.client is None:  # the playback thread moved it
                return
            with self._lock:
                self.clock.seek(event.target.value)
                self._show_locked(self.clock.time)

        @self._play_button.on_click
        def _(_) -> None:
            with self._lock:
                self.clock.pause() if self.clock.playing else self.clock.play()
                self._mark_playing_locked()

        @self._speed.on_update
        def _(event) -> None:
            if event.target.value > 0:
                self.clock.speed = float(event.target.value)

        @self._loop.on_update
        def _(event) -> None:
            self.clock.loop = bool(event.target.value)

    def _mark_playing_locked(self) -> None:
        self._play_button.label = "Pause" if self.clock.playing else "Play"
        self._play_button.icon = viser.Icon.PLAYER_PAUSE if self.clock.playing else viser.Icon.PLAYER_PLAY

    def show(self, t: float) -> None:
        """Poses the robot at the frame of simulated time t [s] and moves the slider there."""
        with self._lock:
            self._show_locked(t)

    def _show_locked(self, t: float) -> None:
        m, d, r = self.replay.model, self._data, self.replay
        k = r.frame_at(t)
        d.qpos[:] = r.qpos[k]
        self._mj.mj_kinematics(m, d)
        with self.server.atomic():
            for b in range(1, m.nbody):
                self._bodies[b].position = d.xpos[b]
                self._bodies[b].wxyz = d.xquat[b]
        self._slider.value = float(r.times[k])  # the shown frame's time, not the clock's between frames
        self._time_text.value = f"{r.times[k]:.3f} s (frame {k + 1} / {len(r.times)})"

    def body_pose(self, body: str) -> tuple:
        """(position [m], quaternion w-x-y-z) of a body's scene node, in the world frame."""
        node = self._bodies[self._mj.mj_name2id(self.replay.model, self._mj.mjtObj.mjOBJ_BODY, body)]
        return np.array(node.position), np.array(node.wxyz)

    def _look_at_robot(self) -> None:
        """The camera new clients start with: toward the base at the first frame, from its front-left."""
        base = np.array(self._data.xpos[base_body(self.replay.model)])
        self.server.initial_camera.look_at = base
        self.server.initial_camera.position = base + _CAMERA_OFFSET_M

    def _play(self) -> None:
        wall = time.monotonic()
        while not self._stop.wait(FRAME_PERIOD_S):
            now = time.monotonic()
            with self._lock:
                if self.clock.playing:
                    self._show_locked(self.clock.advance(now - wall))
                    if not self.clock.playing:  # stopped at the end (no loop)
                        self._mark_playing_locked()
            wall = now

    def wait(self) -> None:
        """Blocks until stop() (or Ctrl-C, which stops the server)."""
        try:
            while not self._stop.wait(0.5):
                pass
        except KeyboardInterrupt:
            pass
        finally:
            self.stop()

    def stop(self) -> None:
        """Ends the playback and the server (a second call does nothing)."""
        if self._stop.is_set():
            return
        self._stop.set()
        if self._thread.is_alive() and threading.current_thread() is not self._thread:
            self._thread.join(timeout=2.0)
        self.server.stop()


def _check_port_free(host: str, port: int) -> None:
    if port == 0:  # the OS picks a free one
        return
    with socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_STREAM) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as the server binds: TIME_WAIT does not count
        try:
            s.bind((host, port))
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                raise PortInUse(errno.EADDRINUSE, f"{host}:{port}: the port is in use; expected a free port "
                                                  f"(--port)") from exc
            raise OSError(exc.errno, f"{host}:{port}: cannot listen there ({exc.strerror}); expected a local "
                                     f"address (--host) and a free port (--port)") from exc


def _node_name(name: str) -> str:
    return name.replace("/", "_")  # '/' nests scene nodes in viser
