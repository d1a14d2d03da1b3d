//! Learning the four corridor model primitives (E, N, W, S) on the corridor environments
//! of `mazes/corridors/` (the paper's Figure 10: three environments per direction), for
//! `mphrl learn-primitives` and for runs configured with learned primitives and no file;
//! and their held-out score. Each primitive is learned in a PPO run of its own (a PPO
//! agent explores while the network learns), so this sits where runs are made, above the
//! agent; the primitives themselves (`src/mphrl/model_primitive.rs`) know nothing of it.

use std::fmt;

use nalgebra::DMatrix;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::check::{self, InvalidValue};
use crate::env::{Env, LabelScheme, VecEnv};
use crate::maze::{Maze, MazeError};
use crate::mphrl::agent::AgentError;
use crate::mphrl::model_primitive::{next_state_stats, Learned, ModelPrimitives, Transitions};
use crate::mphrl::ppo::gather_columns;
use crate::mphrl::{Agent, AgentConfig, IterationStats, Method, TaskProgress};
use crate::nn::{Adam, AdamConfig, Mlp, MlpCache, NnError};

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

/// How learned primitives are trained (`mphrl learn-primitives`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LearnPrimitivesConfig {
    /// Environment steps per primitive (the authors: 3e7 on the ant).
    pub steps: u64,
    /// The PPO agent that explores each corridor environment (one subpolicy).
    pub agent: AgentConfig,
    /// Passes over each iteration's batch for the prediction network.
    pub epochs: usize,
    /// Minibatch size of the prediction network's updates.
    pub minibatch: usize,
    /// Base learning rate of the prediction network (annealed like PPO's).
    pub lr: f32,
    /// The prediction loss: weighted (the paper) or unweighted (the authors' code).
    pub loss: PredictionLoss,
    /// Train the network on standardized inputs (s, a) (running mean and std of the
    /// experience, folded into the first layer when done, so the saved network takes raw
    /// inputs); false: raw inputs, as the authors' code.
    pub standardize_inputs: bool,
}

/// The squared error a learned primitive minimizes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PredictionLoss {
    /// The paper's "weighted mean square error": each dimension's error divided by the
    /// variance of that dimension of the next states seen so far, so that the loss is the
    /// primitive's negative log-likelihood under the diagonal Gaussian it is used with.
    #[default]
    Weighted,
    /// The authors' released code: Σ_dims (prediction − s')² on raw values, dominated by
    /// the dimensions with the largest raw changes.
    Unweighted,
}

impl Default for LearnPrimitivesConfig {
    fn default() -> Self {
        Self {
            steps: 1_000_000,
            agent: AgentConfig {
                method: Method::Ppo,
                ..AgentConfig::default()
            },
            epochs: 10,
            minibatch: 4096,
            lr: 3e-4,
            loss: PredictionLoss::default(),
            standardize_inputs: true,
        }
    }
}

impl LearnPrimitivesConfig {
    /// Checks every field's range (the key and range are in the error).
    pub fn validate(&self) -> Result<(), InvalidValue> {
        check::in_range("steps", self.steps, 1, 10_000_000_000)?;
        self.agent.validate().map_err(|e| e.within("agent"))?;
        check::in_range("epochs", self.epochs, 1, 1000)?;
        check::in_range("minibatch", self.minibatch, 1, 1_000_000)?;
        check::in_range("lr", self.lr, 0.0, 1.0)
    }
}

/// Mean weighted squared prediction error per sample, Σ_d w_d (f_d(s, a) − (s'_d − s_d))²,
/// of `net` on a batch (`weights`: one per observation dimension); adds its gradient into
/// `grad`.
fn prediction_step(
    net: &Mlp,
    input: &DMatrix<f32>,
    target: &DMatrix<f32>,
    weights: &[f32],
    cache: &mut MlpCache,
    grad: &mut [f32],
) -> f32 {
    net.forward(input, cache);
    let n = input.ncols() as f32;
    let mut diff = cache.output() - target;
    let mut loss = 0.0;
    for mut column in diff.column_iter_mut() {
        for (e, w) in column.iter_mut().zip(weights) {
            loss += w * *e * *e;
            *e *= 2.0 * w / n;
        }
    }
    net.backward(cache, &diff, grad, None);
    loss / n
}

/// Trains one primitive: a PPO agent explores `envs` (the three corridor environments of
/// one direction, spread over the actors) while an MLP learns to predict s' from (s, a)
/// by squared error on the same batches (the change s' − s; weighted and on standardized
/// inputs as `config` says). Returns the network (taking raw inputs) and its last mean
/// squared error per sample.
pub fn learn_primitive<E: Env>(
    envs: &mut VecEnv<E>,
    config: &LearnPrimitivesConfig,
    seed: u64,
    mut progress: impl FnMut(u64, f32, &IterationStats),
) -> Result<(Mlp, f32), NnError> {
    use rand::SeedableRng;
    let (d, a) = (envs.observation_dim(), envs.action_dim());
    let mut agent = Agent::new(config.agent.clone(), d, a, seed).map_err(|e| match e {
        AgentError::Nn(e) => e,
        other => unreachable!("a PPO agent loads no file: {other}"),
    })?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5EED);
    let mut net = Learned::new_net(d, a, &mut rng)?;
    let mut adam = Adam::new(net.num_params(), AdamConfig::default())?;
    let (mut cache, mut grad) = (MlpCache::default(), vec![0.0; net.num_params()]);
    let (mut steps, mut loss) = (0u64, f32::NAN);
    let mut next_stats = next_state_stats(d)?;
    let mut input_stats = next_state_stats(d + a)?;
    let mut weights = vec![1.0; d];
    while steps < config.steps {
        let (rollout, episodes) = agent.collect(envs);
        if config.loss == PredictionLoss::Weighted {
            next_stats.update(rollout.next_obs.as_slice());
            for (w, s) in weights.iter_mut().zip(next_stats.std()) {
                *w = 1.0 / (s * s);
            }
        }
        let progress_now = TaskProgress {
            source_task: true,
            timesteps: steps,
            budget: config.steps,
        };
        let stats = agent.update(&rollout, &episodes, progress_now);
        let lr = config.lr
            * (1.0 - steps as f32 / config.steps as f32).max(config.agent.ppo.anneal_floor);
        let mut input = Learned::inputs(&rollout.obs, &rollout.actions);
        if config.standardize_inputs {
            input_stats.update(input.as_slice());
            for mut column in input.column_iter_mut() {
                for ((x, m), s) in column
                    .iter_mut()
                    .zip(input_stats.mean())
                    .zip(input_stats.std())
                {
                    *x = (*x - m) / s;
                }
            }
        }
        let change = &rollout.next_obs - &rollout.obs;
        let m = input.ncols();
        let mb = config.minibatch.clamp(1, m);
        let mut order: Vec<usize> = (0..m).collect();
        let (mut xb, mut yb) = (DMatrix::zeros(0, 0), DMatrix::zeros(0, 0));
        let (mut total, mut count) = (0.0, 0);
        for _ in 0..config.epochs {
            rand::seq::SliceRandom::shuffle(order.as_mut_slice(), &mut rng);
            for idx in order.chunks_exact(mb) {
                gather_columns(&input, idx, &mut xb);
                gather_columns(&change, idx, &mut yb);
                grad.fill(0.0);
                total += prediction_step(&net, &xb, &yb, &weights, &mut cache, &mut grad);
                count += 1;
                adam.step(net.params_mut(), &grad, lr);
            }
        }
        loss = total / count.max(1) as f32;
        steps += rollout.len() as u64;
        progress(steps, loss, &stats);
    }
    if config.standardize_inputs {
        net.fold_input_standardization(input_stats.mean(), input_stats.std());
    }
    Ok((net, loss))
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

/// The held-out measure of a set of corridor primitives that `mphrl learn-primitives`
/// prints: [`score_primitives`] on random-action transitions the learning never saw, in the
/// corridor environments and in mazes. Its scores draw from one stream (the hand-designed
/// primitives' noise), so they are a function of the seed and of the order they are asked
/// for in: [`HeldOut::corridors`], then [`HeldOut::mazes`].
pub struct HeldOut<'a> {
    build: &'a dyn Fn(Maze) -> Box<dyn Env>,
    primitives: &'a dyn ModelPrimitives,
    steps: usize,
    seed: u64,
    rng: ChaCha8Rng,
}

impl<'a> HeldOut<'a> {
    /// Scores `primitives` in environments built by `build` on `steps` random-action
    /// transitions per direction (and per maze), episodes seeded by `seed` apart from the
    /// learning's streams.
    pub fn new(
        build: &'a dyn Fn(Maze) -> Box<dyn Env>,
        primitives: &'a dyn ModelPrimitives,
        steps: usize,
        seed: u64,
    ) -> Self {
        use rand::SeedableRng;
        Self {
            build,
            primitives,
            steps,
            seed,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// The score in the corridor environments ([`corridor_experience`]), and again with
    /// the goal direction made uninformative ([`Experience::with_uninformative`]): in a
    /// corridor environment it points along the corridor, a cue a maze does not offer.
    pub fn corridors(&mut self) -> Result<CorridorScores, LearnError> {
        let (experience, next_std) =
            corridor_experience(self.build, self.steps, self.seed ^ 0x4E1D)?;
        let with_goal_direction = experience.score(self.primitives, &next_std, &mut self.rng);
        let probe = (self.build)(Maze::shipped(&corridor(DIRECTIONS[0], 1))?);
        let cue_free = experience.with_uninformative(&goal_direction(&*probe), &mut self.rng);
        let without_goal_direction = cue_free.score(self.primitives, &next_std, &mut self.rng);
        Ok(CorridorScores {
            steps: self.steps,
            with_goal_direction,
            without_goal_direction,
        })
    }

    /// The score on the states of `mazes` (maze references: shipped names or `.toml`
    /// files; [`maze_experience`] from each maze's start), labelled by their corridors.
    pub fn mazes(&mut self, mazes: &[impl AsRef<str>]) -> Result<MazeScore, LearnError> {
        let (experience, next_std) =
            maze_experience(self.build, mazes, self.steps, self.seed ^ 0x3A2E)?;
        Ok(MazeScore {
            mazes: mazes.len(),
            steps: self.steps,
            score: experience.score(self.primitives, &next_std, &mut self.rng),
        })
    }
}

/// [`HeldOut::corridors`]: the corridor environments' scores; its `Display` is the lines
/// `mphrl learn-primitives` prints.
#[derive(Clone, Debug, PartialEq)]
pub struct CorridorScores {
    /// Random-action transitions per direction.
    pub steps: usize,
    /// On the transitions as they are.
    pub with_goal_direction: PrimitiveScore,
    /// With the goal direction made uninformative.
    pub without_goal_direction: PrimitiveScore,
}

impl fmt::Display for CorridorScores {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (with, without) = (&self.with_goal_direction, &self.without_goal_direction);
        write!(
            f,
            "held-out score ({} random-action steps per direction): the right primitive is the most likely on {:.1} % of states, margin {:.2} nats",
            self.steps,
            100.0 * with.accuracy,
            with.margin
        )?;
        per_direction(f, with)?;
        write!(
            f,
            "\nwithout the goal direction (made uninformative): {:.1} % of states, margin {:.2} nats (chance {:.0} %)",
            100.0 * without.accuracy,
            without.margin,
            100.0 / DIRECTIONS.len() as f64
        )
    }
}

/// [`HeldOut::mazes`]: the score in the mazes; its `Display` is the lines `mphrl
/// learn-primitives` prints.
#[derive(Clone, Debug, PartialEq)]
pub struct MazeScore {
    /// Mazes scored in.
    pub mazes: usize,
    /// Random-action transitions per maze.
    pub steps: usize,
    /// The score over all of them.
    pub score: PrimitiveScore,
}

impl fmt::Display for MazeScore {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "in the {} maze(s) given ({} random-action steps each from the start): {:.1} % of states, margin {:.2} nats",
            self.mazes,
            self.steps,
            100.0 * self.score.accuracy,
            self.score.margin
        )?;
        per_direction(f, &self.score)
    }
}

/// The observation indices of `env`'s goal direction (none if it observes none).
fn goal_direction(env: &dyn Env) -> Vec<usize> {
    env.observation_layout()
        .iter()
        .filter(|r| r.name == "goal_direction")
        .flat_map(|r| r.range())
        .collect()
}

/// One line per direction of `score`: its states, accuracy (%) and margin (nats).
fn per_direction(f: &mut fmt::Formatter<'_>, score: &PrimitiveScore) -> fmt::Result {
    for (dir, (n, acc, margin)) in DIRECTIONS.iter().zip(&score.per_label) {
        write!(
            f,
            "\n  {}: {n} states, {:.1} %, margin {margin:.2} nats",
            dir.to_uppercase(),
            100.0 * acc
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::{AntMaze, AntMazeConfig, PointMaze, PointMazeConfig};
    use crate::mphrl::HandDesigned;
    use rand::SeedableRng;

    /// Primitives that know each sample's true next state and region (the labels), so
    /// they are right on every sample whatever the inputs.
    const EXACT: HandDesigned = HandDesigned {
        k: 4,
        sigma_inside: 0.0,
        sigma_outside: 0.5,
    };

    fn score(accuracy: f64, margin: f64) -> PrimitiveScore {
        PrimitiveScore {
            per_label: vec![
                (6000, 0.989, 1.33),
                (6000, 0.868, 0.62),
                (5, 1.0, -0.004),
                (0, 0.0, 0.0),
            ],
            accuracy,
            margin,
        }
    }

    /// The point mass in `maze`, in its default configuration.
    fn point(maze: Maze) -> Box<dyn Env> {
        Box::new(PointMaze::new(maze, PointMazeConfig::default()))
    }

    /// The weighted loss's gradient matches central finite differences, and weights of one
    /// give the plain squared error.
    #[test]
    fn weighted_prediction_gradient_matches_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut net = Learned::new_net(3, 1, &mut rng).unwrap();
        let input = DMatrix::from_fn(4, 5, |r, c| ((r * 5 + c) as f32 * 0.37).sin());
        let target = DMatrix::from_fn(3, 5, |r, c| ((r + 2 * c) as f32 * 0.61).cos());
        let weights = [0.5, 4.0, 20.0];
        let mut cache = MlpCache::default();
        let mut grad = vec![0.0; net.num_params()];
        let loss = prediction_step(&net, &input, &target, &weights, &mut cache, &mut grad);
        net.forward(&input, &mut cache);
        let diff = cache.output() - &target;
        let by_hand: f32 = diff
            .column_iter()
            .map(|c| c.iter().zip(&weights).map(|(e, w)| w * e * e).sum::<f32>())
            .sum::<f32>()
            / 5.0;
        assert!(
            (loss - by_hand).abs() < 1e-5 * by_hand,
            "{loss} vs {by_hand}"
        );
        let mut scratch = vec![0.0; net.num_params()];
        let h = 1e-3;
        for p in (0..net.num_params()).step_by(7) {
            let x = net.params_mut()[p];
            net.params_mut()[p] = x + h;
            let up = prediction_step(&net, &input, &target, &weights, &mut cache, &mut scratch);
            net.params_mut()[p] = x - h;
            let down = prediction_step(&net, &input, &target, &weights, &mut cache, &mut scratch);
            net.params_mut()[p] = x;
            let numeric = (up - down) / (2.0 * h);
            assert!(
                (numeric - grad[p]).abs() < 2e-2 * (1.0 + grad[p].abs()),
                "parameter {p}: finite differences {numeric}, backward {}",
                grad[p]
            );
        }
        let plain = prediction_step(&net, &input, &target, &[1.0; 3], &mut cache, &mut grad);
        assert!((plain - diff.norm_squared() / 5.0).abs() < 1e-5);
    }

    #[test]
    fn the_held_out_scores_print_one_line_per_direction() {
        let corridors = CorridorScores {
            steps: 6000,
            with_goal_direction: score(0.9641, 1.806),
            without_goal_direction: score(0.37, -1.27),
        };
        assert_eq!(
            corridors.to_string(),
            "held-out score (6000 random-action steps per direction): the right primitive is \
             the most likely on 96.4 % of states, margin 1.81 nats\n  \
             E: 6000 states, 98.9 %, margin 1.33 nats\n  \
             N: 6000 states, 86.8 %, margin 0.62 nats\n  \
             W: 5 states, 100.0 %, margin -0.00 nats\n  \
             S: 0 states, 0.0 %, margin 0.00 nats\n\
             without the goal direction (made uninformative): 37.0 % of states, margin -1.27 \
             nats (chance 25 %)"
        );
        let mazes = MazeScore {
            mazes: 2,
            steps: 500,
            score: score(0.5, 0.25),
        };
        let text = mazes.to_string();
        assert!(
            text.starts_with(
                "in the 2 maze(s) given (500 random-action steps each from the start): 50.0 % \
                 of states, margin 0.25 nats\n  E: 6000 states"
            ),
            "{text}"
        );
        assert_eq!(text.lines().count(), 1 + DIRECTIONS.len(), "{text}");
    }

    #[test]
    fn the_goal_direction_follows_the_lidar_in_both_worlds() {
        let maze = || Maze::shipped("corridors/e-1").unwrap();
        let ant = AntMaze::new(maze(), AntMazeConfig::default());
        assert_eq!(goal_direction(&*point(maze())), [4, 5]);
        assert_eq!(goal_direction(&ant), [4, 5]);
        // In the east corridor the goal lies east.
        let mut env = point(maze());
        let mut obs = vec![0.0; env.observation_dim()];
        env.reset(0, &mut obs);
        assert!(obs[4] > 0.9 && obs[5].abs() < 0.3, "{obs:?}");
    }

    #[test]
    fn the_held_out_measure_is_a_function_of_its_seed_and_sees_every_direction() {
        let build = point;
        let measure = |seed| {
            let mut h = HeldOut::new(&build, &EXACT, 60, seed);
            (h.corridors().unwrap(), h.mazes(&["l-maze"]).unwrap())
        };
        let (corridors, mazes) = measure(1);
        assert_eq!((corridors.clone(), mazes.clone()), measure(1));
        assert_ne!(corridors, measure(2).0);
        let s = &corridors.with_goal_direction;
        assert_eq!(s.accuracy, 1.0, "{s:?}");
        assert!(
            s.per_label.iter().all(|&(n, acc, _)| n == 60 && acc == 1.0),
            "{s:?}"
        );
        // These primitives read the labels, not the goal direction.
        assert_eq!(corridors.without_goal_direction.accuracy, 1.0);
        assert_eq!((mazes.mazes, mazes.steps), (1, 60));
        let in_maze: usize = mazes.score.per_label.iter().map(|e| e.0).sum();
        assert_eq!(in_maze, 60);
        let err = HeldOut::new(&build, &EXACT, 10, 1)
            .mazes(&["no/such/maze.toml"])
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains("no/such/maze.toml"), "{err}");
    }
}
