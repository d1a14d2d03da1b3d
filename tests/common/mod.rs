//! Helpers shared by the integration tests.

use mphrl::env::{Env, VecEnv};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Steps `v` `steps` times with uniform random actions (seeded by `seed`) and returns the
/// bit patterns of every reward and every observation along the way: equal traces mean
/// bit-identical runs.
pub fn random_action_trace<E: Env>(v: &mut VecEnv<E>, steps: usize, seed: u64) -> Vec<u32> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = v.len() * v.action_dim();
    let mut trace = Vec::new();
    for _ in 0..steps {
        let a: Vec<f32> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let out = v.step(&a).to_vec();
        trace.extend(out.iter().map(|s| s.step.reward.to_bits()));
        trace.extend(
            v.actors()
                .iter()
                .flat_map(|a| a.observation())
                .map(|x| x.to_bits()),
        );
    }
    trace
}
