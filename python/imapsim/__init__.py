"""imapsim: a multi-agent driving simulator on real WOMD scenes, from Python.

    import imapsim
    env = imapsim.parallel_env("scenarios/default.yaml")          # PettingZoo parallel API
    ego = imapsim.ego_env("scenarios/lane_change.yaml")            # Gymnasium Env for the ego
    vec = imapsim.VectorEnv("scenarios/default.yaml", num_envs=16)  # batched, stepped in C++

Agent names are track ids as strings. Keyword overrides are scenario YAML keys
(scenarios/README.md), e.g. ``episode_steps=40`` or ``observation={"max_agents": 8}``; they are
checked like keys written in the file. Errors carry the C++ message: ValueError for bad input
(file, field, agent), KeyError for unknown agent names, FileNotFoundError for missing files.
"""
from imapsim._core import known_controllers, data_root
from imapsim.spaces import Box, GYMNASIUM_AVAILABLE
from imapsim.parallel import ParallelEnv, parallel_env
from imapsim.ego import EgoEnv, ego_env
from imapsim.vector import VectorEnv
from imapsim.video import VideoWriter
from imapsim.scenarios import scenario_path

__all__ = [
    "parallel_env", "ParallelEnv", "ego_env", "EgoEnv", "VectorEnv", "Box", "VideoWriter",
    "scenario_path", "known_controllers", "data_root", "GYMNASIUM_AVAILABLE",
]
__version__ = "0.1.0"
