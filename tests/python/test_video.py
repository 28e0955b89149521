"""The mp4 of a run, rendered headless (EGL, OSMesa fallback) from the logged ground-truth qpos."""
import numpy as np
import pytest

from poise.sim import log as logio
from poise.sim import stand, video


def test_the_video_has_one_frame_per_logged_qpos(tmp_path):
    result = stand.run_stand(0.2, sensor_noise=False)
    logio.write_log(result.log, result.actuator_names, tmp_path)
    ticks, q, fps = logio.qpos_frames(tmp_path / "qpos_frames.parquet")
    assert fps == 30.0 and q.shape[0] == 6                               # 0.2 s at 30 frames per simulated second
    np.testing.assert_array_equal(ticks, [0, 34, 67, 100, 134, 167])     # ceil(i · 1000 / 30)
    mp4 = tmp_path / "run.mp4"
    try:
        info = video.render_run(tmp_path / "qpos_frames.parquet", mp4, xml=result.xml, width=320, height=240)
    except RuntimeError as exc:
        if "no headless GL backend" in str(exc):
            pytest.skip(f"no headless GL backend on this machine (EGL and OSMesa both failed): {exc}")
        raise
    assert info["frames"] == 6
    assert mp4.stat().st_size > 2_000
    import imageio.v2 as imageio
    reader = imageio.get_reader(str(mp4))
    try:
        assert reader.count_frames() == 6
        assert reader.get_meta_data()["fps"] == pytest.approx(30.0)
        frame = reader.get_data(0)
        assert frame.shape == (240, 320, 3) and frame.std() > 5   # the robot and the floor, not a blank image
    finally:
        reader.close()
