#!/usr/bin/env python3
"""MuJoCo's ant in motion: the reference side of the side-by-side fidelity comparison.

Raw MuJoCo on Gymnasium's ant.xml (MjModel.from_xml_path, mj_step), once with the xml's
own integrator (RK4, timestep 0.01; key "rk4") and once with m.opt.integrator =
mjINT_EULER (key "euler"). One env step = 5 mj_step calls (0.05 s) under one ctrl.
ctrl is in actuator order [hip_4, ankle_4, hip_1, ankle_1, hip_2, ankle_2, hip_3, ankle_3],
in [-1, 1] (the xml's gear 150 scales it to N m). qpos = [x y z, qw qx qy qz, hip_1,
ankle_1, hip_2, ankle_2, hip_3, ankle_3, hip_4, ankle_4]; "qpos0" is the xml's qpos0
exactly: torso (0, 0, 0.75), identity quaternion, every hinge 0 (the ankles 30 deg
outside their limits), zero velocity, zero ctrl. Nothing is random but the action stream.

Shared definitions
  floor contact  a contact between the floor geom and an ant geom whose normal force
                 (mj_contactForce, component 0) is > 1e-3 N, evaluated on the state after
                 the step in question by mj_forward (which leaves the trajectory bit for bit
                 unchanged; checked). A body "touches" when one of its geoms has one.
  foot i         the body moved by joint ankle_i (its only geom is the lower-leg capsule):
                 foot_1 left_ankle_geom, foot_2 right_ankle_geom, foot_3 third_ankle_geom,
                 foot_4 fourth_ankle_geom.
  excursion      per hinge, max(lo - q, q - hi, 0) in deg, lo/hi from the xml (hips
                 [-30, 30], ankle_1 and ankle_4 [30, 70], ankle_2 and ankle_3 [-70, -30]).
  yaw            atan2(2(qw qz + qx qy), 1 - 2(qy^2 + qz^2)) of the torso, deg.
  ankles-down    ctrl +1 on ankle_1 and ankle_4, -1 on ankle_2 and ankle_3, hips 0: the
                 direction in which the ranges bend the shins down (torque toward the
                 range, away from 0).
  settle T s     from qpos0, 20 T env steps (100 T mj_step) at zero ctrl.

Action stream (key "first_actions_seed0" holds its first 3 rows of seed 0, 17 digits;
"first_u64_seed0" the first 3 raw outputs): SplitMix64 with u64 state s = seed; next():
s = s + 0x9E3779B97F4A7C15 (mod 2^64); z = s; z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9;
z = (z ^ (z >> 27)) * 0x94D049BB133111EB (both mod 2^64); return z ^ (z >> 31). A value
is u = (next() >> 11) * 2^-53 (float64 in [0, 1)), a = 2u - 1 (exact). Each env step draws
8 values, in actuator order, from one stream per seed that runs on across the episode.

Keys per integrator ("rk4", "euler"), each with a "protocol" string:
  random       seeds 0..N-1 (--seeds, 20), up to --steps (1000) env steps from qpos0.
               Per env step: ctrl = the stream's next 8 values, 5 mj_step, then sample,
               then end the episode if torso z < 0.2 or z > 1.0 or qpos[5] (qy) < -0.5.
               per_seed: steps (env steps taken, the ending one included; --steps if
               none), jump (ended with z > 1.0), z_sd (population sd of torso z over the
               samples of env steps 1..min(100, steps)), foot_contact (per foot, fraction
               of env steps 1..steps whose sample has the foot touching the floor),
               airborne (fraction of those with no ant body touching it), excursion_deg
               (per hinge, max over env steps 1..steps), excursion_after_1s_deg (the same
               over env steps 21..steps: without qpos0's start transient).
               summary: median steps, jump count, mean z_sd, mean foot_contact (per foot
               and the mean of the four), mean airborne, per-hinge and overall max of the
               excursions over seeds.
  drop         hips 0, ankles at their nearest limit (ankle_1 +30, ankle_2 -30, ankle_3
               -30, ankle_4 +30 deg), torso (0, 0, 1.0), identity, zero velocity, zero
               ctrl, 200 mj_step (2 s). Samples z_k, vz_k = qvel[2] (world frame) at
               t_k = 0.01 k, k = 0..200 (k = 0 the start). first_min: the smallest k in
               1..199 with z_k < z_{k-1} and z_k <= z_{k+1} (z, t). rebound_z: max z_j,
               j > that k (z, t). first_contact_t: the first k >= 1 with a floor contact.
               max_up_vz: max vz_j over j >= that k (vz, t). z_end: z_200.
  ankle_swing  qpos0, zero ctrl, 50 mj_step (0.5 s), sampled after every mj_step
               (t = 0.01..0.50): per ankle the largest |angle| (deg) and its t, each
               ankle's angle at 0.5 s (deg), torso z at 0.5 s and its max (and t).
  rest         qpos0, zero ctrl, 6000 mj_step: torso z at 5 s (after step 500) and 60 s.
  ankles_down  the "ankles-down hop" (matches the held-out 0.774 m, see "variants"):
               qpos0, zero ctrl, 100 mj_step (1 s), sampled after every mj_step
               (t = 0.01..1.00): the limits throw the ankles down from 0 and the torso
               hops; peak torso z and its t, z at 1 s. (Its peak is ankle_swing's z_max.)
  ankles_down_push  settle 1 s, then ankles-down ctrl (+-1) for 300 mj_step (3 s),
               sampled after every mj_step of those 3 s: peak z, its t (from the start of
               the 3 s), z at the end. (The brief's fallback; an actuated hop.)
  hip_twist    the "hip-twist" (closest to the held-out -22.75 deg, see "variants"):
               settle 2 s, then ctrl +0.5 on all four hips, ankles 0, for 100 mj_step
               (1 s): torso yaw at the start and at the end (deg), z at the end.
  hip_twist_full  settle 1 s, then ctrl +1 on all four hips for 300 mj_step (3 s): the
               same figures. (The brief's fallback.)

Key "variants": the search for the protocols of two held-out MuJoCo (RK4) figures, an
"ankles-down hop" peak torso z of 0.774 m and a "hip-twist" torso yaw of -22.75 deg.
Ankles-down variants: start qpos0 / ankles-at-limit pose (as in drop) at z 0.75 /
settle 1 s; ankle ctrl ankles-down, zero or the opposite (hips 0); 500 mj_step sampled
after each; peak z and its t, z at 1, 2, 3, 5 s (every peak falls in the first second,
so the peak of a 1, 2, 3 or 5 s run is the same). Hip-twist variants: start qpos0 /
settle 1 s / settle 2 s; hips +1, +0.5 or -1 (ankles 0); yaw at 1..5 s. "match" marks
the ones within 0.005 m / 0.2 deg. Only the zero-ctrl qpos0 release gives 0.774 m in
RK4 (0.77403); the yaw drifts ~0.1 deg/s after the twist and depends on the settling
time by up to ~0.8 deg, so several hip-twist variants fall within 0.2 deg; the closest,
settle 2 s + hips +0.5 for 1 s (-22.7497), is "hip_twist", a weak identification.
"""

import argparse
import json
import math
import os
import platform
import statistics
import sys
import time
import warnings

import numpy as np

warnings.filterwarnings("ignore")

SUBSTEPS = 5
FORCE_MIN = 1e-3  # N, a contact's normal force for it to count as touching
MASK = (1 << 64) - 1
HINGES = ["hip_1", "ankle_1", "hip_2", "ankle_2", "hip_3", "ankle_3", "hip_4", "ankle_4"]
ANKLES = ["ankle_1", "ankle_2", "ankle_3", "ankle_4"]
ACT_ORDER = ["hip_4", "ankle_4", "hip_1", "ankle_1", "hip_2", "ankle_2", "hip_3", "ankle_3"]
ANKLE_LIMIT_DEG = {"ankle_1": 30.0, "ankle_2": -30.0, "ankle_3": -30.0, "ankle_4": 30.0}
DOWN = {"ankle_1": 1.0, "ankle_2": -1.0, "ankle_3": -1.0, "ankle_4": 1.0}
TARGET_HOP_Z, TARGET_YAW = 0.774, -22.75
TOL_Z, TOL_YAW = 0.005, 0.2


def note(msg):
    print(f"# {msg}", file=sys.stderr, flush=True)


def ant_xml():
    import gymnasium

    return os.path.join(os.path.dirname(gymnasium.__file__), "envs", "mujoco", "assets", "ant.xml")


class SplitMix64:
    def __init__(self, seed):
        self.s = seed & MASK

    def next(self):
        self.s = (self.s + 0x9E3779B97F4A7C15) & MASK
        z = self.s
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
        return z ^ (z >> 31)

    def action(self):
        return [2.0 * ((self.next() >> 11) * 2.0**-53) - 1.0 for _ in range(8)]


class Ant:
    """Gymnasium's ant.xml with one integrator, and the indices the measurements use."""

    def __init__(self, integrator):
        import mujoco

        self.mj = mujoco
        m = mujoco.MjModel.from_xml_path(ant_xml())
        if integrator == "euler":
            m.opt.integrator = mujoco.mjtIntegrator.mjINT_EULER
        assert abs(m.opt.timestep - 0.01) < 1e-12, m.opt.timestep
        self.m = m
        jid = {n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in HINGES}
        self.qadr = {n: int(m.jnt_qposadr[j]) for n, j in jid.items()}
        assert [self.qadr[n] for n in HINGES] == list(range(7, 15))
        self.range_deg = {n: np.degrees(m.jnt_range[j]) for n, j in jid.items()}
        for n, lim in ANKLE_LIMIT_DEG.items():  # the nearest limit to 0, per the xml
            lo, hi = self.range_deg[n]
            assert math.isclose(lim, lo if abs(lo) < abs(hi) else hi), (n, lo, hi)
        act = [m.joint(int(m.actuator_trnid[a, 0])).name for a in range(m.nu)]
        assert act == ACT_ORDER, act
        self.act = {n: a for a, n in enumerate(act)}
        # foot i: the body the joint ankle_i moves (the child of the ankle joint)
        self.foot_body = [int(m.jnt_bodyid[jid[n]]) for n in ANKLES]
        self.floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
        self.torso = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "torso")
        self.f6 = np.zeros(6)

    def data(self, start="qpos0", z=None, settle_s=1):
        d = self.mj.MjData(self.m)
        if start == "limit":
            for n, deg in ANKLE_LIMIT_DEG.items():
                d.qpos[self.qadr[n]] = math.radians(deg)
        elif start == "settle":
            self.step(d, 20 * settle_s * SUBSTEPS)
        else:
            assert start == "qpos0", start
        if z is not None:
            d.qpos[2] = z
        return d

    def ctrl(self, **by_joint):
        c = np.zeros(self.m.nu)
        for n, v in by_joint.items():
            c[self.act[n]] = v
        return c

    def step(self, d, n=1):
        self.mj.mj_step(self.m, d, nstep=n)

    def touching(self, d):
        """Set of ant bodies with a floor contact of normal force > FORCE_MIN, on the
        current state (mj_forward; it leaves the trajectory unchanged)."""
        self.mj.mj_forward(self.m, d)
        bodies = set()
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = int(c.geom1), int(c.geom2)
            if self.floor not in (g1, g2):
                continue
            other = g2 if g1 == self.floor else g1
            self.mj.mj_contactForce(self.m, d, i, self.f6)
            if self.f6[0] > FORCE_MIN:
                bodies.add(int(self.m.geom_bodyid[other]))
        return bodies

    def excursion(self, d):
        out = []
        for n in HINGES:
            q = math.degrees(d.qpos[self.qadr[n]])
            lo, hi = self.range_deg[n]
            out.append(max(lo - q, q - hi, 0.0))
        return out


def yaw_deg(q):
    w, x, y, z = q[3:7]
    return math.degrees(math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def measure_random(ant, seeds, steps):
    per_seed = []
    for seed in range(seeds):
        rng = SplitMix64(seed)
        d = ant.data()
        zs, foot, airborne = [], [0, 0, 0, 0], 0
        exc = [0.0] * 8
        exc_late = [0.0] * 8
        jump, k = False, 0
        while k < steps:
            d.ctrl[:] = rng.action()
            ant.step(d, SUBSTEPS)
            k += 1
            z = float(d.qpos[2])
            zs.append(z)
            touch = ant.touching(d)
            for i, b in enumerate(ant.foot_body):
                foot[i] += b in touch
            airborne += not touch
            e = ant.excursion(d)
            exc = [max(a, b) for a, b in zip(exc, e)]
            if k > 20:
                exc_late = [max(a, b) for a, b in zip(exc_late, e)]
            if z < 0.2 or z > 1.0 or d.qpos[5] < -0.5:
                jump = z > 1.0
                break
        per_seed.append({
            "seed": seed,
            "steps": k,
            "jump": jump,
            "z_sd": float(np.std(zs[:100])),
            "foot_contact": [f / k for f in foot],
            "airborne": airborne / k,
            "excursion_deg": dict(zip(HINGES, exc)),
            "excursion_after_1s_deg": dict(zip(HINGES, exc_late)),
        })
    fc = np.mean([s["foot_contact"] for s in per_seed], axis=0)
    worst = {n: max(s["excursion_deg"][n] for s in per_seed) for n in HINGES}
    worst_late = {n: max(s["excursion_after_1s_deg"][n] for s in per_seed) for n in HINGES}
    summary = {
        "median_steps": statistics.median(s["steps"] for s in per_seed),
        "jump_ends": sum(s["jump"] for s in per_seed),
        "mean_z_sd": float(np.mean([s["z_sd"] for s in per_seed])),
        "mean_foot_contact": {f"foot_{i + 1}": float(v) for i, v in enumerate(fc)},
        "mean_foot_contact_all": float(fc.mean()),
        "mean_airborne": float(np.mean([s["airborne"] for s in per_seed])),
        "worst_excursion_deg": worst,
        "worst_excursion_overall_deg": max(worst.values()),
        "worst_excursion_after_1s_deg": worst_late,
        "worst_excursion_after_1s_overall_deg": max(worst_late.values()),
    }
    protocol = (f"seeds 0..{seeds - 1}, SplitMix64(seed) actions, up to {steps} env steps of "
                "5 mj_step from qpos0; after each env step sample, then end if z < 0.2 or "
                "z > 1.0 or qpos[5] < -0.5; z_sd over the first min(100, steps) samples (ddof 0); "
                "contact = normal force > 1e-3 N on the post-step state (mj_forward); "
                "excursions in deg at env-step samples (after_1s: env steps 21..)")
    return {"protocol": protocol, "seeds": seeds, "max_steps": steps,
            "summary": summary, "per_seed": per_seed}


def measure_drop(ant):
    d = ant.data("limit", z=1.0)
    zs, vz, contact = [float(d.qpos[2])], [float(d.qvel[2])], [False]
    for _ in range(200):
        ant.step(d)
        zs.append(float(d.qpos[2]))
        vz.append(float(d.qvel[2]))
        contact.append(bool(ant.touching(d)))
    kmin = next(k for k in range(1, 200) if zs[k] < zs[k - 1] and zs[k] <= zs[k + 1])
    jr = kmin + 1 + int(np.argmax(zs[kmin + 1:]))
    kc = next(k for k in range(1, 201) if contact[k])
    jv = kc + int(np.argmax(vz[kc:]))
    return {
        "protocol": "hips 0, ankles at nearest limit (+30, -30, -30, +30 deg for ankle_1..4), "
                    "torso z 1.0, identity, zero velocity and ctrl; 200 mj_step, samples "
                    "k = 0..200 at t = 0.01 k; first_min = first k in 1..199 with "
                    "z_k < z_(k-1) and z_k <= z_(k+1); rebound = max z after it; max_up_vz = "
                    "max qvel[2] from the first sample with a floor contact on",
        "first_min_z": zs[kmin], "first_min_t": round(kmin * 0.01, 2),
        "rebound_z": zs[jr], "rebound_t": round(jr * 0.01, 2),
        "first_contact_t": round(kc * 0.01, 2),
        "max_up_vz": vz[jv], "max_up_vz_t": round(jv * 0.01, 2),
        "z_end": zs[200],
    }


def measure_ankle_swing(ant):
    d = ant.data()
    ang = {n: [] for n in ANKLES}
    zs = []
    for _ in range(50):
        ant.step(d)
        for n in ANKLES:
            ang[n].append(math.degrees(d.qpos[ant.qadr[n]]))
        zs.append(float(d.qpos[2]))
    out = {"protocol": "qpos0, zero ctrl, 50 mj_step, samples after every mj_step "
                       "(t = 0.01..0.50); angles in deg"}
    for n in ANKLES:
        k = int(np.argmax(np.abs(ang[n])))
        out[n] = {"max_abs_deg": abs(ang[n][k]), "max_abs_t": round((k + 1) * 0.01, 2),
                  "end_deg": ang[n][-1]}
    k = int(np.argmax(zs))
    out.update(z_end=zs[-1], z_max=zs[k], z_max_t=round((k + 1) * 0.01, 2))
    return out


def measure_rest(ant):
    d = ant.data()
    ant.step(d, 500)
    z5 = float(d.qpos[2])
    ant.step(d, 5500)
    return {"protocol": "qpos0, zero ctrl, 6000 mj_step; torso z after steps 500 and 6000",
            "z_5s": z5, "z_60s": float(d.qpos[2])}


def run_z(ant, d, ctrl, n):
    d.ctrl[:] = ctrl
    zs = []
    for _ in range(n):
        ant.step(d)
        zs.append(float(d.qpos[2]))
    return zs


def measure_ankles_down(ant):
    zs = run_z(ant, ant.data(), ant.ctrl(), 100)
    k = int(np.argmax(zs))
    return {"protocol": "qpos0 (ankles 0, outside their limits), zero ctrl, 100 mj_step "
                        "(1 s), torso z sampled after every mj_step (t = 0.01..1.00); the "
                        "limits throw the ankles down and the torso hops; peak z, its t, z at 1 s",
            "peak_z": zs[k], "peak_t": round((k + 1) * 0.01, 2), "z_end": zs[-1]}


def measure_ankles_down_push(ant):
    d = ant.data("settle")
    zs = run_z(ant, d, ant.ctrl(**DOWN), 300)
    k = int(np.argmax(zs))
    return {"protocol": "settle 1 s (qpos0, 20 env steps at zero ctrl), then ctrl +1 on "
                        "ankle_1 and ankle_4, -1 on ankle_2 and ankle_3, hips 0, for 300 "
                        "mj_step (3 s), z sampled after every mj_step of those 3 s; t from "
                        "the start of the 3 s",
            "peak_z": zs[k], "peak_t": round((k + 1) * 0.01, 2), "z_end": zs[-1]}


def twist(ant, settle_s, v, n):
    d = ant.data("settle", settle_s=settle_s)
    yaw0 = yaw_deg(d.qpos)
    d.ctrl[:] = ant.ctrl(hip_1=v, hip_2=v, hip_3=v, hip_4=v)
    ant.step(d, n)
    return {"protocol": f"settle {settle_s} s (qpos0, {20 * settle_s} env steps at zero ctrl), "
                        f"then ctrl {v:+} on all four hips, ankles 0, for {n} mj_step "
                        f"({n // 100} s); torso yaw (deg) at the start and the end",
            "yaw_start_deg": yaw0, "yaw_end_deg": yaw_deg(d.qpos), "z_end": float(d.qpos[2])}


def variants(ants):
    starts = [("qpos0", {}), ("limit z0.75", {"start": "limit"}), ("settle 1 s", {"start": "settle"}),
              ("settle 2 s", {"start": "settle", "settle_s": 2})]
    hop = []
    for name, kw in starts[:3]:
        for sign, sgn in (("down", 1.0), ("zero", 0.0), ("up", -1.0)):
            row = {"start": name, "ankle_ctrl": sign}
            for label, ant in ants.items():
                zs = run_z(ant, ant.data(**kw), ant.ctrl(**{n: sgn * v for n, v in DOWN.items()}), 500)
                k = int(np.argmax(zs))
                row[label] = {"peak_z": zs[k], "peak_t": round((k + 1) * 0.01, 2),
                              "z_at_s": {T: zs[100 * T - 1] for T in (1, 2, 3, 5)},
                              "match": abs(zs[k] - TARGET_HOP_Z) < TOL_Z}
            hop.append(row)
    twists = []
    for name, kw in (starts[0], starts[2], starts[3]):
        for v in (1.0, 0.5, -1.0):
            row = {"start": name, "hip_ctrl": v}
            for label, ant in ants.items():
                d = ant.data(**kw)
                d.ctrl[:] = ant.ctrl(hip_1=v, hip_2=v, hip_3=v, hip_4=v)
                ys = {}
                for T in range(1, 6):
                    ant.step(d, 100)
                    ys[T] = yaw_deg(d.qpos)
                row[label] = {"yaw_at_s_deg": ys,
                              "match_at_s": [T for T, y in ys.items() if abs(y - TARGET_YAW) < TOL_YAW]}
            twists.append(row)
    m_hop = [(r["start"], r["ankle_ctrl"]) for r in hop if r["rk4"]["match"]]
    m_twist = [(r["start"], r["hip_ctrl"], r["rk4"]["match_at_s"]) for r in twists if r["rk4"]["match_at_s"]]
    return {
        "protocol": "ankles-down: start qpos0 / ankles-at-limit pose at z 0.75 / settle 1 s, "
                    "ankle ctrl ankles-down (+1 ankle_1, ankle_4, -1 ankle_2, ankle_3), zero or "
                    "the opposite, hips 0, 500 mj_step sampled after each; hip-twist: start "
                    "qpos0 / settle 1 s / settle 2 s, hips +1 / +0.5 / -1, ankles 0, yaw at 1..5 s",
        "targets": {"hop_peak_z": TARGET_HOP_Z, "twist_yaw_deg": TARGET_YAW,
                    "tolerance": {"z": TOL_Z, "yaw_deg": TOL_YAW}},
        "ankles_down": hop, "hip_twist": twists,
        "rk4_matches": {"ankles_down": m_hop, "hip_twist": m_twist},
        "official": {
            "ankles_down": "qpos0, zero ctrl (the only RK4 variant within 0.005 m: 0.77403 m); "
                           "the brief's fallback is kept as ankles_down_push",
            "hip_twist": "settle 2 s, hips +0.5 for 1 s (the closest RK4 variant: -22.7497 deg; "
                         "others fall within 0.2 deg too); the brief's fallback is kept as "
                         "hip_twist_full"},
    }


def versions():
    import importlib.metadata as md

    v = {"python": platform.python_version()}
    for pkg in ("mujoco", "gymnasium", "numpy"):
        try:
            v[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            pass
    return v


def g(x, nd=4):
    return f"{x:.{nd}f}"


def print_table(res, var):
    r, e = res["rk4"], res["euler"]
    rows = []

    def row(name, f, nd=4):
        rows.append((name, f(r) if isinstance(f(r), str) else g(f(r), nd),
                     f(e) if isinstance(f(e), str) else g(f(e), nd)))

    def sec(name):
        rows.append((f"[{name}]", "", ""))

    s = lambda x: x["random"]["summary"]
    sec(f"random ({r['random']['seeds']} seeds, <= {r['random']['max_steps']} env steps)")
    row("median steps", lambda x: str(s(x)["median_steps"]))
    row("jump ends", lambda x: str(s(x)["jump_ends"]))
    row("mean z sd (first 100 steps) [m]", lambda x: s(x)["mean_z_sd"])
    for i in range(4):
        row(f"foot_{i + 1} contact fraction", lambda x, i=i: s(x)["mean_foot_contact"][f"foot_{i + 1}"], 3)
    row("mean foot contact fraction", lambda x: s(x)["mean_foot_contact_all"], 3)
    row("airborne fraction", lambda x: s(x)["mean_airborne"], 3)
    for n in HINGES:
        row(f"worst excursion {n} [deg] (after 1 s)",
            lambda x, n=n: f"{s(x)['worst_excursion_deg'][n]:.2f} ({s(x)['worst_excursion_after_1s_deg'][n]:.2f})")
    row("worst excursion overall [deg] (after 1 s)",
        lambda x: f"{s(x)['worst_excursion_overall_deg']:.2f} ({s(x)['worst_excursion_after_1s_overall_deg']:.2f})")
    sec("drop from z 1.0, ankles at limits")
    dr = lambda x: x["drop"]
    row("first min z [m] @ t", lambda x: f"{dr(x)['first_min_z']:.4f} @ {dr(x)['first_min_t']:.2f}")
    row("rebound z [m] @ t", lambda x: f"{dr(x)['rebound_z']:.4f} @ {dr(x)['rebound_t']:.2f}")
    row("first floor contact t [s]", lambda x: f"{dr(x)['first_contact_t']:.2f}")
    row("max upward vz after contact [m/s] @ t", lambda x: f"{dr(x)['max_up_vz']:.4f} @ {dr(x)['max_up_vz_t']:.2f}")
    row("z at 2 s [m]", lambda x: dr(x)["z_end"])
    sec("ankle_swing (qpos0, 0.5 s)")
    sw = lambda x: x["ankle_swing"]
    for n in ANKLES:
        row(f"{n} max |angle| [deg] @ t; at 0.5 s",
            lambda x, n=n: f"{sw(x)[n]['max_abs_deg']:.2f} @ {sw(x)[n]['max_abs_t']:.2f}; {sw(x)[n]['end_deg']:.2f}")
    row("z at 0.5 s [m]", lambda x: sw(x)["z_end"])
    row("max z [m] @ t", lambda x: f"{sw(x)['z_max']:.4f} @ {sw(x)['z_max_t']:.2f}")
    sec("rest (qpos0)")
    row("z at 5 s [m]", lambda x: x["rest"]["z_5s"])
    row("z at 60 s [m]", lambda x: x["rest"]["z_60s"])
    sec("ankles_down (qpos0, zero ctrl, 1 s)")
    row("peak z [m] @ t", lambda x: f"{x['ankles_down']['peak_z']:.5f} @ {x['ankles_down']['peak_t']:.2f}")
    row("z at 1 s [m]", lambda x: x["ankles_down"]["z_end"])
    sec("ankles_down_push (settle 1 s, ankles-down +-1 for 3 s)")
    row("peak z [m] @ t", lambda x: f"{x['ankles_down_push']['peak_z']:.4f} @ {x['ankles_down_push']['peak_t']:.2f}")
    row("z at end [m]", lambda x: x["ankles_down_push"]["z_end"])
    sec("hip_twist (settle 2 s, hips +0.5 for 1 s)")
    row("yaw at end [deg]", lambda x: x["hip_twist"]["yaw_end_deg"], 4)
    sec("hip_twist_full (settle 1 s, hips +1 for 3 s)")
    row("yaw at end [deg]", lambda x: x["hip_twist_full"]["yaw_end_deg"], 4)
    w = max(len(a) for a, _, _ in rows)
    print(f"{'':{w}}  {'RK4':>24}  {'Euler':>24}")
    for a, b, c in rows:
        print(f"{a:{w}}  {b:>24}  {c:>24}")

    print(f"\nvariants: ankles-down hop (target peak z {TARGET_HOP_Z} m), peak z @ t; z at 1/2/3/5 s")
    for v in var["ankles_down"]:
        cells = []
        for lab in ("rk4", "euler"):
            x = v[lab]
            cells.append(f"{lab} {x['peak_z']:.4f}@{x['peak_t']:.2f}{'*' if x['match'] else ' '} "
                         + "/".join(f"{x['z_at_s'][T]:.3f}" for T in (1, 2, 3, 5)))
        print(f"  {v['start']:<12} {v['ankle_ctrl']:<5} " + "  ".join(cells))
    print(f"variants: hip twist (target yaw {TARGET_YAW} deg), yaw at 1/2/3/4/5 s")
    for v in var["hip_twist"]:
        cells = []
        for lab in ("rk4", "euler"):
            x = v[lab]
            cells.append(f"{lab} " + "/".join(f"{x['yaw_at_s_deg'][T]:.2f}" for T in range(1, 6))
                         + ("*" if x["match_at_s"] else " "))
        print(f"  {v['start']:<12} {v['hip_ctrl']:+.1f}  " + "  ".join(cells))
    print(f"(* within {TOL_Z} m / {TOL_YAW} deg) RK4 matches: {var['rk4_matches']}")
    for k, v in var["official"].items():
        print(f"official {k}: {v}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="fidelity.json")
    ap.add_argument("--seeds", type=int, default=20, help="random: seeds 0..N-1")
    ap.add_argument("--steps", type=int, default=1000, help="random: env steps per episode at most")
    args = ap.parse_args()
    if not (args.seeds > 0 and args.steps > 0):
        ap.error("--seeds and --steps must be positive")
    t0 = time.perf_counter()
    rng = SplitMix64(0)
    first_u64 = [rng.next() for _ in range(3)]
    rng = SplitMix64(0)
    first_actions = [rng.action() for _ in range(3)]
    ants = {"rk4": Ant("rk4"), "euler": Ant("euler")}
    res = {}
    for label, ant in ants.items():
        note(f"{label}: random, drop, ankle_swing, rest, ankles_down, hip_twist")
        res[label] = {
            "integrator": "RK4 (the xml's)" if label == "rk4" else "Euler (m.opt.integrator)",
            "random": measure_random(ant, args.seeds, args.steps),
            "drop": measure_drop(ant),
            "ankle_swing": measure_ankle_swing(ant),
            "rest": measure_rest(ant),
            "ankles_down": measure_ankles_down(ant),
            "ankles_down_push": measure_ankles_down_push(ant),
            "hip_twist": twist(ant, 2, 0.5, 100),
            "hip_twist_full": twist(ant, 1, 1.0, 300),
        }
    note("variants")
    var = variants(ants)
    print("first_actions_seed0 (actuator order hip_4, ankle_4, hip_1, ankle_1, hip_2, ankle_2, hip_3, ankle_3):")
    for a in first_actions:
        print("  [" + ", ".join(f"{x:.17g}" for x in a) + "]")
    print()
    print_table(res, var)
    out = {
        "measured": {
            "date_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            "versions": versions(),
            "xml": ant_xml(),
            "seconds": round(time.perf_counter() - t0, 1),
        },
        "config": {"seeds": args.seeds, "max_steps": args.steps, "substeps": SUBSTEPS,
                   "timestep": 0.01, "contact_force_min_n": FORCE_MIN,
                   "actuator_order": ACT_ORDER, "qpos_hinge_order": HINGES},
        "first_u64_seed0": [f"0x{x:016X}" for x in first_u64],
        "first_actions_seed0": "@FIRST_ACTIONS@",
        **res,
        "variants": var,
    }
    text = json.dumps(out, indent=2)
    rows = ",\n    ".join("[" + ", ".join(f"{x:.17g}" for x in a) + "]" for a in first_actions)
    text = text.replace('"@FIRST_ACTIONS@"', "[\n    " + rows + "\n  ]")
    with open(args.out, "w") as f:
        f.write(text + "\n")
    note(f"wrote {args.out} in {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
