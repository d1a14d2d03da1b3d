//! The mixture policy of Eq. 6: K Gaussian subpolicies π_k(a|s) = N(μ_k(s), diag σ_k²)
//! (mean from an MLP, state-independent log-std per subpolicy) composed by the gating
//! controller's probabilities g_k(s): π(a|s) = Σ_k g_k(s) π_k(a|s). Acting samples k ~ g,
//! then a ~ π_k. The PPO baseline is the same with K = 1.

use nalgebra::DMatrix;
use rand::Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::nn::{categorical, gaussian, Init, Mlp, MlpCache, MlpWorkspace, NnError};

/// K Gaussian subpolicies over normalized observations.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MixturePolicy {
    /// Mean networks μ_k: observation → action (tanh hidden layers, linear output).
    pub subpolicies: Vec<Mlp>,
    /// log σ_k per subpolicy, `K × action_dim`.
    pub log_std: Vec<Vec<f32>>,
}

impl MixturePolicy {
    /// `k` subpolicies with hidden layers `hidden`, normc(1.0) weights on every layer and
    /// log-std 0, as the authors.
    pub fn new<R: Rng + ?Sized>(
        k: usize,
        obs_dim: usize,
        act_dim: usize,
        hidden: &[usize],
        rng: &mut R,
    ) -> Result<Self, NnError> {
        let sizes: Vec<usize> = std::iter::once(obs_dim)
            .chain(hidden.iter().copied())
            .chain(std::iter::once(act_dim))
            .collect();
        let subpolicies = (0..k)
            .map(|_| Mlp::new(&sizes, Init::NormC(1.0), rng))
            .collect::<Result<_, _>>()?;
        Ok(Self {
            subpolicies,
            log_std: vec![vec![0.0; act_dim]; k],
        })
    }

    /// Number of subpolicies K.
    pub fn len(&self) -> usize {
        self.subpolicies.len()
    }

    /// Whether there is no subpolicy.
    pub fn is_empty(&self) -> bool {
        self.subpolicies.is_empty()
    }

    /// Action dimension.
    pub fn action_dim(&self) -> usize {
        self.log_std[0].len()
    }

    /// Samples k ~ `gating` (probabilities over K) and a ~ π_k(·|obs) into `action`;
    /// returns k. `obs` is normalized; allocation-free.
    pub fn act<R: Rng + ?Sized>(
        &self,
        obs: &[f32],
        gating: &[f32],
        ws: &mut MlpWorkspace,
        mean: &mut [f32],
        rng: &mut R,
        action: &mut [f32],
    ) -> usize {
        let k = if gating.len() == 1 {
            0
        } else {
            categorical::sample(gating, rng)
        };
        self.subpolicies[k].forward_one(obs, ws, mean);
        gaussian::sample(mean, &self.log_std[k], rng, action);
        k
    }

    /// The mean action of subpolicy `k` (the deterministic policy), allocation-free.
    pub fn mean_action(&self, k: usize, obs: &[f32], ws: &mut MlpWorkspace, out: &mut [f32]) {
        self.subpolicies[k].forward_one(obs, ws, out);
    }

    /// Batched forward: for normalized observations `x` (`obs_dim × n`) and `actions`
    /// (`act_dim × n`), writes log N_k(a_i | μ_k(s_i), σ_k) into `log_n` (`K × n`) and
    /// keeps each subpolicy's activations in `caches[k]` for [`MixturePolicy::backward`].
    pub fn log_densities(
        &self,
        x: &DMatrix<f32>,
        actions: &DMatrix<f32>,
        caches: &mut Vec<MlpCache>,
        log_n: &mut DMatrix<f32>,
    ) {
        let n = x.ncols();
        caches.resize_with(self.len(), MlpCache::default);
        // Each subpolicy on its own rayon task (the same arithmetic whatever the threads).
        let rows: Vec<Vec<f32>> = self
            .subpolicies
            .par_iter()
            .zip(caches.par_iter_mut())
            .enumerate()
            .map(|(k, (net, cache))| {
                net.forward(x, cache);
                let means = cache.output();
                (0..n)
                    .map(|i| {
                        gaussian::log_prob(
                            actions.column(i).as_slice(),
                            means.column(i).as_slice(),
                            &self.log_std[k],
                        )
                    })
                    .collect()
            })
            .collect();
        resize(log_n, self.len(), n);
        for (k, row) in rows.iter().enumerate() {
            for (i, v) in row.iter().enumerate() {
                log_n[(k, i)] = *v;
            }
        }
    }

    /// Adds the gradient of Σ_i w_i · log π(a_i|s_i) with respect to every subpolicy's
    /// parameters (into `grads[k]`) and log-std (into `d_log_std[k]`), for the batch last
    /// passed to [`MixturePolicy::log_densities`]. `responsibilities` (`K × n`) are
    /// g_k N_k / Σ_j g_j N_j, the share of each subpolicy in each log π: the gating
    /// controller's weighting of the policy gradient.
    pub fn backward(
        &self,
        caches: &mut [MlpCache],
        actions: &DMatrix<f32>,
        responsibilities: &DMatrix<f32>,
        w: &[f32],
        grad: &mut PolicyGrad,
    ) {
        let n = actions.ncols();
        let ad = self.action_dim();
        let PolicyGrad {
            nets: grads,
            log_std: d_log_std,
            d_mean,
        } = grad;
        // Each subpolicy on its own rayon task, with its own buffers: the same arithmetic
        // whatever the threads.
        self.subpolicies
            .par_iter()
            .zip(caches.par_iter_mut())
            .zip(grads.par_iter_mut())
            .zip(d_log_std.par_iter_mut())
            .zip(d_mean.par_iter_mut())
            .enumerate()
            .for_each(|(k, ((((net, cache), grad), d_log_std), d_mean))| {
                resize(d_mean, ad, n);
                d_mean.fill(0.0);
                let mut any = false;
                {
                    let means = cache.output();
                    for i in 0..n {
                        let scale = w[i] * responsibilities[(k, i)];
                        if scale == 0.0 {
                            continue;
                        }
                        any = true;
                        gaussian::log_prob_grad(
                            actions.column(i).as_slice(),
                            means.column(i).as_slice(),
                            &self.log_std[k],
                            scale,
                            d_mean.column_mut(i).as_mut_slice(),
                            d_log_std,
                        );
                    }
                }
                if any {
                    net.backward(cache, &*d_mean, grad, None);
                }
            });
    }
}

#[derive(Clone, Debug)]
pub struct PolicyGrad {
    /// Per subpolicy, the flat gradient of its network.
    pub nets: Vec<Vec<f32>>,
    /// Per subpolicy, the gradient of its log-std.
    pub log_std: Vec<Vec<f32>>,
    /// Per subpolicy, ∂L/∂μ_k (`act_dim × n`), a buffer of the backward pass.
    d_mean: Vec<DMatrix<f32>>,
}

impl PolicyGrad {
    /// Zeroed buffers shaped like `policy`.
    pub fn new(policy: &MixturePolicy) -> Self {
        Self {
            nets: policy
                .subpolicies
                .iter()
                .map(|p| vec![0.0; p.num_params()])
                .collect(),
            log_std: policy.log_std.iter().map(|l| vec![0.0; l.len()]).collect(),
            d_mean: vec![DMatrix::zeros(0, 0); policy.len()],
        }
    }

    /// Sets every gradient to zero.
    pub fn zero(&mut self) {
        self.nets
            .iter_mut()
            .chain(self.log_std.iter_mut())
            .for_each(|g| g.fill(0.0));
    }
}

/// Mixture log-probabilities log π_i = logsumexp_k(log g_ki + log N_ki) into `log_pi`
/// (length n) and the responsibilities g_k N_k / π into `resp` (`K × n`).
pub fn mixture(
    log_gating: &DMatrix<f32>,
    log_n: &DMatrix<f32>,
    log_pi: &mut Vec<f32>,
    resp: &mut DMatrix<f32>,
) {
    let (k, n) = log_n.shape();
    log_pi.resize(n, 0.0);
    resize(resp, k, n);
    for i in 0..n {
        let mut m = f32::NEG_INFINITY;
        for j in 0..k {
            m = m.max(log_gating[(j, i)] + log_n[(j, i)]);
        }
        let mut s = 0.0;
        for j in 0..k {
            let e = (log_gating[(j, i)] + log_n[(j, i)] - m).exp();
            resp[(j, i)] = e;
            s += e;
        }
        for j in 0..k {
            resp[(j, i)] /= s;
        }
        log_pi[i] = m + s.ln();
    }
}

/// Reshapes `m` to `rows × cols` (contents unspecified) when it has another shape.
pub(crate) fn resize(m: &mut DMatrix<f32>, rows: usize, cols: usize) {
    if m.shape() != (rows, cols) {
        *m = DMatrix::zeros(rows, cols);
    }
}
