//! Physical facts of the Rapier ant against MuJoCo's (measured on MuJoCo 2.3.7 and 4.0.1): rest
//! height, joint limits, walking, determinism, static friction, no bounce, contact forces.
//! Rest height, limits and walking are checked at the faithful setting, at the fast one
//! (`SimConfig::fast`) and at the faithful one with the mass matrix once per physics step
//! (`SimConfig::mass_matrix_per_step`), the settings the benchmarks also report.

use mphrl::env::ant::{AntBody, AntState};
use mphrl::env::ant_fidelity::{rest_height, settle, trot_displacement, worst_limit_excursion};
use mphrl::sim::SimConfig;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d::prelude::*;

const MASS: f32 = 0.91088;
const G: f32 = 9.81;

fn flat(sim: &SimConfig) -> AntBody {
    AntBody::new(sim, &[], [0.0, 0.0])
}

#[test]
fn rest_height_after_five_seconds_matches_mujoco() {
    for sim in [
        SimConfig::default(),
        SimConfig::fast(),
        SimConfig::mass_matrix_per_step(),
    ] {
        let z = rest_height(&sim);
        // MuJoCo's ant rests at 0.3725 m (2.3.7) to 0.3825 m (4.0.1); ours at 0.364 m, so
        // this window is wider than MuJoCo's below. The 5 mm skin alone reproduces 0.3727 m
        // with stiff contacts (a contact skin is how Rapier models MuJoCo's margin); the 8 Hz, ratio 2
        // contacts that stop the rebound (`dropped_ant_does_not_bounce`) let the feet sink a further
        // ~9 mm under the ant's weight. Meeting MuJoCo's window needs other contact or
        // skin settings, measured against the rebound, limit and friction tests.
        assert!((0.36..=0.39).contains(&z), "rest height {z} m with {sim:?}");
    }
}

#[test]
fn contact_forces_carry_the_weight_at_rest() {
    let sim = SimConfig::default();
    let mut ant = flat(&sim);
    ant.reset(0, 0.0);
    settle(&mut ant, 3.0, &sim);
    let f: [f32; 3] = std::array::from_fn(|k| ant.contact_forces().iter().map(|w| w[3 + k]).sum());
    assert!(
        (f[2] - MASS * G).abs() < 0.05 * MASS * G,
        "vertical contact force {f:?}"
    );
    assert!(
        f[0].abs() < 0.05 && f[1].abs() < 0.05,
        "horizontal contact force {f:?}"
    );
}

#[test]
fn joint_limits_hold_under_random_actions() {
    // Measured here: 1.70 deg faithful, 4.97 deg fast (over 10 other action seeds: 1.3-2.0
    // and 3.3-4.8 deg). The fast setting's 0.025 s step lets a hinge travel further past
    // its limit before the limit constraint catches it, hence its looser bound.
    let faithful = worst_limit_excursion(&SimConfig::default());
    assert!(
        faithful < 3.0,
        "faithful: worst limit violation {faithful:.2} deg"
    );
    let fast = worst_limit_excursion(&SimConfig::fast());
    assert!(fast < 6.0, "fast: worst limit violation {fast:.2} deg");
    // Measured: 1.75 deg; the faithful bound.
    let frozen = worst_limit_excursion(&SimConfig::mass_matrix_per_step());
    assert!(
        frozen < 3.0,
        "mass matrix per step: worst limit violation {frozen:.2} deg"
    );
}

#[test]
fn open_loop_trot_walks_forward_at_the_faithful_and_the_fast_setting() {
    // Measured: 6.46 m forward and 1.22 m sideways (faithful), 6.52 m and 0.96 m (fast),
    // 6.38 m and 0.87 m (mass matrix per step).
    let mut walked = Vec::new();
    for sim in [
        SimConfig::default(),
        SimConfig::fast(),
        SimConfig::mass_matrix_per_step(),
    ] {
        let [dx, dy] = trot_displacement(&sim)
            .unwrap_or_else(|k| panic!("{sim:?}: fell or flipped at env step {k}"));
        assert!(dx > 5.0, "{sim:?}: walked only {dx:.2} m forward in 10 s");
        assert!(dy.abs() < 2.0, "{sim:?}: drifted {dy:.2} m sideways");
        walked.push([dx, dy]);
    }
    // The per-step mass matrix is a different integrator, not a no-op.
    assert_ne!(walked[0], walked[2]);
}

#[test]
fn same_seed_gives_bit_identical_trajectories() {
    let sim = SimConfig::default();
    let run = || {
        let mut ant = flat(&sim);
        ant.reset(11, 0.1);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut states = Vec::new();
        for _ in 0..100 {
            let a: [f32; 8] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
            ant.step(&a);
            states.push(ant.state());
        }
        states
    };
    let (a, b) = (run(), run());
    let bits = |s: &AntState| {
        let mut v: Vec<u32> = s.q.iter().chain(&s.qd).map(|x| x.to_bits()).collect();
        v.extend(s.position.to_array().map(f32::to_bits));
        v.extend(s.linvel.to_array().map(f32::to_bits));
        v
    };
    assert!(a.iter().zip(&b).all(|(x, y)| bits(x) == bits(y)));
}

/// Pushes the resting ant's torso along +x with `force` N for 3.5 s; returns the
/// distance it moved [m] and its final speed [m/s].
fn push(force: f32) -> (f32, f32) {
    let sim = SimConfig::default();
    let mut ant = flat(&sim);
    ant.reset(0, 0.0);
    settle(&mut ant, 3.0, &sim);
    let x0 = ant.state().position.x;
    let root = ant.robot().root;
    for _ in 0..(3.5 / sim.dt) as usize {
        ant.world_mut()
            .step_with(|bodies| bodies[root].add_force(Vector::new(force, 0.0, 0.0), true));
    }
    let s = ant.state();
    (s.position.x - x0, s.linvel.length())
}

#[test]
fn static_friction_holds_below_mu_m_g_and_not_above() {
    let mu_m_g = 1.0 * MASS * G;
    // The passive legs swing about their hips until the hip limits stop them (about 0.7 m
    // of torso travel); then static friction holds the feet and the ant stops.
    let (dx, v) = push(0.8 * mu_m_g);
    assert!(
        dx < 1.0 && v < 0.02,
        "0.8 mu m g: moved {dx} m, still at {v} m/s"
    );
    let (dx, v) = push(1.2 * mu_m_g);
    assert!(
        dx > 3.0 && v > 1.0,
        "1.2 mu m g: moved only {dx} m, at {v} m/s"
    );
}

/// Drops the ant at `speed` m/s onto the floor; returns the largest upward torso speed.
fn rebound(sim: &SimConfig, speed: f32) -> f32 {
    let mut ant = flat(sim);
    let mut s = ant.start_state().clone();
    s.position.z = 0.45;
    s.linvel = Vector::new(0.0, 0.0, -speed);
    ant.set_state(&s);
    let mut best = f32::NEG_INFINITY;
    for _ in 0..(1.0 / sim.dt) as usize {
        ant.world_mut().step_with(|_| {});
        best = best.max(ant.state().linvel.z);
    }
    best
}

#[test]
fn dropped_ant_does_not_bounce() {
    for sim in [SimConfig::default(), SimConfig::mass_matrix_per_step()] {
        let v = rebound(&sim, 3.0);
        assert!(v < 0.1, "rebound {v} m/s with {sim:?}");
    }
    // Rapier's default contacts (30 Hz, damping ratio 10) do bounce: the reason for ours.
    assert!(rebound(&SimConfig::rapier_contacts(), 3.0) > 0.3);
}

#[test]
fn the_presets_ant_moves_as_mujocos() {
    use mphrl::env::ant_motion::Motion;
    use mphrl::motion_reference::{checks, MotionReference};
    // MuJoCo 4.0.1's ant.xml (RK4) measured by benches/reference/fidelity.py, 100 seeds.
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("results/bench/fidelity-mujoco-2026-12-19.json");
    let mj = MotionReference::from_file(&file).unwrap();
    let ours = Motion::measure(&SimConfig::mujoco_motion(), mj.seeds, 1000);
    for c in checks(&ours, &mj) {
        // The one bound no setting meets: MuJoCo's standing ant creeps down from 0.59 m to
        // its rest height in 60 s (its soft friction lets the feet slide); ours stands.
        if c.what.starts_with("rest height") {
            assert_eq!(c.pass, Some(false), "the creep is reproduced now: {c:?}");
            assert!((0.55..0.62).contains(&c.ours), "{c:?}");
            continue;
        }
        assert_ne!(c.pass, Some(false), "{c:?}");
    }
    // The stiff-limited ant of the earlier presets lives 8x as long under random actions.
    let before = Motion::measure(&SimConfig::mass_matrix_per_step(), mj.seeds, 1000);
    assert!(before.median_steps() > 5.0 * mj.random.median_steps);
}
