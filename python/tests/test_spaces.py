"""The fallback Box (used when Gymnasium is not importable) behaves as Gymnasium's Box."""
import numpy as np
import pytest

import imapsim
from conftest import DEFAULT
from imapsim.spaces import _FallbackBox


def test_fallback_box_contains_samples_and_seeds():
    box = _FallbackBox(np.array([-5, -1], np.float32), np.array([5, 1], np.float32))
    assert box.shape == (2,) and box.dtype == np.float32
    box.seed(3)
    a = [box.sample() for _ in range(100)]
    assert all(box.contains(x) and x.dtype == np.float32 for x in a)
    box.seed(3)
    assert np.array_equal(box.sample(), a[0])  # same seed, same samples
    assert not box.contains(np.array([6.0, 0.0], np.float32))
    assert not box.contains(np.zeros(3, np.float32))
    assert not box.contains(np.zeros(2, np.float64))  # float64 does not cast safely to float32
    assert not box.contains("not an array")
    unbounded = _FallbackBox(np.array([-np.inf, 0], np.float32), np.array([np.inf, np.inf], np.float32), seed=0)
    assert np.all(np.isfinite(unbounded.sample())) and unbounded.sample()[1] >= 0
    with pytest.raises(ValueError):
        _FallbackBox(np.ones(2), np.zeros(2))


def test_env_spaces_describe_the_observations():
    env = imapsim.parallel_env(DEFAULT, observation={"max_agents": 3, "max_road_points": 5})
    a = env.possible_agents[0]
    space = env.observation_space(a)
    assert space.shape == (7 + 3 * 13 + 5 * 12,) and space.dtype == np.float32
    obs, _ = env.reset(seed=0)
    assert all(space.contains(o) for o in obs.values())
    assert not space.contains(obs[a] + 1e9)  # bounds are finite and enforced
