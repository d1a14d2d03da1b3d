"""A simple learner improves on the point maze within a few thousand steps (numpy only)."""

import gymnasium as gym
import numpy as np

import mphrl  # noqa: F401  (registers the environments)

STEPS = 150


def episode_return(env, theta):
    obs, _ = env.reset(seed=0)
    total = 0.0
    for _ in range(STEPS):
        obs, reward, terminated, truncated, _ = env.step(np.clip(theta @ obs, -1, 1))
        total += reward
        if terminated or truncated:
            break
    return total


def test_random_search_improves_the_return_on_the_point_maze():
    # Basic random search (Mania et al. 2018) on a linear policy, 4 directions a round.
    env = gym.make("mphrl/PointMaze-v0", maze="10-maze/01")
    rng = np.random.default_rng(0)
    dims = (env.action_space.shape[0], env.observation_space.shape[0])
    theta = np.zeros(dims, np.float32)
    before = episode_return(env, theta)
    steps = 0
    for _ in range(5):
        deltas = rng.standard_normal((4, *dims)).astype(np.float32)
        plus = np.array([episode_return(env, theta + 0.3 * d) for d in deltas])
        minus = np.array([episode_return(env, theta - 0.3 * d) for d in deltas])
        steps += 8 * STEPS
        scale = np.concatenate([plus, minus]).std() + 1e-6
        theta += 0.1 / scale * np.tensordot(plus - minus, deltas, axes=1) / len(deltas)
    after = episode_return(env, theta)
    assert steps <= 6000
    # Standing still earns nothing; walking the first corridor east earns progress.
    assert abs(before) < 1.0
    assert after > before + 100.0, (before, after)
