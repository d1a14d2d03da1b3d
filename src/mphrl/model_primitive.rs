//! Model primitives T̂(s' | s, a, M_k): K imperfect world models, each accurate in its own
//! region of specialization. Their likelihoods of the observed next state decide the
//! posterior the gating controller learns from.
//!
//! - [`HandDesigned`] (the paper's controlled experiments): from the true next state,
//!   μ_k = s' + σ_k · std ⊙ ε, ε ~ N(0, I) drawn afresh every iteration, with σ_k the
//!   primitive's noise inside or outside its region (0 and 0.5 by default; a soft label w
//!   gives σ = w·σ_in + (1 − w)·σ_out), and std the per-dimension empirical std of the next
//!   states seen in the run; T̂_k(s') = N(s'; μ_k, diag std²).
//! - [`Learned`]: an MLP per primitive predicting s' from (s, a) as s + f_k(s, a) (the
//!   network learns the change, which is small and smooth where s' itself is not), trained
//!   by squared error (weighted by the next states' variance, [`PredictionLoss`]) on the
//!   corridor environments, with the same diagonal Gaussian likelihood.

use std::path::Path;

use nalgebra::DMatrix;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use super::policy::resize;
use crate::check::{self, InvalidValue};
use crate::nn::{Init, Mlp, MlpCache, NnError, NormalizerConfig, RunningNormalizer};

/// Which model primitives score the transitions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum PrimitivesConfig {
    /// Noisy copies of the true next state (the paper's controlled experiments).
    HandDesigned {
        /// σ inside the primitive's region.
        sigma_inside: f32,
        /// σ outside it.
        sigma_outside: f32,
    },
    /// Learned prediction networks (`mphrl learn-primitives` writes a file of them).
    Learned {
        /// The primitives file; none: the run learns them first into its directory's
        /// `primitives.json` (the learned-primitives experiment), with `learn`.
        #[serde(default)]
        file: Option<std::path::PathBuf>,
        /// How a run learns them when `file` is none.
        #[serde(default)]
        learn: Box<LearnPrimitivesConfig>,
    },
}

impl PrimitivesConfig {
    /// Checks every field's range (the key and range are in the error).
    pub fn validate(&self) -> Result<(), InvalidValue> {
        match self {
            PrimitivesConfig::HandDesigned {
                sigma_inside,
                sigma_outside,
            } => {
                check::in_range("sigma_inside", *sigma_inside, 0.0, 100.0)?;
                check::in_range("sigma_outside", *sigma_outside, 0.0, 100.0)
            }
            PrimitivesConfig::Learned { learn, .. } => {
                learn.validate().map_err(|e| e.within("learn"))
            }
        }
    }
}

/// The running statistics of next states whose per-dimension std scales every primitive's
/// likelihood (the paper's Σ, estimated from the experience): unclipped, floored at 1e-3.
pub fn next_state_stats(obs_dim: usize) -> Result<RunningNormalizer, NnError> {
    RunningNormalizer::new(
        obs_dim,
        NormalizerConfig {
            std_floor: 1e-3,
            clip: f32::MAX,
        },
    )
}

/// A batch of transitions to score, samples as columns.
pub struct Transitions<'a> {
    /// Raw observations s, `obs_dim × n`.
    pub obs: &'a DMatrix<f32>,
    /// Actions a, `act_dim × n`.
    pub actions: &'a DMatrix<f32>,
    /// Raw next observations s', `obs_dim × n`.
    pub next_obs: &'a DMatrix<f32>,
    /// Region labels of s under the primitives' scheme, `K × n` (weights in [0, 1]).
    pub labels: &'a DMatrix<f32>,
}

/// A set of K model primitives.
pub trait ModelPrimitives: Send + Sync {
    /// Number of primitives K.
    fn len(&self) -> usize;

    /// Whether there is none (never for a valid set).
    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// log T̂(s'_i | s_i, a_i, M_k) into `out[k, i]` (`K × n`), up to a constant common to
    /// all k. `next_std` is the per-dimension std of next states (length obs_dim);
    /// `rng` draws the hand-designed primitives' noise.
    fn log_likelihoods(
        &self,
        t: &Transitions<'_>,
        next_std: &[f32],
        rng: &mut ChaCha8Rng,
        out: &mut DMatrix<f32>,
    );
}

/// Log-density of s' under N(mean, diag std²), without the −½ log 2π terms (common to all
/// primitives).
fn diag_gaussian_log_density(
    next: impl Iterator<Item = f32>,
    mean: impl Iterator<Item = f32>,
    std: &[f32],
) -> f32 {
    next.zip(mean)
        .zip(std)
        .map(|((x, m), s)| {
            let z = (x - m) / s;
            -0.5 * z * z - s.ln()
        })
        .sum()
}

/// The paper's hand-designed primitives: noisy copies of the true next state.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HandDesigned {
    /// Number of primitives K (the label scheme's size).
    pub k: usize,
    /// Noise scale σ inside the primitive's region (0 by default).
    pub sigma_inside: f32,
    /// Noise scale σ outside it (0.5 by default).
    pub sigma_outside: f32,
}

impl ModelPrimitives for HandDesigned {
    fn len(&self) -> usize {
        self.k
    }

    fn log_likelihoods(
        &self,
        t: &Transitions<'_>,
        next_std: &[f32],
        rng: &mut ChaCha8Rng,
        out: &mut DMatrix<f32>,
    ) {
        let n = t.next_obs.ncols();
        resize(out, self.k, n);
        for i in 0..n {
            let next = t.next_obs.column(i);
            for k in 0..self.k {
                let w = t.labels[(k, i)];
                let sigma = w * self.sigma_inside + (1.0 - w) * self.sigma_outside;
                let mean = next.iter().zip(next_std).map(|(&x, &s)| {
                    let eps: f32 = StandardNormal.sample(&mut *rng);
                    x + sigma * s * eps
                });
                out[(k, i)] = diag_gaussian_log_density(next.iter().copied(), mean, next_std);
            }
        }
    }
}

/// The model primitives an MPHRL agent scores its transitions with.
#[derive(Clone, Debug, PartialEq)]
pub enum Primitives {
    /// Noisy copies of the true next state.
    HandDesigned(HandDesigned),
    /// Prediction networks.
    Learned(Learned),
}

impl Primitives {
    /// The learned networks, if these are learned primitives.
    pub fn learned(&self) -> Option<&Learned> {
        match self {
            Primitives::Learned(l) => Some(l),
            Primitives::HandDesigned(_) => None,
        }
    }
}

impl ModelPrimitives for Primitives {
    fn len(&self) -> usize {
        match self {
            Primitives::HandDesigned(h) => h.len(),
            Primitives::Learned(l) => l.len(),
        }
    }

    fn log_likelihoods(
        &self,
        t: &Transitions<'_>,
        next_std: &[f32],
        rng: &mut ChaCha8Rng,
        out: &mut DMatrix<f32>,
    ) {
        match self {
            Primitives::HandDesigned(h) => h.log_likelihoods(t, next_std, rng, out),
            Primitives::Learned(l) => l.log_likelihoods(t, next_std, rng, out),
        }
    }
}

/// Learned primitives: one MLP per primitive predicting s' − s from the raw (s, a).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Learned {
    /// Prediction networks f_k: (obs_dim + act_dim) → obs_dim, one per primitive; the
    /// prediction of s' is s + f_k(s, a).
    pub nets: Vec<Mlp>,
}

/// Error loading or saving learned model primitives.
#[derive(Debug, thiserror::Error)]
pub enum PrimitiveFileError {
    /// The file could not be read or written.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: String,
        /// What failed.
        source: std::io::Error,
    },
    /// The file is not a model-primitive file of this version.
    #[error("{file}: not a model-primitive file ({reason})")]
    Format {
        /// The file.
        file: String,
        /// What was wrong.
        reason: String,
    },
    /// The file's networks do not fit the environment.
    #[error("{file}: {what}")]
    Mismatch {
        /// The file.
        file: String,
        /// What does not fit.
        what: String,
    },
}

impl Learned {
    /// A single untrained primitive network (2×64 tanh, Glorot) for `obs_dim` and `act_dim`.
    pub fn new_net<R: Rng + ?Sized>(
        obs_dim: usize,
        act_dim: usize,
        rng: &mut R,
    ) -> Result<Mlp, NnError> {
        Mlp::new(&[obs_dim + act_dim, 64, 64, obs_dim], Init::Glorot, rng)
    }

    /// Writes the primitives to `path` (JSON; atomically: temporary file, then rename).
    pub fn save(&self, path: &Path) -> Result<(), PrimitiveFileError> {
        let text = serde_json::to_string(self).map_err(|e| PrimitiveFileError::Format {
            file: path.display().to_string(),
            reason: e.to_string(),
        })?;
        crate::io::write_atomic(path, text.as_bytes()).map_err(|source| PrimitiveFileError::Io {
            file: path.display().to_string(),
            source,
        })
    }

    /// Reads primitives from `path`, checking they fit `obs_dim` and `act_dim`.
    pub fn load(path: &Path, obs_dim: usize, act_dim: usize) -> Result<Self, PrimitiveFileError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| PrimitiveFileError::Io {
            file: file.clone(),
            source,
        })?;
        let learned: Learned =
            serde_json::from_str(&text).map_err(|e| PrimitiveFileError::Format {
                file: file.clone(),
                reason: e.to_string(),
            })?;
        for (k, net) in learned.nets.iter().enumerate() {
            if net.input_dim() != obs_dim + act_dim || net.output_dim() != obs_dim {
                return Err(PrimitiveFileError::Mismatch {
                    file,
                    what: format!(
                        "primitive {k} maps {} → {} values, the environment needs {} → {obs_dim}",
                        net.input_dim(),
                        net.output_dim(),
                        obs_dim + act_dim
                    ),
                });
            }
        }
        Ok(learned)
    }

    /// Stacks (s, a) into the networks' input, `(obs_dim + act_dim) × n`.
    pub fn inputs(obs: &DMatrix<f32>, actions: &DMatrix<f32>) -> DMatrix<f32> {
        let (d, n) = obs.shape();
        let a = actions.nrows();
        DMatrix::from_fn(d + a, n, |r, c| {
            if r < d {
                obs[(r, c)]
            } else {
                actions[(r - d, c)]
            }
        })
    }
}

impl ModelPrimitives for Learned {
    fn len(&self) -> usize {
        self.nets.len()
    }

    fn log_likelihoods(
        &self,
        t: &Transitions<'_>,
        next_std: &[f32],
        _rng: &mut ChaCha8Rng,
        out: &mut DMatrix<f32>,
    ) {
        let n = t.next_obs.ncols();
        resize(out, self.nets.len(), n);
        let input = Self::inputs(t.obs, t.actions);
        let mut cache = MlpCache::default();
        for (k, net) in self.nets.iter().enumerate() {
            net.forward(&input, &mut cache);
            let delta = cache.output();
            for i in 0..n {
                let (s_i, d_i) = (t.obs.column(i), delta.column(i));
                let pred = s_i.iter().zip(d_i.iter()).map(|(s, d)| s + d);
                out[(k, i)] =
                    diag_gaussian_log_density(t.next_obs.column(i).iter().copied(), pred, next_std);
            }
        }
    }
}

/// How learned primitives are trained (`mphrl learn-primitives`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LearnPrimitivesConfig {
    /// Environment steps per primitive (the authors: 3e7 on the ant).
    pub steps: u64,
    /// The PPO agent that explores each corridor environment (one subpolicy).
    pub agent: super::AgentConfig,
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
            agent: super::AgentConfig {
                method: super::Method::Ppo,
                ..super::AgentConfig::default()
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
pub fn learn_primitive<E: crate::env::Env>(
    envs: &mut crate::env::VecEnv<E>,
    config: &LearnPrimitivesConfig,
    seed: u64,
    mut progress: impl FnMut(u64, f32, &super::IterationStats),
) -> Result<(Mlp, f32), NnError> {
    use rand::SeedableRng;
    let (d, a) = (envs.observation_dim(), envs.action_dim());
    let mut agent = super::Agent::new(config.agent.clone(), d, a, seed).map_err(|e| match e {
        super::agent::AgentError::Nn(e) => e,
        other => unreachable!("a PPO agent loads no file: {other}"),
    })?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5EED);
    let mut net = Learned::new_net(d, a, &mut rng)?;
    let mut adam = crate::nn::Adam::new(net.num_params(), crate::nn::AdamConfig::default())?;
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
        let progress_now = super::TaskProgress {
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
                super::ppo::gather_columns(&input, idx, &mut xb);
                super::ppo::gather_columns(&change, idx, &mut yb);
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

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
}
