"""No memory growth over 10,000 steps through the Python API (resident set size checked)."""
import numpy as np

import imapsim
from conftest import DEFAULT


def rss_mib():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    raise RuntimeError("no VmRSS in /proc/self/status")


def test_no_memory_growth_over_10000_steps():
    env = imapsim.parallel_env(DEFAULT, episode_steps=50, observation={"max_road_points": 200})
    action = np.array([0.2, 0.0], np.float32)

    def run(steps):
        done = 0
        while done < steps:
            if not env.agents:
                env.reset()
            env.step({a: action for a in env.agents})
            done += 1

    env.reset(seed=0)
    run(1000)  # warm-up: allocator pools and caches reach their size
    before = rss_mib()
    run(10000)
    growth = rss_mib() - before
    assert growth < 8.0, f"RSS grew by {growth:.1f} MiB over 10,000 steps"
