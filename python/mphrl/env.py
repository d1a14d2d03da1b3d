"""One mphrl world as a ``gymnasium.Env``."""

import gymnasium
import numpy as np

from mphrl import _mphrl
from mphrl._spaces import world_args, world_spaces


class MphrlEnv(gymnasium.Env):
    """A world of ``kind`` ("ant-maze", "point-maze", "pick-place") on ``maze`` (mazes) or
    ``task`` (pick-place), its default configuration changed by the ``config`` dict.

    Observations are float32 vectors (``observation_layout`` names their parts), actions
    float32 in [-1, 1]. ``terminated`` and ``truncated`` are the Rust environment's
    (truncated at ``horizon`` steps). ``info`` has ``success``, one ``reward_<term>`` per
    reward term (they sum to the reward), ``label_<scheme>`` (the region label of the state
    the action was taken in, e.g. ``label_corridor``: E=0, N=1, W=2, S=3), ``position`` and
    ``velocity`` (m, m/s, world frame) and ``path_distance`` (m; mazes). Each episode's
    initial-state noise is drawn from ``self.np_random``, so ``reset(seed=s)`` repeats it.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(self, kind, maze=None, task=None, config=None, render_mode=None):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f'render_mode {render_mode!r}: only "rgb_array" is available')
        self._env = _mphrl.Env(*world_args(kind, maze, task, config))
        d = self._env.describe()
        self.observation_space, self.action_space = world_spaces(d)
        self.kind = kind
        self.horizon = d["horizon"]
        self.reward_terms = list(d["reward_terms"])
        self.label_schemes = list(d["label_schemes"])
        self.observation_layout = list(d["observation_layout"])
        self.config_json = d["config"]
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": round(1.0 / d["control_dt"])}

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        obs = self._env.reset(int(self.np_random.integers(0, 2**63)))
        return obs, {}

    def step(self, action):
        action = np.ascontiguousarray(action, dtype=np.float32).reshape(-1)
        obs, reward, terminated, truncated, info = self._env.step(action)
        return obs, float(reward), terminated, truncated, info

    def render(self):
        if self.render_mode == "rgb_array":
            return self._env.render()
        return None
