"""Headless mp4 of a closed-loop run, rendered offline from the logged
ground-truth qpos (ClosedLoopLog.qpos_frames, 30 per simulated second) with
mujoco.Renderer; written with imageio + imageio-ffmpeg (its own ffmpeg binary).

Backend: MUJOCO_GL (default egl, set by the CLI before mujoco is imported).
MuJoCo fixes its GL backend at import, so if rendering fails in this process
the frames are rendered again in a child process with MUJOCO_GL=osmesa; if
that fails too, RuntimeError says what to install.

    python -m poise.sim.video OUT_DIR/qpos_frames.parquet OUT.mp4   # offline
"""
from __future__ import annotations

import os
import pathlib
import subprocess
import sys

import numpy as np

WIDTH, HEIGHT = 640, 480


def _render_here(xml: str, qpos: np.ndarray, path: pathlib.Path, fps: float, width: int, height: int,
                 pelvis: str = "pelvis") -> int:
    import imageio.v2 as imageio
    import mujoco

    m = mujoco.MjModel.from_xml_string(xml)
    m.vis.global_.offwidth = max(m.vis.global_.offwidth, width)
    m.vis.global_.offheight = max(m.vis.global_.offheight, height)
    d = mujoco.MjData(m)
    renderer = mujoco.Renderer(m, height, width)
    try:
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        cam.trackbodyid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, pelvis)
        cam.distance, cam.azimuth, cam.elevation = 3.2, 135.0, -10.0
        writer = imageio.get_writer(str(path), fps=fps, codec="libx264", quality=7, macro_block_size=2,  # yuv420p: even sizes
                                    ffmpeg_log_level="error")
        n = 0
        try:
            for q in qpos:
                d.qpos[:] = q
                mujoco.mj_forward(m, d)
                renderer.update_scene(d, cam)
                writer.append_data(renderer.render())
                n += 1
        finally:
            writer.close()
    finally:
        renderer.close()
    return n


def render_mp4(xml: str, qpos: np.ndarray, path, *, fps: float = 30.0, width: int = WIDTH, height: int = HEIGHT) -> dict:
    """Renders qpos (frames × nq) of the MJCF `xml` to `path` (mp4). Returns {frames, backend, path}."""
    path = pathlib.Path(path)
    qpos = np.atleast_2d(np.asarray(qpos, float))
    os.environ.setdefault("MUJOCO_GL", "egl")
    backend = os.environ["MUJOCO_GL"]
    try:
        return {"frames": _render_here(xml, qpos, path, fps, width, height), "backend": backend, "path": str(path)}
    except Exception as exc:  # noqa: BLE001 — any GL failure: try OSMesa in a fresh process
        first = f"MUJOCO_GL={backend}: {exc.__class__.__name__}: {exc}"
    if backend == "osmesa":
        raise RuntimeError(f"video: rendering failed ({first}); install EGL (libegl1) or OSMesa (libosmesa6)")
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        xml_path, q_path = pathlib.Path(tmp) / "model.xml", pathlib.Path(tmp) / "qpos.npy"
        xml_path.write_text(xml)
        np.save(q_path, qpos)
        env = dict(os.environ, MUJOCO_GL="osmesa", PYOPENGL_PLATFORM="osmesa")
        r = subprocess.run([sys.executable, "-m", "poise.sim.video", "--xml", str(xml_path), "--qpos", str(q_path),
                            "--fps", str(fps), "--size", str(width), str(height), "--out", str(path)],
                           env=env, capture_output=True, text=True)
    if r.returncode != 0:
        last = (r.stderr.strip().splitlines() or ["?"])[-1]
        raise RuntimeError(f"video: no headless GL backend works ({first}; MUJOCO_GL=osmesa: {last}); "
                           "install EGL (libegl1 + a GPU or Mesa driver) or OSMesa (libosmesa6)")
    return {"frames": len(qpos), "backend": "osmesa", "path": str(path)}


def render_run(frames_parquet, path, *, xml: str | None = None, **kw) -> dict:
    """mp4 of a run directory's qpos_frames.parquet (pa45's simulation model by default)."""
    from ..robots import pa45
    from .log import qpos_frames

    _, q, fps = qpos_frames(frames_parquet)
    return render_mp4(xml or pa45().mjcf(), q, path, fps=fps, **kw)


def _main(argv=None) -> int:
    import argparse

    p = argparse.ArgumentParser(prog="python -m poise.sim.video", description=__doc__.split("\n\n")[0])
    p.add_argument("frames", nargs="?", help="qpos_frames.parquet of a run")
    p.add_argument("mp4", nargs="?", help="output path")
    p.add_argument("--xml"), p.add_argument("--qpos"), p.add_argument("--out")
    p.add_argument("--fps", type=float, default=30.0)
    p.add_argument("--size", type=int, nargs=2, default=(WIDTH, HEIGHT), metavar=("W", "H"))
    a = p.parse_args(argv)
    if a.xml and a.qpos and a.out:  # the OSMesa child: render here or fail
        n = _render_here(pathlib.Path(a.xml).read_text(), np.load(a.qpos), pathlib.Path(a.out), a.fps, *a.size)
        print(n)
        return 0
    if not (a.frames and a.mp4):
        p.error("give FRAMES.parquet OUT.mp4")
    print(render_run(a.frames, a.mp4, width=a.size[0], height=a.size[1]))
    return 0


if __name__ == "__main__":
    sys.exit(_main())


def render_log_video(log, xml: str, path) -> dict:
    """Renders a closed-loop log's ground-truth qpos frames (poise.ClosedLoopLog) to `path`.

    Returns the summary's "video" entry: {file, frames, fps, gl_backend}, or {error} when no headless GL
    backend is available (the caller decides whether that is fatal)."""
    import pathlib as _pl

    from .. import _core

    a = _core.closed_loop_log_arrays(log)
    try:
        info = render_mp4(xml, a["qpos_frames"].T, _pl.Path(path), fps=float(a["video_fps"]))
    except RuntimeError as exc:
        return {"error": str(exc)}
    return {"file": _pl.Path(path).name, "frames": info["frames"], "fps": float(a["video_fps"]),
            "gl_backend": info["backend"]}
