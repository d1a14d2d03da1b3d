"""The mphrl worlds as Gymnasium environments, simulated in Rust (Rapier).

Importing the package registers three environments:

- ``mphrl/AntMaze-v0``: MuJoCo's ant (8 actuators) in a maze, ``maze="10-maze/01"`` by
  default: any shipped maze by name (``mphrl.shipped_mazes()``) or a maze file's path
  ending in ``.toml``.
- ``mphrl/PointMaze-v0``: the point mass (2 actuators) in a maze, the same ``maze``.
- ``mphrl/PickPlace-v0``: the stacker arm (5 actuators), ``task="task-0"`` .. ``"task-7"``
  (8-Pickup&Place).

Each takes ``config`` (a dict of the environment's configuration keys to change, as in a
run's ``config.toml`` under ``[env.config]``) and ``render_mode="rgb_array"``.
``gymnasium.make_vec(id, num_envs, threads=...)`` gives :class:`mphrl.vector.VectorEnv`,
stepped on Rust threads; :mod:`mphrl.sb3` adapts it to Stable-Baselines3.
"""

import gymnasium

from mphrl._mphrl import shipped_mazes
from mphrl.env import MphrlEnv
from mphrl.vector import VectorEnv

__all__ = ["MphrlEnv", "VectorEnv", "shipped_mazes", "ENV_IDS"]

#: The registered environment ids, with the kind of world each makes.
ENV_IDS = {
    "mphrl/AntMaze-v0": ("ant-maze", "maze", "10-maze/01"),
    "mphrl/PointMaze-v0": ("point-maze", "maze", "10-maze/01"),
    "mphrl/PickPlace-v0": ("pick-place", "task", "task-0"),
}

for _id, (_kind, _arg, _default) in ENV_IDS.items():
    if _id not in gymnasium.registry:
        gymnasium.register(
            id=_id,
            entry_point="mphrl.env:MphrlEnv",
            vector_entry_point="mphrl.vector:VectorEnv",
            kwargs={"kind": _kind, _arg: _default},
            # The environments truncate at their own horizon (info: the `truncated` flag).
            max_episode_steps=None,
            disable_env_checker=False,
        )
