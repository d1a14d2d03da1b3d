//! Learning the four corridor model primitives (E, N, W, S) on the corridor environments
//! of `mazes/corridors/` (the paper's Figure 10: three environments per direction), for
//! `mphrl learn-primitives` and for runs configured with learned primitives and no file.

use crate::env::{Env, VecEnv};
use crate::maze::{Maze, MazeError};
use crate::mphrl::model_primitive::{learn_primitive, LearnPrimitivesConfig, Learned};
use crate::mphrl::IterationStats;
use crate::nn::NnError;

/// The directions, in label order (`LabelScheme::Corridor`: E=0, N=1, W=2, S=3).
pub const DIRECTIONS: [&str; 4] = ["e", "n", "w", "s"];

/// Corridor environments per direction (`mazes/corridors/{dir}-{1,2,3}.toml`).
pub const ENVIRONMENTS_PER_DIRECTION: usize = 3;

/// Why the primitives could not be learned.
#[derive(Debug, thiserror::Error)]
pub enum LearnError {
    /// A corridor maze file.
    #[error(transparent)]
    Maze(#[from] MazeError),
    /// The networks.
    #[error(transparent)]
    Nn(#[from] NnError),
}

/// Learns one primitive per direction: a PPO agent explores that direction's corridor
/// environments (spread over its actors, built by `build`) while the primitive's network
/// learns to predict the next state. `progress(direction, steps, prediction error, stats)`
/// is called after every iteration. Seeded by `seed` (each direction its own stream).
pub fn learn_corridor_primitives(
    build: &dyn Fn(Maze) -> Box<dyn Env>,
    config: &LearnPrimitivesConfig,
    seed: u64,
    mut progress: impl FnMut(&str, u64, f32, &IterationStats),
) -> Result<Learned, LearnError> {
    let mut nets = Vec::with_capacity(DIRECTIONS.len());
    for (k, dir) in DIRECTIONS.iter().enumerate() {
        let mazes: Vec<Maze> = (1..=ENVIRONMENTS_PER_DIRECTION)
            .map(|i| Maze::from_file(format!("mazes/corridors/{dir}-{i}.toml")))
            .collect::<Result<_, _>>()?;
        let envs: Vec<Box<dyn Env>> = (0..config.agent.ppo.actors)
            .map(|i| build(mazes[i % mazes.len()].clone()))
            .collect();
        let stream = seed ^ (0xC0FF_EE00 + k as u64);
        let mut v = VecEnv::new(envs, stream);
        let (net, _) = learn_primitive(&mut v, config, stream, |steps, loss, stats| {
            progress(dir, steps, loss, stats)
        })?;
        nets.push(net);
    }
    Ok(Learned { nets })
}
