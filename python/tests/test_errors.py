"""Bad input becomes a Python exception carrying the engine's message, never a crash."""
import math

import numpy as np
import pytest

import imapsim
from conftest import DEFAULT


def test_missing_scenario_file():
    with pytest.raises(FileNotFoundError, match="no_such.yaml"):
        imapsim.parallel_env("no_such.yaml")


def test_unknown_override_key_names_the_key():
    with pytest.raises(ValueError, match="episode_stepz"):
        imapsim.parallel_env(DEFAULT, episode_stepz=3)


def test_bad_override_value_names_the_field():
    with pytest.raises(ValueError, match="episode_steps"):
        imapsim.parallel_env(DEFAULT, episode_steps=0)
    with pytest.raises(ValueError, match="overrides"):
        imapsim.parallel_env(DEFAULT, episode_steps=math.nan)


def test_unknown_controller_lists_the_known_ones():
    with pytest.raises(ValueError, match="idm"):
        imapsim.ego_env(DEFAULT, agents={"others": {"controller": "no_such_controller"}})


def test_step_errors_name_the_agent():
    env = imapsim.parallel_env(DEFAULT)
    with pytest.raises(ValueError, match="reset"):
        env.step({})
    env.reset(seed=0)
    a = env.agents[0]
    actions = {x: np.zeros(2, np.float32) for x in env.agents}
    with pytest.raises(KeyError, match="999999999"):
        env.step(dict(actions, **{"999999999": np.zeros(2)}))
    with pytest.raises(KeyError, match="not_an_id"):
        env.step(dict(actions, not_an_id=np.zeros(2)))
    with pytest.raises(ValueError, match=a):
        env.step(dict(actions, **{a: np.array([math.nan, 0.0])}))
    with pytest.raises(ValueError, match=a):
        env.step(dict(actions, **{a: np.zeros(3)}))
    missing = dict(actions)
    del missing[a]
    with pytest.raises(ValueError, match=f"no action for agent {a}"):
        env.step(missing)
    # After the errors the env still steps normally.
    _, _, _, _, infos = env.step(actions)
    assert set(infos) == set(actions)


def test_out_of_range_actions_are_clipped_and_reported():
    env = imapsim.parallel_env(DEFAULT)
    env.reset(seed=0)
    _, _, _, _, infos = env.step({x: np.array([50.0, -9.0]) for x in env.agents})
    info = next(iter(infos.values()))
    assert info["action_clipped"] and info["applied_action"] == (5.0, -1.0)


def test_bad_constructor_arguments():
    with pytest.raises(ValueError, match="render_mode"):
        imapsim.parallel_env(DEFAULT, render_mode="human")
    with pytest.raises(ValueError, match="controlled"):
        imapsim.parallel_env(DEFAULT, controlled="everyone")
    with pytest.raises(ValueError, match="42"):
        imapsim.parallel_env(DEFAULT, controlled=["42"])
    with pytest.raises(ValueError, match="width"):
        imapsim.parallel_env(DEFAULT, render_mode="rgb_array", render_options={"width": 2})
    with pytest.warns(UserWarning, match="ignoring unknown options"):
        imapsim.parallel_env(DEFAULT).reset(options={"start_step": 3})
    with pytest.raises(ValueError, match="options must be a dict"):
        imapsim.parallel_env(DEFAULT).reset(options=3)
    with pytest.raises(ValueError, match="initial_position_noise_m"):
        imapsim.parallel_env(DEFAULT).reset(options={"initial_position_noise_m": -1.0})


def test_render_without_mode_warns_and_returns_none():
    env = imapsim.parallel_env(DEFAULT)
    env.reset(seed=0)
    with pytest.warns(UserWarning):
        assert env.render() is None


def test_video_writer_refuses_to_overwrite(tmp_path):
    env = imapsim.parallel_env(DEFAULT, render_mode="rgb_array", render_options={"width": 64, "height": 48})
    env.reset(seed=0)
    path = tmp_path / "episode.mp4"
    with imapsim.VideoWriter(path, 64, 48, fps=10) as video:
        for _ in range(3):
            video.write(env.render())
            env.step({a: np.zeros(2) for a in env.agents})
        assert video.frames_written == 3
    assert path.stat().st_size > 0
    with pytest.raises(ValueError, match="exists"):
        imapsim.VideoWriter(path, 64, 48)
    with pytest.raises(ValueError, match="H, W, 3"):
        imapsim.VideoWriter(tmp_path / "b.mp4", 64, 48).write(np.zeros((48, 64), np.uint8))
