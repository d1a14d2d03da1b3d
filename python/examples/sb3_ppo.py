"""Stable-Baselines3 PPO on an mphrl world, through the Python package.

    pip install ./python stable-baselines3
    python python/examples/sb3_ppo.py --env point --steps 300000
    python python/examples/sb3_ppo.py --env ant --steps 3000000 --threads 2

Prints, per rollout, the steps so far, the mean return and success of the episodes that
ended, and at the end the success of deterministic (mean-action) episodes from fresh starts.
The schedule is the paper's PPO for the ant (16 actors x 2048 steps, minibatches of 256 per
actor, 10 epochs) and the point world's smaller one (16 x 256, minibatches of 64 per actor).
"""

import argparse
import time

import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback

from mphrl.sb3 import Sb3VecEnv

WORLDS = {
    # kind, steps per actor, minibatch per actor, hidden layers
    "point": ("point-maze", 256, 64, [64, 64]),
    "ant": ("ant-maze", 2048, 256, [64, 64]),
}


class Progress(BaseCallback):
    """One line per rollout: steps, episodes ended, their mean return and success."""

    def __init__(self):
        super().__init__()
        self.t0 = time.perf_counter()
        self.returns, self.successes = [], []

    def _on_step(self):
        for info in self.locals["infos"]:
            if "episode" in info:
                self.returns.append(info["episode"]["r"])
                self.successes.append(info["is_success"])
        return True

    def _on_rollout_end(self):
        if self.returns:
            print(
                f"{self.num_timesteps:>9} steps | {len(self.returns):>3} episodes, "
                f"return {np.mean(self.returns):8.1f}, success {np.mean(self.successes):.2f} | "
                f"{self.num_timesteps / (time.perf_counter() - self.t0):6.0f} steps/s",
                flush=True,
            )
        self.returns, self.successes = [], []


def evaluate(model, kind, maze, episodes, seed):
    """Success rate and mean return of `episodes` deterministic episodes."""
    env = Sb3VecEnv(kind, num_envs=episodes, maze=maze, seed=seed)
    obs = env.reset()
    done = np.zeros(episodes, bool)
    returns, success = np.zeros(episodes), np.zeros(episodes, bool)
    while not done.all():
        action, _ = model.predict(obs, deterministic=True)
        obs, reward, dones, infos = env.step(action)
        returns += np.where(done, 0.0, reward)
        for i in np.flatnonzero(dones & ~done):
            success[i] = infos[i]["is_success"]
        done |= dones
    return success.mean(), returns.mean()


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--env", choices=WORLDS, default="point")
    p.add_argument("--maze", default="10-maze/01", help="a shipped maze's name or a .toml path")
    p.add_argument("--steps", type=int, default=300_000)
    p.add_argument("--num-envs", type=int, default=16)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--eval-episodes", type=int, default=16)
    args = p.parse_args()

    kind, n_steps, minibatch, hidden = WORLDS[args.env]
    env = Sb3VecEnv(kind, args.num_envs, maze=args.maze, threads=args.threads, seed=args.seed)
    model = PPO(
        "MlpPolicy",
        env,
        n_steps=n_steps,
        batch_size=minibatch * args.num_envs,
        n_epochs=10,
        policy_kwargs={"net_arch": hidden},
        seed=args.seed,
        device="cpu",
        verbose=0,
    )
    print(f"SB3 PPO on {kind} {args.maze}: {args.num_envs} envs on {args.threads} thread(s)")
    model.learn(args.steps, callback=Progress())
    rate, ret = evaluate(model, kind, args.maze, args.eval_episodes, args.seed + 10_000)
    print(f"evaluation, {args.eval_episodes} deterministic episodes: success {rate:.2f}, return {ret:.1f}")


if __name__ == "__main__":
    main()
