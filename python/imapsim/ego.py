"""A Gymnasium environment for the ego: the ego acts from Python, every other agent is driven by
its scenario YAML controller (IMAP, IDM, log replay, ...). Derives from gymnasium.Env when
Gymnasium is importable; without it the class keeps the same interface (np_random, spaces,
reset(seed=, options=), step, render, close)."""
import json

import numpy as np

from imapsim import _core
from imapsim.parallel import RENDER_MODES, _check_options
from imapsim.scenarios import load_config
from imapsim.spaces import Box

try:  # pragma: no cover - depends on the machine
    import gymnasium as _gym
    _EnvBase = _gym.Env
except ImportError:
    _gym = None
    _EnvBase = object


class EgoEnv(_EnvBase):
    metadata = {"render_modes": RENDER_MODES, "render_fps": 10}

    def __init__(self, scenario, render_mode=None, render_options=None, **overrides):
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise ValueError(f"render_mode must be None or one of {RENDER_MODES}, got {render_mode!r}")
        self._config = load_config(scenario, overrides)
        options = dict(render_options or {}) if render_mode else None
        self._env = _core.DrivenEnv(self._config, "ego", [], options)
        self.render_mode = render_mode
        self.metadata = dict(type(self).metadata, render_fps=self._env.render_fps)
        self.ego = self._env.possible_agents[0]
        self.observation_space = Box(self._env.observation_low, self._env.observation_high, dtype=np.float32)
        self.action_space = Box(self._env.action_low, self._env.action_high, dtype=np.float32)
        self._np_random = None
        self._episode_over = True

    @property
    def np_random(self):
        """The environment's numpy Generator (Gymnasium's seeding: reset(seed=) re-seeds it)."""
        if self._np_random is None:
            self._np_random = np.random.default_rng()
        return self._np_random

    @np_random.setter
    def np_random(self, value):
        self._np_random = value

    def reset(self, *, seed=None, options=None):
        options = _check_options(options)
        if seed is not None:
            seed = int(seed)
            if seed < 0:
                raise ValueError(f"reset: seed must be >= 0, got {seed}")
            self._np_random = np.random.default_rng(seed)
        observations, infos = self._env.reset(seed, float(options.get("initial_position_noise_m", 0.0)))
        self._episode_over = False
        return observations[self.ego], infos[self.ego]

    def step(self, action):
        if self._episode_over:
            raise ValueError("step: the episode is over (or reset() was not called); call reset()")
        observations, rewards, terminations, truncations, infos = self._env.step({self.ego: action})
        terminated = bool(terminations[self.ego])
        truncated = bool(truncations[self.ego]) or (self._env.done and not terminated)
        self._episode_over = terminated or truncated
        return observations[self.ego], float(rewards[self.ego]), terminated, truncated, infos[self.ego]

    def render(self):
        if self.render_mode is None:
            return None
        return self._env.render()

    def close(self):
        self._env.close()

    def metrics(self):
        """The episode's metrics so far, as `imapsim run --metrics-json` writes them."""
        return json.loads(self._env.metrics_json())

    @property
    def roles(self):
        return self._env.roles


if _gym is not None and "imapsim/Ego-v0" not in _gym.registry:  # gymnasium.make("imapsim/Ego-v0", scenario=...)
    _gym.register(id="imapsim/Ego-v0", entry_point="imapsim.ego:EgoEnv")


def ego_env(scenario, **kwargs):
    """A Gymnasium environment of the ego in `scenario` (path or shipped name); see EgoEnv."""
    return EgoEnv(scenario, **kwargs)
