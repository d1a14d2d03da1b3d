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
//!   network learns the change, which is small and smooth where s' itself is not), with
//!   the same diagonal Gaussian likelihood. Learning them is a PPO run on the corridor
//!   environments, made where runs are made (`src/experiment/primitives.rs`); here they
//!   are only loaded and used.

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
        /// The primitives file; none: the run's own, which it learns first into its
        /// directory's `primitives.json` (the learned-primitives experiment; how, the run's
        /// configuration says).
        #[serde(default)]
        file: Option<std::path::PathBuf>,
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
            PrimitivesConfig::Learned { .. } => Ok(()),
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
