//! Mid-sequence starts: the drop of the task's sequence an 8-Pickup&Place episode starts
//! at (the authors' `random_index`, whose distribution their code does not publish). An episode starting at drop k has the boxes of drops 0..k already
//! resting at those drops' targets, so the later drops' releases are tried from good
//! configurations far more often than from the first drop alone.
//!
//! In TOML (`[env.config] start_drop`): `"first"` (every episode starts at drop 0, the
//! paper's evaluation setting), `"uniform"` (each drop of the task equally often) or a list
//! of non-negative weights, one per drop index (a task with fewer drops than the list uses
//! the leading weights).

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use serde::de::{self, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Where in the drop sequence episodes start.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum StartDrop {
    /// Always at the first drop.
    #[default]
    First,
    /// At drop k ~ U{0 .. drops − 1}.
    Uniform,
    /// At drop k with probability proportional to `weights[k]` (non-negative, finite, not
    /// all zero).
    Weights(Vec<f32>),
}

/// A start distribution that cannot be used.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum StartDropError {
    /// A name other than `first` or `uniform`.
    #[error("start_drop: unknown value `{0}` (expected \"first\", \"uniform\" or a list of weights, one per drop)")]
    UnknownName(String),
    /// A negative, NaN or infinite weight.
    #[error("start_drop: weight {index} is {value}, expected a finite number ≥ 0")]
    BadWeight {
        /// Its index.
        index: usize,
        /// Its value.
        value: f32,
    },
    /// Weights whose count is not the longest task's drop count.
    #[error("start_drop: {found} weights, expected {expected} (one per drop of the longest task)")]
    Length {
        /// Weights given.
        found: usize,
        /// Drops of the longest task.
        expected: usize,
    },
    /// Weights that are zero on every drop of a task.
    #[error("start_drop: the weights of the first {drops} drops (of {task}) are all zero")]
    AllZero {
        /// The task's drop count.
        drops: usize,
        /// The task's name.
        task: String,
    },
}

impl From<StartDropError> for crate::check::InvalidValue {
    fn from(e: StartDropError) -> Self {
        use crate::check::InvalidValue;
        let key = "start_drop";
        match e {
            StartDropError::UnknownName(name) => InvalidValue::new(
                key,
                "\"first\", \"uniform\" or a list of weights, one per drop",
                name,
            ),
            StartDropError::BadWeight { index, value } => InvalidValue::new(
                key,
                "finite weights ≥ 0",
                format!("{value} (weight {index})"),
            ),
            StartDropError::Length { found, expected } => InvalidValue::new(
                key,
                format!("{expected} weights (one per drop of the longest task)"),
                format!("{found} weights"),
            ),
            StartDropError::AllZero { drops, task } => InvalidValue::new(
                key,
                format!("weights not all zero on the first {drops} drops (of {task})"),
                "all zero",
            ),
        }
    }
}

impl StartDrop {
    /// Checks the distribution's values (names are checked when parsed).
    pub fn check_values(&self) -> Result<(), StartDropError> {
        if let StartDrop::Weights(w) = self {
            if let Some(index) = w.iter().position(|x| !(x.is_finite() && *x >= 0.0)) {
                return Err(StartDropError::BadWeight {
                    index,
                    value: w[index],
                });
            }
        }
        Ok(())
    }

    /// Checks that the distribution fits tasks of these names and drop counts: weights
    /// have one entry per drop of the longest task and are not all zero on any task.
    pub fn check(&self, tasks: &[(String, usize)]) -> Result<(), StartDropError> {
        self.check_values()?;
        let StartDrop::Weights(w) = self else {
            return Ok(());
        };
        let expected = tasks.iter().map(|&(_, d)| d).max().unwrap_or(0);
        if w.len() != expected {
            return Err(StartDropError::Length {
                found: w.len(),
                expected,
            });
        }
        for (task, drops) in tasks {
            if w[..*drops].iter().sum::<f32>() <= 0.0 {
                return Err(StartDropError::AllZero {
                    drops: *drops,
                    task: task.clone(),
                });
            }
        }
        Ok(())
    }

    /// Draws the start drop of a task of `drops` drops from `rng` (`First` draws
    /// nothing). Weights beyond the list count as zero and weights that are all zero on
    /// this task give the first drop ([`StartDrop::check`] rejects both in a config).
    pub fn sample(&self, drops: usize, rng: &mut ChaCha8Rng) -> usize {
        match self {
            StartDrop::First => 0,
            StartDrop::Uniform => rng.random_range(0..drops.max(1)),
            StartDrop::Weights(w) => {
                let w = &w[..w.len().min(drops)];
                let total: f32 = w.iter().sum();
                if total <= 0.0 {
                    return 0;
                }
                let mut u = rng.random_range(0.0..total);
                for (k, &x) in w.iter().enumerate() {
                    if u < x {
                        return k;
                    }
                    u -= x;
                }
                // Rounding left `u` at the end: the last drop with weight.
                w.iter().rposition(|&x| x > 0.0).unwrap_or(0)
            }
        }
    }
}

impl Serialize for StartDrop {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            StartDrop::First => s.serialize_str("first"),
            StartDrop::Uniform => s.serialize_str("uniform"),
            StartDrop::Weights(w) => w.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for StartDrop {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = StartDrop;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                // The key is named here: TOML's spans are lost inside the tagged `[env]`.
                f.write_str(
                    "start_drop = \"first\", \"uniform\" or a list of weights, one per drop",
                )
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<StartDrop, E> {
                match v {
                    "first" => Ok(StartDrop::First),
                    "uniform" => Ok(StartDrop::Uniform),
                    _ => Err(E::custom(StartDropError::UnknownName(v.to_owned()))),
                }
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<StartDrop, A::Error> {
                let mut w = Vec::new();
                while let Some(x) = seq.next_element::<f32>()? {
                    w.push(x);
                }
                let start = StartDrop::Weights(w);
                start.check_values().map_err(de::Error::custom)?;
                Ok(start)
            }
        }
        d.deserialize_any(V)
    }
}
