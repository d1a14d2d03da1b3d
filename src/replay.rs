//! Replaying recorded actions on the ant, for debugging a policy or comparing the
//! simulation against another simulator.

use crate::env::ant::AntBody;
use crate::env::{AntMaze, AntMazeConfig, Env};
use crate::maze::Maze;

/// One replayed step: the state after it, in MuJoCo's conventions.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayRow {
    /// Simulated time after the step [s].
    pub time: f32,
    /// Torso centre [m, world].
    pub position: [f32; 3],
    /// Torso orientation quaternion (w, x, y, z).
    pub quaternion: [f32; 4],
    /// Hinge angles [rad] in qpos order (hip_1, ankle_1, ..., hip_4, ankle_4).
    pub joint_angles: [f32; 8],
    /// Reward of the step (0 on a flat floor: there is no task).
    pub reward: f32,
    /// Whether the episode ended at this step (then the replay stops).
    pub done: bool,
}

/// CSV header of [`ReplayRow`]s.
pub const REPLAY_HEADER: [&str; 18] = [
    "time", "x", "y", "z", "qw", "qx", "qy", "qz", "hip_1", "ankle_1", "hip_2", "ankle_2", "hip_3",
    "ankle_3", "hip_4", "ankle_4", "reward", "done",
];

impl ReplayRow {
    /// The row as CSV fields, in [`REPLAY_HEADER`] order.
    pub fn fields(&self) -> Vec<String> {
        let mut f = vec![format!("{}", self.time)];
        f.extend(self.position.iter().map(|x| x.to_string()));
        f.extend(self.quaternion.iter().map(|x| x.to_string()));
        f.extend(self.joint_angles.iter().map(|x| x.to_string()));
        f.push(self.reward.to_string());
        f.push((self.done as u8).to_string());
        f
    }
}

/// Drives the ant with `actions` (one row of 8 values per env step, Gymnasium's Ant
/// action order) from the noise-free start pose, or from a noisy one drawn from `seed`,
/// in `maze` (with its rewards and terminations) or on a flat floor (`None`; the episode
/// then ends only on a fall or a simulation failure). Stops at the first step that ends the
/// episode.
pub fn replay_ant(
    maze: Option<Maze>,
    config: &AntMazeConfig,
    actions: &[[f32; 8]],
    seed: Option<u64>,
) -> Vec<ReplayRow> {
    let noise = if seed.is_some() {
        config.reset_noise
    } else {
        0.0
    };
    let dt = config.sim.env_dt();
    let row = |ant: &AntBody, i: usize, reward: f32, done: bool| {
        let s = ant.state();
        ReplayRow {
            time: dt * (i + 1) as f32,
            position: s.position.into(),
            quaternion: [s.rotation.w, s.rotation.x, s.rotation.y, s.rotation.z],
            joint_angles: s.q,
            reward,
            done,
        }
    };
    let mut rows = Vec::with_capacity(actions.len());
    match maze {
        Some(maze) => {
            let config = AntMazeConfig {
                reset_noise: noise,
                ..config.clone()
            };
            let mut env = AntMaze::new(maze, config);
            let mut obs = vec![0.0; env.observation_dim()];
            env.reset(seed.unwrap_or(0), &mut obs);
            for (i, a) in actions.iter().enumerate() {
                let step = env.step(a, &mut obs);
                let done = step.terminated || step.truncated;
                rows.push(row(env.ant(), i, step.reward, done));
                if done {
                    break;
                }
            }
        }
        None => {
            let mut ant = AntBody::new(&config.sim, &[], [0.0, 0.0]);
            ant.reset(seed.unwrap_or(0), noise);
            for (i, a) in actions.iter().enumerate() {
                ant.step(a);
                let z = ant.state().position.z;
                let done = !ant.is_finite() || z < config.healthy_z[0] || z > config.healthy_z[1];
                rows.push(row(&ant, i, 0.0, done));
                if done {
                    break;
                }
            }
        }
    }
    rows
}
