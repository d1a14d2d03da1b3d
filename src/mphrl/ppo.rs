//! Proximal policy optimization on the mixture policy (the paper's "Optimize L^PG" and
//! "Optimize L^BL" lines of Algorithms 1-2): rollout storage, generalized advantage
//! estimation with value bootstrap where episodes are cut, and the clipped-surrogate and
//! value-regression updates, with the numbers that tell whether PPO is healthy
//! (approximate KL, clip fraction, explained variance).

use nalgebra::DMatrix;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::policy::{mixture, resize, MixturePolicy, PolicyGrad};
use crate::check::{self, InvalidValue};
use crate::env::MAX_REWARD_TERMS;
use crate::nn::{Adam, Mlp, MlpCache};

/// The PPO hyperparameters (the paper's Table 1; one line each).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoConfig {
    /// Parallel actors (environments).
    pub actors: usize,
    /// Environment steps per actor per iteration.
    pub steps_per_actor: usize,
    /// Passes over the batch per iteration.
    pub epochs: usize,
    /// Minibatch size per actor (the minibatch holds `actors ×` this many samples).
    pub minibatch_per_actor: usize,
    /// Discount γ.
    pub gamma: f32,
    /// GAE parameter λ.
    pub lambda: f32,
    /// Clipping coefficient ε (annealed with the learning rate).
    pub clip: f32,
    /// Value-loss coefficient c1.
    pub value_coef: f32,
    /// Base learning rate of the subpolicies and the value network.
    pub lr: f32,
    /// Adam's ε.
    pub adam_eps: f32,
    /// Global gradient-norm clip (the paper: none).
    pub max_grad_norm: Option<f32>,
    /// Floor of the linear annealing multiplier of the learning rate and ε.
    pub anneal_floor: f32,
    /// Lower bound of every subpolicy's log-std, applied after each step (the paper:
    /// none; a departure that keeps exploring when the entropy coefficient is 0, as
    /// Table 1's is; e.g. −1.6 for σ ≥ 0.2).
    pub log_std_min: Option<f32>,
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            actors: 16,
            steps_per_actor: 2048,
            epochs: 10,
            minibatch_per_actor: 256,
            gamma: 0.99,
            lambda: 0.95,
            clip: 0.2,
            value_coef: 1.0,
            lr: 3e-4,
            adam_eps: 1e-5,
            max_grad_norm: None,
            anneal_floor: 0.01,
            log_std_min: None,
        }
    }
}

impl PpoConfig {
    /// Checks every field's range (the key and range are in the error).
    pub fn validate(&self) -> Result<(), InvalidValue> {
        check::in_range("actors", self.actors, 1, 1024)?;
        check::in_range("steps_per_actor", self.steps_per_actor, 1, 1_000_000)?;
        check::in_range("epochs", self.epochs, 1, 1000)?;
        check::in_range(
            "minibatch_per_actor",
            self.minibatch_per_actor,
            1,
            1_000_000,
        )?;
        check::in_range("gamma", self.gamma, 0.0, 1.0)?;
        check::in_range("lambda", self.lambda, 0.0, 1.0)?;
        check::positive("clip", self.clip, 1.0)?;
        check::in_range("value_coef", self.value_coef, 0.0, 1e3)?;
        check::in_range("lr", self.lr, 0.0, 1.0)?;
        check::positive("adam_eps", self.adam_eps, 1.0)?;
        if let Some(c) = self.max_grad_norm {
            check::positive("max_grad_norm", c, 1e6)?;
        }
        if let Some(m) = self.log_std_min {
            check::in_range("log_std_min", m, -20.0, 2.0)?;
        }
        check::in_range("anneal_floor", self.anneal_floor, 0.0, 1.0)
    }

    /// Samples per iteration.
    pub fn batch_size(&self) -> usize {
        self.actors * self.steps_per_actor
    }

    /// Samples per minibatch (at most the batch).
    pub fn minibatch_size(&self) -> usize {
        (self.actors * self.minibatch_per_actor).clamp(1, self.batch_size())
    }
}

/// One iteration of experience from N actors × T steps, stored actor-major
/// (sample index = actor × T + t).
#[derive(Clone, Debug, Default)]
pub struct Rollout {
    /// Number of actors N.
    pub actors: usize,
    /// Steps per actor T.
    pub steps: usize,
    /// Raw observations s, `obs_dim × (N·T)`.
    pub obs: DMatrix<f32>,
    /// Raw next observations s' (before any reset), `obs_dim × (N·T)`.
    pub next_obs: DMatrix<f32>,
    /// Actions, `act_dim × (N·T)`.
    pub actions: DMatrix<f32>,
    /// Region labels of s under the agent's scheme, `K × (N·T)`.
    pub labels: DMatrix<f32>,
    /// Rewards.
    pub rewards: Vec<f32>,
    /// The step ended the episode in a terminal state (no bootstrap).
    pub terminated: Vec<bool>,
    /// The step ended the episode by the horizon (bootstrap from `next_obs`).
    pub truncated: Vec<bool>,
    /// Raw observation of each actor after its last step, `obs_dim × N`.
    pub last_obs: DMatrix<f32>,
    /// Release attempts that ended in the rollout: failed, successful
    /// ([`crate::env::Info::release`]; zero outside pick-and-place).
    pub releases: [usize; 2],
    /// Mean of each reward term per step over the N·T steps, in
    /// [`crate::env::Env::reward_terms`] order (unused entries 0).
    pub reward_terms: [f32; MAX_REWARD_TERMS],
}

impl Rollout {
    /// Total samples N·T.
    pub fn len(&self) -> usize {
        self.rewards.len()
    }

    /// Whether it holds no sample.
    pub fn is_empty(&self) -> bool {
        self.rewards.is_empty()
    }
}

/// Generalized advantage estimation over each actor's steps. `values[i]` = V(s_i);
/// `next_values[i]` = V(s'_i), used where the episode continues past step i
/// (truncation, or the end of the rollout); terminal steps bootstrap 0. Returns
/// (advantages, value targets).
pub fn gae(
    rollout: &Rollout,
    values: &[f32],
    next_values: &[f32],
    gamma: f32,
    lambda: f32,
) -> (Vec<f32>, Vec<f32>) {
    let (n, t_len) = (rollout.actors, rollout.steps);
    let mut adv = vec![0.0; n * t_len];
    for a in 0..n {
        let mut next_adv = 0.0;
        for t in (0..t_len).rev() {
            let i = a * t_len + t;
            let last = t + 1 == t_len;
            let (bootstrap, continues) = if rollout.terminated[i] {
                (0.0, false)
            } else if rollout.truncated[i] || last {
                (next_values[i], false)
            } else {
                (values[i + 1], true)
            };
            let delta = rollout.rewards[i] + gamma * bootstrap - values[i];
            next_adv = delta
                + if continues {
                    gamma * lambda * next_adv
                } else {
                    0.0
                };
            adv[i] = next_adv;
        }
    }
    let returns = adv.iter().zip(values).map(|(a, v)| a + v).collect();
    (adv, returns)
}

/// Health numbers of one PPO update (means over its minibatch steps).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct PpoStats {
    /// Clipped surrogate loss (to minimize).
    pub policy_loss: f32,
    /// Value MSE.
    pub value_loss: f32,
    /// Approximate KL(old ‖ new), the estimator mean((r − 1) − log r).
    pub approx_kl: f32,
    /// Fraction of samples whose ratio left [1 − ε, 1 + ε].
    pub clip_fraction: f32,
    /// 1 − Var(returns − V)/Var(returns), of the values before the update.
    pub explained_variance: f32,
}

/// The trainable parts PPO updates, with their optimizers.
pub struct PpoLearner<'a> {
    /// The subpolicies (means and log-stds).
    pub policy: &'a mut MixturePolicy,
    /// One Adam per subpolicy network.
    pub policy_opt: &'a mut [Adam],
    /// One Adam per subpolicy log-std vector.
    pub log_std_opt: &'a mut [Adam],
    /// The value network.
    pub value: &'a mut Mlp,
    /// Its Adam.
    pub value_opt: &'a mut Adam,
}

/// The per-sample inputs of a PPO update, all over the same N·T samples.
pub struct PpoBatch<'a> {
    /// Normalized observations, `obs_dim × M`.
    pub x: &'a DMatrix<f32>,
    /// Actions, `act_dim × M`.
    pub actions: &'a DMatrix<f32>,
    /// log g_k(s) of the mixture weights used (fixed during the update), `K × M`.
    pub log_gating: &'a DMatrix<f32>,
    /// log π_mix(a|s) of the policy before the update.
    pub old_log_pi: &'a [f32],
    /// Advantages (normalized over the batch here).
    pub advantages: &'a [f32],
    /// Value targets.
    pub returns: &'a [f32],
    /// Values before the update (for the explained variance).
    pub values: &'a [f32],
    /// Samples that take part in the subpolicy update (the safety filter), or all.
    pub policy_mask: Option<&'a [bool]>,
}

/// Normalizes `a` to mean 0 and std 1 (the authors' whole-batch normalization).
pub fn normalize_advantages(a: &mut [f32]) {
    let n = a.len().max(1) as f32;
    let mean = a.iter().sum::<f32>() / n;
    let var = a.iter().map(|x| (x - mean).powi(2)).sum::<f32>() / n;
    let std = var.sqrt().max(1e-8);
    a.iter_mut().for_each(|x| *x = (*x - mean) / std);
}

fn explained_variance(values: &[f32], returns: &[f32]) -> f32 {
    let n = returns.len().max(1) as f32;
    let var = |it: &mut dyn Iterator<Item = f32>| {
        let v: Vec<f32> = it.collect();
        let m = v.iter().sum::<f32>() / n;
        v.iter().map(|x| (x - m).powi(2)).sum::<f32>() / n
    };
    let vr = var(&mut returns.iter().copied());
    if vr == 0.0 {
        return 0.0;
    }
    1.0 - var(&mut returns.iter().zip(values).map(|(r, v)| r - v)) / vr
}

/// Copies the columns `idx` of `src` into `dst` (resized to `src.nrows() × idx.len()`).
pub fn gather_columns(src: &DMatrix<f32>, idx: &[usize], dst: &mut DMatrix<f32>) {
    resize(dst, src.nrows(), idx.len());
    for (j, &i) in idx.iter().enumerate() {
        dst.column_mut(j).copy_from(&src.column(i));
    }
}

/// Runs `epochs` passes of clipped-surrogate and value updates over shuffled minibatches.
/// `lr` and `clip` are this iteration's annealed learning rate and ε.
pub fn update(
    learner: &mut PpoLearner<'_>,
    batch: &PpoBatch<'_>,
    config: &PpoConfig,
    lr: f32,
    clip: f32,
    rng: &mut ChaCha8Rng,
) -> PpoStats {
    let m = batch.old_log_pi.len();
    let mb = config.minibatch_size().min(m);
    let PpoLearner {
        policy,
        policy_opt,
        log_std_opt,
        value,
        value_opt,
    } = learner;
    let k = policy.len();
    let mut order: Vec<usize> = (0..m).collect();
    let mut adv = batch.advantages.to_vec();
    normalize_advantages(&mut adv);

    // Buffers reused across minibatches.
    let (mut x, mut act, mut log_g) = (
        DMatrix::zeros(0, 0),
        DMatrix::zeros(0, 0),
        DMatrix::zeros(0, 0),
    );
    let (mut log_n, mut resp) = (DMatrix::zeros(0, 0), DMatrix::zeros(0, 0));
    let mut log_pi = Vec::new();
    let mut caches = Vec::new();
    let mut value_cache = MlpCache::default();
    let mut grad = PolicyGrad::new(policy);
    let mut value_grad = vec![0.0; value.num_params()];
    let mut w = vec![0.0; mb];

    let mut stats = PpoStats::default();
    let mut updates = 0usize;
    for _ in 0..config.epochs {
        order.shuffle(rng);
        for idx in order.chunks_exact(mb) {
            gather_columns(batch.x, idx, &mut x);
            gather_columns(batch.actions, idx, &mut act);
            gather_columns(batch.log_gating, idx, &mut log_g);
            let b = idx.len() as f32;
            let x = &x;
            // The subpolicies and the value network share no parameter: the two updates
            // run side by side, each with the arithmetic it has alone.
            let policy_step = || {
                policy.log_densities(x, &act, &mut caches, &mut log_n);
                mixture(&log_g, &log_n, &mut log_pi, &mut resp);

                // Clipped surrogate: L = −mean(min(r·A, clip(r)·A)); dL/dlog π = −r·A/B
                // where the unclipped term is the minimum, else 0.
                let (mut loss, mut kl, mut clipped, mut active) = (0.0, 0.0, 0.0, 0usize);
                for (j, &i) in idx.iter().enumerate() {
                    let use_it = batch.policy_mask.is_none_or(|mask| mask[i]);
                    let log_r = log_pi[j] - batch.old_log_pi[i];
                    let r = log_r.exp();
                    let a = adv[i];
                    kl += (r - 1.0) - log_r;
                    clipped += ((r - 1.0).abs() > clip) as u8 as f32;
                    if !use_it {
                        w[j] = 0.0;
                        continue;
                    }
                    active += 1;
                    let unclipped = r * a;
                    let clipped_obj = r.clamp(1.0 - clip, 1.0 + clip) * a;
                    loss -= unclipped.min(clipped_obj);
                    w[j] = if unclipped <= clipped_obj {
                        -unclipped
                    } else {
                        0.0
                    };
                }
                let scale = 1.0 / active.max(1) as f32;
                w.iter_mut().for_each(|x| *x *= scale);
                grad.zero();
                policy.backward(&mut caches, &act, &resp, &w[..idx.len()], &mut grad);
                for s in 0..k {
                    policy_opt[s].step(policy.subpolicies[s].params_mut(), &grad.nets[s], lr);
                    log_std_opt[s].step(&mut policy.log_std[s], &grad.log_std[s], lr);
                    if let Some(min) = config.log_std_min {
                        policy.log_std[s].iter_mut().for_each(|l| *l = l.max(min));
                    }
                }
                (loss * scale, kl / b, clipped / b)
            };
            // Value regression: c1 · mean((V − R)²).
            let value_step = || {
                value.forward(x, &mut value_cache);
                let mut d_v = DMatrix::zeros(1, idx.len());
                let mut vloss = 0.0;
                for (j, &i) in idx.iter().enumerate() {
                    let e = value_cache.output()[(0, j)] - batch.returns[i];
                    vloss += e * e / b;
                    d_v[(0, j)] = 2.0 * config.value_coef * e / b;
                }
                value_grad.fill(0.0);
                value.backward(&mut value_cache, &d_v, &mut value_grad, None);
                value_opt.step(value.params_mut(), &value_grad, lr);
                vloss
            };
            let ((loss, kl, clipped), vloss) = rayon::join(policy_step, value_step);

            stats.policy_loss += loss;
            stats.value_loss += vloss;
            stats.approx_kl += kl;
            stats.clip_fraction += clipped;
            updates += 1;
        }
    }
    let u = updates.max(1) as f32;
    stats.policy_loss /= u;
    stats.value_loss /= u;
    stats.approx_kl /= u;
    stats.clip_fraction /= u;
    stats.explained_variance = explained_variance(batch.values, batch.returns);
    stats
}
