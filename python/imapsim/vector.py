"""N environments stepped together in C++ (threads, the GIL released), for RL trainers.

    vec = imapsim.VectorEnv("scenarios/default.yaml", num_envs=16, threads=2)
    obs, info = vec.reset(seed=0)              # obs: (N, A, D) float32, info["alive"]: (N, A) bool
    obs, rew, term, trunc, info = vec.step(actions)   # actions: (N, A, 2) float32

Slot k of env i is its k-th controlled agent (ascending track id; info["agent_ids"], -1 for an
unused slot). Only alive slots' actions are read. An env whose episode ended is reset in the same
step: its row of obs and alive belongs to the new episode, info["episode_done"][i] is True and
info["episode_return"][i] / info["episode_length"][i] describe the finished one (the summed
reward of its controlled agents and its steps). reset(seed=s) starts env i's seed sequence at
s + i (or at seeds[i] for reset(seed=[...]), one per env); each auto-reset takes the next seed of
that env's sequence.

The returned arrays are views of buffers the engine overwrites on the next step (no copies per
step); copy them to keep them.
"""
import numpy as np

from imapsim import _core
from imapsim.scenarios import control_arguments, load_config
from imapsim.spaces import Box


class VectorEnv:
    def __init__(self, scenarios, num_envs=None, threads=1, controlled="all", **overrides):
        if isinstance(scenarios, (str, bytes)) or hasattr(scenarios, "__fspath__"):
            scenarios = [scenarios]
        scenarios = list(scenarios)
        if not scenarios:
            raise ValueError("VectorEnv: give at least one scenario")
        if num_envs is None:
            num_envs = len(scenarios)
        if int(num_envs) < 1:
            raise ValueError(f"VectorEnv: num_envs must be at least 1, got {num_envs}")
        configs_by_scenario = {}
        configs = []
        for i in range(int(num_envs)):
            s = scenarios[i % len(scenarios)]
            if s not in configs_by_scenario:
                configs_by_scenario[s] = load_config(s, overrides)
            configs.append(configs_by_scenario[s])
        mode, names = control_arguments(controlled)
        self._envs = _core.BatchedEnvs(configs, mode, names, int(threads))
        self.num_envs = self._envs.num_envs
        self.max_agents = self._envs.max_agents
        self.obs_dim = self._envs.obs_dim
        self.threads = self._envs.threads
        # Envs of equal configs share one compiled scene (C++ SceneModel): built once, read by all.
        self.num_scene_models = self._envs.num_scene_models
        bounds = self._envs  # every env shares the observation and action bounds
        self.single_observation_space = Box(bounds.observation_low, bounds.observation_high, dtype=np.float32)
        self.single_action_space = Box(bounds.action_low, bounds.action_high, dtype=np.float32)
        shape = (self.num_envs, self.max_agents)
        self.observation_space = Box(np.broadcast_to(bounds.observation_low, shape + (self.obs_dim,)),
                                     np.broadcast_to(bounds.observation_high, shape + (self.obs_dim,)),
                                     dtype=np.float32)
        self.action_space = Box(np.broadcast_to(bounds.action_low, shape + (2,)),
                                np.broadcast_to(bounds.action_high, shape + (2,)), dtype=np.float32)
        self._arrays = self._envs.arrays()
        self._was_reset = False

    def _info(self):
        a = self._arrays
        return {"alive": a["alive"], "agent_ids": a["agent_ids"], "episode_done": a["episode_done"],
                "episode_return": a["episode_return"], "episode_length": a["episode_length"]}

    def reset(self, seed=None, options=None):
        if options:
            raise ValueError(f"VectorEnv.reset: unknown options {sorted(options)}")
        if seed is None:
            seed = 0
        if np.ndim(seed) == 0:
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = [int(s) for s in seed]
            if len(seeds) != self.num_envs:
                raise ValueError(f"VectorEnv.reset: {len(seeds)} seeds for {self.num_envs} envs")
        if min(seeds) < 0:
            raise ValueError(f"VectorEnv.reset: seeds must be >= 0, got {min(seeds)}")
        self._envs.reset(seeds)
        self._was_reset = True
        return self._arrays["observations"], self._info()

    def step(self, actions):
        if not self._was_reset:
            raise ValueError("VectorEnv.step: call reset() first")
        actions = np.asarray(actions, dtype=np.float32)
        if actions.shape != (self.num_envs, self.max_agents, 2):
            raise ValueError(f"VectorEnv.step: actions must have shape {(self.num_envs, self.max_agents, 2)}, "
                             f"got {actions.shape}")
        self._envs.step(np.ascontiguousarray(actions))
        a = self._arrays
        return a["observations"], a["rewards"], a["terminated"], a["truncated"], self._info()

    @property
    def episode_seeds(self):
        """The seed of each env's current episode."""
        return self._envs.episode_seeds()

    def metrics(self, i):
        """Env i's current episode metrics (as `imapsim run --metrics-json`)."""
        import json
        return json.loads(self._envs.metrics_json(int(i)))

    def close(self):
        self._envs = None
        self._arrays = None
