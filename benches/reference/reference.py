#!/usr/bin/env python3
"""The reference stack's throughput on this machine, for `mphrl bench --reference`.

Writes reference.json: {"measured": {date, cpu, versions, load}, "figures": {key: {value,
unit, what}}}. Each figure is the median of `--reps` windows of `--window` seconds after a
warm-up, one core, random actions; the busy cores of other processes during the windows
are recorded next to it (`foreign_cores`), since on a shared machine they set the noise.

Keys (the ones src/bench.rs compares with):
  mujoco_raw_ant_rk4, mujoco_raw_ant_euler  raw mj_step on Gymnasium's ant.xml (dt 0.01),
                                            in env steps/s of 5 physics steps
  gym_ant_v5                                Gymnasium Ant-v5 env.step
  gym_antmaze_umaze                         Gymnasium-Robotics AntMaze_UMaze-v5 env.step
  dmc_stacker_stack_2                       dm_control stacker/stack_2 env.step
  sb3_ppo_ant_v5                            Stable-Baselines3 PPO on Ant-v5, collection +
                                            update (n_steps 2048, batch 64, 10 epochs), 1 thread
  sb3_ppo_update_samples                    its update alone, in samples/s (minibatch steps x 64)
The PPO figures need requirements-ppo.txt; without torch they are left out (and said so).

Started from the project's research script (shared/anchors/bench_anchors.py).
"""

import argparse
import json
import os
import platform
import statistics
import sys
import time
import warnings

import numpy as np

warnings.filterwarnings("ignore")
FIGURES = {}
ARGS = None


def note(msg):
    print(f"# {msg}", file=sys.stderr, flush=True)


def busy_cores_s():
    """CPU seconds (all cores) the machine spent busy, from /proc/stat."""
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    return (sum(v[:8]) - v[3] - v[4]) / os.sysconf("SC_CLK_TCK")


def own_cpu_s():
    t = os.times()
    return t.user + t.system


def windows(step_chunk, chunk):
    """Median rate [items/s] of ARGS.reps windows of step_chunk() (which does `chunk`
    items) after a warm-up, and the most cores other processes used in a window."""
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < 0.5:
        step_chunk()
    rates, foreign = [], []
    for _ in range(ARGS.reps):
        b0, o0, t0 = busy_cores_s(), own_cpu_s(), time.perf_counter()
        n = 0
        while time.perf_counter() - t0 < ARGS.window:
            step_chunk()
            n += chunk
        wall = time.perf_counter() - t0
        rates.append(n / wall)
        foreign.append(max(0.0, (busy_cores_s() - b0 - (own_cpu_s() - o0)) / wall))
    return statistics.median(rates), max(foreign), rates


def record(key, value, unit, what, foreign, detail=""):
    FIGURES[key] = {"value": value, "unit": unit, "what": what, "foreign_cores": round(foreign, 2)}
    note(f"{key}: {value:.1f} {unit} ({what}); other processes used up to {foreign:.2f} cores {detail}")


def ant_xml():
    import gymnasium

    return os.path.join(os.path.dirname(gymnasium.__file__), "envs", "mujoco", "assets", "ant.xml")


def bench_raw():
    import mujoco

    for label, integrator in (("rk4", None), ("euler", mujoco.mjtIntegrator.mjINT_EULER)):
        m = mujoco.MjModel.from_xml_path(ant_xml())
        if integrator is not None:
            m.opt.integrator = integrator
        assert abs(m.opt.timestep - 0.01) < 1e-12, m.opt.timestep
        d = mujoco.MjData(m)
        ctrl = np.random.default_rng(0).uniform(-1.0, 1.0, size=(5000, m.nu))
        state = {"i": 0}

        def chunk():
            # One env step: 5 physics steps under one action; reset every 1000 env steps.
            i = state["i"]
            for k in range(200):
                d.ctrl[:] = ctrl[(i + k) % 5000]
                mujoco.mj_step(m, d, nstep=5)
            state["i"] = i + 200
            if state["i"] % 1000 == 0:
                mujoco.mj_resetData(m, d)

        rate, foreign, rates = windows(chunk, 200)
        name = "RK4" if integrator is None else "Euler"
        record(f"mujoco_raw_ant_{label}", rate, "env steps/s",
               f"raw MuJoCo ant.xml ({name} 0.01 x 5)", foreign, rates)


def bench_gym(key, env_id, what):
    import gymnasium as gym

    env = gym.make(env_id)
    env.reset(seed=0)
    lo, hi = env.action_space.low, env.action_space.high
    acts = np.random.default_rng(0).uniform(lo, hi, size=(4096,) + lo.shape).astype(env.action_space.dtype)
    state = {"i": 0}

    def chunk():
        i = state["i"]
        for k in range(200):
            _, _, term, trunc, _ = env.step(acts[(i + k) % 4096])
            if term or trunc:
                env.reset()
        state["i"] = i + 200

    rate, foreign, rates = windows(chunk, 200)
    record(key, rate, "env steps/s", what, foreign, rates)
    env.close()


def bench_dmc():
    from dm_control import suite

    env = suite.load("stacker", "stack_2", task_kwargs={"random": 0})
    spec = env.action_spec()
    acts = np.random.default_rng(0).uniform(spec.minimum, spec.maximum, size=(4096,) + spec.shape)
    env.reset()
    state = {"i": 0}

    def chunk():
        i = state["i"]
        for k in range(100):
            if env.step(acts[(i + k) % 4096]).last():
                env.reset()
        state["i"] = i + 100

    rate, foreign, rates = windows(chunk, 100)
    record("dmc_stacker_stack_2", rate, "env steps/s", "dm_control stacker/stack_2", foreign, rates)


def bench_ppo():
    try:
        import torch
        from stable_baselines3 import PPO
        from stable_baselines3.common.callbacks import BaseCallback
    except ImportError as e:
        note(f"PPO figures left out: {e} (install requirements-ppo.txt)")
        return

    class Timer(BaseCallback):
        collect_s = 0.0

        def _on_rollout_start(self):
            self.t = time.perf_counter()

        def _on_rollout_end(self):
            self.collect_s += time.perf_counter() - self.t

        def _on_step(self):
            return True

    torch.set_num_threads(1)
    model = PPO("MlpPolicy", "Ant-v5", n_steps=2048, batch_size=64, n_epochs=10,
                device="cpu", seed=0, verbose=0)
    cb = Timer()
    b0, o0, t0 = busy_cores_s(), own_cpu_s(), time.perf_counter()
    model.learn(total_timesteps=ARGS.ppo_timesteps, callback=cb)
    wall = time.perf_counter() - t0
    foreign = max(0.0, (busy_cores_s() - b0 - (own_cpu_s() - o0)) / wall)
    steps = model.num_timesteps
    update_s = wall - cb.collect_s
    samples = model._n_updates * 2048  # every epoch goes over the 2048 samples once
    record("sb3_ppo_ant_v5", steps / wall, "timesteps/s",
           "Stable-Baselines3 PPO on Ant-v5, 1 thread", foreign)
    record("sb3_ppo_update_samples", samples / update_s, "samples/s",
           "Stable-Baselines3 PPO update (minibatches of 64)", foreign)


def versions():
    import importlib.metadata as md

    v = {"python": platform.python_version()}
    for pkg in ("mujoco", "gymnasium", "gymnasium-robotics", "dm-control", "numpy",
                "stable-baselines3", "torch", "envpool", "mphrl"):
        try:
            v[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            pass
    return v


def main():
    global ARGS
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="reference.json")
    ap.add_argument("--window", type=float, default=3.0, help="seconds per window")
    ap.add_argument("--reps", type=int, default=3, help="windows per figure (median)")
    ap.add_argument("--ppo-timesteps", type=int, default=20480)
    ap.add_argument("--only", default="raw,ant,antmaze,dmc,ppo")
    ARGS = ap.parse_args()
    if not (ARGS.window > 0 and ARGS.reps > 0 and ARGS.ppo_timesteps >= 2048):
        ap.error("--window and --reps must be positive, --ppo-timesteps at least 2048")
    only = set(ARGS.only.split(","))
    load_before = os.getloadavg()
    if "raw" in only:
        bench_raw()
    if "ant" in only:
        bench_gym("gym_ant_v5", "Ant-v5", "Gymnasium Ant-v5")
    if "antmaze" in only:
        import gymnasium as gym
        import gymnasium_robotics

        gym.register_envs(gymnasium_robotics)
        bench_gym("gym_antmaze_umaze", "AntMaze_UMaze-v5", "Gymnasium-Robotics AntMaze_UMaze-v5")
    if "dmc" in only:
        bench_dmc()
    if "ppo" in only:
        bench_ppo()
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    measured = {
        "date_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "cpu": f"{cpu} x{os.cpu_count()}",
        "load_average_before": [round(x, 2) for x in load_before],
        "load_average_after": [round(x, 2) for x in os.getloadavg()],
        "versions": versions(),
    }
    with open(ARGS.out, "w") as f:
        json.dump({"measured": measured, "figures": FIGURES}, f, indent=2)
    note(f"wrote {ARGS.out}")


if __name__ == "__main__":
    main()
