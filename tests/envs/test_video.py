"""Gymnasium's RecordVideo wrapper writes an .mp4 of an env's rgb_array frames (moviepy, the
video extra)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import RecordVideo

import virtualtools.envs  # noqa: F401

pytest.importorskip("moviepy", reason="moviepy is not installed (the video extra: pip install -e '.[video]')")


def test_record_video_writes_an_mp4_of_the_episode(tmp_path):
    env = RecordVideo(
        gym.make("VirtualTools/Bridge_A-Attempts-v0", render_mode="rgb_array", render_size=120),
        str(tmp_path / "videos"),
        name_prefix="bridge",
    )
    env.reset(seed=0)
    placements = [(0, (10.0, 10.0)), (0, (310.0, 550.0)), (1, (500.0, 400.0))]  # an illegal one, two runs
    for tool, pos in placements:
        _, _, terminated, truncated, _ = env.step({"tool": tool, "position": np.array(pos, dtype=np.float32)})
        assert not (terminated or truncated)
    env.close()
    (video,) = (tmp_path / "videos").glob("*.mp4")
    assert video.name == "bridge-episode-0.mp4"
    assert b"ftyp" in video.read_bytes()[:64]  # an MP4 container
    from moviepy.video.io.VideoFileClip import VideoFileClip

    clip = VideoFileClip(str(video))
    try:  # 4 frames (the reset and 3 steps) at the env's 2 frames per second
        assert tuple(clip.size) == (120, 120) and clip.duration == pytest.approx(2.0, abs=0.6)
    finally:
        clip.close()
