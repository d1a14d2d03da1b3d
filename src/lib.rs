//! mphrl
pub mod robot;
