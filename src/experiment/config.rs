//! A training run's whole configuration: the environment and its tasks, the agent, the
//! lifelong schedule. Every hyperparameter can be set from a TOML file; unknown keys are
//! errors that name the file.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::env::{
    AntMaze, AntMazeConfig, Env, PickPlace, PickPlaceConfig, PickPlaceTask, PointMaze,
    PointMazeConfig,
};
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
    /// The stacker arm's pick-and-place tasks (8-Pickup&Place).
    PickPlace {
        /// The tasks, by name (`task-0` .. `task-7`), in order.
        tasks: Vec<String>,
        /// Environment parameters.
        #[serde(default)]
        config: PickPlaceConfig,
    },
}

/// One task of a run: a maze, or a pick-and-place task.
#[derive(Clone, Debug, PartialEq)]
pub enum Task {
    /// A maze (for the point-mass and ant mazes).
    Maze(Box<Maze>),
    /// A pick-and-place task.
    PickPlace(PickPlaceTask),
}

impl Task {
    /// The task's name (the maze's name, or `task-N`).
    pub fn name(&self) -> String {
        match self {
            Task::Maze(maze) => maze.name().to_string(),
            Task::PickPlace(task) => task.name(),
        }
    }
}

/// A task that cannot be loaded.
#[derive(Debug, thiserror::Error)]
pub enum TaskError {
    /// A maze file.
    #[error(transparent)]
    Maze(#[from] MazeError),
    /// A pick-and-place task name.
    #[error("env.tasks: {0}")]
    PickPlace(#[from] crate::env::PickPlaceError),
}

impl EnvConfig {
    /// Number of tasks.
    pub fn num_tasks(&self) -> usize {
        match self {
            EnvConfig::PointMaze { tasks, .. } | EnvConfig::AntMaze { tasks, .. } => tasks.len(),
            EnvConfig::PickPlace { tasks, .. } => tasks.len(),
        }
    }

    /// The tasks as the configuration names them: maze files or pick-and-place task names.
    pub fn task_ids(&self) -> Vec<String> {
        match self {
            EnvConfig::PointMaze { tasks, .. } | EnvConfig::AntMaze { tasks, .. } => {
                tasks.iter().map(|f| f.display().to_string()).collect()
            }
            EnvConfig::PickPlace { tasks, .. } => tasks.clone(),
        }
    }

    /// Loads every task (so a bad maze file or task name fails before training starts).
    pub fn load_tasks(&self) -> Result<Vec<Task>, TaskError> {
        match self {
            EnvConfig::PointMaze { tasks, .. } | EnvConfig::AntMaze { tasks, .. } => tasks
                .iter()
                .map(|f| Ok(Task::Maze(Box::new(Maze::from_file(f)?))))
                .collect(),
            EnvConfig::PickPlace { tasks, .. } => tasks
                .iter()
                .map(|n| Ok(Task::PickPlace(PickPlaceTask::from_name(n)?)))
                .collect(),
        }
    }

    /// One environment of `task` (a task of another kind than the environment's is a
    /// programming error: [`EnvConfig::load_tasks`] makes the right kind).
    pub fn build(&self, task: &Task) -> Box<dyn Env> {
        match (self, task) {
            (EnvConfig::PointMaze { config, .. }, Task::Maze(maze)) => {
                Box::new(PointMaze::new((**maze).clone(), config.clone()))
            }
            (EnvConfig::AntMaze { config, .. }, Task::Maze(maze)) => {
                Box::new(AntMaze::new((**maze).clone(), config.clone()))
            }
            (EnvConfig::PickPlace { config, .. }, Task::PickPlace(task)) => {
                Box::new(PickPlace::new(*task, config.clone()))
            }
            _ => panic!("task {} does not fit this environment", task.name()),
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

    /// Whether `self` and `other` describe the same experiment: equal but for `threads`,
    /// which is where a run happens to execute, not what it computes (results are the same
    /// for every thread count).
    pub fn same_experiment(&self, other: &TrainConfig) -> bool {
        let without_threads = |c: &TrainConfig| {
            TrainConfig {
                threads: None,
                ..c.clone()
            }
            .to_toml()
        };
        without_threads(self) == without_threads(other)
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
        if self.env.num_tasks() == 0 {
            return bad("env.tasks: expected at least one task".into());
        }
        if let EnvConfig::PickPlace { tasks, .. } = &self.env {
            for name in tasks {
                if let Err(e) = PickPlaceTask::from_name(name) {
                    return bad(format!("env.tasks: {e}"));
                }
            }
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
            if n == 0 || n >= self.env.num_tasks() {
                return bad(format!(
                    "lifelong.relearn_from: expected a task number in 1..{} (tasks after it are relearned), found {n}",
                    self.env.num_tasks()
                ));
            }
        }
        if self.lifelong.success_window == 0 || self.lifelong.task_budget == 0 {
            return bad("lifelong.success_window and lifelong.task_budget must be positive".into());
        }
        let l = &self.lifelong;
        if !(1..=l.success_window).contains(&l.min_window) {
            return bad(format!(
                "lifelong.min_window: expected 1..={} (at most success_window), found {}",
                l.success_window, l.min_window
            ));
        }
        Ok(())
    }
}
