//! Which cues of the point mass's observation let learned model primitives tell the
//! corridor directions apart on the held-out corridor experience of `mphrl
//! learn-primitives --eval`: the score as it is, then with the goal direction and/or the
//! position made uninformative (the same random value put into s and s' of each sample, so
//! the true change is unaltered). A score that collapses without a cue means the primitives
//! separate the corridor environments by that cue, which a maze does not offer (in a maze
//! the goal direction and the position say little about the current corridor).
//!
//! Run: `cargo run --release --example primitive_cues -- PRIMITIVES.json [STEPS]`
//! (a point-mass primitives file from `mphrl learn-primitives --world point`; STEPS
//! held-out random-action steps per direction, 6000 by default).

use mphrl::env::{Env, PointMaze, PointMazeConfig};
use mphrl::experiment::primitives::{corridor_experience, Experience};
use mphrl::maze::Maze;
use mphrl::mphrl::Learned;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Puts the same random value into dimensions `dims` of s and s' of every sample: a unit
/// vector (`unit`) or an offset uniform in ±8 m added to both.
fn scramble(x: &mut Experience, dims: [usize; 2], unit: bool, rng: &mut ChaCha8Rng) {
    let d = x.dims.0;
    for (s, next) in x
        .obs
        .chunks_exact_mut(d)
        .zip(x.next_obs.chunks_exact_mut(d))
    {
        if unit {
            let angle: f32 = rng.random_range(0.0..std::f32::consts::TAU);
            for (k, v) in dims.iter().zip([angle.cos(), angle.sin()]) {
                s[*k] = v;
                next[*k] = v;
            }
        } else {
            for k in dims {
                let offset: f32 = rng.random_range(-8.0..8.0);
                s[k] += offset;
                next[k] += offset;
            }
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(file) = args.get(1) else {
        eprintln!("usage: primitive_cues PRIMITIVES.json [STEPS]");
        std::process::exit(2)
    };
    let steps = args.get(2).map_or(6000, |s| {
        s.parse().unwrap_or_else(|_| {
            eprintln!("primitive_cues: {s}: expected a step count");
            std::process::exit(2)
        })
    });
    let config = PointMazeConfig::default();
    let rays = config.lidar.rays;
    // The observation's layout (src/env/point_maze.rs): lidar, goal direction, position.
    let (goal, position) = ([rays, rays + 1], [rays + 2, rays + 3]);
    let build = |m: Maze| -> Box<dyn Env> { Box::new(PointMaze::new(m, config.clone())) };
    let (x, next_std) = corridor_experience(&build, steps, 0x4E1D).unwrap_or_else(|e| {
        eprintln!("primitive_cues: {e}");
        std::process::exit(2)
    });
    let learned = Learned::load(file.as_ref(), x.dims.0, x.dims.1).unwrap_or_else(|e| {
        eprintln!("primitive_cues: {e}");
        std::process::exit(2)
    });
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for (name, goal_off, position_off) in [
        ("as it is", false, false),
        ("goal direction uninformative", true, false),
        ("position uninformative", false, true),
        ("both uninformative", true, true),
    ] {
        let mut y = x.clone();
        if goal_off {
            scramble(&mut y, goal, true, &mut rng);
        }
        if position_off {
            scramble(&mut y, position, false, &mut rng);
        }
        let score = y.score(&learned, &next_std, &mut rng);
        let per: Vec<String> = score
            .per_label
            .iter()
            .map(|(_, acc, _)| format!("{:.1}", 100.0 * acc))
            .collect();
        println!(
            "{name:<30} {:5.1} % right, margin {:6.2} nats (E N W S: {} %)",
            100.0 * score.accuracy,
            score.margin,
            per.join(" ")
        );
    }
}
