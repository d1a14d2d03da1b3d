//! A training run's whole configuration: the environment and its tasks, the agent, the
//! lifelong schedule. Every hyperparameter can be set from a TOML file; unknown keys are
//! errors that name the file.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::check::{self, InvalidValue};
use crate::env::{
    AntMaze, AntMazeConfig, Env, LabelScheme, PickPlace, PickPlaceConfig, PickPlaceTask, PointMaze,
    PointMazeConfig, StartDrop,
};
use crate::evaluation::EvaluationConfig;
use crate::lifelong::LifelongConfig;
use crate::maze::{shipped, Maze, MazeError};
use crate::mphrl::{AgentConfig, PrimitivesConfig};

/// Which environment the tasks run in.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum EnvConfig {
    /// The point mass in the mazes (fast).
    PointMaze {
        /// The tasks in order: maze references, each a shipped maze's name (`10-maze/01`) or
        /// a maze file's path ending in `.toml` ([`crate::maze::shipped`]).
        tasks: Vec<String>,
        /// Environment parameters.
        #[serde(default)]
        config: PointMazeConfig,
    },
    /// MuJoCo's ant in the mazes (the paper's setting).
    AntMaze {
        /// The tasks in order: maze references, each a shipped maze's name (`10-maze/01`) or
        /// a maze file's path ending in `.toml` ([`crate::maze::shipped`]).
        tasks: Vec<String>,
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

    /// The tasks as the configuration names them: maze references or pick-and-place task
    /// names.
    pub fn task_ids(&self) -> Vec<String> {
        match self {
            EnvConfig::PointMaze { tasks, .. }
            | EnvConfig::AntMaze { tasks, .. }
            | EnvConfig::PickPlace { tasks, .. } => tasks.clone(),
        }
    }

    /// The environment kind as a configuration file writes it.
    pub fn kind(&self) -> &'static str {
        match self {
            EnvConfig::PointMaze { .. } => "point-maze",
            EnvConfig::AntMaze { .. } => "ant-maze",
            EnvConfig::PickPlace { .. } => "pick-place",
        }
    }

    /// Names of the environment's reward terms ([`crate::env::Env::reward_terms`]).
    pub fn reward_terms(&self) -> &'static [&'static str] {
        match self {
            EnvConfig::PointMaze { .. } => &crate::env::point_maze::REWARD_TERMS,
            EnvConfig::AntMaze { .. } => &crate::env::ant_maze::REWARD_TERMS,
            EnvConfig::PickPlace { .. } => &crate::env::pick_place::REWARD_TERMS,
        }
    }

    /// The label schemes the environment fills.
    pub fn label_schemes(&self) -> &'static [LabelScheme] {
        match self {
            EnvConfig::PointMaze { .. } | EnvConfig::AntMaze { .. } => &LabelScheme::MAZE,
            EnvConfig::PickPlace { .. } => &LabelScheme::PICK_PLACE,
        }
    }

    /// Checks the tasks and the environment parameters (keys from `env` down).
    pub fn validate(&self) -> Result<(), InvalidValue> {
        if self.num_tasks() == 0 {
            return Err(InvalidValue::new("tasks", "at least one task", "none"));
        }
        if let EnvConfig::PointMaze { tasks, .. } | EnvConfig::AntMaze { tasks, .. } = self {
            if let Some(bad) = tasks.iter().find(|t| !shipped::is_reference(t)) {
                return Err(InvalidValue::new("tasks", shipped::EXPECTED, bad));
            }
        }
        let config = match self {
            EnvConfig::PointMaze { config, .. } => config.validate(),
            EnvConfig::AntMaze { config, .. } => config.validate(),
            EnvConfig::PickPlace { tasks, config } => {
                let mut drops = Vec::new();
                for name in tasks {
                    let task = PickPlaceTask::from_name(name).map_err(|_| {
                        InvalidValue::new("tasks", "task names task-0 .. task-7", name)
                    })?;
                    drops.push((task.name(), task.drops().len()));
                }
                config
                    .validate()
                    .and_then(|()| config.start_drop.check(&drops).map_err(InvalidValue::from))
            }
        };
        config.map_err(|e| e.within("config"))
    }

    /// Loads every task (so a bad maze file or task name fails before training starts).
    pub fn load_tasks(&self) -> Result<Vec<Task>, TaskError> {
        match self {
            EnvConfig::PointMaze { tasks, .. } | EnvConfig::AntMaze { tasks, .. } => tasks
                .iter()
                .map(|f| Ok(Task::Maze(Box::new(Maze::load(f)?))))
                .collect(),
            EnvConfig::PickPlace { tasks, .. } => tasks
                .iter()
                .map(|n| Ok(Task::PickPlace(PickPlaceTask::from_name(n)?)))
                .collect(),
        }
    }

    /// The same environment with every episode from the task's standard start: for
    /// pick-and-place `start_drop = "first"` (what an evaluation of the full sequence
    /// uses); the mazes are unchanged.
    pub fn standard_start(&self) -> EnvConfig {
        let mut c = self.clone();
        if let EnvConfig::PickPlace { config, .. } = &mut c {
            config.start_drop = StartDrop::First;
        }
        c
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
    /// Evaluation from the standard start beside training (columns of `metrics.csv`).
    #[serde(default)]
    pub evaluation: EvaluationConfig,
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
        self.compared(false) == other.compared(false)
    }

    /// Whether `self` continues the experiment `earlier`: the same in every key but the
    /// name, the thread count, the evaluation and the tasks, of which `earlier`'s are the
    /// first (compared as loaded, so a maze named by its path and by its shipped name is
    /// one task). A lifelong run so goes on to new tasks, after its own or during them,
    /// and may start or change its evaluation, which only observes: it acts on its own
    /// environments and seeds and never changes the training. The same experiment
    /// ([`TrainConfig::same_experiment`]) continues itself.
    pub fn continues(&self, earlier: &TrainConfig) -> bool {
        let (Ok(mine), Ok(theirs)) = (self.env.load_tasks(), earlier.env.load_tasks()) else {
            return false;
        };
        theirs.len() <= mine.len()
            && mine[..theirs.len()] == theirs[..]
            && self.compared(true) == earlier.compared(true)
    }

    /// The configuration as TOML without the keys an experiment's identity ignores: the
    /// thread count always; with `continuing`, also the name, the evaluation and the tasks
    /// ([`TrainConfig::continues`] compares those itself).
    fn compared(&self, continuing: bool) -> String {
        let mut c = TrainConfig {
            threads: None,
            ..self.clone()
        };
        if continuing {
            c.name.clear();
            c.evaluation = EvaluationConfig::default();
            match &mut c.env {
                EnvConfig::PointMaze { tasks, .. }
                | EnvConfig::AntMaze { tasks, .. }
                | EnvConfig::PickPlace { tasks, .. } => tasks.clear(),
            }
        }
        c.to_toml()
    }

    /// Checks values that parse but cannot run; the error names `file` and the key.
    pub fn validate(&self, file: &str) -> Result<(), ConfigError> {
        self.check().map_err(|e| ConfigError::Invalid {
            file: file.to_string(),
            message: e.to_string(),
        })
    }

    /// Every section's own checks, and the checks across sections.
    fn check(&self) -> Result<(), InvalidValue> {
        if let Some(t) = self.threads {
            check::in_range("threads", t, 1, 1024)?;
        }
        self.env.validate().map_err(|e| e.within("env"))?;
        let schemes = self.env.label_schemes();
        if !schemes.contains(&self.agent.labels) {
            let names: Vec<String> = schemes.iter().map(|s| scheme_name(*s)).collect();
            return Err(InvalidValue::new(
                "agent.labels",
                format!(
                    "a label scheme of the {} environment ({})",
                    self.env.kind(),
                    names.join(", ")
                ),
                scheme_name(self.agent.labels),
            ));
        }
        let learns_primitives = matches!(
            self.agent.primitives,
            PrimitivesConfig::Learned { file: None, .. }
        );
        if learns_primitives && matches!(self.env, EnvConfig::PickPlace { .. }) {
            return Err(InvalidValue::new(
                "agent.primitives.file",
                "a primitives file (primitives are learned in corridor mazes only)",
                "none",
            ));
        }
        self.agent.validate().map_err(|e| e.within("agent"))?;
        self.lifelong
            .validate(self.env.num_tasks())
            .map_err(|e| e.within("lifelong"))
    }
}

/// A label scheme as a configuration file writes it (`box-stage`).
fn scheme_name(scheme: LabelScheme) -> String {
    serde_json::to_value(scheme)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_else(|| format!("{scheme:?}"))
}
