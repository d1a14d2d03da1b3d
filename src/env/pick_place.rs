//! 8-Pickup&Place: dm_control's stacker arm moves two boxes to a sequence of targets in
//! the stack (the paper's taskset; the sequences, stages and reward are those of the
//! authors' code, its pick-and-place environment; the arena is this project's,
//! [`super::stacker`]).
//!
//! Task k of [`TASKS`] is a sequence of drops (box → slot and level); an episode succeeds
//! (and terminates) when every drop is done. Horizon 1536 control steps of 0.01 s.
//!
//! | obs index | meaning | unit, frame |
//! |---|---|---|
//! | 0..16 | sin, cos of the joint angles arm_root, arm_shoulder, arm_elbow, arm_wrist, finger, fingertip, thumb, thumbtip (dm_control's order) | – |
//! | 16..24 | the same joints' rates | rad/s |
//! | 24..29 | touch: log1p of the normal force inside palm, finger, thumb, fingertip, thumbtip sites | log1p(N) |
//! | 29..33 | hand: wrist x, z, sin, cos of the hand angle (about −y from +z; π points down) | m, world |
//! | 33..41 | per box: centre x, z, sin, cos of its angle about +y | m, world |
//! | 41..47 | per box: vx, vz, angular velocity about +y | m/s, rad/s |
//! | 47..51 | per box: its current target x, z (its next drop's target; its own centre when it has no drop left) | m, world |
//! | 51..63 | per box: grasp − box, target − box, grasp − target (x, z each) | m |
//! | 63..65 | box 0 − box 1 | m |
//! | 65..79 | per box: one-hot of its stage (reach-above, lower-to, grasp, pick-up, carry, drop) or 1 in the seventh entry when it is not the current box | – |
//! | 79..81 | current-box flags (box 0, box 1) | – |
//!
//! Actions (5, dm_control's order, each clipped to ±1): root, shoulder, elbow and wrist
//! torques of 12, 8, 4 and 2 N·m per unit, and the grasp: 2 N·m per unit on the thumb, with
//! the finger coupled to it (positive closes).
//!
//! Reward: the decrease of the stage potential ([`super::stage::potential`]) over the
//! step; when a drop completes, the potential moves on to the next drop in the same step.
//! The one reward term is `potential`.
//!
//! [`Info`] here: `position` is the grasp site (x, 0, z) (m), `velocity` the current box's
//! velocity (vx, 0, vz) (m/s), `path_distance` the stage potential after the step (0 at
//! success) and `release` marks the end of a drop stage: `Some(true)` when the drop
//! completed, `Some(false)` when the drop stage fell back to one without the box in hand
//! (reach-above, lower-to or grasp: the box was let go off its target).
//!
//! Episodes start at the drop [`PickPlaceConfig::start_drop`] draws (the authors'
//! `random_index`, [`super::start_drop`]); the boxes of the drops before it are placed at
//! those drops' targets and settled.
//!
//! Physics timing ([`PickPlaceConfig::default`]): 0.005 s × 2 physics steps per 0.01 s
//! control step, 4 solver iterations, contact softness 100 Hz / damping ratio 1, no
//! contact skin; the evidence (grasps hold, boxes rest and stack, no tunnelling, speed) is
//! printed by `cargo run --release --example stacker_timing` and listed in the README.

use serde::{Deserialize, Serialize};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::stacker::{target_position, Stacker, BOX_HALF, NUM_BOXES};
use super::stage::{potential, Geometry, Stage, StageOutcome, NUM_STAGES};
use super::start_drop::StartDrop;
use super::{
    layout, ActionError, Env, EnvSpec, EnvStateError, Failure, Info, LabelScheme, Labels, Step,
};
use crate::check::{self, InvalidValue};
use crate::sim::SimConfig;

/// One drop of a task: move `box_index` to `slot` at `level` (0: on the table, 1: on top
/// of the other box).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Drop {
    /// The box to move (0 or 1).
    pub box_index: usize,
    /// The target slot (0 or 1).
    pub slot: usize,
    /// The target level (0 or 1).
    pub level: usize,
}

const fn d(box_index: usize, slot: usize, level: usize) -> Drop {
    Drop {
        box_index,
        slot,
        level,
    }
}

/// The eight tasks of 8-Pickup&Place (the authors' `All-stack_2-v0`).
pub const TASKS: [&[Drop]; 8] = [
    &[d(0, 0, 0), d(1, 0, 1)],
    &[d(1, 1, 0), d(0, 0, 0), d(0, 1, 1)],
    &[d(1, 0, 0), d(1, 1, 0)],
    &[d(0, 0, 0), d(0, 1, 0), d(1, 1, 1)],
    &[d(0, 1, 0), d(1, 1, 1), d(1, 0, 0)],
    &[d(0, 1, 0), d(0, 0, 0), d(0, 1, 0)],
    &[d(1, 0, 0), d(0, 0, 1)],
    &[d(1, 1, 0), d(0, 1, 1), d(0, 0, 0)],
];

/// Bad input to the pick-and-place environment.
#[derive(Debug, thiserror::Error)]
pub enum PickPlaceError {
    /// A task name that is not one of `task-0` .. `task-7`.
    #[error("unknown pick-and-place task `{0}` (expected task-0 .. task-7)")]
    UnknownTask(String),
    /// An action of the wrong length (5: root, shoulder, elbow, wrist, grasp) or with a
    /// non-finite entry.
    #[error(transparent)]
    Action(#[from] ActionError),
}

/// A task of 8-Pickup&Place by index 0..8.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PickPlaceTask(usize);

impl PickPlaceTask {
    /// Task `index`, if it is below 8.
    pub fn new(index: usize) -> Result<Self, PickPlaceError> {
        if index < TASKS.len() {
            Ok(Self(index))
        } else {
            Err(PickPlaceError::UnknownTask(format!("task-{index}")))
        }
    }

    /// The task named `task-N`.
    pub fn from_name(name: &str) -> Result<Self, PickPlaceError> {
        name.strip_prefix("task-")
            .and_then(|n| n.parse::<usize>().ok())
            .filter(|&n| n < TASKS.len() && name == format!("task-{n}"))
            .map(Self)
            .ok_or_else(|| PickPlaceError::UnknownTask(name.to_owned()))
    }

    /// Every task, in order.
    pub fn all() -> impl Iterator<Item = Self> {
        (0..TASKS.len()).map(Self)
    }

    /// Its index.
    pub fn index(self) -> usize {
        self.0
    }

    /// Its name, `task-N`.
    pub fn name(self) -> String {
        format!("task-{}", self.0)
    }

    /// Its drops, in order.
    pub fn drops(self) -> &'static [Drop] {
        TASKS[self.0]
    }
}

/// Parameters of the pick-and-place environment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PickPlaceConfig {
    /// Episode horizon (control steps).
    pub horizon: usize,
    /// Physics timing and contacts.
    pub sim: SimConfig,
    /// Reset noise on the four arm joints: U(±joint_noise) (rad).
    pub joint_noise: f32,
    /// Reset noise on each box's start x: U(±box_noise) (m).
    pub box_noise: f32,
    /// The drop episodes start at (the authors' `random_index`): `"first"`, `"uniform"`
    /// or weights per drop index.
    pub start_drop: StartDrop,
    /// Control steps a mid-sequence start lets its placed boxes settle (the arm is put
    /// back afterwards).
    pub settle_steps: usize,
    /// Level-1 targets over the other box's actual x instead of the slot's (a departure
    /// from the authors: see [`PickPlace::target`]).
    pub level1_over_box: bool,
    /// The stall rule: truncate an episode after this many control steps in which the
    /// stage did not advance (a later stage of the current drop, or a completed drop);
    /// 0 never does (the authors' episodes run to the horizon). A departure from the
    /// authors, for more release attempts per iteration: see README, 8-Pickup&Place.
    pub stall_steps: usize,
}

impl Default for PickPlaceConfig {
    fn default() -> Self {
        Self {
            horizon: 1536,
            sim: SimConfig {
                dt: 0.005,
                substeps: 2,
                solver_iterations: 4,
                contact_frequency: 100.0,
                contact_damping_ratio: 1.0,
                contact_skin: 0.0,
                mass_matrix_per_step: false,
                ..SimConfig::default()
            },
            joint_noise: 0.05,
            box_noise: 0.01,
            start_drop: StartDrop::First,
            settle_steps: 10,
            level1_over_box: false,
            stall_steps: 0,
        }
    }
}

impl PickPlaceConfig {
    /// Checks every field's range (the key and range are in the error).
    pub fn validate(&self) -> Result<(), InvalidValue> {
        check::in_range("horizon", self.horizon, 1, super::MAX_HORIZON)?;
        self.sim.validate().map_err(|e| e.within("sim"))?;
        check::in_range("joint_noise", self.joint_noise, 0.0, 1.0)?;
        check::in_range("box_noise", self.box_noise, 0.0, 0.1)?;
        check::in_range("stall_steps", self.stall_steps, 0, super::MAX_HORIZON)
    }
}

/// Names of the pick-and-place task's reward terms, in `Info::reward_terms` order.
pub const REWARD_TERMS: [&str; 1] = ["potential"];
const SCHEMES: [LabelScheme; 3] = LabelScheme::PICK_PLACE;
/// Observation length.
pub const OBSERVATION_DIM: usize = 81;
/// One-hot entries per box stage: the six stages and "not the current box".
const STAGE_SLOTS: usize = NUM_STAGES + 1;

/// Where the task is: the drops left and the stage of the current one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct Progress {
    /// Index of the current drop in the task (all done when it equals the drop count).
    next: usize,
    /// Stage of the current drop's box (meaningless when done).
    stage: usize,
}

/// The pick-and-place environment.
pub struct PickPlace {
    config: PickPlaceConfig,
    task: PickPlaceTask,
    stacker: Stacker,
    spec: EnvSpec,
    progress: Progress,
    potential: f32,
    steps: usize,
    /// The step at which the stage last advanced (or the episode started).
    advanced_at: usize,
}

impl PickPlace {
    /// Task `task` with the arm upright and the boxes at their starts.
    pub fn new(task: PickPlaceTask, config: PickPlaceConfig) -> Self {
        let stacker = Stacker::new(&config.sim);
        let layout = layout(&[
            ("arm_angles_sin_cos", 16),
            ("arm_velocities", 8),
            ("touch", 5),
            ("hand_pose", 4),
            ("box_poses", 4 * NUM_BOXES),
            ("box_velocities", 3 * NUM_BOXES),
            ("box_targets", 2 * NUM_BOXES),
            ("relative_vectors", 6 * NUM_BOXES + 2),
            ("box_stages", STAGE_SLOTS * NUM_BOXES),
            ("current_box", NUM_BOXES),
        ]);
        debug_assert_eq!(
            layout.last().map(|r| r.start + r.len),
            Some(OBSERVATION_DIM)
        );
        let spec = EnvSpec {
            observation_layout: layout,
            action_dim: ACTION_DIM,
            reward_terms: &REWARD_TERMS,
            horizon: config.horizon,
            label_schemes: &SCHEMES,
        };
        let mut env = Self {
            config,
            task,
            stacker,
            spec,
            progress: Progress { next: 0, stage: 0 },
            potential: 0.0,
            steps: 0,
            advanced_at: 0,
        };
        env.update_progress();
        env
    }

    /// The task.
    pub fn task(&self) -> PickPlaceTask {
        self.task
    }

    /// The arm, the boxes and their Rapier world.
    pub fn stacker(&self) -> &Stacker {
        &self.stacker
    }

    /// Mutable access to the world (to pose it in tests; call
    /// [`PickPlace::update_progress`] after teleporting).
    pub fn stacker_mut(&mut self) -> &mut Stacker {
        &mut self.stacker
    }

    /// The configuration.
    pub fn config(&self) -> &PickPlaceConfig {
        &self.config
    }

    /// The current drop, `None` when the task is done.
    pub fn current_drop(&self) -> Option<Drop> {
        self.task.drops().get(self.progress.next).copied()
    }

    /// How many drops are complete.
    pub fn drops_done(&self) -> usize {
        self.progress.next
    }

    /// The current box's stage, `None` when the task is done.
    pub fn stage(&self) -> Option<Stage> {
        self.current_drop().map(|_| Stage::ALL[self.progress.stage])
    }

    /// The stage potential of the current state (0 when the task is done).
    pub fn potential(&self) -> f32 {
        self.potential
    }

    /// The geometry the stage rules read for `drop`.
    pub fn geometry(&self, drop: Drop) -> Geometry {
        Geometry {
            grasp: self.stacker.grasp_site(),
            tips: self.stacker.tip_positions(),
            box_position: self.stacker.box_position(drop.box_index),
            target: self.target(drop),
        }
    }

    /// The target of `drop` now (m): [`target_position`] of its slot and level, or, for a
    /// level-1 drop with [`PickPlaceConfig::level1_over_box`], over the other box's actual
    /// x (within 1.5 box sizes of the slot, the tolerance its own drop was accepted with).
    pub fn target(&self, drop: Drop) -> [f32; 2] {
        let t = target_position(drop.slot, drop.level);
        if drop.level == 0 || !self.config.level1_over_box {
            return t;
        }
        let x = self.stacker.box_position(1 - drop.box_index)[0];
        let tolerance = 1.5 * BOX_HALF;
        [x.clamp(t[0] - tolerance, t[0] + tolerance), t[1]]
    }

    /// Starts the task at drop `start` (clamped to the last drop): the boxes of the drops
    /// before it are placed at those drops' targets and settled, the arm keeps its pose,
    /// and the step counter restarts.
    pub fn start_at(&mut self, start: usize) {
        let drops = self.task.drops();
        let start = start.min(drops.len() - 1);
        if start > 0 {
            let mut positions: [[f32; 2]; NUM_BOXES] =
                std::array::from_fn(|b| self.stacker.box_position(b));
            for d in &drops[..start] {
                positions[d.box_index] = target_position(d.slot, d.level);
            }
            self.stacker
                .place_boxes(&positions, self.config.settle_steps);
        }
        self.progress = Progress {
            next: start,
            stage: 0,
        };
        (self.steps, self.advanced_at) = (0, 0);
        self.update_progress();
    }

    /// Recomputes the stage from the geometry, completing drops (possibly several) whose
    /// boxes rest released on their targets, and the potential.
    pub fn update_progress(&mut self) {
        let drops = self.task.drops();
        while let Some(&drop) = drops.get(self.progress.next) {
            match self.geometry(drop).stage() {
                StageOutcome::Done => self.progress.next += 1,
                StageOutcome::In(stage) => {
                    self.progress.stage = stage.index();
                    let after = drops.len() - self.progress.next - 1;
                    self.potential = potential(&self.geometry(drop), stage, after);
                    return;
                }
            }
        }
        self.potential = 0.0;
    }

    /// The target of box `b`: that of its next remaining drop, or its own centre.
    fn box_target(&self, b: usize) -> [f32; 2] {
        self.task.drops()[self.progress.next..]
            .iter()
            .find(|d| d.box_index == b)
            .map_or(self.stacker.box_position(b), |d| self.target(*d))
    }

    fn observe(&self, obs: &mut [f32]) {
        let s = self.stacker.state();
        let mut o = 0;
        let mut put = |vals: &[f32]| {
            obs[o..o + vals.len()].copy_from_slice(vals);
            o += vals.len();
        };
        // URDF order → dm_control's order (finger, fingertip before thumb, thumbtip).
        const ORDER: [usize; 8] = [0, 1, 2, 3, 6, 7, 4, 5];
        for &k in &ORDER {
            put(&[s.q[k].sin(), s.q[k].cos()]);
        }
        for &k in &ORDER {
            put(&[s.qd[k]]);
        }
        put(&self.stacker.touch().map(f32::ln_1p));
        let (wrist, angle) = self.stacker.hand_pose();
        put(&[wrist[0], wrist[1], angle.sin(), angle.cos()]);
        for b in &s.boxes {
            put(&[b.position[0], b.position[1], b.angle.sin(), b.angle.cos()]);
        }
        for b in &s.boxes {
            put(&[b.velocity[0], b.velocity[1], b.angular_velocity]);
        }
        let targets: [[f32; 2]; NUM_BOXES] = std::array::from_fn(|b| self.box_target(b));
        for t in &targets {
            put(t);
        }
        let g = self.stacker.grasp_site();
        for (b, t) in s.boxes.iter().zip(&targets) {
            let p = b.position;
            put(&[g[0] - p[0], g[1] - p[1], t[0] - p[0], t[1] - p[1]]);
            put(&[g[0] - t[0], g[1] - t[1]]);
        }
        let (p0, p1) = (s.boxes[0].position, s.boxes[1].position);
        put(&[p0[0] - p1[0], p0[1] - p1[1]]);
        let current = self.current_drop().map(|d| d.box_index);
        for b in 0..NUM_BOXES {
            let mut onehot = [0.0; STAGE_SLOTS];
            onehot[if current == Some(b) {
                self.progress.stage
            } else {
                NUM_STAGES
            }] = 1.0;
            put(&onehot);
        }
        for b in 0..NUM_BOXES {
            put(&[if current == Some(b) { 1.0 } else { 0.0 }]);
        }
        debug_assert_eq!(o, OBSERVATION_DIM);
    }

    /// [`Env::step`] with its input checked: an action of the wrong length or with a
    /// non-finite entry is an error and leaves the environment untouched.
    pub fn try_step(&mut self, action: &[f32], obs: &mut [f32]) -> Result<Step, PickPlaceError> {
        check_action(action)?;
        Ok(self.step(action, obs))
    }
}

/// The arm's action dimension: root, shoulder, elbow, wrist, grasp.
pub const ACTION_DIM: usize = 5;

/// Checks that `action` has 5 finite entries (root, shoulder, elbow, wrist, grasp).
pub fn check_action(action: &[f32]) -> Result<(), PickPlaceError> {
    Ok(super::check_action(action, ACTION_DIM)?)
}

impl Env for PickPlace {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn labels(&self) -> Labels {
        let mut labels = Labels::default();
        // After success the last drop's box in its drop stage.
        let (b, stage) = match self.current_drop() {
            Some(d) => (d.box_index, self.progress.stage),
            None => (
                self.task.drops().last().map_or(0, |d| d.box_index),
                NUM_STAGES - 1,
            ),
        };
        labels.set_hard(LabelScheme::BoxStage, b * NUM_STAGES + stage);
        labels.set_hard(LabelScheme::Box, b);
        labels.set_hard(LabelScheme::Stage, stage);
        labels
    }

    fn reset(&mut self, seed: u64, obs: &mut [f32]) {
        let c = &self.config;
        self.stacker.reset(seed, c.joint_noise, c.box_noise);
        // Its own stream of the seed, so the reset noise is the same for every start.
        let start = match c.start_drop {
            StartDrop::First => 0,
            ref start => {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                rng.set_stream(1);
                start.sample(self.task.drops().len(), &mut rng)
            }
        };
        self.start_at(start);
        self.observe(obs);
    }

    /// Steps with `action` (5 entries; a wrong length or a non-finite entry ends the
    /// episode with [`Failure::NonFinite`], as a NaN in the simulation does; use
    /// [`PickPlace::try_step`] to get an error instead).
    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Step {
        let labels = self.labels();
        let fail = |obs: &mut [f32]| {
            obs.fill(0.0);
            Step {
                reward: 0.0,
                terminated: true,
                truncated: false,
                info: Info {
                    failure: Some(Failure::NonFinite),
                    labels,
                    ..Info::default()
                },
            }
        };
        if let Err(e) = check_action(action) {
            tracing::warn!(%e, "pick-and-place: bad action; ending the episode");
            return fail(obs);
        }
        self.stacker.step(action);
        self.steps += 1;
        if !self.stacker.is_finite() {
            tracing::warn!(
                step = self.steps,
                "pick-and-place simulation failed; ending the episode"
            );
            return fail(obs);
        }
        let (before, was) = (self.potential, self.progress.clone());
        self.update_progress();
        let reward = before - self.potential;
        let release = if was.stage != Stage::Drop.index() {
            None
        } else if self.progress.next > was.next {
            Some(true)
        } else if self.progress.stage < Stage::PickUp.index() {
            Some(false)
        } else {
            None
        };
        let success = self.current_drop().is_none();
        if (self.progress.next, self.progress.stage) > (was.next, was.stage) {
            self.advanced_at = self.steps;
        }
        let stall = self.config.stall_steps;
        let stalled = stall > 0 && self.steps - self.advanced_at >= stall;
        self.observe(obs);
        let g = self.stacker.grasp_site();
        let v = self.current_drop().map_or([0.0; 2], |d| {
            self.stacker.state().boxes[d.box_index].velocity
        });
        Step {
            reward,
            terminated: success,
            truncated: !success && (self.steps >= self.config.horizon || stalled),
            info: Info {
                success,
                failure: None,
                labels,
                position: [g[0], 0.0, g[1]],
                velocity: [v[0], 0.0, v[1]],
                path_distance: self.potential,
                reward_terms: [reward, 0.0, 0.0, 0.0],
                release,
            },
        }
    }

    fn save_state(&self) -> Vec<u8> {
        postcard::to_stdvec(&(
            self.stacker.save_state(),
            &self.progress,
            self.potential,
            self.steps,
            self.advanced_at,
        ))
        .expect("the world serializes")
    }

    /// Also reads the states saved before the stall rule existed (no `advanced_at`: the
    /// stage then counts as having advanced at the saved step).
    fn load_state(&mut self, bytes: &[u8]) -> Result<(), EnvStateError> {
        type Saved = (Vec<u8>, Progress, f32, usize);
        let (saved, advanced_at): (Saved, Option<usize>) =
            match postcard::from_bytes::<(Vec<u8>, Progress, f32, usize, usize)>(bytes) {
                Ok((w, p, v, s, a)) => ((w, p, v, s), Some(a)),
                Err(_) => (
                    postcard::from_bytes(bytes)
                        .map_err(|e| EnvStateError(format!("pick and place: {e}")))?,
                    None,
                ),
            };
        let (world, progress, potential, steps) = saved;
        if progress.next > self.task.drops().len() || progress.stage >= NUM_STAGES {
            return Err(EnvStateError(format!(
                "pick and place: drop {} stage {} does not fit {}",
                progress.next,
                progress.stage,
                self.task.name()
            )));
        }
        let advanced_at = advanced_at.unwrap_or(steps);
        if advanced_at > steps {
            return Err(EnvStateError(format!(
                "pick and place: the stage advanced at step {advanced_at}, after step {steps}"
            )));
        }
        self.stacker.load_state(&world)?;
        (self.progress, self.potential, self.steps) = (progress, potential, steps);
        self.advanced_at = advanced_at;
        Ok(())
    }

    fn shapes(&self) -> Vec<crate::sim::Shape> {
        crate::sim::body_shapes(self.stacker.world())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn states_saved_before_the_stall_rule_still_load_and_continue_the_same() {
        let task = PickPlaceTask::new(0).unwrap();
        let mut env = PickPlace::new(task, PickPlaceConfig::default());
        let mut obs = vec![0.0; OBSERVATION_DIM];
        env.reset(1, &mut obs);
        let action = [0.3, -0.2, 0.1, 0.0, 0.5];
        for _ in 0..20 {
            env.step(&action, &mut obs);
        }
        // The format of earlier versions: no `advanced_at`.
        let legacy = postcard::to_stdvec(&(
            env.stacker.save_state(),
            &env.progress,
            env.potential,
            env.steps,
        ))
        .unwrap();
        let mut old = PickPlace::new(task, PickPlaceConfig::default());
        old.load_state(&legacy).unwrap();
        assert_eq!((old.steps, old.advanced_at), (20, 20));
        let mut now = PickPlace::new(task, PickPlaceConfig::default());
        now.load_state(&env.save_state()).unwrap();
        let (mut a, mut b) = (obs.clone(), obs.clone());
        for _ in 0..20 {
            let (x, y) = (old.step(&action, &mut a), now.step(&action, &mut b));
            assert_eq!(x.reward.to_bits(), y.reward.to_bits());
            assert_eq!(a, b);
        }
        assert!(old.load_state(&legacy[..legacy.len() - 3]).is_err());
    }
}
