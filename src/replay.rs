//! Replaying recorded actions on the ant or on a pick-and-place task, for debugging a
//! policy or comparing the simulation against another simulator, and the CSV state rows
//! both write.

use crate::env::ant::AntBody;
use crate::env::pick_place::{check_action, PickPlaceError};
use crate::env::{AntMaze, AntMazeConfig, Env, PickPlace, PickPlaceConfig, PickPlaceTask};
use crate::maze::Maze;

/// An action file that cannot be replayed; the message names the file and the line.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {message}")]
pub struct ActionFileError {
    /// The file.
    pub file: String,
    /// What is wrong, with the line.
    pub message: String,
}

/// Reads an action CSV: one or more rows of `width` finite numbers (in the `order` named
/// in errors); a first row that is not numeric is a header.
pub fn read_actions(
    path: &std::path::Path,
    width: usize,
    order: &str,
) -> Result<Vec<Vec<f32>>, ActionFileError> {
    let bad = |message: String| ActionFileError {
        file: path.display().to_string(),
        message,
    };
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| bad(format!("cannot read the action file ({e})")))?;
    let mut rows = Vec::new();
    for (i, rec) in r.records().enumerate() {
        let line = i + 1;
        let rec = rec.map_err(|e| bad(format!("line {line}: {e}")))?;
        let parsed: Result<Vec<f32>, _> = rec.iter().map(str::parse::<f32>).collect();
        match parsed {
            Err(_) if i == 0 => continue, // header
            Err(e) => return Err(bad(format!("line {line}: not a number ({e})"))),
            Ok(v) if v.len() != width => {
                return Err(bad(format!(
                    "line {line}: expected {width} actions ({order}), found {}",
                    v.len()
                )))
            }
            Ok(v) if v.iter().any(|x| !x.is_finite()) => {
                return Err(bad(format!("line {line}: actions must be finite")))
            }
            Ok(v) => rows.push(v),
        }
    }
    if rows.is_empty() {
        return Err(bad(format!("no rows of {width} actions ({order})")));
    }
    Ok(rows)
}

/// A CSV document: `header`, then one record per row of fields.
pub fn csv_bytes(
    header: &[&str],
    rows: impl IntoIterator<Item = Vec<String>>,
) -> Result<Vec<u8>, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header)?;
    for r in rows {
        w.write_record(&r)?;
    }
    w.into_inner().map_err(|e| e.into_error().into())
}

/// One replayed step: the state after it, in MuJoCo's conventions.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayRow {
    /// Simulated time after the step (s).
    pub time: f32,
    /// Torso centre (m, world).
    pub position: [f32; 3],
    /// Torso orientation quaternion (w, x, y, z).
    pub quaternion: [f32; 4],
    /// Hinge angles (rad) in qpos order (hip_1, ankle_1, ..., hip_4, ankle_4).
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

/// One pick-and-place step: the state after it.
#[derive(Clone, Debug, PartialEq)]
pub struct PickPlaceRow {
    /// Simulated time after the step (s).
    pub time: f32,
    /// Joint angles (rad) in `robot::stacker::JOINTS` order.
    pub joint_angles: [f32; 8],
    /// Per box: centre x, z (m) and angle about +y (rad).
    pub boxes: [[f32; 3]; 2],
    /// Per box: its stage index 0..6 if it is the current box, else −1.
    pub stages: [i32; 2],
    /// Reward of the step.
    pub reward: f32,
    /// Whether the episode ended at this step.
    pub done: bool,
}

/// CSV header of [`PickPlaceRow`]s.
pub const PICK_PLACE_HEADER: [&str; 19] = [
    "time",
    "arm_root",
    "arm_shoulder",
    "arm_elbow",
    "arm_wrist",
    "thumb",
    "thumbtip",
    "finger",
    "fingertip",
    "box0_x",
    "box0_z",
    "box0_angle",
    "box1_x",
    "box1_z",
    "box1_angle",
    "box0_stage",
    "box1_stage",
    "reward",
    "done",
];

impl PickPlaceRow {
    /// The row of `env`'s state after a step with `reward`, ending the episode or not.
    pub fn of(env: &PickPlace, reward: f32, done: bool, steps: usize) -> Self {
        let s = env.stacker().state();
        let current = env.current_drop().map(|d| d.box_index);
        let stage = env.stage().map_or(-1, |s| s.index() as i32);
        Self {
            time: env.config().sim.env_dt() * steps as f32,
            joint_angles: s.q,
            boxes: s.boxes.map(|b| [b.position[0], b.position[1], b.angle]),
            stages: [0, 1].map(|b| if current == Some(b) { stage } else { -1 }),
            reward,
            done,
        }
    }

    /// Whether the episode ended at this step with the task done: no box is current
    /// (every stage −1) once the last drop is complete.
    pub fn solved(&self) -> bool {
        self.done && self.stages.iter().all(|&s| s == -1)
    }

    /// The row as CSV fields, in [`PICK_PLACE_HEADER`] order.
    pub fn fields(&self) -> Vec<String> {
        let mut f = vec![self.time.to_string()];
        f.extend(self.joint_angles.iter().map(|x| x.to_string()));
        f.extend(self.boxes.iter().flatten().map(|x| x.to_string()));
        f.extend(self.stages.iter().map(|x| x.to_string()));
        f.push(self.reward.to_string());
        f.push((self.done as u8).to_string());
        f
    }
}

/// Drives pick-and-place `task` with `actions` (one row of 5 values per control step:
/// root, shoulder, elbow, wrist, grasp) from the noise-free start, or from the noisy one
/// drawn from `seed`. Stops at the first step that ends the episode. A row of the wrong
/// length or with a non-finite value is an error naming its index.
pub fn replay_pick_place(
    task: PickPlaceTask,
    config: &PickPlaceConfig,
    actions: &[Vec<f32>],
    seed: Option<u64>,
) -> Result<Vec<PickPlaceRow>, (usize, PickPlaceError)> {
    for (i, a) in actions.iter().enumerate() {
        check_action(a).map_err(|e| (i, e))?;
    }
    let config = match seed {
        Some(_) => config.clone(),
        None => PickPlaceConfig {
            joint_noise: 0.0,
            box_noise: 0.0,
            ..config.clone()
        },
    };
    let mut env = PickPlace::new(task, config);
    let mut obs = vec![0.0; env.observation_dim()];
    env.reset(seed.unwrap_or(0), &mut obs);
    let mut rows = Vec::with_capacity(actions.len());
    for (i, a) in actions.iter().enumerate() {
        let step = env.step(a, &mut obs);
        let done = step.terminated || step.truncated;
        rows.push(PickPlaceRow::of(&env, step.reward, done, i + 1));
        if done {
            break;
        }
    }
    Ok(rows)
}

/// One fixed rollout of [`reference_rollouts`]: its name, the steps it ran and the FNV-1a
/// checksum of its state rows as CSV (every float printed exactly).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ReferenceRollout {
    /// What was simulated.
    pub name: &'static str,
    /// Env steps until the rollout ended.
    pub steps: usize,
    /// FNV-1a (64 bit) of the rows' CSV, header included.
    pub digest: u64,
}

/// A line of `examples/embedder/reference.txt`: the digest (16 hex digits), the steps,
/// the name.
impl std::fmt::Display for ReferenceRollout {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:016x} {} {}", self.digest, self.steps, self.name)
    }
}

/// Fixed rollouts on settings that build on crates.io Rapier as well as on the patched
/// one: the ant (faithful setting, flat floor, the noisy start of seed 3) driven for 300
/// env steps by a fixed script of sines, and the scripted expert through pick-and-place
/// `task-0` from its noise-free start (the default configuration). Two builds of mphrl
/// that simulate alike (with or without the `rapier-patch` feature, any profile) give the
/// same digests; `examples/embedder` checks an embedder's build against this repository's.
pub fn reference_rollouts() -> Vec<ReferenceRollout> {
    let digest = |header: &[&str], rows: Vec<Vec<String>>| {
        crate::io::fnv1a(&csv_bytes(header, rows).expect("CSV into memory"))
    };
    let script: Vec<[f32; 8]> = (0..300)
        .map(|t| std::array::from_fn(|j| (0.3 * t as f32 + 0.7 * j as f32).sin()))
        .collect();
    let ant = replay_ant(None, &AntMazeConfig::default(), &script, Some(3));
    let ant = ReferenceRollout {
        name: "ant, faithful, 300 steps of sines",
        steps: ant.len(),
        digest: digest(&REPLAY_HEADER, ant.iter().map(ReplayRow::fields).collect()),
    };

    let task = PickPlaceTask::new(0).expect("task-0 exists");
    let config = PickPlaceConfig {
        joint_noise: 0.0,
        box_noise: 0.0,
        ..PickPlaceConfig::default()
    };
    let mut env = PickPlace::new(task, config);
    let mut obs = vec![0.0; env.observation_dim()];
    env.reset(0, &mut obs);
    let mut expert = crate::expert::Expert::new(&env);
    let mut rows = Vec::new();
    loop {
        let step = env.step(&expert.act(&env), &mut obs);
        let done = step.terminated || step.truncated;
        rows.push(PickPlaceRow::of(&env, step.reward, done, rows.len() + 1));
        if done {
            break;
        }
    }
    let arm = ReferenceRollout {
        name: "pick-and-place task-0, the scripted expert",
        steps: rows.len(),
        digest: digest(
            &PICK_PLACE_HEADER,
            rows.iter().map(PickPlaceRow::fields).collect(),
        ),
    };
    vec![ant, arm]
}

#[cfg(test)]
mod tests {
    use super::PickPlaceRow;

    #[test]
    fn a_pick_place_row_is_solved_when_the_episode_ends_with_no_box_current() {
        let row = |stages, done| PickPlaceRow {
            time: 0.0,
            joint_angles: [0.0; 8],
            boxes: [[0.0; 3]; 2],
            stages,
            reward: 0.0,
            done,
        };
        assert!(row([-1, -1], true).solved());
        // Ended at the horizon with a box still current, or not ended yet.
        assert!(!row([-1, 3], true).solved());
        assert!(!row([0, -1], true).solved());
        assert!(!row([-1, -1], false).solved());
    }
}
