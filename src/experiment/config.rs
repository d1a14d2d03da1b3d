//! A training run's whole configuration: the environment and its tasks, the agent, the
//! lifelong schedule. Every hyperparameter can be set from a TOML file; unknown keys are
//! errors that name the file.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::env::{AntMaze, AntMazeConfig, Env, PointMaze, PointMazeConfig};
use crate::lifelong::LifelongConfig;
use crate::maze::{Maze, MazeError};
use crate::mphrl::AgentConfig;

/// Which environment the tasks run in.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum EnvConfig {
    /// The point mass in the mazes (fast).
    PointMaze {
        /// The tasks: maze files, in order.
        tasks: Vec<PathBuf>,
        /// Environment parameters.
        #[serde(default)]
        config: PointMazeConfig,
    },
    /// MuJoCo's ant in the mazes (the paper's setting).
    AntMaze {
        /// The tasks: maze files, in order.
        tasks: Vec<PathBuf>,
        /// Environment parameters.
        #[serde(default)]
        config: AntMazeConfig,
    },
}

impl EnvConfig {
    /// The task files.
    pub fn tasks(&self) -> &[PathBuf] {
        match self {
            EnvConfig::PointMaze { tasks, .. } | EnvConfig::AntMaze { tasks, .. } => tasks,
        }
    }

    /// Loads every task's maze (so a bad file fails before training starts).
    pub fn load_mazes(&self) -> Result<Vec<Maze>, MazeError> {
        self.tasks().iter().map(Maze::from_file).collect()
    }

    /// One environment of task `maze`.
    pub fn build(&self, maze: Maze) -> Box<dyn Env> {
        match self {
            EnvConfig::PointMaze { config, .. } => Box::new(PointMaze::new(maze, config.clone())),
            EnvConfig::AntMaze { config, .. } => Box::new(AntMaze::new(maze, config.clone())),
        }
    }
}

/// Everything a run is a function of (with its seed).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainConfig {
    /// Name of the experiment (the preset's name).
    pub name: String,
    /// The run's seed: every random stream derives from it.
    #[serde(default)]
    pub seed: u64,
    /// Worker threads for the actors (default: every core).
    #[serde(default)]
    pub threads: Option<usize>,
    /// Environment and tasks.
    pub env: EnvConfig,
    /// The agent (MPHRL or PPO) and its hyperparameters.
    #[serde(default)]
    pub agent: AgentConfig,
    /// The lifelong schedule.
    #[serde(default)]
    pub lifelong: LifelongConfig,
}

/// A configuration file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read or written.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: String,
        /// What failed.
        source: std::io::Error,
    },
    /// The file is not a valid configuration (unknown key, wrong type, ...).
    #[error("{file}: {message}")]
    Invalid {
        /// The file.
        file: String,
        /// What is wrong, with the key or line.
        message: String,
    },
}

impl TrainConfig {
    /// Reads a configuration file.
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            file: file.clone(),
            source,
        })?;
        Self::from_toml_str(&text, &file)
    }

    /// Parses a configuration from TOML text; `file` names it in errors.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, ConfigError> {
        let config: TrainConfig = toml::from_str(text).map_err(|e| ConfigError::Invalid {
            file: file.to_string(),
            message: e.to_string(),
        })?;
        config.validate(file)?;
        Ok(config)
    }

    /// The configuration as TOML (what a run directory's `config.toml` holds).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a configuration serializes")
    }

    /// Checks values that parse but cannot run.
    pub fn validate(&self, file: &str) -> Result<(), ConfigError> {
        let bad = |message: String| {
            Err(ConfigError::Invalid {
                file: file.to_string(),
                message,
            })
        };
        let p = &self.agent.ppo;
        if self.env.tasks().is_empty() {
            return bad("env.tasks: expected at least one maze file".into());
        }
        if p.actors == 0 || p.steps_per_actor == 0 || p.epochs == 0 || p.minibatch_per_actor == 0 {
            return bad("agent.ppo: actors, steps_per_actor, epochs and minibatch_per_actor must be positive".into());
        }
        if !(0.0..=1.0).contains(&self.lifelong.success_threshold) {
            return bad(format!(
                "lifelong.success_threshold: expected a fraction in [0, 1], found {}",
                self.lifelong.success_threshold
            ));
        }
        if let Some(n) = self.lifelong.relearn_from {
            if n == 0 || n >= self.env.tasks().len() {
                return bad(format!(
                    "lifelong.relearn_from: expected a task number in 1..{} (tasks after it are relearned), found {n}",
                    self.env.tasks().len()
                ));
            }
        }
        if self.lifelong.success_window == 0 || self.lifelong.task_budget == 0 {
            return bad("lifelong.success_window and lifelong.task_budget must be positive".into());
        }
        Ok(())
    }
}
