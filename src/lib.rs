//! mphrl

pub mod maze;
pub mod render;
