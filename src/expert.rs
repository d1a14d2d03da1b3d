//! A scripted expert for 8-Pickup&Place: inverse kinematics on the planar arm plus a small
//! state machine over the stages. It proves that the simulation can grasp, carry, stack and
//! release, and gives a demonstration policy (`mphrl expert`).
//!
//! The arm is commanded in joint space: [`arm_ik`] turns a grasp-site position and a hand
//! angle into the four arm angles, and [`JointPd`] turns target angles into actions
//! (torque / gear, clipped to ±1). Each phase of [`Expert`] sets a grasp-site target and a
//! gripper command; it moves on when the target is reached (or the gripper has had time to
//! close or open).

use std::f32::consts::PI;

use crate::env::pick_place::{Drop, PickPlace, PickPlaceConfig, PickPlaceTask};
use crate::env::stacker::{Stacker, BOX_HALF, BOX_MASS};
use crate::env::stage::Stage;
use crate::env::{Env, Step};
use crate::robot::stacker::{GRASP_SITE, LINK_LENGTHS, ROOT_POSITION};

/// The hand angle (rad, about −y from +z) that points the hand straight down.
pub const HAND_DOWN: f32 = PI;

/// Unit vector `[x, z]` of a link at angle `phi` (rad, about −y from +z).
fn direction(phi: f32) -> [f32; 2] {
    [-phi.sin(), phi.cos()]
}

/// `a` wrapped into (−π, π].
pub fn wrap_angle(a: f32) -> f32 {
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    if w <= -PI {
        w + 2.0 * PI
    } else {
        w
    }
}

/// The grasp-site position `[x, z]` (m) and hand angle (rad) of the arm angles `q`
/// (root, shoulder, elbow, wrist; rad).
pub fn arm_fk(q: &[f32; 4]) -> ([f32; 2], f32) {
    let [mut x, mut z] = [ROOT_POSITION[0], ROOT_POSITION[2]];
    let mut phi = 0.0;
    for (k, &qk) in q.iter().enumerate() {
        phi += qk;
        let length = if k < 3 { LINK_LENGTHS[k] } else { GRASP_SITE };
        let [dx, dz] = direction(phi);
        x += length * dx;
        z += length * dz;
    }
    ([x, z], phi)
}

/// Arm angles (root, shoulder, elbow, wrist; rad, each wrapped into (−π, π]) that put the
/// grasp site at `grasp` (`[x, z]`, m) with the hand at angle `hand` (rad). The lower arm is
/// kept parallel to the hand when it can be, and tilted by up to 0.9 rad when the target is
/// too far for that; the shoulder always bends toward +x (one elbow branch).
/// `None` if the target is out of reach or needs a joint beyond its limit.
pub fn arm_ik(grasp: [f32; 2], hand: f32) -> Option<[f32; 4]> {
    let [l1, l2, l3] = LINK_LENGTHS;
    let d4 = direction(hand);
    let wrist = [grasp[0] - GRASP_SITE * d4[0], grasp[1] - GRASP_SITE * d4[1]];
    let root = [ROOT_POSITION[0], ROOT_POSITION[2]];
    let tilts = [
        0.0, 0.15, -0.15, 0.3, -0.3, 0.45, -0.45, 0.6, -0.6, 0.9, -0.9,
    ];
    for tilt in tilts {
        let phi3 = hand + tilt;
        let d3 = direction(phi3);
        let elbow = [wrist[0] - l3 * d3[0], wrist[1] - l3 * d3[1]];
        let (dx, dz) = (elbow[0] - root[0], elbow[1] - root[1]);
        let d = (dx * dx + dz * dz).sqrt();
        if d > 0.98 * (l1 + l2) || d < (l1 - l2).abs() + 1e-3 {
            continue;
        }
        let psi = (-dx).atan2(dz);
        let alpha = ((l1 * l1 + d * d - l2 * l2) / (2.0 * l1 * d))
            .clamp(-1.0, 1.0)
            .acos();
        // One elbow branch everywhere (the shoulder bends toward +x), so that a continuous
        // path of targets gives continuous angles.
        let phi1 = psi + alpha;
        let d1 = direction(phi1);
        let s = [root[0] + l1 * d1[0], root[1] + l1 * d1[1]];
        let phi2 = (-(elbow[0] - s[0])).atan2(elbow[1] - s[1]);
        let q = [
            wrap_angle(phi1),
            wrap_angle(phi2 - phi1),
            wrap_angle(phi3 - phi2),
            wrap_angle(hand - phi3),
        ];
        if within_limits(&q) {
            return Some(q);
        }
    }
    None
}

/// Whether shoulder, elbow and wrist are inside their limits with a 0.05 rad margin.
fn within_limits(q: &[f32; 4]) -> bool {
    let m = 0.05;
    q[1].abs() < 2.792527 - m && q[2].abs() < 2.792527 - m && q[3].abs() < 2.443461 - m
}

/// A joint-space PD controller with an integral term for the four arm joints: action
/// `clip((kp·e + ki·∫e − kd·q̇) / gear, −1, 1)` with `e` the wrapped angle error.
#[derive(Clone, Debug, PartialEq)]
pub struct JointPd {
    /// Proportional gains (N·m/rad).
    pub kp: [f32; 4],
    /// Derivative gains (N·m·s/rad), on top of the joints' own damping.
    pub kd: [f32; 4],
    /// Integral gains (N·m/(rad·s)).
    pub ki: [f32; 4],
    /// Actuator gears (N·m per unit action).
    pub gear: [f32; 4],
    integral: [f32; 4],
}

impl Default for JointPd {
    fn default() -> Self {
        Self {
            kp: [60.0, 40.0, 20.0, 6.0],
            kd: [1.0, 0.6, 0.3, 0.05],
            ki: [40.0, 30.0, 15.0, 4.0],
            gear: [12.0, 8.0, 4.0, 2.0],
            integral: [0.0; 4],
        }
    }
}

impl JointPd {
    /// The four arm actions toward `target` from angles `q` and rates `qd` (rad, rad/s),
    /// with `feedforward` torques (N·m, e.g. [`gravity_torques`]) added, advancing the
    /// integral by `dt` (s).
    pub fn act(
        &mut self,
        target: &[f32; 4],
        q: &[f32],
        qd: &[f32],
        feedforward: &[f32; 4],
        dt: f32,
    ) -> [f32; 4] {
        let mut u = [0.0; 4];
        for k in 0..4 {
            // Only the root is unlimited: the others must not be driven the long way round.
            let e = if k == 0 {
                wrap_angle(target[k] - q[k])
            } else {
                target[k] - q[k]
            };
            self.integral[k] = (self.integral[k] + e * dt).clamp(-0.05, 0.05);
            let torque = feedforward[k] + self.kp[k] * e + self.ki[k] * self.integral[k]
                - self.kd[k] * qd[k];
            u[k] = (torque / self.gear[k]).clamp(-1.0, 1.0);
        }
        u
    }

    /// Clears the integral.
    pub fn reset(&mut self) {
        self.integral = [0.0; 4];
    }
}

/// Joint torques (N·m) that hold the four arm joints against gravity: for joint k, the
/// weight of every body beyond it times its horizontal lever arm, plus a `payload` (kg) at
/// the grasp site (a held box).
pub fn gravity_torques(stacker: &Stacker, payload: f32) -> [f32; 4] {
    let p = &stacker.world().physics;
    let g = -p.gravity.z;
    let bodies = &stacker.robot().bodies;
    let grasp = stacker.grasp_site();
    let mut tau = [0.0; 4];
    for (k, t) in tau.iter_mut().enumerate() {
        // bodies[0] is the fixed base; joint k moves bodies[k + 1] and everything after.
        let joint_x = p.bodies[bodies[k + 1].handle].translation().x;
        let mut sum = payload * g * (grasp[0] - joint_x);
        for b in &bodies[k + 1..] {
            let rb = &p.bodies[b.handle];
            sum += rb.mass() * g * (rb.center_of_mass().x - joint_x);
        }
        *t = sum;
    }
    tau
}

/// Height of the grasp site while travelling between the two sides (m): a held box hangs
/// 0.03-0.04 m lower, clear of the walls (0.055 m) and of a box on the table (0.044 m), and
/// inside the carry band of table and stacked targets.
pub const TRAVEL_HEIGHT: f32 = 0.15;
/// Grasp-site height above a box centre when the fingers close on it (m): the fingertips are
/// then level with the box centre, and clear of the table.
pub const GRASP_HEIGHT: f32 = 0.03;
/// Speed of the commanded grasp-site path while travelling (m/s).
pub const SPEED: f32 = 0.5;
/// Speed of the commanded grasp-site path while going down to a box or a target (m/s).
pub const SLOW_SPEED: f32 = 0.2;
/// Height above a box or target centre where the hand settles before going down (m).
const APPROACH_HEIGHT: f32 = 0.1;
/// Control steps given to the gripper to close or open.
pub const GRIP_STEPS: usize = 25;
/// The grasp-site position where the expert starts from the upright arm (m).
const HOME: [f32; 2] = [0.0, 0.25];
/// Control steps of the joint-space move from the start pose to [`HOME`].
const HOME_STEPS: usize = 60;

/// What the expert is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Joint-space move from the start pose to the hand-down home pose.
    Home,
    /// Up to travel height, then above the box.
    ToBox,
    /// Settling right above the box.
    AboveBox,
    /// Down around the box, fingers open.
    Descend,
    /// Closing the fingers.
    Close,
    /// Up to travel height with the box.
    Lift,
    /// Above the target.
    Transport,
    /// Settling right above the target.
    AboveTarget,
    /// Down until the box rests on its target.
    Lower,
    /// Opening the fingers.
    Open,
    /// Up and away from the released box.
    Retreat,
}

/// The scripted expert: a state machine over the phases of each drop, commanding a
/// grasp-site path through [`arm_ik`] and [`JointPd`].
#[derive(Clone, Debug)]
pub struct Expert {
    pd: JointPd,
    phase: Phase,
    /// Steps spent in the phase.
    steps: usize,
    /// The phase's goal for the grasp site (m).
    goal: [f32; 2],
    /// The commanded grasp-site position, moving toward `goal` at [`SPEED`] (m).
    commanded: [f32; 2],
    /// Joint angles at the start (for the home move).
    start: [f32; 4],
    dt: f32,
}

/// The expert in [`crate::env::releases::record_releases`]: a new one for every episode.
impl crate::env::releases::Controller for Expert {
    fn reset(&mut self, env: &PickPlace, _seed: u64) {
        *self = Expert::new(env);
    }
    fn act(&mut self, env: &PickPlace, _obs: &[f32], action: &mut [f32]) {
        action.copy_from_slice(&Expert::act(self, env));
    }
}

/// The expert, except that it opens the hand as soon as its box reaches the drop stage
/// (the grasp site within 1.5 box sizes of the point 3 box sizes above the target): how the
/// trained agents let go (`mphrl releases --early-release`).
pub struct EarlyRelease(pub Expert);

impl crate::env::releases::Controller for EarlyRelease {
    fn reset(&mut self, env: &PickPlace, seed: u64) {
        self.0.reset(env, seed);
    }
    fn act(&mut self, env: &PickPlace, obs: &[f32], action: &mut [f32]) {
        crate::env::releases::Controller::act(&mut self.0, env, obs, action);
        if env.stage() == Some(Stage::Drop) {
            action[4] = -1.0;
        }
    }
}

impl Expert {
    /// An expert for `env` in its current (start) state.
    pub fn new(env: &PickPlace) -> Self {
        let q = env.stacker().state().q;
        Self {
            pd: JointPd::default(),
            phase: Phase::Home,
            steps: 0,
            goal: HOME,
            commanded: HOME,
            start: [q[0], q[1], q[2], q[3]],
            dt: env.config().sim.env_dt(),
        }
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    fn enter(&mut self, phase: Phase, goal: [f32; 2]) {
        self.phase = phase;
        self.steps = 0;
        self.goal = goal;
    }

    /// The next phase and its goal once the current one is finished, for drop `drop`.
    fn next(&mut self, env: &PickPlace, drop: Drop) {
        let b = env.stacker().box_position(drop.box_index);
        let t = env.target(drop);
        let g = env.stacker().grasp_site();
        let (phase, goal) = match self.phase {
            Phase::Home | Phase::Retreat => (Phase::ToBox, [b[0], TRAVEL_HEIGHT]),
            Phase::ToBox => (Phase::AboveBox, [b[0], b[1] + APPROACH_HEIGHT]),
            Phase::AboveBox => (Phase::Descend, [b[0], b[1] + GRASP_HEIGHT]),
            Phase::Descend => (Phase::Close, self.goal),
            Phase::Close => (Phase::Lift, [self.goal[0], TRAVEL_HEIGHT]),
            // A missed grasp (the box stayed behind): open, go up and try again.
            Phase::Lift if (g[0] - b[0]).hypot(g[1] - b[1]) > 3.0 * BOX_HALF => {
                (Phase::Open, self.goal)
            }
            Phase::Lift => (Phase::Transport, [t[0], TRAVEL_HEIGHT]),
            Phase::Transport => (Phase::AboveTarget, [t[0], t[1] + APPROACH_HEIGHT]),
            Phase::AboveTarget => (Phase::Lower, [t[0], t[1] + GRASP_HEIGHT - 0.005]),
            Phase::Lower => (Phase::Open, self.goal),
            // Straight up: the drop may already count as done, and `t` be the next one's.
            Phase::Open => (Phase::Retreat, [self.goal[0], TRAVEL_HEIGHT]),
        };
        self.enter(phase, goal);
    }

    /// Whether the phase is finished.
    fn finished(&self, env: &PickPlace) -> bool {
        match self.phase {
            Phase::Home => self.steps >= HOME_STEPS + 10,
            Phase::Close | Phase::Open => self.steps >= GRIP_STEPS,
            // Settle to 3 mm so that the open fingers go down clear of the box and walls.
            Phase::AboveBox | Phase::AboveTarget => {
                let g = env.stacker().grasp_site();
                let close = (g[0] - self.goal[0]).hypot(g[1] - self.goal[1]) < 0.003;
                self.commanded == self.goal && (close || self.steps > 60)
            }
            _ => {
                let g = env.stacker().grasp_site();
                let reached = self.commanded == self.goal;
                let close = (g[0] - self.goal[0]).hypot(g[1] - self.goal[1]) < 0.008;
                reached && (close || self.steps > 150)
            }
        }
    }

    /// The action (5 values) for the current state of `env`.
    pub fn act(&mut self, env: &PickPlace) -> [f32; 5] {
        if let Some(drop) = env.current_drop() {
            if self.finished(env) {
                self.next(env, drop);
            }
        } else if self.phase != Phase::Retreat {
            // The task is done: move away from the last box.
            let g = env.stacker().grasp_site();
            self.enter(Phase::Retreat, [g[0], TRAVEL_HEIGHT]);
        }
        self.steps += 1;
        let s = env.stacker().state();
        let holding = matches!(
            self.phase,
            Phase::Close | Phase::Lift | Phase::Transport | Phase::AboveTarget | Phase::Lower
        );
        let target = if self.phase == Phase::Home {
            let home = arm_ik(HOME, HAND_DOWN).expect("the home pose is reachable");
            let f = (self.steps as f32 / HOME_STEPS as f32).min(1.0);
            std::array::from_fn(|k| self.start[k] + f * (home[k] - self.start[k]))
        } else {
            let (dx, dz) = (
                self.goal[0] - self.commanded[0],
                self.goal[1] - self.commanded[1],
            );
            let d = dx.hypot(dz);
            let speed = match self.phase {
                Phase::Descend | Phase::Lower | Phase::AboveBox | Phase::AboveTarget => SLOW_SPEED,
                _ => SPEED,
            };
            let step = speed * self.dt;
            self.commanded = if d <= step {
                self.goal
            } else {
                [
                    self.commanded[0] + dx / d * step,
                    self.commanded[1] + dz / d * step,
                ]
            };
            arm_ik(self.commanded, HAND_DOWN).unwrap_or(self.start)
        };
        let payload = if holding { BOX_MASS } else { 0.0 };
        let ff = gravity_torques(env.stacker(), payload);
        let u = self.pd.act(&target, &s.q, &s.qd, &ff, self.dt);
        let grip = if holding { 1.0 } else { -1.0 };
        [u[0], u[1], u[2], u[3], grip]
    }
}

/// The result of an expert run.
#[derive(Clone, Debug, PartialEq)]
pub struct ExpertRun {
    /// Whether every drop was done within the horizon.
    pub success: bool,
    /// Control steps taken (to success, or the horizon).
    pub steps: usize,
    /// Sum of rewards.
    pub episode_return: f32,
    /// The (drop index, stage) pairs in the order they were first seen.
    pub stages: Vec<(usize, Stage)>,
}

/// Runs the expert on `task` from the start state drawn from `seed`; `on_step` sees the
/// environment after each step, the action and the step.
pub fn run_expert(
    task: PickPlaceTask,
    config: &PickPlaceConfig,
    seed: u64,
    mut on_step: impl FnMut(&PickPlace, &[f32; 5], &Step),
) -> ExpertRun {
    let mut env = PickPlace::new(task, config.clone());
    let mut obs = vec![0.0; env.observation_dim()];
    env.reset(seed, &mut obs);
    let mut expert = Expert::new(&env);
    let mut run = ExpertRun {
        success: false,
        steps: 0,
        episode_return: 0.0,
        stages: Vec::new(),
    };
    let note = |env: &PickPlace, stages: &mut Vec<(usize, Stage)>| {
        if let Some(stage) = env.stage() {
            let key = (env.drops_done(), stage);
            if !stages.contains(&key) {
                stages.push(key);
            }
        }
    };
    note(&env, &mut run.stages);
    loop {
        let action = expert.act(&env);
        let step = env.step(&action, &mut obs);
        run.steps += 1;
        run.episode_return += step.reward;
        note(&env, &mut run.stages);
        on_step(&env, &action, &step);
        if step.terminated || step.truncated {
            run.success = step.info.success;
            return run;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ik_then_fk_returns_the_target() {
        for &(x, z) in &[
            (0.11, 0.022),
            (-0.23, 0.066),
            (0.23, 0.2),
            (-0.11, 0.15),
            (0.0, 0.1),
        ] {
            let q = arm_ik([x, z], HAND_DOWN).expect("reachable");
            let ([gx, gz], phi) = arm_fk(&q);
            assert!(
                (gx - x).abs() < 1e-4 && (gz - z).abs() < 1e-4,
                "{x} {z}: {gx} {gz}"
            );
            assert!(wrap_angle(phi - HAND_DOWN).abs() < 1e-4);
        }
        assert!(arm_ik([0.6, 0.0], HAND_DOWN).is_none(), "beyond 0.515 m");
    }

    #[test]
    fn wrap_angle_stays_in_the_half_open_interval() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-5);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-5);
        assert!((wrap_angle(0.5) - 0.5).abs() < 1e-6);
        assert!((wrap_angle(-7.0) - (-7.0 + 2.0 * PI)).abs() < 1e-5);
    }
}
