//! The ant in motion next to MuJoCo's: reads the figures `benches/reference/fidelity.py`
//! measured on MuJoCo's `ant.xml` (RK4, 0.01 s × 5) and checks ours
//! ([`crate::env::ant_motion::Motion`], the same protocols and the same action scripts)
//! against them, with the bounds the project holds a physics setting to.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::env::ant_motion::Motion;

/// A `fidelity.json` that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum MotionReferenceError {
    /// The file cannot be read.
    #[error("{path}: cannot read it")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not `fidelity.py`'s JSON.
    #[error("{path}: not a file written by benches/reference/fidelity.py: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// What was wrong.
        message: String,
    },
}

/// The random-action summary of one integrator.
#[derive(Clone, Debug, Deserialize)]
pub struct RandomSummary {
    /// Median env steps to the episode's end.
    pub median_steps: f32,
    /// Episodes that ended by a jump.
    pub jump_ends: usize,
    /// Mean of the per-episode torso-height sd over the first 100 env steps (m).
    pub mean_z_sd: f32,
    /// Mean fraction of env steps a foot touches the floor.
    pub mean_foot_contact_all: f32,
    /// Mean fraction of env steps with no body on the floor.
    pub mean_airborne: f32,
    /// Worst hinge excursion past a limit (deg).
    pub worst_excursion_overall_deg: f32,
    /// The same from env step 21 on (deg).
    pub worst_excursion_after_1s_overall_deg: f32,
}

#[derive(Clone, Debug, Deserialize)]
struct Random {
    seeds: u64,
    summary: RandomSummary,
}

#[derive(Clone, Debug, Deserialize)]
struct Rest {
    z_60s: f32,
}

#[derive(Clone, Debug, Deserialize)]
struct AnklesDown {
    peak_z: f32,
    z_end: f32,
}

#[derive(Clone, Debug, Deserialize)]
struct HipTwist {
    yaw_end_deg: f32,
}

#[derive(Clone, Debug, Deserialize)]
struct Drop {
    max_up_vz: f32,
}

#[derive(Clone, Debug, Deserialize)]
struct Integrator {
    random: Random,
    rest: Rest,
    ankles_down: AnklesDown,
    hip_twist: HipTwist,
    drop: Drop,
}

#[derive(Clone, Debug, Deserialize)]
struct File {
    rk4: Integrator,
}

/// MuJoCo's figures (RK4) that the checks compare with.
#[derive(Clone, Debug)]
pub struct MotionReference {
    /// Random-action episodes measured (seeds 0..N).
    pub seeds: u64,
    /// The random-action summary.
    pub random: RandomSummary,
    /// Torso height after 60 s at rest (m).
    pub rest_60s: f32,
    /// Ankles-down hop: peak torso height (m) and height at 1 s (m).
    pub ankles_down: [f32; 2],
    /// Hip twist: torso yaw at the end (deg).
    pub hip_twist: f32,
    /// Drop from 1 m: the largest upward torso speed (m/s).
    pub drop_rebound_speed: f32,
}

impl MotionReference {
    /// Reads `fidelity.py`'s JSON.
    pub fn from_file(path: &Path) -> Result<Self, MotionReferenceError> {
        let text = std::fs::read_to_string(path).map_err(|source| MotionReferenceError::Read {
            path: path.into(),
            source,
        })?;
        let f: File = serde_json::from_str(&text).map_err(|e| MotionReferenceError::Parse {
            path: path.into(),
            message: e.to_string(),
        })?;
        let r = f.rk4;
        Ok(Self {
            seeds: r.random.seeds,
            random: r.random.summary,
            rest_60s: r.rest.z_60s,
            ankles_down: [r.ankles_down.peak_z, r.ankles_down.z_end],
            hip_twist: r.hip_twist.yaw_end_deg,
            drop_rebound_speed: r.drop.max_up_vz,
        })
    }
}

/// One figure next to MuJoCo's, and whether it is within its bound.
#[derive(Clone, Debug, PartialEq)]
pub struct Check {
    /// What is compared.
    pub what: &'static str,
    /// MuJoCo's figure.
    pub mujoco: f32,
    /// Ours.
    pub ours: f32,
    /// The bound, in words.
    pub bound: &'static str,
    /// Whether ours is within it; `None` for a figure reported without a bound.
    pub pass: Option<bool>,
}

/// Ours against MuJoCo's, figure by figure. The bounds: the median steps to the episode's
/// end within 0.67-1.5× MuJoCo's, the torso-height sd within ±25 %, the share of jumps within
/// ±20 points, the rest height after 60 s within 0.03 m, the ankles-down hop's peak within
/// 0.05 m and its height at 1 s within 0.03 m, the hip twist within 2°, and the worst limit
/// excursion under random actions no larger than MuJoCo's on the same scripts. Feet on
/// the floor, airborne share and the drop's rebound speed are reported without a bound.
pub fn checks(ours: &Motion, mj: &MotionReference) -> Vec<Check> {
    let m = &mj.random;
    let share = |jumps: usize, n: usize| 100.0 * jumps as f32 / n as f32;
    let jumps_ours = share(ours.jumps(), ours.random.len());
    let jumps_mj = share(m.jump_ends, mj.seeds as usize);
    let ratio = ours.median_steps() / m.median_steps;
    let within = |a: f32, b: f32, tol: f32| Some((a - b).abs() <= tol);
    let row = |what, mujoco, ours, bound, pass| Check {
        what,
        mujoco,
        ours,
        bound,
        pass,
    };
    vec![
        row(
            "median env steps to the end, random actions",
            m.median_steps,
            ours.median_steps(),
            "0.67-1.5x",
            Some((0.67..=1.5).contains(&ratio)),
        ),
        row(
            "episodes ended by a jump (%)",
            jumps_mj,
            jumps_ours,
            "+-20 points",
            within(jumps_ours, jumps_mj, 20.0),
        ),
        row(
            "torso-z sd, first 100 env steps (m)",
            m.mean_z_sd,
            ours.z_sd(),
            "+-25 %",
            within(ours.z_sd(), m.mean_z_sd, 0.25 * m.mean_z_sd),
        ),
        row(
            "feet on the floor (fraction of env steps)",
            m.mean_foot_contact_all,
            ours.foot_contact(),
            "reported",
            None,
        ),
        row(
            "airborne (fraction of env steps)",
            m.mean_airborne,
            ours.airborne(),
            "reported",
            None,
        ),
        row(
            "worst limit excursion, random actions (deg)",
            m.worst_excursion_overall_deg,
            ours.worst_excursion(),
            "<= MuJoCo's",
            Some(ours.worst_excursion() <= m.worst_excursion_overall_deg),
        ),
        row(
            "the same after 1 s (deg)",
            m.worst_excursion_after_1s_overall_deg,
            ours.worst_excursion_after_1s(),
            "<= MuJoCo's",
            Some(ours.worst_excursion_after_1s() <= m.worst_excursion_after_1s_overall_deg),
        ),
        row(
            "rest height after 60 s (m)",
            mj.rest_60s,
            ours.rest[1],
            "+-0.03 m",
            within(ours.rest[1], mj.rest_60s, 0.03),
        ),
        row(
            "ankles-down hop, peak (m)",
            mj.ankles_down[0],
            ours.ankles_down[0],
            "+-0.05 m",
            within(ours.ankles_down[0], mj.ankles_down[0], 0.05),
        ),
        row(
            "ankles-down hop, height at 1 s (m)",
            mj.ankles_down[1],
            ours.ankles_down[2],
            "+-0.03 m",
            within(ours.ankles_down[2], mj.ankles_down[1], 0.03),
        ),
        row(
            "hip twist, yaw after 1 s (deg)",
            mj.hip_twist,
            ours.hip_twist,
            "+-2 deg",
            within(ours.hip_twist, mj.hip_twist, 2.0),
        ),
        row(
            "drop from 1 m, largest upward speed (m/s)",
            mj.drop_rebound_speed,
            ours.drop.rebound_speed,
            "reported",
            None,
        ),
    ]
}

/// The checks as a Markdown table.
pub fn table(checks: &[Check]) -> String {
    let mut out =
        String::from("| figure | MuJoCo RK4 | ours | bound | |\n| --- | --- | --- | --- | --- |\n");
    for c in checks {
        let verdict = match c.pass {
            Some(true) => "pass",
            Some(false) => "FAIL",
            None => "",
        };
        out.push_str(&format!(
            "| {} | {:.3} | {:.3} | {} | {} |\n",
            c.what, c.mujoco, c.ours, c.bound, verdict
        ));
    }
    out
}
