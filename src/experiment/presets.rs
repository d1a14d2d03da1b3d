//! Named presets: each paper experiment as a ready configuration, on the ant (the paper's
//! setting) and on the point mass (the same mazes, much faster). `mphrl presets` lists
//! them; `mphrl train NAME` runs one.

use std::path::PathBuf;

use super::config::{EnvConfig, TrainConfig};
use crate::env::{AntMazeConfig, LabelScheme, PickPlaceConfig, PointMazeConfig};
use crate::lifelong::LifelongConfig;
use crate::mphrl::{AgentConfig, Method, PpoConfig};

/// A named configuration.
pub struct Preset {
    /// The name `mphrl train` takes.
    pub name: &'static str,
    /// One line on what it runs.
    pub description: &'static str,
    build: fn() -> TrainConfig,
}

impl Preset {
    /// The preset's configuration.
    pub fn config(&self) -> TrainConfig {
        (self.build)()
    }
}

/// The preset `mphrl train` runs when given none: MPHRL through the point-mass 10-Maze,
/// which shows the lifelong loop (decomposition, then transfer) within minutes on 2 cores.
pub const DEFAULT_PRESET: &str = "quickstart";

#[derive(Clone, Copy)]
enum World {
    Point,
    Ant,
}

fn maze_files(names: &[&str]) -> Vec<PathBuf> {
    names
        .iter()
        .map(|n| PathBuf::from(format!("mazes/{n}")))
        .collect()
}

fn ten_maze() -> Vec<PathBuf> {
    (1..=10)
        .map(|i| PathBuf::from(format!("mazes/10-maze/{i:02}.toml")))
        .collect()
}

/// The paper's agent for `method`, K from `labels`.
fn agent(method: Method, labels: LabelScheme, world: World) -> AgentConfig {
    let ppo = match world {
        // Table 1: 16 actors × 2048 steps, minibatches of 256 per actor.
        World::Ant => PpoConfig::default(),
        // The point mass learns from far fewer samples: 16 × 256 per iteration.
        World::Point => PpoConfig {
            steps_per_actor: 256,
            minibatch_per_actor: 64,
            ..PpoConfig::default()
        },
    };
    let policy_hidden = match method {
        Method::Mphrl => vec![16, 16],
        Method::Ppo => vec![64, 64],
    };
    AgentConfig {
        method,
        labels,
        policy_hidden,
        ppo,
        ..AgentConfig::default()
    }
}

fn run(
    name: &str,
    world: World,
    tasks: Vec<PathBuf>,
    method: Method,
    labels: LabelScheme,
) -> TrainConfig {
    let (env, budget) = match world {
        World::Point => (
            EnvConfig::PointMaze {
                tasks,
                config: PointMazeConfig::default(),
            },
            3_000_000,
        ),
        World::Ant => (
            EnvConfig::AntMaze {
                tasks,
                config: AntMazeConfig::default(),
            },
            30_000_000,
        ),
    };
    TrainConfig {
        name: name.to_string(),
        seed: 0,
        threads: None,
        env,
        agent: agent(method, labels, world),
        lifelong: LifelongConfig {
            task_budget: budget,
            ..LifelongConfig::default()
        },
    }
}

/// 8-Pickup&Place (the paper's section 5.1.2): the eight tasks in order, Table 1's PPO
/// setting, hand-designed primitives with σ 0 inside their stage and 0.5 outside (the
/// default), success threshold 75%.
fn pick_place(name: &str, method: Method) -> TrainConfig {
    TrainConfig {
        name: name.to_string(),
        seed: 0,
        threads: None,
        env: EnvConfig::PickPlace {
            tasks: (0..8).map(|k| format!("task-{k}")).collect(),
            config: PickPlaceConfig::default(),
        },
        agent: agent(method, LabelScheme::BoxStage, World::Ant),
        lifelong: LifelongConfig {
            task_budget: 30_000_000,
            success_threshold: 0.75,
            ..LifelongConfig::default()
        },
    }
}

macro_rules! preset {
    ($name:literal, $desc:literal, $world:expr, $tasks:expr, $method:expr, $labels:expr) => {
        Preset {
            name: $name,
            description: $desc,
            build: || run($name, $world, $tasks, $method, $labels),
        }
    };
}

/// Every preset.
pub fn presets() -> Vec<Preset> {
    use LabelScheme::{Corridor, HorizontalVertical};
    use Method::{Mphrl, Ppo};
    use World::{Ant, Point};
    vec![
        preset!("quickstart", "MPHRL (4 primitives) through the point-mass 10-Maze: the lifelong loop in minutes on 2 cores", Point, ten_maze(), Mphrl, Corridor),
        preset!("point-l-maze-mphrl", "single task: MPHRL, 2 primitives (H-V), point-mass L-Maze", Point, maze_files(&["l-maze.toml"]), Mphrl, HorizontalVertical),
        preset!("point-l-maze-ppo", "single task: PPO baseline, point-mass L-Maze", Point, maze_files(&["l-maze.toml"]), Ppo, Corridor),
        preset!("point-d-maze-mphrl", "single task: MPHRL, 4 primitives (corridors), point-mass D-Maze", Point, maze_files(&["d-maze.toml"]), Mphrl, Corridor),
        preset!("point-d-maze-ppo", "single task: PPO baseline, point-mass D-Maze", Point, maze_files(&["d-maze.toml"]), Ppo, Corridor),
        preset!("point-10-maze-mphrl", "lifelong: MPHRL, 4 primitives, point-mass 10-Maze", Point, ten_maze(), Mphrl, Corridor),
        preset!("point-10-maze-ppo", "lifelong: PPO baseline re-initialized per task, point-mass 10-Maze", Point, ten_maze(), Ppo, Corridor),
        preset!("ant-l-maze-mphrl", "single task: MPHRL, 2 primitives (H-V), ant L-Maze (the paper's setting)", Ant, maze_files(&["l-maze.toml"]), Mphrl, HorizontalVertical),
        preset!("ant-l-maze-ppo", "single task: PPO baseline, ant L-Maze", Ant, maze_files(&["l-maze.toml"]), Ppo, Corridor),
        preset!("ant-d-maze-mphrl", "single task: MPHRL, 4 primitives, ant D-Maze", Ant, maze_files(&["d-maze.toml"]), Mphrl, Corridor),
        preset!("ant-d-maze-ppo", "single task: PPO baseline, ant D-Maze", Ant, maze_files(&["d-maze.toml"]), Ppo, Corridor),
        preset!("ant-10-maze-mphrl", "lifelong: MPHRL, 4 primitives, ant 10-Maze (Table 2)", Ant, ten_maze(), Mphrl, Corridor),
        preset!("ant-10-maze-ppo", "lifelong: PPO baseline re-initialized per task, ant 10-Maze (Table 2)", Ant, ten_maze(), Ppo, Corridor),
        Preset { name: "8-pick-place-mphrl", description: "lifelong: MPHRL, 12 primitives (box x stage), the stacker's 8-Pickup&Place", build: || pick_place("8-pick-place-mphrl", Mphrl) },
        Preset { name: "8-pick-place-ppo", description: "lifelong: PPO baseline re-initialized per task, 8-Pickup&Place", build: || pick_place("8-pick-place-ppo", Ppo) },
    ]
}

/// The preset called `name`.
pub fn preset(name: &str) -> Option<TrainConfig> {
    presets()
        .into_iter()
        .find(|p| p.name == name)
        .map(|p| p.config())
}
