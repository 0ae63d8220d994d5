"""PettingZoo parallel API semantics (written from PettingZoo's documented contract and its
parallel_api_test), on every shipped scenario."""
import numpy as np
import pytest

import imapsim
from conftest import DEFAULT, SCENARIOS, random_actions


def test_there_are_scenarios_to_check():
    assert DEFAULT in SCENARIOS and len(SCENARIOS) >= 5


def test_shipped_scenarios_by_name_from_any_directory():
    env = imapsim.parallel_env("default")  # scenario_path: the checkout's scenarios/default.yaml
    assert {env.roles[a] for a in env.possible_agents} == {"python"}
    ego = imapsim.ego_env("lane_change", episode_steps=2)  # the others load ../models/imap_map.pt
    ego.reset(seed=0)
    ego.step(np.zeros(2, np.float32))
    with pytest.raises(FileNotFoundError, match="no_such_scenario"):
        imapsim.parallel_env("no_such_scenario")


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_parallel_api_conformance(scenario):
    env = imapsim.parallel_env(scenario, episode_steps=6)
    assert env.metadata["name"] and "rgb_array" in env.metadata["render_modes"]
    assert env.metadata["render_fps"] == pytest.approx(10.0)
    assert env.possible_agents and all(isinstance(a, str) for a in env.possible_agents)
    assert len(set(env.possible_agents)) == len(env.possible_agents)
    assert env.max_num_agents == len(env.possible_agents)
    for a in env.possible_agents:
        # The same object on every call, and a distinct object per agent of this env.
        assert env.observation_space(a) is env.observation_space(a)
        assert env.action_space(a) is env.action_space(a)
    if len(env.possible_agents) > 1:
        a, b = env.possible_agents[:2]
        assert env.observation_space(a) is not env.observation_space(b)

    observations, infos = env.reset(seed=3)
    assert set(observations) == set(env.agents) == set(infos)
    assert set(env.agents) <= set(env.possible_agents)
    assert env.num_agents == len(env.agents)
    for a, o in observations.items():
        assert o.dtype == np.float32 and env.observation_space(a).contains(o), a
    start = {infos[a]["step"] for a in infos}
    assert len(start) == 1
    start = start.pop()
    rng = np.random.default_rng(0)
    steps = 0
    while env.agents:
        live = list(env.agents)
        observations, rewards, terminations, truncations, infos = env.step(random_actions(env, rng))
        steps += 1
        # Every dict has exactly the agents that were live before the step.
        for d in (observations, rewards, terminations, truncations, infos):
            assert set(d) == set(live)
        for a in live:
            assert env.observation_space(a).contains(observations[a])
            assert isinstance(rewards[a], float) and np.isfinite(rewards[a])
            assert isinstance(terminations[a], bool) and isinstance(truncations[a], bool)
            assert infos[a]["step"] == start + steps
        # Done agents are removed and never come back.
        done = {a for a in live if terminations[a] or truncations[a]}
        assert not (done & set(env.agents))
        assert set(env.agents) <= set(live)
    assert steps == 6  # truncated at episode_steps
    assert all(truncations[a] or terminations[a] for a in live)
    with pytest.raises(ValueError):
        env.step({})
    state = env.state()
    assert state.ndim == 2 and state.shape[1] == 6
    env.close()
    env.close()  # harmless twice


def test_reset_is_deterministic_and_seeds_restart_the_sequence():
    def rollout(env, seed, steps=5):
        obs, _ = env.reset(seed=seed)
        out = [np.concatenate([obs[a] for a in sorted(obs)])]
        for _ in range(steps):
            obs, *_ = env.step({a: np.array([1.0, 0.1], np.float32) for a in env.agents})
            out.append(np.concatenate([obs[a] for a in sorted(obs)]))
        return out

    env = imapsim.parallel_env(DEFAULT)
    first = rollout(env, 11)
    again = rollout(imapsim.parallel_env(DEFAULT), 11)
    for x, y in zip(first, again):
        assert np.array_equal(x, y)
    # Without a seed the next episode seed is drawn from the sequence the last seed started.
    env.reset(seed=5)
    s1 = env.episode_seed
    env.reset()
    s2 = env.episode_seed
    env2 = imapsim.parallel_env(DEFAULT)
    env2.reset(seed=5)
    env2.reset()
    assert s1 == 5 and s2 == env2.episode_seed and s2 != 5


def test_reset_option_initial_position_noise():
    env = imapsim.parallel_env(DEFAULT)
    env.reset(seed=3)
    clean = env.state().copy()
    env.reset(seed=3, options={"initial_position_noise_m": 0.5})
    noisy = env.state().copy()
    env.reset(seed=3, options={"initial_position_noise_m": 0.5})
    assert np.array_equal(env.state(), noisy)  # drawn from the episode seed
    moved = np.linalg.norm(noisy[:, :2] - clean[:, :2], axis=1)
    simulated = [i for i, name in enumerate(env.roles) if env.roles[name] == "python"]
    assert moved[simulated].max() > 0.1 and 0.05 < np.median(moved[simulated]) < 2.0


def test_subset_of_agents_from_python_the_others_keep_their_controllers():
    full = imapsim.parallel_env(DEFAULT)
    assert len(full.possible_agents) >= 3
    chosen = full.possible_agents[1:3]
    env = imapsim.parallel_env(DEFAULT, controlled=chosen)
    assert env.possible_agents == sorted(chosen, key=int)
    roles = env.roles
    assert all(roles[a] == "python" for a in chosen)
    assert any(r == "imap" for a, r in roles.items() if a not in chosen)
    assert roles[env.ego] == "idm"
    env.reset(seed=0)
    # The ego (IDM) and the unchosen IMAP agents move without actions from Python.
    before = env.state().copy()
    for _ in range(5):
        env.step({a: np.zeros(2, np.float32) for a in env.agents})
    after = env.state()
    assert np.linalg.norm(after[:, :2] - before[:, :2], axis=1).max() > 1.0
    with pytest.raises(KeyError, match="not one of this env"):
        env.step({full.possible_agents[0]: np.zeros(2)})


def test_metrics_and_returns_match_the_episode():
    env = imapsim.parallel_env(DEFAULT, episode_steps=10)
    env.reset(seed=0)
    total = {}
    while env.agents:
        _, rewards, *_ = env.step({a: np.array([0.5, 0.0]) for a in env.agents})
        for a, r in rewards.items():
            total[a] = total.get(a, 0.0) + r
    m = env.metrics()
    assert m["steps"] == 10 and m["agents"] == len(env.possible_agents)
    returns = env.returns()
    for a, r in total.items():
        assert returns[a] == pytest.approx(r, rel=1e-12)
