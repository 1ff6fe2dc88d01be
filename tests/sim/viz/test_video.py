"""Videos: real H.264 MP4 files written through imageio-ffmpeg and read back frame by frame."""

from __future__ import annotations

import gc
import warnings

import imageio_ffmpeg
import numpy as np
import pytest
import yaml

from epso.errors import InputError
from epso.palette import robot_rgb
from epso.scenario import scenario_from_dict
from sim.viz.video import Mp4Writer, VideoRecorder

SMALL = {
    "name": "video-small",
    "world": {"width": 16, "height": 12},
    "obstacles": [{"kind": "box", "name": "rack", "min": [7, 3], "max": [9, 9]}],
    "robots": [{"name": "a", "start": [2, 6], "goal": [14, 6]}, {"name": "b", "start": [14, 2], "goal": [2, 10]}],
}


def read_back(path) -> tuple[list[np.ndarray], tuple[int, int]]:
    """Every decoded frame (H, W, 3) and the (width, height) ffmpeg reports."""
    with warnings.catch_warnings():  # imageio-ffmpeg's reader drops ffmpeg's pipes unclosed (third-party)
        warnings.simplefilter("ignore", ResourceWarning)
        gen = imageio_ffmpeg.read_frames(str(path))
        meta = gen.__next__()
        w, h = meta["size"]
        frames = [np.frombuffer(f, dtype=np.uint8).reshape(h, w, 3) for f in gen]
        gc.collect()
    return frames, (w, h)


def test_writer_frame_count_size_and_colours_read_back(tmp_path):
    path = tmp_path / "out" / "flat.mp4"
    writer = Mp4Writer(path, 64, 48, fps=10)
    for k in range(12):
        frame = np.zeros((48, 64, 3), np.uint8)
        frame[..., 0] = 200 if k % 2 else 20  # red / dark frames alternate
        frame[..., 2] = 40
        writer.write(frame)
    assert not path.exists()  # written to PATH.partial until closed
    assert writer.close() == path and not writer.partial_path.exists()
    frames, size = read_back(path)
    assert size == (64, 48) and len(frames) == 12
    assert imageio_ffmpeg.count_frames_and_secs(str(path)) == (12, pytest.approx(1.2, abs=0.05))
    np.testing.assert_allclose(frames[1].reshape(-1, 3).mean(axis=0), [200, 0, 40], atol=12)
    np.testing.assert_allclose(frames[2].reshape(-1, 3).mean(axis=0), [20, 0, 40], atol=12)


def test_writer_refuses_odd_sizes_and_bad_paths(tmp_path):
    with pytest.raises(InputError, match="even"):
        Mp4Writer(tmp_path / "x.mp4", 63, 48)
    with pytest.raises(InputError, match=".mp4"):
        Mp4Writer(tmp_path / "x.avi", 64, 48)
    with pytest.raises(InputError, match="fps"):
        Mp4Writer(tmp_path / "x.mp4", 64, 48, fps=0)


@pytest.mark.parametrize("camera", ["top", "follow:b"])
def test_trial_video_has_a_frame_per_frame_time_and_shows_the_robots(tmp_path, camera):
    from sim.scene.cameras import top_view_pixels
    from sim.trial import run_settings, run_trial

    scenario = scenario_from_dict(SMALL)
    path = tmp_path / f"{camera.replace(':', '-')}.mp4"
    video = VideoRecorder(path, camera=camera, fps=10, width=160)
    result = run_trial(scenario, "epso-safe", 0, settings=run_settings(time_limit_s=2.0), observer=video)
    frames, size = read_back(path)
    expected = int(np.floor(result.sim_time_s * 10 + 1e-6)) + 1  # frames at 0, 0.1, ..., the last tick
    assert len(frames) == video.frames == expected
    assert video.renders <= len(frames)
    assert size == (160, 120)  # top: the world's 4:3 aspect; follow: 3:4 of the width
    if camera == "top":
        first = frames[0].astype(float)
        for i, robot in enumerate(scenario.robots):
            col, row = top_view_pixels(scenario, np.array([robot.start]), 160, 120)[0].astype(int)
            patch = first[row - 3 : row + 4, col - 3 : col + 4].reshape(-1, 3)
            assert np.linalg.norm(patch - robot_rgb(i), axis=1).min() < 80, robot.name
    else:
        assert frames[-1].std() > 10  # the followed robot's surroundings, not a blank frame


def test_cli_render_video_checks_outputs_before_any_work(tmp_path, capsys):
    from sim.cli import main

    scenario = tmp_path / "small.yaml"
    scenario.write_text(yaml.safe_dump(SMALL))
    base = ["render", str(scenario)]
    assert main([*base, "--video", str(tmp_path / "x.avi"), "--planner", "epso-safe"]) == 2
    assert "error: --video:" in capsys.readouterr().err
    assert main([*base, "--video", str(tmp_path / "x.mp4")]) == 2  # needs a planner
    assert main([*base, "--video", str(tmp_path / "x.mp4"), "--planner", "epso-safe", "--camera", "follow:zz"]) == 2
    assert "error: camera: follow: must be one of a, b (got 'zz')" in capsys.readouterr().err  # the registries' wording
    assert main([*base, "--video", str(tmp_path / "x.mp4"), "--planner", "epso-safe", "--dynamics", "nope"]) == 2
    assert "error: dynamics: must be one of mujoco, kinematic (got 'nope')" in capsys.readouterr().err  # the registry's
    assert main(base) == 2  # neither -o nor --video
    assert not list(tmp_path.glob("x.*"))
    out = tmp_path / "v.mp4"
    code = main([*base, "--video", str(out), "--planner", "epso-safe", "--time-limit", "1", "--fps", "5",
                 "--width", "96"])  # fmt: skip
    assert code == 0
    assert "6 frames at 5 fps" in capsys.readouterr().out
    frames, size = read_back(out)
    assert len(frames) == 6 and size == (96, 72)
