"""Gymnasium Env semantics of the ego environment (written from Gymnasium's documented API and its
env_checker): spaces, reset/step signatures and types, seeding, episode end, render."""
import numpy as np
import pytest

import imapsim
from conftest import DEFAULT, EMBEDDED_SCENE, SCENARIOS


@pytest.mark.parametrize("scenario", [s for s in SCENARIOS if "/planning/" not in s])
def test_ego_env_conformance(scenario):
    env = imapsim.ego_env(scenario, episode_steps=4)
    assert env.observation_space.shape == (env._env.obs_dim,)
    assert env.action_space.shape == (2,)
    assert np.array_equal(env.action_space.low, [-5, -1]) and np.array_equal(env.action_space.high, [5, 1])
    obs, info = env.reset(seed=0)
    assert isinstance(info, dict) and obs.dtype == np.float32 and env.observation_space.contains(obs)
    n = 0
    while True:
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        n += 1
        assert env.observation_space.contains(obs)
        assert isinstance(reward, float) and isinstance(terminated, bool) and isinstance(truncated, bool)
        if terminated or truncated:
            break
    assert n <= 4 and (terminated or n == 4)
    with pytest.raises(ValueError, match="episode is over"):
        env.step(np.zeros(2, np.float32))
    env.close()


def test_the_others_keep_their_yaml_controllers():
    env = imapsim.ego_env(DEFAULT)
    roles = env.roles
    assert roles[env.ego] == "python"
    assert "imap" in roles.values()
    env.reset(seed=0)
    for _ in range(3):
        env.step(np.array([0.0, 0.0], np.float32))
    m = env.metrics()
    assert m["steps"] == 3 and m["others"] > 0


def test_log_replayed_ego_becomes_simulated():
    env = imapsim.ego_env(EMBEDDED_SCENE, episode_steps=10)
    assert env.roles[env.ego] == "python"
    obs0, _ = env.reset(seed=0)
    for _ in range(10):
        obs, _, terminated, truncated, _ = env.step(np.array([5.0, 0.0], np.float32))
    assert truncated and not terminated
    assert obs[0] > obs0[0] + 3.0  # its speed (observation[0]) grew under full acceleration


def test_seeding_as_gymnasium():
    env = imapsim.ego_env(DEFAULT, episode_steps=5)
    env.reset(seed=42)
    a = env.np_random.random()
    env.reset(seed=42)
    assert env.np_random.random() == a

    def episode(e, seed):
        o, _ = e.reset(seed=seed)
        out = [o]
        for _ in range(5):
            o, *_ = e.step(np.array([1.0, 0.05], np.float32))
            out.append(o)
        return np.stack(out)

    assert np.array_equal(episode(env, 7), episode(imapsim.ego_env(DEFAULT, episode_steps=5), 7))


def test_render_returns_an_rgb_frame():
    env = imapsim.ego_env(DEFAULT, render_mode="rgb_array", render_options={"width": 96, "height": 64})
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (64, 96, 3) and frame.dtype == np.uint8
    assert frame.std() > 0  # not a blank frame
    for _ in range(5):
        env.step(np.array([2.0, 0.0], np.float32))
    assert not np.array_equal(env.render(), frame)  # the world moved (and the clock label)
    assert imapsim.ego_env(DEFAULT).render() is None
