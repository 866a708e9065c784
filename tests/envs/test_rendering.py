"""Frames: shape, dtype, and the beam moves between frames."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from beam_env.envs.rendering import FRAME_SIZE, exaggeration_factor


@pytest.mark.parametrize("scenario", ["paper-fig5", "random-maneuver"])
def test_rgb_frames(env_id, scenario):
    env = gym.make(env_id, scenario=scenario, render_mode="rgb_array")
    env.reset(seed=2)
    first = env.render()
    assert first.shape == (FRAME_SIZE[1], FRAME_SIZE[0], 3) and first.dtype == np.uint8
    frames = [first]
    for _ in range(3):
        for _ in range(40):
            env.step(env.action_space.sample())
        frames.append(env.render())
    for a, b in zip(frames, frames[1:], strict=False):
        assert a.shape == b.shape
        assert np.count_nonzero(np.any(a != b, axis=2)) > 100  # the arm, beam and trace moved
    # something is drawn beyond the background and the text
    assert len(np.unique(first.reshape(-1, 3), axis=0)) > 10
    env.close()
    env.close()  # closing twice is allowed


def test_render_before_reset_and_without_mode(env_id):
    env = gym.make(env_id, render_mode="rgb_array").unwrapped
    with pytest.raises(RuntimeError):
        env.render()
    plain = gym.make(env_id).unwrapped
    plain.reset(seed=0)
    with pytest.warns(UserWarning):
        assert plain.render() is None


def test_human_mode_headless_does_not_fail(env_id, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    env = gym.make(env_id, render_mode="human", scenario="paper-fig5")
    env.reset(seed=0)
    env.step(env.action_space.sample())
    assert env.render() is None
    env.close()


def test_vector_frames(env_id):
    vec = gym.make_vec(env_id, num_envs=2, render_mode="rgb_array")
    vec.reset(seed=0)
    for _ in range(5):
        vec.step(vec.action_space.sample())
    frames = vec.render()
    assert len(frames) == 2 and all(f.shape == (FRAME_SIZE[1], FRAME_SIZE[0], 3) for f in frames)
    assert not np.array_equal(frames[0], frames[1])


def test_exaggeration_factor_is_round():
    assert exaggeration_factor(3.97e-4, 1.0) == 200.0
    assert exaggeration_factor(1e-3, 1.0) == 100.0
    assert exaggeration_factor(2.6e-4, 1.0) == 200.0


def test_record_video_with_the_video_extra(tmp_path):
    """``pip install beam_env[video]`` (moviepy) is what Gymnasium's RecordVideo needs."""
    pytest.importorskip("moviepy")
    env = gym.make("beam_env/SlidingMassBeam-v0", render_mode="rgb_array", horizon=0.2, n_grid=101)
    env = gym.wrappers.RecordVideo(
        env, str(tmp_path / "videos"), episode_trigger=lambda episode: True, disable_logger=True
    )
    env.reset(seed=0)
    truncated = False
    while not truncated:
        _, _, _, truncated, _ = env.step(env.action_space.sample())
    env.close()
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000
