//! The gating controller P_φ(M_k | s): an MLP (2×64, Glorot) → softmax over the K model
//! primitives. It composes the subpolicies (Eq. 6) and learns only from the cross-entropy
//! against the posterior over model primitives (Eq. 4-5), whose prior comes from a target
//! copy refreshed every iteration. The posterior is Eq. 8 (decoupled, the default) or Eq. 1
//! (coupled with π_k(a|s), for the ablation), computed in log space.

use nalgebra::DMatrix;
use rand::Rng;
use serde::{Deserialize, Serialize};

use super::policy::resize;
use crate::check::{self, InvalidValue};
use crate::nn::{categorical, Init, Mlp, MlpCache, MlpWorkspace, NnError};

/// Which posterior the gating controller is trained towards.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Posterior {
    /// Eq. 8: P(M_k|s) · T̂(s'|s, a, M_k) (the paper's choice).
    Decoupled,
    /// Eq. 1: P(M_k|s) · π_k(a|s) · T̂(s'|s, a, M_k) (the coupling ablation).
    Coupled,
}

/// How the mixture weights are chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GatingMode {
    /// The gating controller's probabilities (the paper).
    Soft,
    /// A one-hot of the gating controller's most probable primitive.
    Hard,
    /// A one-hot of the true region label (the oracle ablation; the controller still trains).
    Oracle,
}

/// The gating controller's hyperparameters and switches.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GatingConfig {
    /// Soft (paper), hard or oracle mixture weights.
    pub mode: GatingMode,
    /// Decoupled (Eq. 8, paper) or coupled (Eq. 1) posterior.
    pub posterior: Posterior,
    /// Hidden layer sizes.
    pub hidden: Vec<usize>,
    /// Base learning rate on the source (first) task: one full-batch step per iteration.
    pub lr_source: f32,
    /// Base learning rate on later tasks.
    pub lr_target: f32,
    /// Passes over the batch (in PPO-sized minibatches) per iteration on later tasks.
    pub epochs_target: usize,
    /// The authors' safety filter on later tasks: samples whose gating cross-entropy is at
    /// least this are left out of the subpolicy update (`None`: off).
    pub safety_filter: Option<f32>,
}

impl Default for GatingConfig {
    fn default() -> Self {
        Self {
            mode: GatingMode::Soft,
            posterior: Posterior::Decoupled,
            hidden: vec![64, 64],
            lr_source: 1e-3,
            lr_target: 3e-3,
            epochs_target: 10,
            safety_filter: Some(20.0),
        }
    }
}

impl GatingConfig {
    /// Checks every field's range (the key and range are in the error).
    pub fn validate(&self) -> Result<(), InvalidValue> {
        check::layer_sizes("hidden", &self.hidden)?;
        check::in_range("lr_source", self.lr_source, 0.0, 1.0)?;
        check::in_range("lr_target", self.lr_target, 0.0, 1.0)?;
        check::in_range("epochs_target", self.epochs_target, 1, 1000)?;
        match self.safety_filter {
            Some(f) => check::positive("safety_filter", f, 1e6),
            None => Ok(()),
        }
    }
}

/// The gating controller and its target copy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GatingController {
    /// The trained network (acting and the PPO mixture use it).
    pub net: Mlp,
    /// The frozen copy giving the posterior's prior; refreshed every iteration.
    pub target: Mlp,
}

impl GatingController {
    /// A fresh controller over `k` primitives with hidden layers `hidden` (the authors:
    /// 64, 64); the target is an independent initialization, as theirs.
    pub fn new<R: Rng + ?Sized>(
        obs_dim: usize,
        k: usize,
        hidden: &[usize],
        rng: &mut R,
    ) -> Result<Self, NnError> {
        let sizes: Vec<usize> = std::iter::once(obs_dim)
            .chain(hidden.iter().copied())
            .chain(std::iter::once(k))
            .collect();
        Ok(Self {
            net: Mlp::new(&sizes, Init::Glorot, rng)?,
            target: Mlp::new(&sizes, Init::Glorot, rng)?,
        })
    }

    /// Number of primitives K.
    pub fn len(&self) -> usize {
        self.net.output_dim()
    }

    /// Whether K is 0 (never).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// P(M_k | obs) into `probs` (length K) for a normalized observation; allocation-free.
    pub fn probs(&self, obs: &[f32], ws: &mut MlpWorkspace, logits: &mut [f32], probs: &mut [f32]) {
        self.net.forward_one(obs, ws, logits);
        categorical::softmax(logits, probs);
    }

    /// Copies the trained network into the target (end of every iteration).
    pub fn refresh_target(&mut self) {
        self.target
            .copy_from(&self.net)
            .expect("net and target share their sizes");
    }
}

/// Column-wise log-softmax of `logits` (`K × n`) into `out`.
pub fn log_softmax_columns(logits: &DMatrix<f32>, out: &mut DMatrix<f32>) {
    resize(out, logits.nrows(), logits.ncols());
    for i in 0..logits.ncols() {
        categorical::log_softmax(
            logits.column(i).as_slice(),
            out.column_mut(i).as_mut_slice(),
        );
    }
}

/// Log-probabilities of `net` (a gating network) on normalized observations `x`.
pub fn log_probs(net: &Mlp, x: &DMatrix<f32>, cache: &mut MlpCache, out: &mut DMatrix<f32>) {
    net.forward(x, cache);
    log_softmax_columns(cache.output(), out);
}

/// The posterior over model primitives of each sample (Eq. 8, or Eq. 1 with
/// `log_pi_k`), normalized in log space: `post[k, i]` ∝ exp(log prior + log likelihood
/// (+ log π_k(a_i|s_i))). All inputs and the output are `K × n`.
pub fn posterior(
    log_prior: &DMatrix<f32>,
    log_likelihood: &DMatrix<f32>,
    log_pi_k: Option<&DMatrix<f32>>,
    post: &mut DMatrix<f32>,
) {
    let (k, n) = log_prior.shape();
    resize(post, k, n);
    for i in 0..n {
        let mut m = f32::NEG_INFINITY;
        for j in 0..k {
            let mut v = log_prior[(j, i)] + log_likelihood[(j, i)];
            if let Some(lp) = log_pi_k {
                v += lp[(j, i)];
            }
            post[(j, i)] = v;
            m = m.max(v);
        }
        let mut s = 0.0;
        for j in 0..k {
            let e = (post[(j, i)] - m).exp();
            post[(j, i)] = e;
            s += e;
        }
        for j in 0..k {
            post[(j, i)] /= s;
        }
    }
}

/// Mean cross-entropy of the gating network's last forward (`cache`) against the soft
/// `targets` (`K × n`); adds its gradient into `grad` (flat, the network's layout).
pub fn cross_entropy_step(
    net: &Mlp,
    cache: &mut MlpCache,
    targets: &DMatrix<f32>,
    grad: &mut [f32],
    d_logits: &mut DMatrix<f32>,
) -> f32 {
    let (k, n) = targets.shape();
    resize(d_logits, k, n);
    d_logits.fill(0.0);
    let mut loss = 0.0;
    {
        let logits = cache.output();
        let scale = 1.0 / n as f32;
        for i in 0..n {
            let l = logits.column(i);
            let t = targets.column(i);
            loss += categorical::cross_entropy(l.as_slice(), t.as_slice());
            categorical::cross_entropy_grad(
                l.as_slice(),
                t.as_slice(),
                scale,
                d_logits.column_mut(i).as_mut_slice(),
            );
        }
    }
    net.backward(cache, &*d_logits, grad, None);
    loss / n as f32
}
