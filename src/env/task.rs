//! The `[env]` section of a run's configuration: which environment the tasks run in, the
//! tasks and the environment's parameters; the tasks loaded, and an environment built for
//! one of them. Below the learning and the run: a run's configuration holds it, and the
//! lifelong loop and the evaluation build their environments with it.

use serde::{Deserialize, Serialize};

use super::{
    AntMaze, AntMazeConfig, Env, LabelScheme, PickPlace, PickPlaceConfig, PickPlaceError,
    PickPlaceTask, PointMaze, PointMazeConfig, StartDrop,
};
use crate::check::InvalidValue;
use crate::maze::{shipped, Maze, MazeError};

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
    PickPlace(#[from] PickPlaceError),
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

    /// Names of the environment's reward terms ([`Env::reward_terms`]).
    pub fn reward_terms(&self) -> &'static [&'static str] {
        match self {
            EnvConfig::PointMaze { .. } => &super::point_maze::REWARD_TERMS,
            EnvConfig::AntMaze { .. } => &super::ant_maze::REWARD_TERMS,
            EnvConfig::PickPlace { .. } => &super::pick_place::REWARD_TERMS,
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
