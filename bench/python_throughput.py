"""Agent-steps per second through the Python package, next to the C++ engine's own loop in the
same process, on one scenario (every simulated agent driven from Python, constant actions).

    PYTHONPATH=build/release/python OPENBLAS_NUM_THREADS=1 python3 bench/python_throughput.py [--scenario S] [--seconds 3]

Rows: the C++ loop (one DrivenEnv stepped in C++: the reference), parallel_env (the dict API:
one Python dict in and five out per step), VectorEnv at N = 1, 16, 64 on one thread and N = 64
on every core; each with the scenario's observations (16 agents, 1000 road points) and without
(observation sizes 0: self features only). ratio = rate / C++ loop rate on the same observation
setting (per core for the threaded row).
"""
import argparse
import os
import time

import numpy as np

import imapsim
from imapsim import _core
from imapsim.scenarios import load_config

NO_OBS = {"observation": {"max_agents": 0, "max_road_points": 0}}


def timed(run, seconds):
    """Calls run() (returns agent-steps done) until `seconds` pass; returns agent-steps/s."""
    run()  # warm-up
    done, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        done += run()
    return done / (time.perf_counter() - t0)


def cpp_rate(scenario, overrides, seconds):
    config = load_config(scenario, overrides)
    steps = 200
    while True:
        agent_steps, s = _core.bench_cpp_loop(config, "all", steps)
        if s > seconds or steps > 10 ** 7:
            return agent_steps / s
        steps *= 4


def parallel_rate(scenario, overrides, seconds):
    env = imapsim.parallel_env(scenario, **overrides)
    env.reset(seed=0)
    action = np.array([0.2, 0.0], np.float32)

    def run():
        n = 0
        for _ in range(50):
            if not env.agents:
                env.reset()
            live = env.agents
            env.step({a: action for a in live})
            n += len(live)
        return n

    return timed(run, seconds)


def vector_rate(scenario, overrides, num_envs, threads, seconds):
    vec = imapsim.VectorEnv(scenario, num_envs=num_envs, threads=threads, **overrides)
    vec.reset(seed=0)
    actions = np.zeros((num_envs, vec.max_agents, 2), np.float32)
    actions[..., 0] = 0.2
    alive = vec.reset(seed=0)[1]["alive"]

    def run():
        n = 0
        for _ in range(10):
            n += int(alive.sum())  # the slots that act in this step
            vec.step(actions)
        return n

    return timed(run, seconds)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="scenarios/default.yaml")
    p.add_argument("--seconds", type=float, default=3.0, help="time per row")
    args = p.parse_args()
    cores = os.cpu_count() or 1
    print(f"scenario {args.scenario}, {cores} cores, {args.seconds:.0f} s per row")
    print(f"| {'':28s} | {'with obs (agent-steps/s)':>25s} | {'ratio':>6s} | {'no obs (agent-steps/s)':>23s} | {'ratio':>6s} |")
    print(f"|{'-' * 30}|{'-' * 27}|{'-' * 8}|{'-' * 25}|{'-' * 8}|")
    ref = {}
    for label, obs in (("with", {}), ("without", NO_OBS)):
        ref[label] = cpp_rate(args.scenario, obs, args.seconds)
    rows = [("C++ loop (reference)", lambda o: cpp_rate(args.scenario, o, args.seconds), 1),
            ("parallel_env (dict API)", lambda o: parallel_rate(args.scenario, o, args.seconds), 1)]
    for n in (1, 16, 64):
        rows.append((f"VectorEnv N={n}, 1 thread", lambda o, n=n: vector_rate(args.scenario, o, n, 1, args.seconds), 1))
    rows.append((f"VectorEnv N=64, {cores} threads", lambda o: vector_rate(args.scenario, o, 64, cores, args.seconds), cores))
    for label, fn, threads in rows:
        with_obs = ref["with"] if label.startswith("C++") else fn({})
        no_obs = ref["without"] if label.startswith("C++") else fn(NO_OBS)
        print(f"| {label:28s} | {with_obs:25,.0f} | {with_obs / threads / ref['with']:6.2f} | "
              f"{no_obs:23,.0f} | {no_obs / threads / ref['without']:6.2f} |", flush=True)


if __name__ == "__main__":
    main()
