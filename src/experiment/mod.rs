//! The paper's experiments: run configurations and named presets.

pub mod config;
pub mod presets;
pub mod primitives;

pub use config::{ConfigError, EnvConfig, TrainConfig};
