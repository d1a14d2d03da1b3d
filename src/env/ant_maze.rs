//! The ant maze: MuJoCo's ant (see [`super::ant`]) walking to the goal of a maze, as in the
//! paper and the authors' code (with the departures README's "Reproducing the paper" and
//! "Physics fidelity" list).
//!
//! | obs index | meaning | unit, frame |
//! |---|---|---|
//! | 0..R | lidar distances to the walls, ray k at angle 2πk/R from +x (R = `lidar.rays`, 4 by default: E, N, W, S) | m |
//! | R, R+1 | unit vector from the torso to the goal | world x, y |
//! | R+2 | torso height | m |
//! | R+3..R+7 | torso orientation quaternion w, x, y, z | world |
//! | R+7..R+15 | hinge angles hip_1, ankle_1, hip_2, ankle_2, hip_3, ankle_3, hip_4, ankle_4 | rad |
//! | R+15..R+18 | torso linear velocity | m/s, world |
//! | R+18..R+21 | torso angular velocity | rad/s, torso frame |
//! | R+21..R+29 | hinge rates, same order as the angles | rad/s |
//! | R+29..R+83 | contact wrench `[tx, ty, tz, fx, fy, fz]` of the torso, then thigh and shin of legs 1..4, each entry clipped to ±1 | N·m, N, world, torques about the ant's COM |
//!
//! Actions (8, Gymnasium's Ant order): hip_4, ankle_4, hip_1, ankle_1, hip_2, ankle_2,
//! hip_3, ankle_3; torque = 150 × clip(a, −1, 1) N·m.
//!
//! Reward terms: `progress` = 50 × decrease of the path distance to the goal; `control` =
//! −0.5‖a‖² (unclipped action); `contact` = −5e-4 × Σ clipped contact wrench²;
//! `termination` = −200 when the episode ends by a fall (torso z outside [0.2, 1.0]) or a
//! flip (torso z-axis pointing down). Success: path distance below the maze's success
//! radius (terminates). Truncation at `horizon` (2048) steps.

use serde::{Deserialize, Serialize};

use super::ant::AntBody;
use super::{
    goal_direction, layout, maze_labels, Env, EnvSpec, EnvStateError, Failure, Info, LabelScheme,
    Labels, Step, MAX_HORIZON, MAX_WEIGHT,
};
use crate::check::{self, InvalidValue};
use crate::maze::Maze;
use crate::sim::{Lidar, LidarConfig, SimConfig};

/// Parameters of the ant maze.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AntMazeConfig {
    /// Episode horizon (steps).
    pub horizon: usize,
    /// Physics timing and contacts.
    pub sim: SimConfig,
    /// Lidar layout.
    pub lidar: LidarConfig,
    /// Weight of the path-distance decrease [1/m].
    pub progress_weight: f32,
    /// Weight of the control cost ‖a‖².
    pub control_weight: f32,
    /// Weight of the contact cost Σ clip(wrench)².
    pub contact_weight: f32,
    /// Penalty when the episode ends by a fall or a flip.
    pub termination_penalty: f32,
    /// Healthy torso heights (m); outside them the episode ends (a fall or a jump).
    pub healthy_z: [f32; 2],
    /// Reset noise scale (Gymnasium Ant's 0.1).
    pub reset_noise: f32,
}

impl Default for AntMazeConfig {
    fn default() -> Self {
        Self {
            horizon: 2048,
            sim: SimConfig::default(),
            lidar: LidarConfig::default(),
            progress_weight: 50.0,
            control_weight: 0.5,
            contact_weight: 5e-4,
            termination_penalty: 200.0,
            healthy_z: [0.2, 1.0],
            reset_noise: 0.1,
        }
    }
}

impl AntMazeConfig {
    /// Checks every field's range (the key and range are in the error).
    pub fn validate(&self) -> Result<(), InvalidValue> {
        check::in_range("horizon", self.horizon, 1, MAX_HORIZON)?;
        self.sim.validate().map_err(|e| e.within("sim"))?;
        self.lidar.validate().map_err(|e| e.within("lidar"))?;
        check::in_range("progress_weight", self.progress_weight, 0.0, MAX_WEIGHT)?;
        check::in_range("control_weight", self.control_weight, 0.0, MAX_WEIGHT)?;
        check::in_range("contact_weight", self.contact_weight, 0.0, MAX_WEIGHT)?;
        check::in_range(
            "termination_penalty",
            self.termination_penalty,
            0.0,
            MAX_WEIGHT,
        )?;
        let [low, high] = self.healthy_z;
        check::in_range("healthy_z[0]", low, 0.0, 10.0)?;
        if !(high > low && high <= 10.0) {
            let expected = format!("a height in ({low}, 10] (above healthy_z[0])");
            return Err(InvalidValue::new("healthy_z[1]", expected, high));
        }
        check::in_range("reset_noise", self.reset_noise, 0.0, 1.0)
    }
}

/// Names of the ant maze's reward terms, in `Info::reward_terms` order.
pub const REWARD_TERMS: [&str; 4] = ["progress", "control", "contact", "termination"];
const SCHEMES: [LabelScheme; 5] = LabelScheme::MAZE;
/// Number of ant bodies whose contact wrench is observed.
const CONTACT_BODIES: usize = 9;
/// How far outside the maze's bounds (or below the floor) the torso may go before the
/// state counts as thrown out of the world (m).
const WORLD_MARGIN: f32 = 50.0;

/// The ant-maze environment.
pub struct AntMaze {
    config: AntMazeConfig,
    maze: Maze,
    ant: AntBody,
    lidar: Lidar,
    spec: EnvSpec,
    distance: f32,
    steps: usize,
}

impl AntMaze {
    /// The ant at the start of `maze`.
    pub fn new(maze: Maze, config: AntMazeConfig) -> Self {
        let ant = AntBody::new(&config.sim, maze.walls(), maze.start());
        let lidar = Lidar::new(&config.lidar);
        let layout = layout(&[
            ("lidar", lidar.len()),
            ("goal_direction", 2),
            ("torso_height", 1),
            ("torso_quaternion", 4),
            ("joint_angles", 8),
            ("torso_linear_velocity", 3),
            ("torso_angular_velocity", 3),
            ("joint_velocities", 8),
            ("contact_forces", CONTACT_BODIES * 6),
        ]);
        let distance = maze.path_distance(maze.start());
        let spec = EnvSpec {
            observation_layout: layout,
            action_dim: 8,
            reward_terms: &REWARD_TERMS,
            horizon: config.horizon,
            label_schemes: &SCHEMES,
        };
        Self {
            config,
            maze,
            ant,
            lidar,
            spec,
            distance,
            steps: 0,
        }
    }

    /// The maze.
    pub fn maze(&self) -> &Maze {
        &self.maze
    }

    /// The ant and its Rapier world.
    pub fn ant(&self) -> &AntBody {
        &self.ant
    }

    /// The ant, to put it in a chosen state (a scripted start, a test); the path distance
    /// of the progress reward and the step count stay as they are.
    pub fn ant_mut(&mut self) -> &mut AntBody {
        &mut self.ant
    }

    /// The configuration.
    pub fn config(&self) -> &AntMazeConfig {
        &self.config
    }

    fn observe(&self, obs: &mut [f32]) {
        let s = self.ant.state();
        let r = self.lidar.len();
        let xy = [s.position.x, s.position.y];
        let q = s.rotation;
        let yaw = (2.0 * (q.w * q.z + q.x * q.y)).atan2(1.0 - 2.0 * (q.y * q.y + q.z * q.z));
        self.lidar.scan(self.ant.world(), xy, yaw, &mut obs[..r]);
        let [gx, gy] = goal_direction(&self.maze, xy);
        let w_local = q.inverse() * s.angvel;
        let mut o = r;
        let mut put = |vals: &[f32]| {
            obs[o..o + vals.len()].copy_from_slice(vals);
            o += vals.len();
        };
        put(&[gx, gy, s.position.z, q.w, q.x, q.y, q.z]);
        put(&s.q);
        put(&[
            s.linvel.x, s.linvel.y, s.linvel.z, w_local.x, w_local.y, w_local.z,
        ]);
        put(&s.qd);
        for w in self.ant.contact_forces() {
            put(&w.map(|x| x.clamp(-1.0, 1.0)));
        }
        debug_assert_eq!(o, obs.len());
    }
}

impl Env for AntMaze {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn labels(&self) -> Labels {
        let s = self.ant.state();
        maze_labels(
            &self.maze,
            [s.position.x, s.position.y],
            [s.linvel.x, s.linvel.y],
        )
    }

    fn reset(&mut self, seed: u64, obs: &mut [f32]) {
        self.ant.reset(seed, self.config.reset_noise);
        let p = self.ant.state().position;
        self.distance = self.maze.path_distance([p.x, p.y]);
        self.steps = 0;
        self.observe(obs);
    }

    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Step {
        let labels = self.labels();
        self.ant.step(action);
        self.steps += 1;
        let s = self.ant.state();
        let b = self.maze.bounds();
        let failure = if !self.ant.is_finite() {
            Some(Failure::NonFinite)
        } else if s.position.x < b.min[0] - WORLD_MARGIN
            || s.position.x > b.max[0] + WORLD_MARGIN
            || s.position.y < b.min[1] - WORLD_MARGIN
            || s.position.y > b.max[1] + WORLD_MARGIN
            || s.position.z < -1.0
        {
            Some(Failure::OutOfWorld)
        } else {
            None
        };
        if let Some(f) = failure {
            tracing::warn!(
                ?f,
                step = self.steps,
                "ant simulation failed; ending the episode"
            );
            obs.fill(0.0);
            return Step {
                reward: 0.0,
                terminated: true,
                truncated: false,
                info: Info {
                    failure: Some(f),
                    labels,
                    ..Info::default()
                },
            };
        }
        let c = &self.config;
        let distance = self.maze.path_distance([s.position.x, s.position.y]);
        let progress = c.progress_weight * (self.distance - distance);
        self.distance = distance;
        let control = -c.control_weight * action.iter().map(|a| a * a).sum::<f32>();
        let contact = -c.contact_weight
            * self
                .ant
                .contact_forces()
                .iter()
                .flatten()
                .map(|x| x.clamp(-1.0, 1.0).powi(2))
                .sum::<f32>();
        let success = distance < self.maze.success_radius();
        let fallen = s.position.z < c.healthy_z[0] || s.position.z > c.healthy_z[1];
        let flipped = (s.rotation * rapier3d::math::Vector::Z).z < 0.0;
        let ended_badly = !success && (fallen || flipped);
        let termination = if ended_badly {
            -c.termination_penalty
        } else {
            0.0
        };
        self.observe(obs);
        Step {
            reward: progress + control + contact + termination,
            terminated: success || ended_badly,
            truncated: !(success || ended_badly) && self.steps >= c.horizon,
            info: Info {
                success,
                failure: None,
                labels,
                position: s.position.into(),
                velocity: s.linvel.into(),
                path_distance: distance,
                reward_terms: [progress, control, contact, termination],
                release: None,
            },
        }
    }

    fn save_state(&self) -> Vec<u8> {
        postcard::to_stdvec(&(self.ant.save_state(), self.distance, self.steps))
            .expect("the world serializes")
    }

    fn load_state(&mut self, bytes: &[u8]) -> Result<(), EnvStateError> {
        let (ant, distance, steps): (Vec<u8>, f32, usize) =
            postcard::from_bytes(bytes).map_err(|e| EnvStateError(format!("ant maze: {e}")))?;
        self.ant.load_state(&ant)?;
        (self.distance, self.steps) = (distance, steps);
        Ok(())
    }

    fn shapes(&self) -> Vec<crate::sim::Shape> {
        crate::sim::body_shapes(self.ant.world())
    }
}
