//! Learning the four corridor model primitives (E, N, W, S) on the corridor environments
//! of `mazes/corridors/` (the paper's Figure 10: three environments per direction), for
//! `mphrl learn-primitives` and for runs configured with learned primitives and no file.

use nalgebra::DMatrix;
use rand_chacha::ChaCha8Rng;

use crate::env::{Env, LabelScheme, VecEnv};
use crate::maze::{Maze, MazeError};
use crate::mphrl::model_primitive::{
    learn_primitive, next_state_stats, LearnPrimitivesConfig, Learned, ModelPrimitives, Transitions,
};
use crate::mphrl::IterationStats;
use crate::nn::NnError;

/// The directions, in label order (`LabelScheme::Corridor`: E=0, N=1, W=2, S=3).
pub const DIRECTIONS: [&str; 4] = ["e", "n", "w", "s"];

/// Corridor environments per direction (the shipped `corridors/{dir}-{1,2,3}`).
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
            .map(|i| Maze::shipped(&corridor(dir, i)))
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

/// How well a set of model primitives tells regions apart on held-out transitions.
#[derive(Clone, Debug, PartialEq)]
pub struct PrimitiveScore {
    /// Per true label k: (samples, fraction on which primitive k has the highest
    /// likelihood, mean margin log T̂_k − max_{j≠k} log T̂_j (nats)).
    pub per_label: Vec<(usize, f64, f64)>,
    /// Fraction of all samples whose own primitive has the highest likelihood.
    pub accuracy: f64,
    /// Mean margin over all samples (nats; negative when another primitive wins).
    pub margin: f64,
}

/// Scores `primitives` on transitions `t` (samples as columns) whose true region is the
/// largest entry of each `t.labels` column; `next_std` as the run computes it (the
/// per-dimension std of next states), `rng` for the hand-designed primitives' noise.
pub fn score_primitives(
    primitives: &dyn ModelPrimitives,
    t: &Transitions<'_>,
    next_std: &[f32],
    rng: &mut ChaCha8Rng,
) -> PrimitiveScore {
    let k = primitives.len();
    let mut ll = DMatrix::zeros(0, 0);
    primitives.log_likelihoods(t, next_std, rng, &mut ll);
    let mut per_label = vec![(0usize, 0.0f64, 0.0f64); k];
    for i in 0..ll.ncols() {
        let labels = t.labels.column(i);
        let own = (0..k).fold(0, |b, j| if labels[j] > labels[b] { j } else { b });
        let best_other = (0..k)
            .filter(|&j| j != own)
            .map(|j| ll[(j, i)])
            .fold(f32::NEG_INFINITY, f32::max);
        let margin = (ll[(own, i)] - best_other) as f64;
        let entry = &mut per_label[own];
        entry.0 += 1;
        entry.1 += f64::from(u8::from(margin > 0.0));
        entry.2 += margin;
    }
    let n: usize = per_label.iter().map(|e| e.0).sum();
    let (right, margin) = per_label
        .iter()
        .fold((0.0, 0.0), |(r, m), e| (r + e.1, m + e.2));
    for e in &mut per_label {
        let count = e.0.max(1) as f64;
        e.1 /= count;
        e.2 /= count;
    }
    PrimitiveScore {
        per_label,
        accuracy: right / n.max(1) as f64,
        margin: margin / n.max(1) as f64,
    }
}

/// Held-out experience of the corridor environments: `steps` transitions of uniformly
/// random actions in each direction's environments (built by `build`, episodes seeded from
/// `seed`), with their corridor labels; and the per-dimension std of the next states.
pub fn corridor_experience(
    build: &dyn Fn(Maze) -> Box<dyn Env>,
    steps: usize,
    seed: u64,
) -> Result<(Experience, Vec<f32>), LearnError> {
    let mazes: Vec<String> = DIRECTIONS
        .iter()
        .flat_map(|dir| (1..=ENVIRONMENTS_PER_DIRECTION).map(move |i| corridor(dir, i)))
        .collect();
    maze_experience(
        build,
        &mazes,
        steps.div_ceil(ENVIRONMENTS_PER_DIRECTION),
        seed,
    )
}

/// The shipped corridor environment `i` (from 1) of direction `dir` (`corridors/e-1`).
fn corridor(dir: &str, i: usize) -> String {
    format!("corridors/{dir}-{i}")
}

/// `steps` transitions of uniformly random actions in each of the mazes `mazes` (maze
/// references: shipped names or `.toml` files; in turn,
/// environments built by `build`, episodes from the maze's start seeded from `seed`), with
/// the corridor labels of their states; and the per-dimension std of the next states.
pub fn maze_experience(
    build: &dyn Fn(Maze) -> Box<dyn Env>,
    mazes: &[impl AsRef<str>],
    steps: usize,
    seed: u64,
) -> Result<(Experience, Vec<f32>), LearnError> {
    use rand::{RngExt, SeedableRng};
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xE7A1);
    let mut x = Experience::default();
    for maze in mazes {
        let mut env = build(Maze::load(maze.as_ref())?);
        let (d, a) = (env.observation_dim(), env.action_dim());
        x.dims = (d, a);
        let (mut obs, mut next) = (vec![0.0; d], vec![0.0; d]);
        let mut action = vec![0.0; a];
        env.reset(rng.random(), &mut obs);
        for _ in 0..steps {
            let labels = env.labels();
            action
                .iter_mut()
                .for_each(|v| *v = rng.random_range(-1.0..=1.0));
            let step = env.step(&action, &mut next);
            x.obs.extend_from_slice(&obs);
            x.actions.extend_from_slice(&action);
            x.next_obs.extend_from_slice(&next);
            x.labels.extend_from_slice(
                labels
                    .mask(LabelScheme::Corridor)
                    .expect("maze environments label corridors"),
            );
            if step.terminated || step.truncated {
                env.reset(rng.random(), &mut obs);
            } else {
                std::mem::swap(&mut obs, &mut next);
            }
        }
    }
    let mut next_stats = next_state_stats(x.dims.0)?;
    next_stats.update(&x.next_obs);
    Ok((x, next_stats.std().to_vec()))
}

/// Transitions gathered for scoring, samples stored column after column.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Experience {
    /// (observation, action) sizes.
    pub dims: (usize, usize),
    /// Observations s.
    pub obs: Vec<f32>,
    /// Actions a.
    pub actions: Vec<f32>,
    /// Next observations s'.
    pub next_obs: Vec<f32>,
    /// Corridor labels of s (E, N, W, S).
    pub labels: Vec<f32>,
}

impl Experience {
    /// This experience with the observation dimensions `dims` made uninformative: each
    /// sample's values there, in s and in s' alike, are those of s of another sample drawn
    /// at random, so they no longer say which corridor the sample came from and their
    /// true change is zero. Scoring it tells whether primitives separate the corridors by
    /// those dimensions alone (e.g. the goal direction, which in a corridor environment
    /// points along the corridor and in a maze does not).
    pub fn with_uninformative(&self, dims: &[usize], rng: &mut ChaCha8Rng) -> Experience {
        use rand::RngExt;
        let d = self.dims.0;
        let n = self.obs.len() / d.max(1);
        let mut x = self.clone();
        for i in 0..n {
            let j = rng.random_range(0..n);
            for &k in dims {
                let v = self.obs[j * d + k];
                x.obs[i * d + k] = v;
                x.next_obs[i * d + k] = v;
            }
        }
        x
    }

    /// Scores `primitives` on this experience ([`score_primitives`]).
    pub fn score(
        &self,
        primitives: &dyn ModelPrimitives,
        next_std: &[f32],
        rng: &mut ChaCha8Rng,
    ) -> PrimitiveScore {
        let (d, a) = self.dims;
        let n = self.obs.len() / d.max(1);
        let m = |v: &[f32], rows| DMatrix::from_column_slice(rows, n, v);
        let (obs, actions, next_obs) = (m(&self.obs, d), m(&self.actions, a), m(&self.next_obs, d));
        let labels = m(&self.labels, DIRECTIONS.len());
        let t = Transitions {
            obs: &obs,
            actions: &actions,
            next_obs: &next_obs,
            labels: &labels,
        };
        score_primitives(primitives, &t, next_std, rng)
    }
}
