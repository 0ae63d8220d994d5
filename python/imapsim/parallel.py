"""PettingZoo's parallel API over the engine: every controlled agent acts at every step.

When PettingZoo is importable ParallelEnv derives from pettingzoo.ParallelEnv; without it the
class has the same attributes and methods (possible_agents, agents, num_agents,
max_num_agents, observation_space(agent), action_space(agent), reset, step, render, close,
state) and behaves the same.
"""
import json
import warnings

import numpy as np

from imapsim import _core
from imapsim.scenarios import control_arguments, load_config
from imapsim.spaces import Box

try:  # pragma: no cover - depends on the machine
    from pettingzoo import ParallelEnv as _ParallelBase
    PETTINGZOO_AVAILABLE = True
except ImportError:
    _ParallelBase = object
    PETTINGZOO_AVAILABLE = False

RENDER_MODES = ["rgb_array"]


RESET_OPTIONS = ("initial_position_noise_m",)


def _check_options(options, allowed=RESET_OPTIONS):
    if options is None:
        return {}
    if not isinstance(options, dict):
        raise ValueError(f"reset: options must be a dict or None, got {type(options).__name__}")
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        # A warning, not an error: PettingZoo's and Gymnasium's API tests pass arbitrary options.
        warnings.warn(f"reset: ignoring unknown options {unknown} (scenario keys such as start_step are "
                      "overrides given when the environment is made)")
    return options


class ParallelEnv(_ParallelBase):
    """Every agent in `controlled` acts from Python; the others keep their YAML controllers.

    controlled: "all" (every simulated agent at the start step), "ego", or a list of agent names.
    render_mode: None or "rgb_array" (render() returns an (H, W, 3) uint8 frame).
    render_options: dict of width, height, view_radius_m, whole_scene, rotate_with_ego, show_ids,
    show_legend. overrides: scenario YAML keys.
    """

    metadata = {"name": "imapsim_parallel_v0", "render_modes": RENDER_MODES, "render_fps": 10,
                "is_parallelizable": True}

    def __init__(self, scenario, controlled="all", render_mode=None, render_options=None, **overrides):
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise ValueError(f"render_mode must be None or one of {RENDER_MODES}, got {render_mode!r}")
        self._config = load_config(scenario, overrides)
        mode, names = control_arguments(controlled)
        options = dict(render_options or {}) if render_mode else None
        self._env = _core.DrivenEnv(self._config, mode, names, options)
        self.render_mode = render_mode
        self.metadata = dict(type(self).metadata, render_fps=self._env.render_fps)
        self.possible_agents = list(self._env.possible_agents)
        self.agents = []
        obs_low, obs_high = self._env.observation_low, self._env.observation_high
        act_low, act_high = self._env.action_low, self._env.action_high
        # One space object per agent and env, returned by every call (PettingZoo's contract).
        self.observation_spaces = {a: Box(obs_low, obs_high, dtype=np.float32) for a in self.possible_agents}
        self.action_spaces = {a: Box(act_low, act_high, dtype=np.float32) for a in self.possible_agents}
        self._closed = False

    # --- PettingZoo API -------------------------------------------------------------------------
    def observation_space(self, agent):
        try:
            return self.observation_spaces[agent]
        except KeyError:
            raise KeyError(f"unknown agent {agent!r} (possible agents: {self.possible_agents})") from None

    def action_space(self, agent):
        try:
            return self.action_spaces[agent]
        except KeyError:
            raise KeyError(f"unknown agent {agent!r} (possible agents: {self.possible_agents})") from None

    @property
    def num_agents(self):
        return len(self.agents)

    @property
    def max_num_agents(self):
        return len(self.possible_agents)

    def reset(self, seed=None, options=None):
        """options: {"initial_position_noise_m": sigma} adds Gaussian noise (drawn from the episode
        seed) to the start positions of the simulated agents."""
        options = _check_options(options)
        if seed is not None:
            seed = int(seed)
            if seed < 0:
                raise ValueError(f"reset: seed must be >= 0, got {seed}")
            for i, agent in enumerate(self.possible_agents):
                self.action_spaces[agent].seed(seed + i)
                self.observation_spaces[agent].seed(seed + i)
        observations, infos = self._env.reset(seed, float(options.get("initial_position_noise_m", 0.0)))
        self.agents = list(observations)
        return observations, infos

    def step(self, actions):
        if not self.agents and self._env.done:
            raise ValueError("step: the episode is over; call reset()")
        observations, rewards, terminations, truncations, infos = self._env.step(actions)
        self.agents = [a for a in self.agents if not (terminations[a] or truncations[a])]
        if self._env.done:
            self.agents = []
        return observations, rewards, terminations, truncations, infos

    def render(self):
        if self.render_mode is None:
            warnings.warn("render() called without render_mode; make the env with render_mode='rgb_array'")
            return None
        return self._env.render()

    def state(self):
        """Every track of the scene now, shape (tracks, 6): x, y, cos, sin (scene frame), speed, present."""
        return self._env.state()

    def close(self):
        if not self._closed:
            self._env.close()
            self._closed = True

    # --- beyond PettingZoo ----------------------------------------------------------------------
    def metrics(self):
        """The episode's metrics so far, as `imapsim run --metrics-json` writes them."""
        return json.loads(self._env.metrics_json())

    def returns(self):
        """Summed reward per agent driven from Python since the last reset."""
        return self._env.returns()

    @property
    def roles(self):
        """Controller name of every track (agents driven from Python: 'python')."""
        return self._env.roles

    @property
    def ego(self):
        return self._env.ego

    @property
    def episode_seed(self):
        return self._env.episode_seed


def parallel_env(scenario, **kwargs):
    """A PettingZoo parallel environment of `scenario` (path or shipped name); see ParallelEnv."""
    return ParallelEnv(scenario, **kwargs)
