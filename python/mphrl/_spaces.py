"""What the Gymnasium classes share: the task argument and the spaces of a world."""

import json

import numpy as np
from gymnasium import spaces


def world_args(kind, maze=None, task=None, config=None):
    """(kind, task, config JSON) for the native classes: the task is the maze reference for
    the mazes and the task name for pick-place."""
    if kind in ("ant-maze", "point-maze"):
        if task is not None:
            raise ValueError(f"{kind} takes `maze`, not `task`")
        name = maze if maze is not None else "10-maze/01"
    elif kind == "pick-place":
        if maze is not None:
            raise ValueError("pick-place takes `task`, not `maze`")
        name = task if task is not None else "task-0"
        if isinstance(name, int):
            name = f"task-{name}"
    else:
        raise ValueError(f'unknown kind {kind!r}: expected "ant-maze", "point-maze" or "pick-place"')
    return kind, str(name), (json.dumps(config) if config else None)


def world_spaces(description):
    """(observation space, action space) of a world: unbounded float32 observations,
    actions in [-1, 1] (the environments clamp them there)."""
    obs = spaces.Box(-np.inf, np.inf, (description["observation_dim"],), np.float32)
    act = spaces.Box(-1.0, 1.0, (description["action_dim"],), np.float32)
    return obs, act
