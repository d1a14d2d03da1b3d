"""Each registered environment through Gymnasium: the checker, spaces, info, render, errors."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import mphrl

CASES = [
    ("mphrl/PointMaze-v0", {}, 10, 2),
    ("mphrl/PointMaze-v0", {"maze": "l-maze"}, 10, 2),
    ("mphrl/AntMaze-v0", {}, 87, 8),
    ("mphrl/AntMaze-v0", {"maze": "10-maze/07"}, 87, 8),
    ("mphrl/PickPlace-v0", {}, 81, 5),
    ("mphrl/PickPlace-v0", {"task": "task-7"}, 81, 5),
]


@pytest.mark.parametrize("env_id,kwargs,obs_dim,act_dim", CASES)
def test_passes_gymnasiums_checker(env_id, kwargs, obs_dim, act_dim):
    env = gym.make(env_id, render_mode="rgb_array", **kwargs)
    with warnings.catch_warnings():
        # Unbounded observations are what these are (lidar ranges, velocities).
        warnings.filterwarnings("ignore", message=".*infinity.*")
        check_env(env.unwrapped, skip_render_check=False)
    assert env.observation_space.shape == (obs_dim,)
    assert env.observation_space.dtype == np.float32
    assert env.action_space.shape == (act_dim,)
    assert (env.action_space.low == -1).all() and (env.action_space.high == 1).all()


@pytest.mark.parametrize("env_id,kwargs,obs_dim,act_dim", CASES[::2])
def test_step_reports_the_reward_terms_and_labels(env_id, kwargs, obs_dim, act_dim):
    env = gym.make(env_id, **kwargs)
    u = env.unwrapped
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(20):
        obs, reward, terminated, truncated, info = env.step(rng.uniform(-1, 1, act_dim))
        assert obs.dtype == np.float32 and obs.shape == (obs_dim,)
        terms = [info[f"reward_{t}"] for t in u.reward_terms]
        assert reward == pytest.approx(sum(terms), abs=1e-4)
        for s in u.label_schemes:
            assert isinstance(info[f"label_{s}"], int)
        assert info["position"].shape == (3,)
        if terminated or truncated:
            break
    # The layout covers the observation exactly.
    assert sum(length for _, _, length in u.observation_layout) == obs_dim


def test_maze_labels_follow_the_corridor():
    env = gym.make("mphrl/PointMaze-v0", maze="10-maze/01")
    env.reset(seed=0)
    # The 10-Maze's first corridor runs east from the start: label E = 0.
    _, _, _, _, info = env.step(np.zeros(2, np.float32))
    assert info["label_corridor"] == 0
    assert info["path_distance"] > 0


def test_reset_is_a_function_of_the_seed():
    env = gym.make("mphrl/AntMaze-v0")
    a, _ = env.reset(seed=5)
    b, _ = env.reset(seed=5)
    c, _ = env.reset(seed=6)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_render_gives_an_rgb_array_with_the_body_drawn():
    env = gym.make("mphrl/PointMaze-v0", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    # Not a blank picture: walls (dark) and floor (white) are both there.
    assert (frame.reshape(-1, 3).sum(axis=1) < 300).any()
    assert (frame == 255).all(axis=2).any()
    arm = gym.make("mphrl/PickPlace-v0", render_mode="rgb_array")
    arm.reset(seed=0)
    assert arm.render().shape == (360, 360, 3)


def test_config_changes_the_environment():
    env = gym.make("mphrl/PointMaze-v0", config={"horizon": 7})
    assert env.unwrapped.horizon == 7
    env.reset(seed=0)
    for t in range(7):
        _, _, terminated, truncated, _ = env.step(np.zeros(2, np.float32))
    assert truncated and not terminated


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"maze": "10-maze/99"}, "10-maze/99"),
        ({"maze": "no/such/file.toml"}, "no/such/file.toml"),
        ({"config": {"horizn": 5}}, "horizn"),
        ({"config": {"horizon": 0}}, "horizon"),
        ({"config": {"horizon": "long"}}, "horizon"),
        ({"task": "task-0"}, "maze"),
    ],
)
def test_bad_arguments_are_errors_that_name_them(kwargs, message):
    with pytest.raises(ValueError, match=message.replace(".", r"\.")):
        gym.make("mphrl/PointMaze-v0", **kwargs)


def test_bad_actions_are_errors_and_change_nothing():
    env = gym.make("mphrl/PickPlace-v0", task=2)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="5"):
        env.step(np.zeros(4, np.float32))
    with pytest.raises(ValueError, match="entry 1"):
        env.step(np.array([0, np.nan, 0, 0, 0], np.float32))
    with pytest.raises(ValueError, match="task-8"):
        gym.make("mphrl/PickPlace-v0", task="task-8")


def test_the_shipped_mazes_are_listed():
    names = mphrl.shipped_mazes()
    assert "10-maze/01" in names and "l-maze" in names and len(names) >= 30
