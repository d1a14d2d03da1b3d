//! The paper's experiments: run configurations, the lifelong loop that runs one
//! (Algorithm 2), the model primitives a run learns first, named presets, sweeps over seeds,
//! the results of run directories and reports over them.

pub mod config;
pub mod lifelong;
pub mod presets;
pub mod primitives;
pub mod report;
pub mod results;
pub mod status;
pub mod sweep;

pub use config::{ConfigError, LifelongConfig, TrainConfig};
