//! Named presets: every experiment of the paper as a ready configuration, each on the ant
//! (the paper's setting) and on the point mass (the same mazes, far faster). `mphrl
//! presets` lists them; `mphrl train NAME` runs one. A maze preset is named
//! `WORLD-EXPERIMENT` with WORLD `point` or `ant`, e.g. `point-10-maze-noise-c`.

use super::config::{LifelongConfig, TrainConfig};
use super::primitives::LearnPrimitivesConfig;
use crate::check::InvalidValue;
use crate::env::{
    AntMaze, AntMazeConfig, Env, EnvConfig, LabelScheme, PickPlaceConfig, PointMaze,
    PointMazeConfig, StartDrop,
};
use crate::evaluation::EvaluationConfig;
use crate::maze::{shipped, Maze};
use crate::mphrl::{
    AgentConfig, GatingConfig, GatingMode, Method, Posterior, PpoConfig, PrimitivesConfig,
};
use crate::sim::SimConfig;

/// A named configuration.
pub struct Preset {
    /// The name `mphrl train` takes.
    pub name: String,
    /// One line on what it runs and which figure or table of the paper it reproduces.
    pub description: String,
    build: Build,
}

/// How a preset's configuration is made.
enum Build {
    /// A maze experiment on one of the worlds.
    Maze(World, fn(World) -> TrainConfig),
    /// A pick-and-place experiment (the arm: no world to choose).
    Arm(fn() -> TrainConfig),
}

impl Preset {
    /// The preset's configuration (seed 0).
    pub fn config(&self) -> TrainConfig {
        let mut c = match self.build {
            Build::Maze(world, build) => build(world),
            Build::Arm(build) => build(),
        };
        c.name = self.name.clone();
        c
    }
}

/// The preset `mphrl train` runs when given none: MPHRL through the point-mass 10-Maze,
/// which shows the lifelong loop (decomposition, then transfer) within minutes on 2 cores.
pub const DEFAULT_PRESET: &str = "quickstart";

/// The body that walks the mazes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum World {
    /// The point mass (fast).
    Point,
    /// MuJoCo's ant (the paper).
    Ant,
}

impl World {
    /// The prefix of the world's preset names (`point`, `ant`).
    fn prefix(self) -> &'static str {
        match self {
            World::Point => "point",
            World::Ant => "ant",
        }
    }

    /// The world's PPO schedule.
    pub fn ppo(self) -> PpoConfig {
        match self {
            // Table 1: 16 actors × 2048 steps, minibatches of 256 per actor.
            World::Ant => PpoConfig::default(),
            // The point mass learns from far fewer samples: 16 × 256 per iteration.
            World::Point => PpoConfig {
                steps_per_actor: 256,
                minibatch_per_actor: 64,
                ..PpoConfig::default()
            },
        }
    }

    /// The world's environment as its maze presets configure it (`PointMazeConfig::default()`,
    /// [`ant_maze_config`]), as a builder from a maze: where `mphrl learn-primitives` learns
    /// and scores primitives. A run that learns its own learns them in its configured
    /// environment instead.
    ///
    /// Errors when this build cannot simulate that configuration (the ant's `mujoco-motion`
    /// setting needs the `rapier-patch` feature), naming the setting.
    pub fn env(self) -> Result<impl Fn(Maze) -> Box<dyn Env>, InvalidValue> {
        let ant = ant_maze_config();
        if self == World::Ant {
            ant.validate()?;
        }
        Ok(move |maze| -> Box<dyn Env> {
            match self {
                World::Point => Box::new(PointMaze::new(maze, PointMazeConfig::default())),
                World::Ant => Box::new(AntMaze::new(maze, ant.clone())),
            }
        })
    }

    /// How the world learns corridor primitives: [`LearnPrimitivesConfig`]'s defaults,
    /// its exploring agent on the world's PPO schedule.
    pub fn learn_primitives(self) -> LearnPrimitivesConfig {
        let mut learn = LearnPrimitivesConfig::default();
        learn.agent.ppo = self.ppo();
        learn
    }
}

/// One maze experiment of the paper, buildable on either world.
struct Experiment {
    /// Name without the world prefix.
    name: &'static str,
    /// What it runs, and where the paper reports it.
    description: &'static str,
    build: fn(World) -> TrainConfig,
}

/// One pick-and-place experiment of the paper.
struct ArmExperiment {
    /// The preset's name.
    name: &'static str,
    /// What it runs, and where the paper reports it.
    description: &'static str,
    build: fn() -> TrainConfig,
}

/// The shipped mazes `names` as tasks.
fn mazes(names: &[&str]) -> Vec<String> {
    names.iter().map(|n| n.to_string()).collect()
}

/// Tasks 1..=n of a shipped taskset (`10-maze/01`, ...).
fn taskset(set: &str, n: usize) -> Vec<String> {
    let tasks = mazes(&shipped::taskset(set));
    assert!(
        tasks.len() >= n,
        "the shipped taskset {set} has {} tasks",
        tasks.len()
    );
    tasks[..n].to_vec()
}

/// The paper's agent for `method`, K from `labels`.
fn agent(method: Method, labels: LabelScheme, world: World) -> AgentConfig {
    let policy_hidden = match method {
        Method::Mphrl => vec![16, 16],
        Method::Ppo => vec![64, 64],
    };
    let mut gating = GatingConfig::default();
    if world == World::Point && method == Method::Mphrl {
        // A departure of the point world (ours, not the paper's): Table 1's 1e-3 was set
        // for the ant's 100-200 source iterations; the point mass's source task lasts
        // 28-37, after which 1e-3 leaves the gating controller at 0.71-0.89 label agreement
        // and 1e-2 at 0.90-0.94 on every seed (results/point-proxy/task1-candidates.md).
        gating.lr_source = 1e-2;
    }
    AgentConfig {
        method,
        labels,
        policy_hidden,
        gating,
        ppo: world.ppo(),
        ..AgentConfig::default()
    }
}

/// The ant maze presets' environment: the `mujoco-motion` physics setting (the mass matrix
/// once per physics step, MuJoCo's soft joint limits, ground friction 2), the ant that
/// moves as MuJoCo's (README, Physics fidelity). The ant results in README before
/// 2026-12-19 were run on the stiffer-limited ant and say which setting they used.
pub fn ant_maze_config() -> AntMazeConfig {
    AntMazeConfig {
        sim: SimConfig::mujoco_motion(),
        ..AntMazeConfig::default()
    }
}

/// The standard run of `method` on the maze `tasks` (hand-designed primitives 0 / 0.5).
fn run(world: World, tasks: Vec<String>, method: Method, labels: LabelScheme) -> TrainConfig {
    // The ant's runs are also judged from the noise-free start, with sampled and mean
    // actions: 8 episodes of each every 10 iterations (at most 10 % of the training steps;
    // the point mass's runs need none).
    let evaluation = match world {
        World::Point => EvaluationConfig::default(),
        World::Ant => EvaluationConfig {
            every: 10,
            episodes: 8,
            mean_action: true,
        },
    };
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
                config: ant_maze_config(),
            },
            30_000_000,
        ),
    };
    TrainConfig {
        name: String::new(),
        seed: 0,
        threads: None,
        env,
        agent: agent(method, labels, world),
        lifelong: LifelongConfig {
            task_budget: budget,
            ..LifelongConfig::default()
        },
        evaluation,
        learn_primitives: None,
    }
}

/// MPHRL on the 10-Maze with the standard four corridor primitives.
fn ten_maze_mphrl(world: World) -> TrainConfig {
    run(
        world,
        taskset("10-maze", 10),
        Method::Mphrl,
        LabelScheme::Corridor,
    )
}

/// The 10-Maze MPHRL run with hand-designed primitives of noise `inside` / `outside`.
fn noise(world: World, inside: f32, outside: f32) -> TrainConfig {
    let mut c = ten_maze_mphrl(world);
    c.agent.primitives = PrimitivesConfig::HandDesigned {
        sigma_inside: inside,
        sigma_outside: outside,
    };
    c
}

/// The 10-Maze MPHRL run with the label scheme `labels` (the model-diversity table).
fn diversity(world: World, labels: LabelScheme) -> TrainConfig {
    let mut c = ten_maze_mphrl(world);
    c.agent.labels = labels;
    c
}

/// The experience experiment: learn the first `after` 10-Maze tasks, then relearn tasks
/// 1..`after`−1, each starting from the subpolicies saved after task `after`.
fn experience(world: World, after: usize) -> TrainConfig {
    let mut tasks = taskset("10-maze", after);
    tasks.extend(taskset("10-maze", after - 1));
    let mut c = run(world, tasks, Method::Mphrl, LabelScheme::Corridor);
    c.lifelong.relearn_from = Some(after);
    c
}

/// The 10-Maze-v2 taskset (its source task does not show every corridor), threshold 70 %.
fn ten_maze_v2(world: World, method: Method) -> TrainConfig {
    let mut c = run(
        world,
        taskset("10-maze-v2", 10),
        method,
        LabelScheme::Corridor,
    );
    c.lifelong.success_threshold = 0.7;
    c
}

/// 8-Pickup&Place (the paper's section 5.1.2): the eight tasks in order, Table 1's
/// pick-and-place setting (24 actors × 1536 steps, gating learning rate 3e-2 on the source
/// task), hand-designed primitives σ 0 inside their stage and 0.5 outside, threshold 75 %.
fn pick_place(method: Method) -> TrainConfig {
    let mut agent = agent(method, LabelScheme::BoxStage, World::Ant);
    agent.ppo.actors = 24;
    agent.ppo.steps_per_actor = 1536;
    agent.gating.lr_source = 3e-2;
    TrainConfig {
        name: String::new(),
        seed: 0,
        threads: None,
        env: EnvConfig::PickPlace {
            tasks: (0..8).map(|k| format!("task-{k}")).collect(),
            // A departure from the authors, measured by `examples/release_geometry.rs`:
            // over the slot, 64 % of the expert's releases on an offset box succeed; over
            // the box, 98 %.
            // Mid-sequence starts as the authors' `random_index` (README: the short runs
            // showed no cost to the evaluation from the first drop).
            config: PickPlaceConfig {
                level1_over_box: true,
                start_drop: StartDrop::Uniform,
                ..PickPlaceConfig::default()
            },
        },
        agent,
        lifelong: LifelongConfig {
            task_budget: 30_000_000,
            success_threshold: 0.75,
            ..LifelongConfig::default()
        },
        // The full sequence from the first drop, 8 episodes every 5 iterations (≈ 7 % of
        // the training steps).
        evaluation: EvaluationConfig {
            every: 5,
            episodes: 8,
            ..EvaluationConfig::default()
        },
        learn_primitives: None,
    }
}

/// 8-Pickup&Place MPHRL with the label scheme `labels` (the model-diversity table).
fn pick_place_labels(labels: LabelScheme) -> TrainConfig {
    let mut c = pick_place(Method::Mphrl);
    c.agent.labels = labels;
    c
}

/// The pick-and-place experiments (the arm only: no world prefix).
static PICK_PLACE: &[ArmExperiment] = &[
    ArmExperiment {
        name: "8-pick-place-mphrl",
        description:
            "lifelong (Fig. 3b): MPHRL, 12 primitives (box × stage), the stacker's 8-Pickup&Place",
        build: || pick_place(Method::Mphrl),
    },
    ArmExperiment {
        name: "8-pick-place-ppo",
        description: "lifelong (Fig. 3b): PPO baseline re-initialized per task, 8-Pickup&Place",
        build: || pick_place(Method::Ppo),
    },
    ArmExperiment {
        name: "8-pick-place-noise-5-20",
        description: "model noise (section 5.3.1): σ inside 5 / outside 20, 8-Pickup&Place",
        build: || {
            let mut c = pick_place(Method::Mphrl);
            c.agent.primitives = PrimitivesConfig::HandDesigned {
                sigma_inside: 5.0,
                sigma_outside: 20.0,
            };
            c
        },
    },
    ArmExperiment {
        name: "8-pick-place-box-only",
        description: "model diversity (Table 2) Box-only: one primitive per box (2)",
        build: || pick_place_labels(LabelScheme::Box),
    },
    ArmExperiment {
        name: "8-pick-place-action-only",
        description: "model diversity (Table 2) Action-only: one primitive per stage (6)",
        build: || pick_place_labels(LabelScheme::Stage),
    },
];

/// Every maze experiment, in the paper's order.
static EXPERIMENTS: &[Experiment] = &[
    Experiment {
        name: "l-maze-mphrl",
        description: "single task (Fig. 2): MPHRL, 2 primitives (H-V corridors), L-Maze",
        build: |w| run(w, mazes(&["l-maze"]), Method::Mphrl, LabelScheme::HorizontalVertical),
    },
    Experiment {
        name: "l-maze-ppo",
        description: "single task (Fig. 2): PPO baseline, L-Maze",
        build: |w| run(w, mazes(&["l-maze"]), Method::Ppo, LabelScheme::Corridor),
    },
    Experiment {
        name: "d-maze-mphrl",
        description: "single task (Fig. 2): MPHRL, 4 primitives (corridors), D-Maze",
        build: |w| run(w, mazes(&["d-maze"]), Method::Mphrl, LabelScheme::Corridor),
    },
    Experiment {
        name: "d-maze-ppo",
        description: "single task (Fig. 2): PPO baseline, D-Maze",
        build: |w| run(w, mazes(&["d-maze"]), Method::Ppo, LabelScheme::Corridor),
    },
    Experiment {
        name: "10-maze-mphrl",
        description: "lifelong (Fig. 3a): MPHRL, 4 corridor primitives σ 0 / 0.5, 10-Maze",
        build: ten_maze_mphrl,
    },
    Experiment {
        name: "10-maze-ppo",
        description: "lifelong (Fig. 3a): PPO baseline re-initialized per task, 10-Maze",
        build: |w| run(w, taskset("10-maze", 10), Method::Ppo, LabelScheme::Corridor),
    },
    Experiment {
        name: "10-maze-noise-a",
        description: "model noise (Fig. 6a) (a): σ inside 0.4 / outside 0.5, good models, limited distinction",
        build: |w| noise(w, 0.4, 0.5),
    },
    Experiment {
        name: "10-maze-noise-b",
        description: "model noise (Fig. 6a) (b): σ 0.5 / 1.0, good models, reasonable distinction",
        build: |w| noise(w, 0.5, 1.0),
    },
    Experiment {
        name: "10-maze-noise-c",
        description: "model noise (Fig. 6a) (c): σ 5 / 10, bad models, reasonable distinction",
        build: |w| noise(w, 5.0, 10.0),
    },
    Experiment {
        name: "10-maze-noise-d",
        description: "model noise (Fig. 6a) (d): σ 9 / 10, bad models, limited distinction",
        build: |w| noise(w, 9.0, 10.0),
    },
    Experiment {
        name: "10-maze-noise-e",
        description: "model noise (Fig. 6a) (e): σ 0.5 / 0.5, identical models (no distinction)",
        build: |w| noise(w, 0.5, 0.5),
    },
    Experiment {
        name: "10-maze-corner-confusion",
        description: "overlapping primitives (Fig. 6b): both corridors' primitives σ 0 in each turn square",
        build: |w| diversity(w, LabelScheme::CornerConfusion),
    },
    Experiment {
        name: "10-maze-extra",
        description: "model diversity (Table 2) Extra: a fifth primitive for moving horizontally (5)",
        build: |w| diversity(w, LabelScheme::Extra),
    },
    Experiment {
        name: "10-maze-hv-corridors",
        description: "model diversity (Table 2) H-V corridors: horizontal and vertical primitives (2)",
        build: |w| diversity(w, LabelScheme::HorizontalVertical),
    },
    Experiment {
        name: "10-maze-velocity",
        description: "model diversity (Table 2) Velocity: moving horizontally / vertically (2)",
        build: |w| diversity(w, LabelScheme::Velocity),
    },
    Experiment {
        name: "10-maze-oracle",
        description: "oracle gating controller (Fig. 7): the true corridor label picks the subpolicy",
        build: |w| {
            let mut c = ten_maze_mphrl(w);
            c.agent.gating.mode = GatingMode::Oracle;
            c
        },
    },
    Experiment {
        name: "10-maze-gating-transfer",
        description: "gating-controller transfer (Fig. 6c): the controller is kept, not reset, per task",
        build: |w| {
            let mut c = ten_maze_mphrl(w);
            c.lifelong.transfer_gating = true;
            c
        },
    },
    Experiment {
        name: "10-maze-subpolicy-reinit",
        description: "subpolicy transfer (Fig. 6c): every network re-initialized per task",
        build: |w| {
            let mut c = ten_maze_mphrl(w);
            c.lifelong.reinit_subpolicies = true;
            c
        },
    },
    Experiment {
        name: "10-maze-coupled",
        description: "coupled posterior (Table 4): Eq. 1 instead of the decoupled Eq. 8",
        build: |w| {
            let mut c = ten_maze_mphrl(w);
            c.agent.gating.posterior = Posterior::Coupled;
            c
        },
    },
    Experiment {
        name: "10-maze-experience-10",
        description: "experience (Table 3): learn 10 tasks, then relearn tasks 1-9 from the subpolicies after task 10",
        build: |w| experience(w, 10),
    },
    Experiment {
        name: "10-maze-experience-6",
        description: "experience (Table 3): learn 6 tasks, then relearn tasks 1-5 from the subpolicies after task 6",
        build: |w| experience(w, 6),
    },
    Experiment {
        name: "10-maze-v2-mphrl",
        description: "partial decomposition (Fig. 8): MPHRL, hand-designed primitives, 10-Maze-v2",
        build: |w| ten_maze_v2(w, Method::Mphrl),
    },
    Experiment {
        name: "10-maze-v2-learned",
        description: "learned primitives (Fig. 8): learns the 4 primitives on mazes/corridors/ first, then 10-Maze-v2",
        build: |w| {
            let mut c = ten_maze_v2(w, Method::Mphrl);
            c.agent.primitives = PrimitivesConfig::Learned { file: None };
            c.learn_primitives = Some(w.learn_primitives());
            c
        },
    },
    Experiment {
        name: "10-maze-v2-ppo",
        description: "partial decomposition (Fig. 8): PPO baseline, 10-Maze-v2",
        build: |w| ten_maze_v2(w, Method::Ppo),
    },
];

/// Every preset: `quickstart`, then each experiment on the point mass and on the ant.
pub fn presets() -> Vec<Preset> {
    let quickstart = Preset {
        name: DEFAULT_PRESET.to_string(),
        description: "MPHRL (4 primitives) through the point-mass 10-Maze: the lifelong loop in minutes on 2 cores".to_string(),
        build: Build::Maze(World::Point, ten_maze_mphrl),
    };
    let mut all = vec![quickstart];
    for world in [World::Point, World::Ant] {
        all.extend(EXPERIMENTS.iter().map(|e| Preset {
            name: format!("{}-{}", world.prefix(), e.name),
            description: e.description.to_string(),
            build: Build::Maze(world, e.build),
        }));
    }
    all.extend(PICK_PLACE.iter().map(|e| Preset {
        name: e.name.to_string(),
        description: e.description.to_string(),
        build: Build::Arm(e.build),
    }));
    all
}

/// The preset called `name`.
pub fn preset(name: &str) -> Option<TrainConfig> {
    presets()
        .into_iter()
        .find(|p| p.name == name)
        .map(|p| p.config())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_validates_and_names_its_config() {
        let all = presets();
        assert_eq!(all.len(), 1 + 2 * EXPERIMENTS.len() + PICK_PLACE.len());
        let mut names: Vec<&str> = all.iter().map(|p| p.name.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), all.len(), "preset names are unique");
        for p in &all {
            let c = p.config();
            c.validate(&p.name).unwrap();
            assert_eq!(c.name, p.name);
            c.env
                .load_tasks()
                .unwrap_or_else(|e| panic!("{}: {e}", p.name));
        }
    }

    #[test]
    fn ablations_change_only_their_switch() {
        let base = preset("point-10-maze-mphrl").unwrap();
        let noise = preset("point-10-maze-noise-c").unwrap();
        assert_eq!(
            noise.agent.primitives,
            PrimitivesConfig::HandDesigned {
                sigma_inside: 5.0,
                sigma_outside: 10.0
            }
        );
        assert_eq!(noise.lifelong, base.lifelong);
        let exp = preset("ant-10-maze-experience-6").unwrap();
        assert_eq!(exp.env.num_tasks(), 6 + 5);
        assert_eq!(exp.env.task_ids()[6], base.env.task_ids()[0]);
        assert_eq!(exp.lifelong.relearn_from, Some(6));
        assert_eq!(exp.lifelong.task_budget, 30_000_000);
        // The point world's source-task gating rate; the ant keeps Table 1's.
        assert_eq!(base.agent.gating.lr_source, 1e-2);
        assert_eq!(
            preset("ant-10-maze-mphrl").unwrap().agent.gating.lr_source,
            1e-3
        );
        // Every ant maze preset on the mujoco-motion setting; the arm keeps its own.
        for p in presets().iter().filter(|p| p.name.starts_with("ant-")) {
            match p.config().env {
                EnvConfig::AntMaze { config, .. } => {
                    assert_eq!(config.sim, SimConfig::mujoco_motion(), "{}", p.name)
                }
                _ => panic!("{} is not an ant maze", p.name),
            }
        }
        let v2 = preset("point-10-maze-v2-ppo").unwrap();
        assert_eq!(v2.lifelong.success_threshold, 0.7);
        assert_eq!(v2.agent.method, Method::Ppo);
    }

    /// `learn-primitives --world ant` learns on the ant the presets run: the same steps as
    /// the presets' environment, not the default (stiff-limited) ant's.
    #[test]
    fn the_worlds_environment_is_its_presets() {
        let maze = || Maze::shipped("corridors/e-1").unwrap();
        let rollout = |mut env: Box<dyn Env>| {
            let mut obs = vec![0.0; env.observation_dim()];
            env.reset(3, &mut obs);
            let action: Vec<f32> = (0..env.action_dim())
                .map(|i| 0.9 - 0.3 * i as f32)
                .collect();
            for _ in 0..40 {
                env.step(&action, &mut obs);
            }
            obs
        };
        let ours = rollout(World::Ant.env().unwrap()(maze()));
        let presets = Box::new(AntMaze::new(maze(), ant_maze_config()));
        assert_eq!(ours, rollout(presets));
        let default = Box::new(AntMaze::new(maze(), AntMazeConfig::default()));
        assert_ne!(ours, rollout(default));
    }
}
