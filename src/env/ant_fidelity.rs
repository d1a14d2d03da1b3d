//! The ant's physical facts at a physics setting, the figures `mphrl bench` prints next to
//! each setting's speed and `tests/ant_fidelity.rs` bounds: the rest height (MuJoCo's ant
//! rests at 0.3725 m in 2.3.7, 0.3825 m in 4.0.1), the worst excursion of a hinge past its
//! limits under random actions, and how far the open-loop [`Trot`] walks in 10 s.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d::prelude::Vector;

use super::ant::{AntBody, AntState};
use super::Trot;
use crate::sim::SimConfig;

/// Whether the torso is healthy: height in [0.2, 1.0] m (AntMaze's termination) and its
/// z axis pointing up (not flipped).
pub fn healthy(s: &AntState) -> bool {
    (0.2..=1.0).contains(&s.position.z) && (s.rotation * Vector::Z).z > 0.0
}

/// The ant on a flat floor, no walls, at the origin.
pub(crate) fn flat(sim: &SimConfig) -> AntBody {
    AntBody::new(sim, &[], [0.0, 0.0])
}

/// Steps the ant under zero action for `seconds` (rounded to env steps).
pub fn settle(ant: &mut AntBody, seconds: f32, sim: &SimConfig) {
    let steps = (seconds / sim.env_dt()).round() as usize;
    for _ in 0..steps {
        ant.step(&[0.0; 8]);
    }
}

/// Torso height after the noise-free ant has stood under zero action for 5 s (m).
pub fn rest_height(sim: &SimConfig) -> f32 {
    let mut ant = flat(sim);
    ant.reset(0, 0.0);
    settle(&mut ant, 5.0, sim);
    ant.state().position.z
}

/// Drives the ant with uniform random actions (seed 3) for 4 episodes of up to 200 env
/// steps (10 s at the 0.05 s env step) from Gymnasium's reset noise, each ending early at
/// a fall or a flip; returns the worst excursion of a hinge beyond its limits (deg).
pub fn worst_limit_excursion(sim: &SimConfig) -> f32 {
    let mut ant = flat(sim);
    let limits: Vec<[f32; 2]> = ant
        .robot()
        .joints
        .iter()
        .map(|j| j.limits.expect("the ant's hinges are limited"))
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut worst = 0.0f32;
    for episode in 0..4 {
        ant.reset(episode, 0.1);
        for _ in 0..200 {
            let a: [f32; 8] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
            ant.step(&a);
            let s = ant.state();
            for (q, [lo, hi]) in s.q.iter().zip(&limits) {
                worst = worst.max(lo - q).max(q - hi);
            }
            if !healthy(&s) {
                break;
            }
        }
    }
    worst.to_degrees()
}

/// Settles the noise-free ant for 1 s, then drives it with the default [`Trot`] for 10 s;
/// returns the torso's displacement `[dx, dy]` (m, world), or the env step at which it
/// fell or flipped.
pub fn trot_displacement(sim: &SimConfig) -> Result<[f32; 2], usize> {
    let mut ant = flat(sim);
    ant.reset(0, 0.0);
    settle(&mut ant, 1.0, sim);
    let start = ant.state().position;
    let trot = Trot::default();
    let steps = (10.0 / sim.env_dt()).round() as usize;
    for k in 0..steps {
        ant.step(&trot.action(k as f32 * sim.env_dt()));
        if !healthy(&ant.state()) {
            return Err(k);
        }
    }
    let d = ant.state().position - start;
    Ok([d.x, d.y])
}

/// The three figures at one setting.
#[derive(Clone, Debug, PartialEq)]
pub struct AntFidelity {
    /// [`rest_height`] (m).
    pub rest_height: f32,
    /// [`worst_limit_excursion`] (deg).
    pub worst_limit_excursion: f32,
    /// [`trot_displacement`] (m), or the step of the fall.
    pub trot: Result<[f32; 2], usize>,
}

impl AntFidelity {
    /// Measures the three figures at `sim` (about 1,300 env steps).
    pub fn measure(sim: &SimConfig) -> Self {
        Self {
            rest_height: rest_height(sim),
            worst_limit_excursion: worst_limit_excursion(sim),
            trot: trot_displacement(sim),
        }
    }
}

impl std::fmt::Display for AntFidelity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "rest height {:.4} m (MuJoCo 0.3725-0.3825), worst limit excursion {:.2} deg, ",
            self.rest_height, self.worst_limit_excursion
        )?;
        match self.trot {
            Ok([dx, dy]) => write!(f, "trot {dx:.2} m forward, {dy:.2} m sideways in 10 s"),
            Err(k) => write!(f, "trot fell at env step {k}"),
        }
    }
}
