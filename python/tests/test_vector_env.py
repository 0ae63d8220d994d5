"""VectorEnv: batched stepping in C++ equals N single environments stepped in a loop."""
import numpy as np
import pytest

import imapsim
from conftest import DEFAULT, REPO

SCENES = [str(REPO / "scenarios" / "default.yaml"), str(REPO / "scenarios" / "traffic_lights.yaml")]


def single_envs_reference(num_envs, seed, actions_seq, **overrides):
    """Runs N parallel_envs with the VectorEnv's seeds and auto-reset rule; returns per step the
    (observations, alive, rewards, episode_done) arrays the VectorEnv should give."""
    envs = [imapsim.parallel_env(SCENES[i % len(SCENES)], **overrides) for i in range(num_envs)]
    a_max = max(len(e.possible_agents) for e in envs)
    d = envs[0].observation_space(envs[0].possible_agents[0]).shape[0]

    def fill(i, obs, out_obs, out_alive):
        for k, name in enumerate(envs[i].possible_agents):
            if name in obs and name in envs[i].agents:
                out_obs[i, k] = obs[name]
                out_alive[i, k] = True

    obs0, alive0 = np.zeros((num_envs, a_max, d), np.float32), np.zeros((num_envs, a_max), bool)
    for i, e in enumerate(envs):
        fill(i, e.reset(seed=seed + i)[0], obs0, alive0)
    steps = []
    alive = alive0
    for actions in actions_seq:
        obs_t, alive_t = np.zeros_like(obs0), np.zeros_like(alive0)
        rew_t, done_t = np.zeros((num_envs, a_max), np.float32), np.zeros(num_envs, bool)
        for i, e in enumerate(envs):
            act = {name: actions[i, k] for k, name in enumerate(e.possible_agents) if alive[i, k]}
            obs, rew, term, trunc, _ = e.step(act)
            for k, name in enumerate(e.possible_agents):
                if name in rew:
                    rew_t[i, k] = rew[name]
            if not e.agents:
                done_t[i] = True
                obs, _ = e.reset()
            fill(i, obs, obs_t, alive_t)
        steps.append((obs_t, alive_t, rew_t, done_t))
        alive = alive_t
    return a_max, obs0, alive0, steps


@pytest.mark.parametrize("threads", [1, 2])
def test_vector_env_equals_single_envs(threads):
    n, steps = 3, 14
    vec = imapsim.VectorEnv(SCENES, num_envs=n, threads=threads, episode_steps=6)
    rng = np.random.default_rng(1)
    actions_seq = [rng.uniform([-5, -1], [5, 1], size=(n, vec.max_agents, 2)).astype(np.float32) for _ in range(steps)]
    a_max, obs0, alive0, ref = single_envs_reference(n, 100, actions_seq, episode_steps=6)
    assert vec.max_agents == a_max
    assert vec.num_scene_models == 2  # envs 0 and 2 share default.yaml's compiled scene
    obs, info = vec.reset(seed=100)
    assert obs.shape == (n, a_max, vec.obs_dim) and obs.dtype == np.float32
    assert np.array_equal(obs, obs0) and np.array_equal(info["alive"], alive0)
    dones = 0
    for t, actions in enumerate(actions_seq):
        obs, rewards, terminated, truncated, info = vec.step(actions)
        r_obs, r_alive, r_rew, r_done = ref[t]
        assert np.array_equal(obs, r_obs), t
        assert np.array_equal(info["alive"], r_alive), t
        assert np.array_equal(rewards, r_rew), t
        assert np.array_equal(info["episode_done"], r_done), t
        dones += int(r_done.sum())
        if r_done.any():
            assert np.all(info["episode_length"][r_done] == 6)
    assert dones >= n  # every env auto-reset at least once


def test_vector_env_is_deterministic_and_shares_its_buffers():
    def run(threads):
        vec = imapsim.VectorEnv(DEFAULT, num_envs=4, threads=threads, episode_steps=5)
        assert vec.num_scene_models == 1  # one compiled scene stepped by 4 envs on `threads` threads
        obs, _ = vec.reset(seed=9)
        first = obs
        out = []
        for _ in range(8):
            obs, rew, *_ = vec.step(np.full((4, vec.max_agents, 2), 0.5, np.float32))
            out.append((obs.copy(), rew.copy()))
        assert obs is first or np.shares_memory(obs, first)  # one buffer, no copy per step
        return out

    a, b = run(1), run(2)
    for (oa, ra), (ob, rb) in zip(a, b):
        assert np.array_equal(oa, ob) and np.array_equal(ra, rb)


def test_vector_env_errors():
    vec = imapsim.VectorEnv(DEFAULT, num_envs=2)
    with pytest.raises(ValueError, match="reset"):
        vec.step(np.zeros((2, vec.max_agents, 2)))
    vec.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        vec.step(np.zeros((2, vec.max_agents, 3)))
    bad = np.zeros((2, vec.max_agents, 2), np.float32)
    bad[1, 0, 0] = np.nan
    with pytest.raises(ValueError, match="env 1 agent"):
        vec.step(bad)
    with pytest.raises(ValueError, match="num_envs"):
        imapsim.VectorEnv(DEFAULT, num_envs=0)
    with pytest.raises(ValueError, match="3 seeds for 2 envs"):
        vec.reset(seed=[1, 2, 3])


def test_per_env_seeds_and_auto_reset_seeds():
    vec = imapsim.VectorEnv(DEFAULT, num_envs=2, episode_steps=2)
    vec.reset(seed=[5, 9])
    assert vec.episode_seeds == [5, 9]
    vec.reset(seed=5)
    assert vec.episode_seeds == [5, 6]  # seed + i
    for _ in range(2):
        vec.step(np.zeros((2, vec.max_agents, 2), np.float32))
    # Both episodes ended and auto-reset with the next seed of each env's sequence, as a single
    # env reset without a seed after reset(seed=5 + i).
    expected = []
    for i in range(2):
        single = imapsim.parallel_env(DEFAULT, episode_steps=2)
        single.reset(seed=5 + i)
        single.reset()
        expected.append(single.episode_seed)
    assert vec.episode_seeds == expected and expected[0] not in (5, 6)
