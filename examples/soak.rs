//! Soak test: a million uniform random-action steps of the ant in the L-Maze and 200 k
//! steps of pick-and-place task 7, across resets (episodes end by the horizon, a fall or
//! a flip). Fails (exit status 1) on a non-finite observation or reward, a simulation
//! failure, or resident memory that grows by more than 16 MiB after the first tenth of
//! the steps (allocator warm-up); prints the resident set at ten points of each run.
//! Not part of `cargo test` (about 15 minutes on one core).
//!
//! Run: `cargo run --release --example soak [ANT_STEPS [PICK_PLACE_STEPS]]`

use std::time::Instant;

use mphrl::env::{AntMaze, AntMazeConfig, Env, PickPlace, PickPlaceConfig, PickPlaceTask};
use mphrl::maze::Maze;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Growth of the resident set allowed after warm-up (KiB).
const MAX_GROWTH_KIB: u64 = 16 * 1024;

/// The process's resident set (KiB), from /proc (None where there is no /proc).
fn resident_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// Steps `env` `steps` times with uniform random actions in [−1, 1], resetting at every
/// episode end; returns an error naming the first bad step or the memory growth.
fn soak(name: &str, env: &mut dyn Env, steps: u64, seed: u64) -> Result<(), String> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut obs = vec![0.0; env.observation_dim()];
    let mut action = vec![0.0; env.action_dim()];
    let mut episodes = 0u64;
    let mut episode_seed = seed;
    env.reset(episode_seed, &mut obs);
    let start = Instant::now();
    let mut baseline = None;
    let mut peak = 0;
    for i in 1..=steps {
        action
            .iter_mut()
            .for_each(|a| *a = rng.random_range(-1.0..=1.0));
        let step = env.step(&action, &mut obs);
        if !step.reward.is_finite() || obs.iter().any(|x| !x.is_finite()) {
            return Err(format!(
                "{name}: step {i}: a non-finite observation or reward"
            ));
        }
        if let Some(f) = step.info.failure {
            return Err(format!("{name}: step {i}: simulation failure {f:?}"));
        }
        if step.terminated || step.truncated {
            episodes += 1;
            episode_seed += 1;
            env.reset(episode_seed, &mut obs);
        }
        if i % (steps / 10).max(1) == 0 {
            let rss = resident_kib();
            let rss_text = rss.map_or("n/a".to_string(), |r| format!("{} KiB", r));
            println!(
                "{name}: {i} steps, {episodes} episodes, {:.0} steps/s, resident {rss_text}",
                i as f64 / start.elapsed().as_secs_f64()
            );
            if let Some(r) = rss {
                let base = *baseline.get_or_insert(r);
                peak = peak.max(r);
                if r > base + MAX_GROWTH_KIB {
                    return Err(format!(
                        "{name}: resident set grew from {base} KiB to {r} KiB"
                    ));
                }
            }
        }
    }
    println!(
        "{name}: ok: {steps} steps, {episodes} episodes, no non-finite value, resident {} KiB after warm-up, peak {peak} KiB",
        baseline.unwrap_or(0)
    );
    Ok(())
}

fn main() {
    let arg = |k: usize, default: u64| {
        std::env::args().nth(k).map_or(default, |s| {
            s.parse().unwrap_or_else(|_| {
                eprintln!("soak: argument {k} ({s}): expected a step count");
                std::process::exit(2)
            })
        })
    };
    let (ant_steps, pick_place_steps) = (arg(1, 1_000_000), arg(2, 200_000));
    let maze = Maze::shipped("l-maze").unwrap_or_else(|e| {
        eprintln!("soak: {e}");
        std::process::exit(2)
    });
    let mut ant = AntMaze::new(maze, AntMazeConfig::default());
    let task = PickPlaceTask::new(7).expect("task 7 exists");
    let mut pick_place = PickPlace::new(task, PickPlaceConfig::default());
    let result = soak("ant maze", &mut ant, ant_steps, 1)
        .and_then(|()| soak("pick-and-place", &mut pick_place, pick_place_steps, 2));
    if let Err(e) = result {
        eprintln!("soak failed: {e}");
        std::process::exit(1);
    }
}
