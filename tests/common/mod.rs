//! Helpers shared by the integration tests.

use std::path::{Path, PathBuf};

use mphrl::env::{Env, VecEnv};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Every file under `dir`, at any depth, that `keep` takes, sorted.
pub fn files_under(dir: &Path, keep: &dyn Fn(&Path) -> bool) -> Vec<PathBuf> {
    fn walk(dir: &Path, keep: &dyn Fn(&Path) -> bool, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, keep, out);
            } else if keep(&path) {
                out.push(path);
            }
        }
    }
    let mut files = Vec::new();
    walk(dir, keep, &mut files);
    files.sort();
    files
}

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

/// Saves `env`'s state, takes 10 more steps of `action`, restores the state after a reset
/// and checks that the same 10 steps give bit-identical observations; a truncated state
/// is an error.
pub fn assert_saved_state_continues<E: Env>(env: &mut E, action: &[f32]) {
    let mut obs = vec![0.0; env.observation_dim()];
    let saved = env.save_state();
    let later: Vec<Vec<f32>> = (0..10)
        .map(|_| {
            env.step(action, &mut obs);
            obs.clone()
        })
        .collect();
    env.reset(99, &mut obs);
    env.load_state(&saved).unwrap();
    for o in &later {
        env.step(action, &mut obs);
        assert_eq!(&obs, o);
    }
    assert!(env.load_state(&saved[..saved.len() / 2]).is_err());
}

/// The rows of a run's `metrics.csv` without the wall-clock `steps_per_second` column:
/// what must be identical between two runs of the same experiment.
pub fn metric_rows(dir: &std::path::Path) -> Vec<String> {
    let speed = mphrl::experiment::lifelong::METRICS_HEADER
        .iter()
        .position(|c| *c == "steps_per_second")
        .expect("metrics.csv has a steps_per_second column");
    std::fs::read_to_string(dir.join("metrics.csv"))
        .unwrap()
        .lines()
        .map(|l| {
            let mut fields: Vec<&str> = l.split(',').collect();
            fields.remove(speed);
            fields.join(",")
        })
        .collect()
}
