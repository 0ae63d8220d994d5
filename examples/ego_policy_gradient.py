"""A short policy-gradient (REINFORCE, reward-to-go with a per-step baseline) loop for the ego in PyTorch: the ego
learns to drive along its lane among the IMAP-driven vehicles of the default scene, and the
mean episode return rises within a few minutes on two cores.

    PYTHONPATH=build/release/python OPENBLAS_NUM_THREADS=1 python3 examples/ego_policy_gradient.py

Needs Debian's python3-torch.
"""
import argparse
import time

import numpy as np
import torch

import imapsim


class GaussianPolicy(torch.nn.Module):
    def __init__(self, obs_dim, hidden=64):
        super().__init__()
        self.net = torch.nn.Sequential(torch.nn.Linear(obs_dim, hidden), torch.nn.Tanh(),
                                       torch.nn.Linear(hidden, hidden), torch.nn.Tanh(),
                                       torch.nn.Linear(hidden, 2))
        self.log_std = torch.nn.Parameter(torch.full((2,), -0.5))

    def dist(self, obs):
        return torch.distributions.Normal(self.net(obs), self.log_std.exp())


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="default")
    p.add_argument("--iterations", type=int, default=100)
    p.add_argument("--episodes", type=int, default=8, help="episodes per update")
    p.add_argument("--steps", type=int, default=40, help="episode length (0.1 s steps)")
    p.add_argument("--lr", type=float, default=3e-3)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()
    torch.manual_seed(args.seed)
    torch.set_num_threads(1)

    # A small observation (self + 4 nearest agents, no road points) keeps the example quick.
    env = imapsim.ego_env(args.scenario, episode_steps=args.steps,
                          observation={"max_agents": 4, "max_road_points": 0})
    low, high = torch.tensor(env.action_space.low), torch.tensor(env.action_space.high)
    policy = GaussianPolicy(env.observation_space.shape[0])
    optimiser = torch.optim.Adam(policy.parameters(), lr=args.lr)
    scale = 0.1  # observations are metres and m/s; bring them near unit range
    history = []
    t0 = time.time()
    episode_seed = args.seed
    for it in range(args.iterations):
        log_probs = torch.zeros(args.episodes, args.steps)
        to_go = torch.zeros(args.episodes, args.steps)  # reward-to-go, 0 after the episode ended
        mask = torch.zeros(args.episodes, args.steps)
        returns = []
        for e in range(args.episodes):
            obs, _ = env.reset(seed=episode_seed)
            episode_seed += 1
            rewards, lp = [], []
            while True:
                d = policy.dist(torch.as_tensor(obs) * scale)
                raw = d.sample()
                lp.append(d.log_prob(raw).sum())
                action = torch.max(torch.min(raw, high), low).numpy()
                obs, reward, terminated, truncated, _ = env.step(action)
                rewards.append(reward)
                if terminated or truncated:
                    break
            t = len(rewards)
            log_probs[e, :t] = torch.stack(lp)
            to_go[e, :t] = torch.tensor(np.cumsum(rewards[::-1])[::-1].copy(), dtype=torch.float32)
            mask[e, :t] = 1
            returns.append(sum(rewards))
        # Per-step baseline: the batch's mean reward-to-go at that step.
        baseline = (to_go * mask).sum(0) / mask.sum(0).clamp(min=1)
        advantage = (to_go - baseline) * mask
        advantage = advantage / (advantage[mask > 0].std() + 1e-6)
        loss = -(log_probs * advantage).sum() / mask.sum()
        r = torch.tensor(returns)
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        history.append(float(r.mean()))
        print(f"iteration {it + 1:3d}  mean return {history[-1]:8.2f}  ({time.time() - t0:5.0f} s)", flush=True)
    k = max(1, len(history) // 5)
    print(f"mean return: first {k} iterations {np.mean(history[:k]):.2f} -> last {k} {np.mean(history[-k:]):.2f}")


if __name__ == "__main__":
    main()
