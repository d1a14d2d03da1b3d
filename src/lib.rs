//! mphrl
pub mod nn;
