//! Small dense networks for acting and learning: tanh MLPs with hand-derived
//! backward passes, Adam, diagonal-Gaussian and categorical distributions,
//! and the running observation normalizer.
//!
//! No tensor framework: the networks have 16-64 hidden units, so per-op
//! overhead would dominate. Acting runs one observation at a time through
//! [`Mlp::forward_one`] (allocation-free, `&self`, shareable across threads);
//! updates run minibatches as nalgebra gemms with samples as columns.
//! Every gradient here is checked against central finite differences in
//! `tests/nn.rs`.

pub mod adam;
pub mod categorical;
pub mod gaussian;
pub mod mlp;
pub mod normalizer;
pub mod tanh;

pub use adam::{grad_norm, Adam, AdamConfig};
pub use mlp::{Init, LayerLayout, Mlp, MlpCache, MlpWorkspace};
pub use normalizer::{NormalizerConfig, RunningNormalizer};

/// Errors from building or restoring networks, optimizers and normalizers.
///
/// Each names the field that is wrong and what was expected; whoever read the
/// data from a file adds the file's name.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NnError {
    /// Layer sizes need an input and an output size, all nonzero.
    #[error("sizes: expected at least 2 layer sizes, all > 0, found {0:?}")]
    InvalidSizes(Vec<usize>),
    /// A numeric setting is outside its valid range.
    #[error("{field}: expected {expected}, found {found}")]
    InvalidValue {
        /// Name of the offending field.
        field: &'static str,
        /// The valid range, in words.
        expected: &'static str,
        /// The value that was given.
        found: f64,
    },
    /// A flat vector has the wrong length for the structure it belongs to.
    #[error("{field}: expected {expected} values, found {found}")]
    LengthMismatch {
        /// Name of the offending field.
        field: &'static str,
        /// Length required by the rest of the structure.
        expected: usize,
        /// Length found.
        found: usize,
    },
    /// Two networks that must share an architecture do not.
    #[error("sizes: expected layer sizes {expected:?}, found {found:?}")]
    ArchitectureMismatch {
        /// Layer sizes of the destination network.
        expected: Vec<usize>,
        /// Layer sizes of the source network.
        found: Vec<usize>,
    },
}
