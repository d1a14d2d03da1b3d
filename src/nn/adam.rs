//! Adam (Kingma & Ba) on flat parameter slices, with an optional global
//! gradient-norm clip.
//!
//! The update is the form of TensorFlow's `AdamOptimizer` and baselines'
//! `MpiAdam`, which the authors used: the bias correction is folded into the
//! step size and ε is added to √v outside it,
//! `θ ← θ − lr·√(1−β2ᵗ)/(1−β1ᵗ) · m / (√v + ε)`.

use serde::{Deserialize, Serialize};

use super::NnError;

/// Adam hyperparameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AdamConfig {
    /// Decay of the first moment, in [0, 1).
    pub beta1: f32,
    /// Decay of the second moment, in [0, 1).
    pub beta2: f32,
    /// Added to √v; > 0.
    pub eps: f32,
    /// If set, the gradient is scaled down to this global L2 norm (> 0)
    /// before it enters the moments (TensorFlow's `clip_by_global_norm`).
    pub max_grad_norm: Option<f32>,
}

impl Default for AdamConfig {
    /// β1 0.9, β2 0.999, ε 1e-5 (the authors' value), no clipping.
    fn default() -> Self {
        AdamConfig {
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-5,
            max_grad_norm: None,
        }
    }
}

impl AdamConfig {
    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), NnError> {
        let bad = |field, expected, found: f32| {
            Err(NnError::InvalidValue {
                field,
                expected,
                found: found as f64,
            })
        };
        if !(0.0..1.0).contains(&self.beta1) {
            return bad("beta1", "a value in [0, 1)", self.beta1);
        }
        if !(0.0..1.0).contains(&self.beta2) {
            return bad("beta2", "a value in [0, 1)", self.beta2);
        }
        if !(self.eps.is_finite() && self.eps > 0.0) {
            return bad("eps", "a finite value > 0", self.eps);
        }
        if let Some(c) = self.max_grad_norm {
            if !(c.is_finite() && c > 0.0) {
                return bad("max_grad_norm", "a finite value > 0", c);
            }
        }
        Ok(())
    }
}

/// Adam state for one parameter vector: first and second moments (same
/// length as the parameters) and the step count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "AdamRecord")]
pub struct Adam {
    config: AdamConfig,
    m: Vec<f32>,
    v: Vec<f32>,
    t: u64,
}

/// The serialized form, validated on the way in.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AdamRecord {
    config: AdamConfig,
    m: Vec<f32>,
    v: Vec<f32>,
    t: u64,
}

impl TryFrom<AdamRecord> for Adam {
    type Error = NnError;

    fn try_from(r: AdamRecord) -> Result<Self, NnError> {
        r.config.validate()?;
        if r.v.len() != r.m.len() {
            return Err(NnError::LengthMismatch {
                field: "v",
                expected: r.m.len(),
                found: r.v.len(),
            });
        }
        Ok(Adam {
            config: r.config,
            m: r.m,
            v: r.v,
            t: r.t,
        })
    }
}

impl Adam {
    /// Fresh state for `num_params` parameters.
    pub fn new(num_params: usize, config: AdamConfig) -> Result<Adam, NnError> {
        config.validate()?;
        Ok(Adam {
            config,
            m: vec![0.0; num_params],
            v: vec![0.0; num_params],
            t: 0,
        })
    }

    /// The hyperparameters.
    pub fn config(&self) -> &AdamConfig {
        &self.config
    }

    /// Number of steps taken since creation or [`Adam::reset`].
    pub fn t(&self) -> u64 {
        self.t
    }

    /// Number of parameters this state is for.
    pub fn num_params(&self) -> usize {
        self.m.len()
    }

    /// Zeroes the moments and the step count (a fresh optimizer).
    pub fn reset(&mut self) {
        self.m.fill(0.0);
        self.v.fill(0.0);
        self.t = 0;
    }

    /// One descent step on `params` along the gradient `grad` of the loss
    /// with learning rate `lr`. Allocation-free.
    ///
    /// Panics if the lengths differ from [`Adam::num_params`].
    pub fn step(&mut self, params: &mut [f32], grad: &[f32], lr: f32) {
        assert_eq!(params.len(), self.m.len(), "Adam::step: parameter length");
        assert_eq!(grad.len(), self.m.len(), "Adam::step: gradient length");
        let AdamConfig {
            beta1,
            beta2,
            eps,
            max_grad_norm,
        } = self.config;
        let scale = match max_grad_norm {
            Some(c) => {
                let norm = grad_norm(grad);
                if norm > c {
                    c / norm
                } else {
                    1.0
                }
            }
            None => 1.0,
        };
        self.t += 1;
        let t = self.t as f64;
        let corr1 = 1.0 - (beta1 as f64).powf(t);
        let corr2 = 1.0 - (beta2 as f64).powf(t);
        let step = (lr as f64 * corr2.sqrt() / corr1) as f32;
        for (((p, &g), m), v) in params
            .iter_mut()
            .zip(grad)
            .zip(&mut self.m)
            .zip(&mut self.v)
        {
            let g = g * scale;
            *m = beta1 * *m + (1.0 - beta1) * g;
            *v = beta2 * *v + (1.0 - beta2) * g * g;
            *p -= step * *m / (v.sqrt() + eps);
        }
    }
}

/// Global L2 norm of a flat gradient (accumulated in f64).
pub fn grad_norm(grad: &[f32]) -> f32 {
    grad.iter()
        .map(|&g| g as f64 * g as f64)
        .sum::<f64>()
        .sqrt() as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_config_is_an_error() {
        let c = AdamConfig {
            beta1: 1.0,
            ..AdamConfig::default()
        };
        assert!(matches!(
            Adam::new(3, c),
            Err(NnError::InvalidValue { field: "beta1", .. })
        ));
        let c = AdamConfig {
            max_grad_norm: Some(0.0),
            ..AdamConfig::default()
        };
        assert!(matches!(
            Adam::new(3, c),
            Err(NnError::InvalidValue {
                field: "max_grad_norm",
                ..
            })
        ));
    }

    #[test]
    fn grad_norm_by_hand() {
        assert_eq!(grad_norm(&[3.0, -4.0]), 5.0);
        assert_eq!(grad_norm(&[]), 0.0);
    }
}
