"""The vector env: Gymnasium's autoreset semantics, thread-count invariance, SB3's adapter."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import mphrl


def rollout(threads, steps=120, num_envs=6, env_id="mphrl/PointMaze-v0", **kwargs):
    env = gym.make_vec(env_id, num_envs=num_envs, threads=threads, **kwargs)
    rng = np.random.default_rng(1)
    obs, _ = env.reset(seed=11)
    out = [obs.copy()]
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(
            rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        )
        out += [obs.copy(), reward.copy(), terminated.copy(), truncated.copy()]
    return out


@pytest.mark.parametrize("env_id", ["mphrl/PointMaze-v0", "mphrl/AntMaze-v0"])
def test_the_same_on_one_and_two_threads(env_id):
    kwargs = {"config": {"horizon": 25}}
    one = rollout(1, env_id=env_id, **kwargs)
    two = rollout(2, env_id=env_id, **kwargs)
    assert len(one) == len(two)
    for a, b in zip(one, two):
        np.testing.assert_array_equal(a, b)


def test_is_a_gymnasium_vector_env_with_batch_first_arrays():
    env = gym.make_vec("mphrl/AntMaze-v0", num_envs=3)
    assert isinstance(env, gym.vector.VectorEnv) and isinstance(env, mphrl.VectorEnv)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (3, 87) and obs.dtype == np.float32
    assert env.observation_space.shape == (3, 87)
    assert env.single_action_space.shape == (8,)
    obs, reward, terminated, truncated, info = env.step(np.zeros((3, 8), np.float32))
    assert obs.flags["C_CONTIGUOUS"] and reward.shape == (3,) and terminated.dtype == bool
    assert info["reward_progress"].shape == (3,) and info["_reward_progress"].all()


def run(mode, steps, num_envs=2):
    env = gym.make_vec(
        "mphrl/PointMaze-v0",
        num_envs=num_envs,
        config={"horizon": 5},
        autoreset_mode=mode,
    )
    rng = np.random.default_rng(7)
    out = [env.reset(seed=3)[0]]
    for _ in range(steps):
        out.append(env.step(rng.uniform(-1, 1, (num_envs, 2)).astype(np.float32)))
    return env, out


def test_next_step_autoreset():
    env, nxt = run(AutoresetMode.NEXT_STEP, 7)
    assert env.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    _, same = run(AutoresetMode.SAME_STEP, 7)
    # Steps 1-5 are the first episode, truncated at step 5 (horizon 5).
    obs, reward, terminated, truncated, info = nxt[5]
    assert truncated.all() and not terminated.any()
    assert (info["episode"]["l"] == 5).all() and info["_episode"].all()
    # NEXT_STEP returns the episode's last observation, which SAME_STEP puts in final_obs.
    for i in range(2):
        np.testing.assert_array_equal(obs[i], same[5][4]["final_obs"][i])
    # Step 6 resets: the action is ignored, reward 0, and the observation is the new
    # episode's first, the one SAME_STEP returned at step 5.
    obs, reward, terminated, truncated, info = nxt[6]
    assert (reward == 0).all() and not truncated.any() and not terminated.any()
    assert not info["_success"].any()
    np.testing.assert_array_equal(obs, same[5][0])
    # Step 7 is the new episode's first step.
    assert (nxt[7][1] != 0).all()


def test_same_step_autoreset():
    env, same = run(AutoresetMode.SAME_STEP, 5)
    obs, reward, terminated, truncated, info = same[5]
    assert truncated.all() and info["_final_obs"].all()
    assert (reward != 0).all()
    before = same[4][0]
    # The returned observation is the next episode's first; the last one is in final_obs.
    for i in range(2):
        assert not np.array_equal(info["final_obs"][i], obs[i])
        assert np.abs(info["final_obs"][i] - before[i]).max() < 1.0
    assert (info["final_info"]["episode"]["l"] == 5).all()


def test_reset_seeds_the_streams():
    env = gym.make_vec("mphrl/AntMaze-v0", num_envs=3)
    a, _ = env.reset(seed=2)
    b, _ = env.reset(seed=2)
    c, _ = env.reset()
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    # Env i of the vector is stream i: its episodes differ from each other.
    assert not np.array_equal(a[0], a[1])
    with pytest.raises(ValueError, match="one int"):
        env.reset(seed=[1, 2, 3])


def test_bad_actions_name_the_env():
    env = gym.make_vec("mphrl/PointMaze-v0", num_envs=2)
    env.reset(seed=0)
    bad = np.zeros((2, 2), np.float32)
    bad[1, 0] = np.inf
    with pytest.raises(ValueError, match=r"actions\[1\]"):
        env.step(bad)
    with pytest.raises(ValueError):
        env.step(np.zeros((3, 2), np.float32))


def test_render_gives_every_envs_frame():
    env = gym.make_vec("mphrl/PickPlace-v0", num_envs=2, render_mode="rgb_array")
    env.reset(seed=0)
    frames = env.render()
    assert len(frames) == 2 and frames[0].shape == (360, 360, 3)


def test_sb3_adapter():
    sb3 = pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.env_checker import check_env  # noqa: F401
    from mphrl.sb3 import Sb3VecEnv

    env = Sb3VecEnv("point-maze", num_envs=2, config={"horizon": 5}, seed=4)
    obs = env.reset()
    assert obs.shape == (2, 10)
    for t in range(5):
        env.step_async(np.zeros((2, 2), np.float32))
        obs, reward, dones, infos = env.step_wait()
    assert dones.all()
    assert infos[0]["TimeLimit.truncated"] and infos[0]["episode"]["l"] == 5
    assert infos[0]["terminal_observation"].shape == (10,)
    assert sb3.__version__
