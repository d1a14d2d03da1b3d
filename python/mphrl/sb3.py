"""The mphrl worlds as a Stable-Baselines3 ``VecEnv`` (needs ``pip install stable-baselines3``).

    from stable_baselines3 import PPO
    from mphrl.sb3 import Sb3VecEnv
    env = Sb3VecEnv("point-maze", num_envs=8, maze="10-maze/01", threads=2)
    PPO("MlpPolicy", env).learn(100_000)

SB3's semantics: an env whose episode ends is reset within the step; ``infos[i]`` then has
``terminal_observation``, ``TimeLimit.truncated`` and ``episode`` (``r``, ``l``), which SB3's
logger reads as a ``Monitor`` wrapper's.
"""

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from mphrl import _mphrl
from mphrl._spaces import world_args, world_spaces


class Sb3VecEnv(VecEnv):
    """``num_envs`` worlds (arguments as :class:`mphrl.MphrlEnv`) on ``threads`` Rust
    threads; env i draws its episodes from stream i of ``seed``."""

    def __init__(self, kind, num_envs=1, maze=None, task=None, config=None, threads=1, seed=0):
        kind, name, config_json = world_args(kind, maze, task, config)
        self._venv = _mphrl.VecEnv(kind, name, num_envs, threads, seed, config_json)
        obs_space, act_space = world_spaces(self._venv.describe())
        self.render_mode = "rgb_array"
        super().__init__(num_envs, obs_space, act_space)
        self._next_seed = seed
        self._actions = None

    def seed(self, seed=None):
        if seed is not None:
            self._next_seed = int(seed)
        return [self._next_seed] * self.num_envs

    def reset(self):
        if self._next_seed is not None:
            obs = self._venv.reseed(self._next_seed)
            self._next_seed = None
        else:
            obs = self._venv.reset_all()
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return obs

    def step_async(self, actions):
        self._actions = np.ascontiguousarray(actions, dtype=np.float32).reshape(self.num_envs, -1)

    def step_wait(self):
        out = self._venv.step(self._actions)
        terminated, truncated = out["terminated"], out["truncated"]
        dones = terminated | truncated
        infos = [{"success": bool(s)} for s in out["success"]]
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = out["final_obs"][i]
            infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            infos[i]["episode"] = {
                "r": float(out["episode_return"][i]),
                "l": int(out["episode_length"][i]),
            }
            infos[i]["is_success"] = bool(out["success"][i])
        return out["obs"], out["reward"], dones, infos

    def close(self):
        pass

    def get_images(self):
        return [self._venv.render(i) for i in range(self.num_envs)]

    def _indices(self, indices):
        return list(range(self.num_envs)) if indices is None else list(np.atleast_1d(indices))

    def get_attr(self, attr_name, indices=None):
        return [getattr(self, attr_name) for _ in self._indices(indices)]

    def set_attr(self, attr_name, value, indices=None):
        setattr(self, attr_name, value)

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        raise NotImplementedError(f"the envs are Rust objects: no method {method_name!r} to call")

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._indices(indices)]
