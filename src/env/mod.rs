//! Environments: the [`Env`] trait, the ant maze, the point-mass maze, the arm's
//! pick-and-place, the vectorized runner, and [`EnvConfig`] (a run's environment and its
//! tasks, which builds them). Environments produce observations, rewards and an [`Info`]
//! carrying the ground truth the model primitives need (the region labels); they know
//! nothing of learning.

pub mod ant;
pub mod ant_fidelity;
pub mod ant_maze;
pub mod ant_motion;
pub mod pick_place;
pub mod point_maze;
pub mod releases;
pub mod stacker;
pub mod stage;
pub mod start_drop;
pub mod task;
pub mod trot;
pub mod vec_env;

pub use ant_maze::{AntMaze, AntMazeConfig};
pub use pick_place::{PickPlace, PickPlaceConfig, PickPlaceError, PickPlaceTask};
pub use point_maze::{PointMaze, PointMazeConfig};
pub use start_drop::{StartDrop, StartDropError};
pub use task::{EnvConfig, Task, TaskError};
pub use trot::Trot;
pub use vec_env::{Actor, ActorState, ActorStep, EpisodeSummary, VecEnv};

use serde::{Deserialize, Serialize};

/// A contiguous named slice of the observation vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ObsRange {
    /// What the entries are (e.g. "lidar", "joint_angles").
    pub name: &'static str,
    /// First index.
    pub start: usize,
    /// Number of entries.
    pub len: usize,
}

impl ObsRange {
    /// The index range `start..start + len`.
    pub fn range(&self) -> std::ops::Range<usize> {
        self.start..self.start + self.len
    }
}

/// What an environment is, apart from its state: the observation's parts, the action's
/// length, the reward terms, the horizon and the label schemes. Fixed at construction.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvSpec {
    /// The observation's named ranges, in order, covering it exactly.
    pub observation_layout: Vec<ObsRange>,
    /// Length of the action vector.
    pub action_dim: usize,
    /// Names of the reward terms reported in [`Info::reward_terms`].
    pub reward_terms: &'static [&'static str],
    /// Episode horizon: the step count at which an episode is truncated (steps).
    pub horizon: usize,
    /// The label schemes the environment fills in [`Info::labels`].
    pub label_schemes: &'static [LabelScheme],
}

impl EnvSpec {
    /// Length of the observation vector (the end of its last range).
    pub fn observation_dim(&self) -> usize {
        self.observation_layout
            .last()
            .map_or(0, |r| r.start + r.len)
    }
}

/// Builds consecutive [`ObsRange`]s from (name, length) pairs.
pub(crate) fn layout(parts: &[(&'static str, usize)]) -> Vec<ObsRange> {
    let mut start = 0;
    parts
        .iter()
        .map(|&(name, len)| {
            let r = ObsRange { name, start, len };
            start += len;
            r
        })
        .collect()
}

/// The label schemes: each assigns every state a (soft) label over the K regions of
/// specialization of one set of model primitives (the paper's standard sets and its
/// ablations).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LabelScheme {
    /// Maze corridor direction E=0, N=1, W=2, S=3 (4 primitives).
    Corridor,
    /// Horizontal (E, W) = 0 or vertical (N, S) = 1 corridor (2 primitives).
    HorizontalVertical,
    /// Dominant axis of the torso velocity: x = 0, y = 1 (2 primitives).
    Velocity,
    /// The 4 corridor labels plus a fifth that is also correct when |vy| > |vx| (5).
    Extra,
    /// Corridor labels, 0.5/0.5 between the two corridors meeting in a turn square (4).
    CornerConfusion,
    /// Pick-and-place: current box × its stage, 6 · box + stage (12, the paper's standard set).
    BoxStage,
    /// Pick-and-place: the current box (2).
    Box,
    /// Pick-and-place: the current box's stage (6).
    Stage,
}

impl LabelScheme {
    /// Every scheme, in storage order.
    pub const ALL: [LabelScheme; 8] = [
        LabelScheme::Corridor,
        LabelScheme::HorizontalVertical,
        LabelScheme::Velocity,
        LabelScheme::Extra,
        LabelScheme::CornerConfusion,
        LabelScheme::BoxStage,
        LabelScheme::Box,
        LabelScheme::Stage,
    ];

    /// The schemes of the maze environments.
    pub const MAZE: [LabelScheme; 5] = [
        LabelScheme::Corridor,
        LabelScheme::HorizontalVertical,
        LabelScheme::Velocity,
        LabelScheme::Extra,
        LabelScheme::CornerConfusion,
    ];

    /// The schemes of the pick-and-place environment.
    pub const PICK_PLACE: [LabelScheme; 3] =
        [LabelScheme::BoxStage, LabelScheme::Box, LabelScheme::Stage];

    /// Number of labels (model primitives) of the scheme.
    pub fn num_labels(self) -> usize {
        match self {
            LabelScheme::Corridor | LabelScheme::CornerConfusion => 4,
            LabelScheme::HorizontalVertical | LabelScheme::Velocity => 2,
            LabelScheme::Extra => 5,
            LabelScheme::BoxStage => 12,
            LabelScheme::Box => 2,
            LabelScheme::Stage => 6,
        }
    }

    fn slot(self) -> usize {
        self as usize
    }
}

/// Largest number of labels of any scheme.
pub const MAX_LABELS: usize = 12;

/// The labels of one state under every scheme an environment provides: a weight per
/// region in [0, 1] (1 = the state is in that primitive's region; soft labels in
/// between). Copyable and allocation-free.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Labels {
    present: u16,
    masks: [[f32; MAX_LABELS]; LabelScheme::ALL.len()],
}

impl Default for Labels {
    fn default() -> Self {
        Self {
            present: 0,
            masks: [[0.0; MAX_LABELS]; LabelScheme::ALL.len()],
        }
    }
}

impl Labels {
    /// Sets the mask of `scheme` (`mask.len()` must be its number of labels).
    pub fn set(&mut self, scheme: LabelScheme, mask: &[f32]) {
        debug_assert_eq!(mask.len(), scheme.num_labels());
        let m = &mut self.masks[scheme.slot()];
        m[..mask.len()].copy_from_slice(mask);
        self.present |= 1 << scheme.slot();
    }

    /// Sets `scheme` to the one-hot label `k`.
    pub fn set_hard(&mut self, scheme: LabelScheme, k: usize) {
        let mut mask = [0.0; MAX_LABELS];
        mask[k] = 1.0;
        self.set(scheme, &mask[..scheme.num_labels()]);
    }

    /// The mask of `scheme` (length = its number of labels), if the environment gives it.
    pub fn mask(&self, scheme: LabelScheme) -> Option<&[f32]> {
        (self.present & (1 << scheme.slot()) != 0)
            .then(|| &self.masks[scheme.slot()][..scheme.num_labels()])
    }

    /// The hard label of `scheme`: the argmax of its mask, ties to the lower index.
    pub fn hard(&self, scheme: LabelScheme) -> Option<usize> {
        self.mask(scheme).map(|m| {
            m.iter()
                .enumerate()
                .fold((0, f32::NEG_INFINITY), |best, (i, &w)| {
                    if w > best.1 {
                        (i, w)
                    } else {
                        best
                    }
                })
                .0
        })
    }
}

/// Why an episode was ended by the simulation rather than by the task.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Failure {
    /// A body's state became non-finite.
    NonFinite,
    /// A body left the world's bounds.
    OutOfWorld,
}

/// The labels of every maze scheme for a torso at `p` moving with `v` (world xy).
pub(crate) fn maze_labels(maze: &crate::maze::Maze, p: [f32; 2], v: [f32; 2]) -> Labels {
    let m = maze.labels(p, v);
    let mut labels = Labels::default();
    labels.set_hard(LabelScheme::Corridor, m.corridor as usize);
    labels.set_hard(LabelScheme::HorizontalVertical, m.hv as usize);
    labels.set_hard(LabelScheme::Velocity, m.velocity as usize);
    labels.set(LabelScheme::Extra, &m.extra);
    labels.set(LabelScheme::CornerConfusion, &m.corner);
    labels
}

/// Unit vector from `xy` to the maze's goal (world frame; the authors' absolute values
/// drop the sign, which makes W and E, N and S indistinguishable, so it is kept).
pub(crate) fn goal_direction(maze: &crate::maze::Maze, xy: [f32; 2]) -> [f32; 2] {
    let g = maze.goal();
    let (dx, dy) = (g[0] - xy[0], g[1] - xy[1]);
    let n = (dx * dx + dy * dy).sqrt().max(1e-6);
    [dx / n, dy / n]
}

/// Longest episode horizon a configuration may ask for (steps).
pub const MAX_HORIZON: usize = 1_000_000;
/// Largest reward weight or penalty a configuration may ask for.
pub const MAX_WEIGHT: f32 = 1e6;

/// Up to this many reward terms are reported separately.
pub const MAX_REWARD_TERMS: usize = 4;

/// Ground truth about one step, for logging and for the model primitives.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Info {
    /// Whether the task was solved at this step.
    pub success: bool,
    /// Set when the simulation broke down (the episode is terminated, reward 0).
    pub failure: Option<Failure>,
    /// Region labels of the state the step started from (`s`, where the action was taken).
    pub labels: Labels,
    /// Torso (or point-mass) position after the step (m, world).
    pub position: [f32; 3],
    /// Torso (or point-mass) linear velocity after the step (m/s, world).
    pub velocity: [f32; 3],
    /// Path distance to the goal after the step (m).
    pub path_distance: f32,
    /// The reward's terms, named by [`Env::reward_terms`]; they sum to the reward.
    pub reward_terms: [f32; MAX_REWARD_TERMS],
    /// Set at a step that ended a release attempt (pick-and-place): `Some(true)` when the
    /// drop completed, `Some(false)` when it failed; `None` otherwise and in the mazes.
    pub release: Option<bool>,
}

/// The outcome of one environment step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Step {
    /// Reward of the transition.
    pub reward: f32,
    /// The episode ended in a terminal state (success, fall, flip, failure).
    pub terminated: bool,
    /// The episode was cut by the horizon (not terminal: bootstrap the value).
    pub truncated: bool,
    /// Ground truth about the step.
    pub info: Info,
}

/// An episodic environment with continuous actions.
pub trait Env: Send {
    /// What the environment is: sizes, observation layout, reward terms, horizon, label
    /// schemes ([`EnvSpec`]).
    fn spec(&self) -> &EnvSpec;
    /// Length of the observation vector.
    fn observation_dim(&self) -> usize {
        self.spec().observation_dim()
    }
    /// Length of the action vector.
    fn action_dim(&self) -> usize {
        self.spec().action_dim
    }
    /// The observation's named ranges, in order, covering it exactly.
    fn observation_layout(&self) -> &[ObsRange] {
        &self.spec().observation_layout
    }
    /// Names of the reward terms reported in [`Info::reward_terms`].
    fn reward_terms(&self) -> &'static [&'static str] {
        self.spec().reward_terms
    }
    /// Episode horizon: the step count at which an episode is truncated.
    fn horizon(&self) -> usize {
        self.spec().horizon
    }
    /// The label schemes this environment fills in [`Info::labels`].
    fn label_schemes(&self) -> &'static [LabelScheme] {
        self.spec().label_schemes
    }
    /// Region labels of the current state (what [`Info::labels`] of the next step holds).
    fn labels(&self) -> Labels;
    /// Starts an episode whose initial-state noise is drawn from `seed`; writes the first
    /// observation into `obs`.
    fn reset(&mut self, seed: u64, obs: &mut [f32]);
    /// Applies `action` for one step and writes the next observation into `obs`.
    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Step;
    /// The dynamic state (mid-episode physics, step counter) for a checkpoint.
    fn save_state(&self) -> Vec<u8>;
    /// Restores a state from [`Env::save_state`] of an environment built the same way.
    fn load_state(&mut self, bytes: &[u8]) -> Result<(), EnvStateError>;
    /// The moving bodies as shapes in the world frame (m), for pictures.
    fn shapes(&self) -> Vec<crate::sim::Shape>;
}

/// An action an environment cannot take.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ActionError {
    /// An action vector of the wrong length.
    #[error("action of {found} values, expected {expected}")]
    Length {
        /// The action's length.
        found: usize,
        /// The environment's action dimension.
        expected: usize,
    },
    /// An action with a NaN or infinite entry.
    #[error("action entry {index} is {value}, expected a finite number")]
    NonFinite {
        /// The entry's index.
        index: usize,
        /// Its value.
        value: f32,
    },
}

/// Checks that `action` has `dim` finite entries (an environment's action dimension).
pub fn check_action(action: &[f32], dim: usize) -> Result<(), ActionError> {
    if action.len() != dim {
        return Err(ActionError::Length {
            found: action.len(),
            expected: dim,
        });
    }
    match action.iter().position(|a| !a.is_finite()) {
        Some(index) => Err(ActionError::NonFinite {
            index,
            value: action[index],
        }),
        None => Ok(()),
    }
}

/// A saved environment state that does not fit the environment.
#[derive(Debug, thiserror::Error)]
#[error("environment state: {0}")]
pub struct EnvStateError(pub String);

impl<E: Env + ?Sized> Env for Box<E> {
    fn spec(&self) -> &EnvSpec {
        (**self).spec()
    }
    fn labels(&self) -> Labels {
        (**self).labels()
    }
    fn reset(&mut self, seed: u64, obs: &mut [f32]) {
        (**self).reset(seed, obs)
    }
    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Step {
        (**self).step(action, obs)
    }
    fn save_state(&self) -> Vec<u8> {
        (**self).save_state()
    }
    fn load_state(&mut self, bytes: &[u8]) -> Result<(), EnvStateError> {
        (**self).load_state(bytes)
    }
    fn shapes(&self) -> Vec<crate::sim::Shape> {
        (**self).shapes()
    }
}
