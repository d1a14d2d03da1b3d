//! Running observation normalizer, as the authors' (baselines')
//! `RunningMeanStd`: per-dimension running sum and sum of squares and a
//! shared count, in f64, starting from (0, 1e-2, 1e-2), i.e. a weak prior of
//! mean 0 and std 1.

use serde::{Deserialize, Serialize};

use super::NnError;

/// Initial sum of squares per dimension and initial count.
const PRIOR: f64 = 1e-2;

/// Settings of a [`RunningNormalizer`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NormalizerConfig {
    /// Lower bound on each dimension's std (> 0); the authors' 0.1.
    pub std_floor: f64,
    /// Normalized values are clipped to ±clip (> 0); the authors' 5.
    pub clip: f32,
}

impl Default for NormalizerConfig {
    fn default() -> Self {
        NormalizerConfig {
            std_floor: 0.1,
            clip: 5.0,
        }
    }
}

impl NormalizerConfig {
    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), NnError> {
        if !(self.std_floor.is_finite() && self.std_floor > 0.0) {
            return Err(NnError::InvalidValue {
                field: "std_floor",
                expected: "a finite value > 0",
                found: self.std_floor,
            });
        }
        if self.clip.is_nan() || self.clip <= 0.0 {
            return Err(NnError::InvalidValue {
                field: "clip",
                expected: "a value > 0",
                found: self.clip as f64,
            });
        }
        Ok(())
    }
}

/// Per-dimension running mean and std of a stream of vectors, and the map
/// x ↦ clip((x − mean)/std, ±clip).
///
/// mean = sum/count, std = sqrt(max(sumsq/count − mean², std_floor²)).
/// The f32 mean and std used by [`RunningNormalizer::normalize`] are
/// refreshed on every update, so acting pays one subtraction and division
/// per dimension.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "NormalizerRecord")]
pub struct RunningNormalizer {
    config: NormalizerConfig,
    sum: Vec<f64>,
    sumsq: Vec<f64>,
    count: f64,
    #[serde(skip)]
    mean: Vec<f32>,
    #[serde(skip)]
    std: Vec<f32>,
}

/// The serialized form, validated on the way in.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct NormalizerRecord {
    config: NormalizerConfig,
    sum: Vec<f64>,
    sumsq: Vec<f64>,
    count: f64,
}

impl TryFrom<NormalizerRecord> for RunningNormalizer {
    type Error = NnError;

    fn try_from(r: NormalizerRecord) -> Result<Self, NnError> {
        r.config.validate()?;
        if r.sumsq.len() != r.sum.len() {
            return Err(NnError::LengthMismatch {
                field: "sumsq",
                expected: r.sum.len(),
                found: r.sumsq.len(),
            });
        }
        if !(r.count.is_finite() && r.count > 0.0) {
            return Err(NnError::InvalidValue {
                field: "count",
                expected: "a finite value > 0",
                found: r.count,
            });
        }
        let dim = r.sum.len();
        let mut n = RunningNormalizer {
            config: r.config,
            sum: r.sum,
            sumsq: r.sumsq,
            count: r.count,
            mean: vec![0.0; dim],
            std: vec![0.0; dim],
        };
        n.refresh();
        Ok(n)
    }
}

impl RunningNormalizer {
    /// A normalizer for `dim`-dimensional vectors with the prior state.
    pub fn new(dim: usize, config: NormalizerConfig) -> Result<RunningNormalizer, NnError> {
        config.validate()?;
        let mut n = RunningNormalizer {
            config,
            sum: vec![0.0; dim],
            sumsq: vec![0.0; dim],
            count: 0.0,
            mean: vec![0.0; dim],
            std: vec![0.0; dim],
        };
        n.reset();
        Ok(n)
    }

    /// Back to the prior state (0, 1e-2, 1e-2): mean 0, std 1.
    pub fn reset(&mut self) {
        self.sum.fill(0.0);
        self.sumsq.fill(PRIOR);
        self.count = PRIOR;
        self.refresh();
    }

    /// Dimension of the vectors.
    pub fn dim(&self) -> usize {
        self.sum.len()
    }

    /// Samples seen, plus the prior's 1e-2.
    pub fn count(&self) -> f64 {
        self.count
    }

    /// The settings.
    pub fn config(&self) -> &NormalizerConfig {
        &self.config
    }

    /// Adds a batch of `n` samples, `n × dim` row-major (one sample after the
    /// other).
    pub fn update(&mut self, batch: &[f32]) {
        let dim = self.dim();
        assert!(
            dim > 0 && batch.len().is_multiple_of(dim),
            "RunningNormalizer::update: batch length {} is not a multiple of dim {dim}",
            batch.len()
        );
        for x in batch.chunks_exact(dim) {
            self.accumulate(x);
        }
        self.refresh();
    }

    /// Adds one sample of `dim` values.
    pub fn update_one(&mut self, x: &[f32]) {
        assert_eq!(x.len(), self.dim(), "RunningNormalizer::update_one: length");
        self.accumulate(x);
        self.refresh();
    }

    /// Current per-dimension mean.
    pub fn mean(&self) -> &[f32] {
        &self.mean
    }

    /// Current per-dimension std (at least `std_floor`).
    pub fn std(&self) -> &[f32] {
        &self.std
    }

    /// `out = clip((x − mean)/std, ±clip)`, allocation-free.
    pub fn normalize(&self, x: &[f32], out: &mut [f32]) {
        assert_eq!(
            x.len(),
            self.dim(),
            "RunningNormalizer::normalize: input length"
        );
        assert_eq!(
            out.len(),
            self.dim(),
            "RunningNormalizer::normalize: output length"
        );
        let c = self.config.clip;
        for (((o, &x), &m), &s) in out.iter_mut().zip(x).zip(&self.mean).zip(&self.std) {
            *o = ((x - m) / s).clamp(-c, c);
        }
    }

    fn accumulate(&mut self, x: &[f32]) {
        for ((s, q), &v) in self.sum.iter_mut().zip(&mut self.sumsq).zip(x) {
            let v = v as f64;
            *s += v;
            *q += v * v;
        }
        self.count += 1.0;
    }

    fn refresh(&mut self) {
        let floor2 = self.config.std_floor * self.config.std_floor;
        for i in 0..self.sum.len() {
            let mean = self.sum[i] / self.count;
            let var = self.sumsq[i] / self.count - mean * mean;
            self.mean[i] = mean as f32;
            self.std[i] = var.max(floor2).sqrt() as f32;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prior_is_mean_zero_std_one() {
        let n = RunningNormalizer::new(3, NormalizerConfig::default()).unwrap();
        assert_eq!(n.mean(), &[0.0; 3]);
        assert_eq!(n.std(), &[1.0; 3]);
        assert_eq!(n.count(), 1e-2);
    }

    #[test]
    fn bad_config_and_records_are_errors() {
        let bad = NormalizerConfig {
            std_floor: 0.0,
            ..Default::default()
        };
        assert!(matches!(
            RunningNormalizer::new(2, bad),
            Err(NnError::InvalidValue {
                field: "std_floor",
                ..
            })
        ));
        let json =
            r#"{"config":{"std_floor":0.1,"clip":5.0},"sum":[0.0,1.0],"sumsq":[1.0],"count":2.0}"#;
        let err = serde_json::from_str::<RunningNormalizer>(json)
            .unwrap_err()
            .to_string();
        assert!(err.contains("sumsq: expected 2 values, found 1"), "{err}");
        let json =
            r#"{"config":{"std_floor":0.1,"clip":5.0},"sum":[0.0],"sumsq":[1.0],"count":0.0}"#;
        let err = serde_json::from_str::<RunningNormalizer>(json)
            .unwrap_err()
            .to_string();
        assert!(err.contains("count"), "{err}");
    }
}
