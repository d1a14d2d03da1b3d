//! A point mass in the maze: the same mazes, rewards, labels and lidar as the ant maze,
//! with a 2-D force instead of the ant. It is not in the paper; it runs the whole MPHRL
//! pipeline much faster, so tests and quick experiments can show decomposition and
//! transfer in minutes.
//!
//! Dynamics: a disc of radius `radius` and mass `mass` on the floor, pushed by the force
//! `max_force · clip(a, −1, 1)` (N) against viscous damping `damping` (N·s/m) (top speed
//! max_force/damping), integrated with semi-implicit Euler in `substeps` steps of `dt`,
//! stopped by the walls (axis by axis, so it slides along them).
//!
//! | obs index | meaning | unit |
//! |---|---|---|
//! | 0..R | lidar distances to the walls, ray k at angle 2πk/R from +x (R = `lidar.rays`, 4 by default: E, N, W, S) | m |
//! | R, R+1 | unit vector from the mass to the goal (world x, y) | – |
//! | R+2, R+3 | position x, y relative to the start (only with `observe_position`) | m |
//! | R+4, R+5 (R+2, R+3 without position) | velocity x, y | m/s |
//!
//! | action index | meaning | unit |
//! |---|---|---|
//! | 0, 1 | force along world x, y, as a fraction of `max_force` (clipped to ±1) | – |
//!
//! Reward terms: `progress` = 50 × decrease of the path distance to the goal; `control` =
//! −0.5‖a‖² (unclipped action). The episode terminates on success (path distance below
//! the maze's success radius) and is truncated at `horizon` steps.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::{
    goal_direction, layout, maze_labels, Env, EnvSpec, EnvStateError, Info, LabelScheme, Labels,
    Step, MAX_HORIZON, MAX_WEIGHT,
};
use crate::check::{self, InvalidValue};
use crate::maze::{Maze, WallBox};
use crate::sim::{Lidar, LidarConfig, SimConfig, World};

/// Parameters of the point-mass maze.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PointMazeConfig {
    /// Episode horizon (steps).
    pub horizon: usize,
    /// Mass (kg).
    pub mass: f32,
    /// Radius of the disc (m) (the ant torso's).
    pub radius: f32,
    /// Force at |a| = 1 (N).
    pub max_force: f32,
    /// Viscous damping (N·s/m).
    pub damping: f32,
    /// Integration step (s).
    pub dt: f32,
    /// Integration steps per env step.
    pub substeps: usize,
    /// Weight of the path-distance decrease [1/m].
    pub progress_weight: f32,
    /// Weight of the control cost ‖a‖².
    pub control_weight: f32,
    /// Reset noise: uniform ±this on the start position (m) and ±this on the velocity (m/s).
    pub reset_noise: f32,
    /// Lidar layout.
    pub lidar: LidarConfig,
    /// Observe the position relative to the start. The authors' ant observes no absolute
    /// position (lidar, goal direction and its own state), and with it the point mass's
    /// policy and gating controller can tell the corridors apart by where they are instead
    /// of by what the model primitives say.
    pub observe_position: bool,
}

impl Default for PointMazeConfig {
    fn default() -> Self {
        Self {
            horizon: 500,
            mass: 1.0,
            radius: 0.25,
            max_force: 5.0,
            damping: 2.5,
            dt: 0.01,
            substeps: 5,
            progress_weight: 50.0,
            control_weight: 0.5,
            reset_noise: 0.1,
            lidar: LidarConfig::default(),
            observe_position: true,
        }
    }
}

impl PointMazeConfig {
    /// Checks every field's range (the key and range are in the error).
    pub fn validate(&self) -> Result<(), InvalidValue> {
        check::in_range("horizon", self.horizon, 1, MAX_HORIZON)?;
        check::positive("mass", self.mass, 1e4)?;
        check::positive("radius", self.radius, 10.0)?;
        check::positive("max_force", self.max_force, 1e6)?;
        check::in_range("damping", self.damping, 0.0, 1e6)?;
        check::positive("dt", self.dt, 0.1)?;
        check::in_range("substeps", self.substeps, 1, 100)?;
        check::in_range("progress_weight", self.progress_weight, 0.0, MAX_WEIGHT)?;
        check::in_range("control_weight", self.control_weight, 0.0, MAX_WEIGHT)?;
        check::in_range("reset_noise", self.reset_noise, 0.0, 10.0)?;
        self.lidar.validate().map_err(|e| e.within("lidar"))
    }
}

/// Names of the point maze's reward terms, in `Info::reward_terms` order.
pub const REWARD_TERMS: [&str; 2] = ["progress", "control"];
const SCHEMES: [LabelScheme; 5] = LabelScheme::MAZE;

/// The point-mass maze environment.
pub struct PointMaze {
    config: PointMazeConfig,
    maze: Maze,
    /// Walls only, for the lidar's ray casts.
    world: World,
    lidar: Lidar,
    spec: EnvSpec,
    pos: [f32; 2],
    vel: [f32; 2],
    distance: f32,
    steps: usize,
}

impl PointMaze {
    /// The point mass in `maze`.
    pub fn new(maze: Maze, config: PointMazeConfig) -> Self {
        let mut world = World::new(&SimConfig::default());
        world.add_walls(maze.walls(), 1.0);
        world.refresh_collisions();
        let lidar = Lidar::new(&config.lidar);
        let mut parts = vec![("lidar", lidar.len()), ("goal_direction", 2)];
        if config.observe_position {
            parts.push(("position", 2));
        }
        parts.push(("velocity", 2));
        let spec = EnvSpec {
            observation_layout: layout(&parts),
            action_dim: 2,
            reward_terms: &REWARD_TERMS,
            horizon: config.horizon,
            label_schemes: &SCHEMES,
        };
        let start = maze.start();
        let distance = maze.path_distance(start);
        Self {
            config,
            maze,
            world,
            lidar,
            spec,
            pos: start,
            vel: [0.0; 2],
            distance,
            steps: 0,
        }
    }

    /// The maze.
    pub fn maze(&self) -> &Maze {
        &self.maze
    }

    /// The configuration.
    pub fn config(&self) -> &PointMazeConfig {
        &self.config
    }

    /// Current position (m, world xy).
    pub fn position(&self) -> [f32; 2] {
        self.pos
    }

    fn observe(&self, obs: &mut [f32]) {
        let r = self.lidar.len();
        self.lidar.scan(&self.world, self.pos, 0.0, &mut obs[..r]);
        let [gx, gy] = goal_direction(&self.maze, self.pos);
        let s = self.maze.start();
        obs[r..r + 2].copy_from_slice(&[gx, gy]);
        let rest = &mut obs[r + 2..];
        if self.config.observe_position {
            rest.copy_from_slice(&[
                self.pos[0] - s[0],
                self.pos[1] - s[1],
                self.vel[0],
                self.vel[1],
            ]);
        } else {
            rest.copy_from_slice(&self.vel);
        }
    }

    /// Moves along one axis by `delta`, stopping at the first wall the disc would enter.
    fn move_axis(&mut self, axis: usize, delta: f32) {
        let r = self.config.radius;
        let mut p = self.pos;
        p[axis] += delta;
        for w in self.maze.walls() {
            if overlaps(w, p, r) {
                // Stop against the wall face on the side the disc came from.
                let face = if delta > 0.0 {
                    w.center[axis] - w.half_extents[axis] - r
                } else {
                    w.center[axis] + w.half_extents[axis] + r
                };
                p[axis] = if delta > 0.0 {
                    face.min(p[axis])
                } else {
                    face.max(p[axis])
                };
                self.vel[axis] = 0.0;
            }
        }
        self.pos = p;
    }
}

/// Whether a disc of radius `r` at `p` overlaps the wall's footprint (as a box grown by r).
fn overlaps(w: &WallBox, p: [f32; 2], r: f32) -> bool {
    (p[0] - w.center[0]).abs() < w.half_extents[0] + r
        && (p[1] - w.center[1]).abs() < w.half_extents[1] + r
}

impl Env for PointMaze {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn labels(&self) -> Labels {
        maze_labels(&self.maze, self.pos, self.vel)
    }

    fn reset(&mut self, seed: u64, obs: &mut [f32]) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let e = self.config.reset_noise;
        let s = self.maze.start();
        let mut noise = || rng.random_range(-e..=e);
        self.pos = [s[0] + noise(), s[1] + noise()];
        self.vel = [noise(), noise()];
        self.distance = self.maze.path_distance(self.pos);
        self.steps = 0;
        self.observe(obs);
    }

    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Step {
        let c = &self.config;
        let labels = self.labels();
        let force = [
            c.max_force * action[0].clamp(-1.0, 1.0),
            c.max_force * action[1].clamp(-1.0, 1.0),
        ];
        let (dt, mass, damping) = (c.dt, c.mass, c.damping);
        for _ in 0..c.substeps {
            for (v, f) in self.vel.iter_mut().zip(force) {
                *v += (f - damping * *v) / mass * dt;
            }
            for axis in 0..2 {
                self.move_axis(axis, self.vel[axis] * dt);
            }
        }
        self.steps += 1;
        let distance = self.maze.path_distance(self.pos);
        let progress = self.config.progress_weight * (self.distance - distance);
        self.distance = distance;
        let control = -self.config.control_weight * (action[0].powi(2) + action[1].powi(2));
        let success = distance < self.maze.success_radius();
        self.observe(obs);
        Step {
            reward: progress + control,
            terminated: success,
            truncated: !success && self.steps >= self.config.horizon,
            info: Info {
                success,
                failure: None,
                labels,
                position: [self.pos[0], self.pos[1], 0.0],
                velocity: [self.vel[0], self.vel[1], 0.0],
                path_distance: distance,
                reward_terms: [progress, control, 0.0, 0.0],
                release: None,
            },
        }
    }

    fn save_state(&self) -> Vec<u8> {
        postcard::to_stdvec(&(self.pos, self.vel, self.distance, self.steps))
            .expect("plain data serializes")
    }

    fn load_state(&mut self, bytes: &[u8]) -> Result<(), EnvStateError> {
        let (pos, vel, distance, steps) =
            postcard::from_bytes(bytes).map_err(|e| EnvStateError(format!("point maze: {e}")))?;
        (self.pos, self.vel, self.distance, self.steps) = (pos, vel, distance, steps);
        Ok(())
    }

    /// The point mass as a ball resting on the floor.
    fn shapes(&self) -> Vec<crate::sim::Shape> {
        let r = self.config.radius;
        vec![crate::sim::Shape::Ball {
            center: [self.pos[0], self.pos[1], r],
            radius: r,
        }]
    }
}
