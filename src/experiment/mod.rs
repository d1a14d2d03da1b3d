//! The paper's experiments: run configurations, named presets, sweeps over seeds, the
//! results of run directories and reports over them.

pub mod config;
pub mod presets;
pub mod primitives;
pub mod report;
pub mod results;
pub mod status;
pub mod sweep;

pub use config::{ConfigError, EnvConfig, TrainConfig};
