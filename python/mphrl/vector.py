"""N mphrl worlds as one ``gymnasium.vector.VectorEnv``, stepped on Rust threads.

The native ``VecEnv`` steps every environment in parallel with the GIL released and returns
each quantity as one batch-first numpy array, ``(num_envs, ...)``. Env i draws its
episodes' initial states from its own stream of the run's seed, so a run is the same for
every ``threads``.
"""

import gymnasium
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from mphrl import _mphrl
from mphrl._spaces import world_args, world_spaces


def _seed_from_entropy():
    return int(np.random.SeedSequence().generate_state(1, np.uint64)[0] >> np.uint64(1))


class VectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` worlds of one kind and task (arguments as :class:`mphrl.MphrlEnv`),
    stepped on ``threads`` Rust threads.

    ``autoreset_mode`` is Gymnasium's: ``NEXT_STEP`` (the default; the step after an
    episode's end resets that env, ignores its action and returns the new first observation
    with reward 0) or ``SAME_STEP`` (the env resets within the step that ended; the last
    observation is in ``info["final_obs"]`` and the step's info in ``info["final_info"]``).
    ``info`` holds, per key, an array over the envs and a ``_key`` mask: ``success``,
    ``reward_<term>``, ``label_<scheme>``, ``position``, ``velocity``, ``path_distance``,
    and ``episode`` (``r`` return, ``l`` length) for the episodes that ended.
    ``reset(seed=s)`` restarts every env's stream from ``s``.
    """

    def __init__(
        self,
        kind,
        num_envs=1,
        maze=None,
        task=None,
        config=None,
        threads=1,
        autoreset_mode=AutoresetMode.NEXT_STEP,
        render_mode=None,
    ):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f'render_mode {render_mode!r}: only "rgb_array" is available')
        mode = AutoresetMode(autoreset_mode)
        if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            raise ValueError(f"autoreset_mode {mode}: NEXT_STEP or SAME_STEP")
        kind, name, config_json = world_args(kind, maze, task, config)
        self._venv = _mphrl.VecEnv(kind, name, num_envs, threads, 0, config_json)
        d = self._venv.describe()
        self.num_envs = num_envs
        self.single_observation_space, self.single_action_space = world_spaces(d)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.reward_terms = list(d["reward_terms"])
        self.label_schemes = list(d["label_schemes"])
        self.horizon = d["horizon"]
        self.render_mode = render_mode
        self.metadata = {
            "autoreset_mode": mode,
            "render_modes": ["rgb_array"],
            "render_fps": round(1.0 / d["control_dt"]),
        }
        self._autoreset = np.zeros(num_envs, dtype=bool)
        self._seeded = False

    def reset(self, *, seed=None, options=None):
        if seed is not None and not isinstance(seed, (int, np.integer)):
            raise ValueError(
                "seed: one int for all envs (env i then draws from stream i of it), "
                f"not {type(seed).__name__}"
            )
        if seed is not None or not self._seeded:
            seed = int(seed) if seed is not None else _seed_from_entropy()
            self._np_random, self._np_random_seed = gymnasium.utils.seeding.np_random(seed)
            obs = self._venv.reseed(seed)
            self._seeded = True
        else:
            obs = self._venv.reset_all()
        self._autoreset[:] = False
        return obs, {}

    def step(self, actions):
        actions = np.ascontiguousarray(actions, dtype=np.float32).reshape(
            self.num_envs, -1
        )
        next_step = self.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
        out = self._venv.step(actions, ~self._autoreset if next_step else None)
        obs = out["obs"]
        terminated, truncated = out["terminated"], out["truncated"]
        ended = terminated | truncated
        info = self._infos(out, out["stepped"])
        if next_step:
            # The ended envs were reset in Rust already; their new first observation is
            # what their next step returns.
            obs[ended] = out["final_obs"][ended]
            self._autoreset = ended
        elif ended.any():
            final_obs = np.full(self.num_envs, None, dtype=object)
            for i in np.flatnonzero(ended):
                final_obs[i] = out["final_obs"][i]
            info["final_obs"], info["_final_obs"] = final_obs, ended
            info["final_info"] = self._infos(out, ended)
            info["_final_info"] = ended
        return obs, out["reward"], terminated, truncated, info

    def _infos(self, out, mask):
        """The step's info arrays, each with its ``_key`` mask (``mask`` for every key but
        ``episode``, whose mask is the envs whose episode ended)."""
        info = {"success": out["success"]}
        for j, term in enumerate(self.reward_terms):
            info[f"reward_{term}"] = out["reward_terms"][:, j]
        for j, scheme in enumerate(self.label_schemes):
            info[f"label_{scheme}"] = out["labels"][:, j]
        for key in ("position", "velocity", "path_distance"):
            info[key] = out[key]
        for key in list(info):
            info[f"_{key}"] = mask
        ended = mask & (out["terminated"] | out["truncated"])
        info["episode"] = {
            "r": out["episode_return"],
            "l": out["episode_length"],
            "_r": ended,
            "_l": ended,
        }
        info["_episode"] = ended
        return info

    def render(self):
        if self.render_mode == "rgb_array":
            return tuple(self._venv.render(i) for i in range(self.num_envs))
        return None
