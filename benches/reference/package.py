#!/usr/bin/env python3
"""The Python package's env steps/s beside EnvPool's and Gymnasium's ants, back to back.

    benches/reference/run.sh --package [--window 3 --reps 3]

(run.sh installs the package from python/ and the reference stack into the venv.) Random
actions, drawn before the timing; each figure is the median of `--reps` windows of
`--window` s after a warm-up (reference.py's method), with the cores other processes used.

Rows: 1 env, 8 envs on 1 thread, 8 envs on 2 threads, each for
  mphrl AntMaze-v0     the package's ant maze (10-Maze task 1, the presets' physics setting);
                       1 env through gymnasium.make (its default wrappers), 8 through
                       gymnasium.make_vec (mphrl.VectorEnv on Rust threads)
  EnvPool Ant-v5       envpool.make("Ant-v5", env_type="gymnasium", num_threads=...)
  Gymnasium AntMaze    AntMaze_UMaze-v5: 1 env; 8 in a SyncVectorEnv (1 process) and in an
                       AsyncVectorEnv (8 worker processes on the 2 cores)
and the Python layer's cost per env step: mphrl.VectorEnv.step against the same envs stepped
by Rust alone (the native VecEnv.run_random), and the single env's native step against
gymnasium.make's.
"""

import argparse
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import reference  # noqa: E402  (the windows and the versions)

ROWS = []


def measure(group, name, step, per_call, actions):
    """Times `step(actions[i])` (`per_call` env steps each) in reference.windows."""
    state = {"i": 0}

    def chunk():
        for _ in range(50):
            step(actions[state["i"] % len(actions)])
            state["i"] += 1

    rate, foreign, rates = reference.windows(chunk, 50 * per_call)
    ROWS.append({"group": group, "name": name, "steps_per_s": rate, "foreign_cores": foreign,
                 "windows": rates})
    reference.note(f"{group} | {name}: {rate:,.0f} env steps/s (other processes up to {foreign:.2f} cores)")
    return rate


def random_actions(shape, n=256):
    return np.random.default_rng(0).uniform(-1, 1, (n, *shape)).astype(np.float32)


def single(env):
    def step(a):
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    return step


def bench_mphrl(envs):
    import gymnasium as gym
    import mphrl  # noqa: F401

    env = gym.make("mphrl/AntMaze-v0")
    env.reset(seed=0)
    measure("1 env", "mphrl AntMaze-v0 (gymnasium.make)", single(env), 1, random_actions((8,)))
    native = env.unwrapped._env
    native.reset(0)

    def native_step(a):
        _, _, term, trunc, _ = native.step(a)
        if term or trunc:
            native.reset(1)
    measure("1 env", "mphrl AntMaze-v0 (native Env.step, no Gymnasium)", native_step, 1,
            random_actions((8,)))
    for threads in (1, 2):
        group = f"{envs} envs on {threads} thread{'s' * (threads > 1)}"
        v = gym.make_vec("mphrl/AntMaze-v0", num_envs=envs, threads=threads)
        v.reset(seed=0)
        measure(group, "mphrl AntMaze-v0 (make_vec, mphrl.VectorEnv)", v.step, envs,
                random_actions((envs, 8)))
        # The same envs stepped by Rust alone, in windows as above.
        raw = v._venv
        rate, foreign, rates = reference.windows(lambda: raw.run_random(50, 0), 50 * envs)
        ROWS.append({"group": group, "name": "mphrl native VecEnv (Rust alone)",
                     "steps_per_s": rate, "foreign_cores": foreign, "windows": rates})
        reference.note(f"{group} | Rust alone: {rate:,.0f} env steps/s")


def bench_envpool(envs):
    import envpool

    for n, threads in ((1, 1), (envs, 1), (envs, 2)):
        group = "1 env" if n == 1 else f"{n} envs on {threads} thread{'s' * (threads > 1)}"
        e = envpool.make("Ant-v5", env_type="gymnasium", num_envs=n, num_threads=threads, seed=0)
        e.reset()
        measure(group, "EnvPool Ant-v5", e.step, n, random_actions((n, 8)))
        e.close()


def bench_antmaze(envs):
    import gymnasium as gym
    import gymnasium_robotics

    gym.register_envs(gymnasium_robotics)
    e = gym.make("AntMaze_UMaze-v5")
    e.reset(seed=0)
    measure("1 env", "Gymnasium AntMaze_UMaze-v5", single(e), 1, random_actions((8,)))
    for threads, mode in ((1, "sync"), (2, "async")):
        group = f"{envs} envs on {threads} thread{'s' * (threads > 1)}"
        v = gym.make_vec("AntMaze_UMaze-v5", num_envs=envs, vectorization_mode=mode)
        v.reset(seed=0)
        label = "SyncVectorEnv" if mode == "sync" else f"AsyncVectorEnv, {envs} processes"
        measure(group, f"Gymnasium AntMaze_UMaze-v5 ({label})", v.step, envs,
                random_actions((envs, 8)))
        v.close()


def table():
    lines = ["| envs, threads | environment | env steps/s | other processes (cores) |",
             "| --- | --- | --- | --- |"]
    for r in ROWS:
        lines.append(f"| {r['group']} | {r['name']} | {r['steps_per_s']:,.0f} | {r['foreign_cores']:.2f} |")
    by = {(r["group"], r["name"]): r["steps_per_s"] for r in ROWS}
    notes = []
    for g in sorted({r["group"] for r in ROWS}):
        py = next((v for (gg, n), v in by.items() if gg == g and n.startswith("mphrl AntMaze-v0 (")), None)
        rust = by.get((g, "mphrl native VecEnv (Rust alone)")) or by.get(
            (g, "mphrl AntMaze-v0 (native Env.step, no Gymnasium)"))
        pool = by.get((g, "EnvPool Ant-v5"))
        if py and rust and g != "1 env":
            notes.append(f"- {g}: the Python layer costs {1e6 * (1 / py - 1 / rust):.1f} µs per env step "
                         f"({py / rust:.2f}× Rust alone)")
        if py and pool:
            notes.append(f"- {g}: the package at {py / pool:.2f}× EnvPool's Ant-v5")
    if ("1 env", "mphrl AntMaze-v0 (gymnasium.make)") in by:
        a = by[("1 env", "mphrl AntMaze-v0 (gymnasium.make)")]
        b = by[("1 env", "mphrl AntMaze-v0 (native Env.step, no Gymnasium)")]
        notes.append(f"- 1 env: gymnasium.make's wrappers and the info dict cost {1e6 * (1 / a - 1 / b):.1f} µs "
                     f"per step over the native step")
    return "\n".join(lines + [""] + notes)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="package.json")
    ap.add_argument("--window", type=float, default=3.0)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--envs", type=int, default=8)
    ap.add_argument("--only", default="mphrl,envpool,antmaze")
    reference.ARGS = args = ap.parse_args()
    only = set(args.only.split(","))
    load_before = os.getloadavg()
    if "mphrl" in only:
        bench_mphrl(args.envs)
    if "envpool" in only:
        bench_envpool(args.envs)
    if "antmaze" in only:
        bench_antmaze(args.envs)
    out = table()
    print(out)
    measured = {
        "date_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "load_average_before": [round(x, 2) for x in load_before],
        "load_average_after": [round(x, 2) for x in os.getloadavg()],
        "versions": reference.versions(),
    }
    with open(args.out, "w") as f:
        json.dump({"measured": measured, "rows": ROWS, "table": out}, f, indent=2)
    reference.note(f"wrote {args.out}")


if __name__ == "__main__":
    main()
