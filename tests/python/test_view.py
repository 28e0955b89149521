"""`poise view RUN`: a run's replay (model, frames, playback clock), its geoms as triangle meshes, the web
viewer's scene against MuJoCo's kinematics, the command's errors, and the web viewer looked at in headless
Chromium (a screenshot that shows the robot)."""
import json
import os
import pathlib
import signal
import socket
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pyarrow.parquet as pq
import pytest

from headless_chromium import HeadlessChromium, find_chromium
from poise import cli
from poise.sim.log import qpos_frames, read_log_metadata
from poise.view import PlaybackClock, load_replay
from poise.view.geom_mesh import geom_rgba, geom_triangles, is_visible
from poise.view.mujoco_viewer import has_display

# The screenshot test paints every robot geom this colour (RGBA 0–1), found nowhere in viser's page.
MAGENTA = "1 0 1 1"
SCREEN = (1280, 800)  # the virtual X screen of MuJoCo viewer's test [pixels]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("stand")
    assert cli.main(["sim", "stand", "--duration", "0.5", "--out", str(out)]) == 0
    return out


def test_the_replay_holds_the_runs_model_frames_and_times(run):
    r = load_replay(run)
    ticks, qpos, fps = qpos_frames(run / "qpos_frames.parquet")
    assert r.name == run.name and r.fps == fps == 30.0
    assert r.model.nq == qpos.shape[1] and np.array_equal(r.qpos, qpos)
    assert r.times == pytest.approx(ticks * 1e-3) and r.start == 0.0 and 0.4 < r.end <= 0.5
    assert [r.frame_at(t) for t in (-1.0, 0.0, r.times[1] - 1e-9, r.times[1], r.end, r.end + 5)] == \
           [0, 0, 0, 1, len(r.times) - 1, len(r.times) - 1]
    assert load_replay(run / "log.parquet").qpos.shape == qpos.shape  # the log's path names the run too


def test_the_playback_clock_runs_at_speed_loops_or_stops():
    c = PlaybackClock(1.0, 3.0, speed=2.0)
    assert c.advance(0.5) == pytest.approx(2.0)              # 0.5 wall s × 2 = 1 simulated s
    assert c.advance(0.75) == pytest.approx(1.5)             # past the end (3.5): wrapped to the start
    c.pause()
    assert c.advance(10.0) == pytest.approx(1.5)
    c.loop = False
    c.play()
    assert c.advance(5.0) == 3.0 and not c.playing           # stopped at the end
    c.play()
    assert c.time == 1.0 and c.playing                       # play at the end starts again
    c.seek(-4.0)
    assert c.time == 1.0
    with pytest.raises(ValueError, match="speed = 0.0: expected > 0"):
        PlaybackClock(0.0, 1.0, speed=0.0)


def test_every_visible_geom_is_a_mesh_the_size_of_the_geom(run):
    m = load_replay(run).model
    drawn = 0
    for g in range(m.ngeom):
        shape = geom_triangles(m, g)
        if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE:
            assert shape is None                             # the floor is a grid
            continue
        verts, faces = shape
        assert faces.ndim == 2 and faces.shape[1] == 3 and faces.max() < len(verts)
        # MuJoCo's bounding box of the geom in its own frame (centre, half sizes)
        centre, half = m.geom_aabb[g][:3], m.geom_aabb[g][3:]
        assert (verts.max(0) + verts.min(0)) / 2 == pytest.approx(centre, abs=1e-6)
        assert (verts.max(0) - verts.min(0)) / 2 == pytest.approx(half, rel=0.02, abs=1e-6)
        drawn += is_visible(m, g)
    assert drawn >= 20
    torso = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "torso")
    assert geom_rgba(m, m.body_geomadr[torso]) == pytest.approx([0.3, 0.35, 0.45, 1.0])


def test_a_mesh_geom_takes_the_models_mesh_and_a_material_its_colour():
    m = mujoco.MjModel.from_xml_string("""<mujoco><asset>
      <mesh name="wedge" vertex="0 0 0  1 0 0  0 1 0  0 0 1"/><material name="red" rgba="1 0 0 1"/></asset>
      <worldbody><body><geom type="mesh" mesh="wedge" material="red"/>
      <geom type="box" size="1 1 1" material="red" rgba="0 1 0 1"/><geom type="box" size="1 1 1" group="3"/>
      </body></worldbody></mujoco>""")
    verts, faces = geom_triangles(m, 0)
    assert (len(verts), len(faces)) == (m.mesh_vertnum[0], m.mesh_facenum[0])
    assert geom_rgba(m, 0) == pytest.approx([1, 0, 0, 1])     # default geom rgba: the material's
    assert geom_rgba(m, 1) == pytest.approx([0, 1, 0, 1])     # its own rgba wins
    assert is_visible(m, 1) and not is_visible(m, 2)         # group 3: hidden in MuJoCo's viewer too


def test_the_web_viewer_poses_every_body_as_mujoco_does(run):
    from poise.view.web import WebViewer

    r = load_replay(run)
    viewer = WebViewer(r, port=0, speed=1.0)
    try:
        assert viewer.url.startswith("http://127.0.0.1:")
        viewer.clock.pause()
        k = len(r.times) // 2
        viewer.show(r.times[k])
        d = mujoco.MjData(r.model)
        d.qpos[:] = r.qpos[k]
        mujoco.mj_kinematics(r.model, d)
        for b in range(1, r.model.nbody):
            position, wxyz = viewer.body_pose(mujoco.mj_id2name(r.model, mujoco.mjtObj.mjOBJ_BODY, b))
            assert position == pytest.approx(d.xpos[b]) and wxyz == pytest.approx(d.xquat[b])
        viewer.clock.play()
        time.sleep(0.3)
        assert viewer.clock.time > r.times[k]                 # the playback thread moved on
    finally:
        viewer.stop()


def run_copy(run, out: pathlib.Path, *, mjcf=None, metadata=True, frames=True) -> pathlib.Path:
    """A copy of the run in `out`: its log with the stored model `mjcf` instead of its own (None: its own) or
    without poise's metadata at all (metadata=False), and its frames unless frames=False."""
    out.mkdir()
    meta = read_log_metadata(run / "log.parquet")
    if mjcf is not None:
        meta["mjcf"] = mjcf
    stored = {"poise": json.dumps(meta)} if metadata else {}
    pq.write_table(pq.read_table(run / "log.parquet").replace_schema_metadata(stored), out / "log.parquet")
    if frames:
        (out / "qpos_frames.parquet").write_bytes((run / "qpos_frames.parquet").read_bytes())
    return out


def test_the_view_commands_errors(run, tmp_path, capsys):
    assert cli.main(["view", str(tmp_path / "nothing"), "--web"]) == 2
    assert "nothing: no log.parquet" in capsys.readouterr().err
    assert cli.main(["view", str(run_copy(run, tmp_path / "only_log", frames=False)), "--web"]) == 2
    assert "qpos_frames.parquet: no such file" in capsys.readouterr().err
    assert cli.main(["view", str(run_copy(run, tmp_path / "bare", metadata=False)), "--web"]) == 2
    assert "log.parquet: schema metadata 'poise' has no 'mjcf'" in capsys.readouterr().err
    assert cli.main(["view", str(run), "--web", "--robot", "pa45-serial"]) == 2  # another model: no crank joints
    err = capsys.readouterr().err
    assert "qpos_frames.parquet: qpos_0 … qpos_" in err and "expected the model's nq" in err
    mjcf = read_log_metadata(run / "log.parquet")["mjcf"].replace('type="box"', 'type="no-such-shape"', 1)
    assert cli.main(["view", str(run_copy(run, tmp_path / "broken", mjcf=mjcf)), "--web"]) == 2
    assert "log.parquet: the run's model (metadata 'mjcf' or its robot) does not load in MuJoCo" in \
           capsys.readouterr().err
    assert cli.main(["view", str(run), "--web", "--speed", "0"]) == 2
    assert "--speed 0.0: expected > 0" in capsys.readouterr().err
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        assert cli.main(["view", str(run), "--web", "--port", str(port)]) == 2
        assert f"127.0.0.1:{port}: the port is in use" in capsys.readouterr().err


def test_a_display_means_mujocos_viewer():
    assert has_display({"DISPLAY": ":0"}) and has_display({"WAYLAND_DISPLAY": "wayland-0"})
    assert not has_display({}) and not has_display({"DISPLAY": ""})


def painted(run, out: pathlib.Path, rgba: str) -> pathlib.Path:
    """A copy of the run whose stored model draws every robot geom (a body's, not the world's) in rgba."""
    root = ET.fromstring(read_log_metadata(run / "log.parquet")["mjcf"])
    for body in root.find("worldbody").iter("body"):
        for geom in body.findall("geom"):
            geom.set("rgba", rgba)
    return run_copy(run, out, mjcf=ET.tostring(root, encoding="unicode"))


def magenta_pixels(image: np.ndarray) -> np.ndarray:
    """Where the image is magenta under any lighting: red and blue alike, both well above green."""
    r, g, b = (image[..., i].astype(int) for i in range(3))
    return (r - g > 60) & (b - g > 60) & (abs(r - b) < 50)


def poise_view(run, *args, display=None) -> subprocess.Popen:
    """`poise view RUN ARGS` as a child process (output and errors on one pipe) with DISPLAY as given (None: no
    display) and SIGINT at its default (a runner in the background inherits it ignored), so Ctrl-C stops it."""
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p)
    if display:
        env["DISPLAY"] = display
    return subprocess.Popen([sys.executable, "-m", "poise.cli", "view", str(run), *args], env=env, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def interrupt(proc: subprocess.Popen) -> str:
    """Ctrl-C to the child; its remaining output once it ended (killed when it did not within 20 s)."""
    proc.send_signal(signal.SIGINT)
    try:
        return proc.communicate(timeout=20)[0]
    except subprocess.TimeoutExpired:
        proc.kill()
        return proc.communicate()[0]


def robot_in_view(screenshot, seconds: float, enough: int = 2000) -> tuple:
    """(image, robot-coloured pixel count) of the first screenshot with more than `enough` of them, or of the last
    one taken within `seconds`."""
    shot, found = None, 0
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        shot = screenshot()
        found = int(magenta_pixels(shot).sum())
        if found > enough:
            break
        time.sleep(0.5)
    return shot, found


def served_url(proc: subprocess.Popen) -> tuple:
    """(URL, the lines before it) once `poise view` prints where its web viewer serves."""
    printed = []
    for line in proc.stdout:  # "poise view: NAME (… s) at http://127.0.0.1:PORT (Ctrl-C stops)"
        if line.startswith("poise view:") and " at http://" in line:
            url = line.split(" at ")[1].split()[0]
            assert url.startswith("http://127.0.0.1:"), line
            return url, printed
        printed.append(line)
    raise AssertionError("poise view ended without serving: " + "".join(printed))


def test_a_display_that_opens_no_window_means_the_web_viewer(run):
    # an X display number no server has here (no socket, no lock): GLFW cannot open a window on it
    unused = next(n for n in range(90, 400) if not os.path.exists(f"/tmp/.X11-unix/X{n}")
                  and not os.path.exists(f"/tmp/.X{n}-lock"))
    proc = poise_view(run, "--port", "0", display=f":{unused}")
    try:
        _, before = served_url(proc)
        assert any("no window on this display" in line and f":{unused}" in line for line in before), before
    finally:
        out = interrupt(proc)
    assert proc.returncode == 0, out


def test_the_web_viewer_shows_the_robot_in_headless_chromium(run, tmp_path):
    find_chromium()
    proc = poise_view(painted(run, tmp_path / "painted", MAGENTA), "--port", "0")  # no display: the web viewer
    try:
        url, _ = served_url(proc)
        with HeadlessChromium(url, width=1000, height=700) as browser:
            # SwiftShader on a busy 2-core machine: the first frame with the scene takes a while
            shot, found = robot_in_view(browser.screenshot, 45)
        (tmp_path / "view.png").write_bytes(_png(shot))
        assert found > 2000, f"{found} robot-coloured pixels in {tmp_path / 'view.png'}"
        ys, xs = np.nonzero(magenta_pixels(shot))
        h, w = shot.shape[:2]
        # the robot stands in the middle of the view (the camera looks at its base), taller than wide
        assert w / 4 < xs.mean() < 3 * w / 4 and h / 5 < ys.mean() < 4 * h / 5, (xs.mean(), ys.mean(), w, h)
        assert np.ptp(ys) > 2 * np.ptp(xs), (np.ptp(ys), np.ptp(xs))
        print(f"robot-coloured pixels in the web viewer: {found} of {h} × {w}")
    finally:
        out = interrupt(proc)
    assert proc.returncode == 0, out


@pytest.fixture
def virtual_screen():
    """An X display on Xvfb (Debian's xvfb, which tools/test.sh installs as root when missing): DISPLAY's value."""
    import shutil

    xvfb = shutil.which("Xvfb")
    assert xvfb, ("no Xvfb on PATH: MuJoCo's viewer is tested on a virtual screen; install Debian's package: "
                  "apt-get install -y xvfb (tools/test.sh does so as root)")
    read, write = os.pipe()
    # -displayfd: Xvfb picks a free display number and writes it to the pipe once it accepts clients
    proc = subprocess.Popen([xvfb, "-displayfd", str(write), "-screen", "0", f"{SCREEN[0]}x{SCREEN[1]}x24",
                             "-nolisten", "tcp"], pass_fds=(write,), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    os.close(write)
    try:
        with os.fdopen(read) as f:
            number = f.readline().strip()
        assert number, f"Xvfb exited with {proc.wait()} before it opened a display"
        yield f":{number}"
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def x_screenshot(display: str) -> np.ndarray:
    """The whole X screen as RGB (height × width × 3), grabbed by imageio-ffmpeg's ffmpeg (x11grab)."""
    import imageio_ffmpeg

    r = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-loglevel", "error", "-f", "x11grab", "-video_size",
                        f"{SCREEN[0]}x{SCREEN[1]}", "-i", display, "-frames:v", "1", "-f", "rawvideo", "-pix_fmt",
                        "rgb24", "-"], capture_output=True, timeout=30)
    assert r.returncode == 0, r.stderr.decode()
    return np.frombuffer(r.stdout, np.uint8).reshape(SCREEN[1], SCREEN[0], 3)


def test_on_a_display_the_run_plays_in_mujocos_viewer(run, tmp_path, virtual_screen):
    proc = poise_view(painted(run, tmp_path / "painted", MAGENTA), display=virtual_screen)
    try:
        shot, found = robot_in_view(lambda: x_screenshot(virtual_screen), 40)
        assert proc.poll() is None, f"poise view exited with {proc.returncode}: {proc.stdout.read()}"
        (tmp_path / "mujoco_viewer.png").write_bytes(_png(shot))
        assert found > 2000, f"{found} robot-coloured pixels in {tmp_path / 'mujoco_viewer.png'}"
        print(f"robot-coloured pixels in MuJoCo's viewer: {found} of {SCREEN[1]} × {SCREEN[0]}")
    finally:
        out = interrupt(proc)                                # Ctrl-C closes the window and ends the command
    assert proc.returncode == 0, out
    assert "poise view:" not in out                          # no web viewer was served


def _png(image: np.ndarray) -> bytes:
    import imageio.v3 as iio

    return iio.imwrite("<bytes>", image, extension=".png")
