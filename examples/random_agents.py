"""Random agents in a real WOMD scene through the PettingZoo parallel API, saved as an MP4.

    PYTHONPATH=build/release/python python3 examples/random_agents.py --video out/random_agents.mp4

(or, after `pip install .` into a venv, plain `python3 examples/random_agents.py`).
"""
import argparse

import imapsim


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="default", help="scenario YAML or shipped name (default: default)")
    p.add_argument("--video", default="out/random_agents.mp4")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--steps", type=int, default=60)
    p.add_argument("--force", action="store_true", help="overwrite the video")
    args = p.parse_args()

    env = imapsim.parallel_env(args.scenario, episode_steps=args.steps, render_mode="rgb_array",
                               render_options={"width": 512, "height": 512})
    observations, infos = env.reset(seed=args.seed)
    for agent in env.possible_agents:
        env.action_space(agent).seed(args.seed)
    total = {a: 0.0 for a in env.possible_agents}
    with imapsim.VideoWriter(args.video, 512, 512, fps=env.metadata["render_fps"], force=args.force) as video:
        video.write(env.render())
        while env.agents:
            actions = {a: env.action_space(a).sample() for a in env.agents}
            observations, rewards, terminations, truncations, infos = env.step(actions)
            for a, r in rewards.items():
                total[a] += r
            video.write(env.render())
        frames = video.frames_written
    m = env.metrics()
    print(f"{len(env.possible_agents)} random agents, {m['steps']} steps, collisions {m['collisions']}, "
          f"offroad {m['offroad']}, mean return {sum(total.values()) / max(len(total), 1):.2f}")
    print(f"video: {args.video} ({frames} frames)")


if __name__ == "__main__":
    main()
