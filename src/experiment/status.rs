//! The health of runs at a glance (`mphrl status`): where each run is, how fast it goes,
//! when its task's budget runs out, whether a process trains it now, and how old its
//! checkpoint is, where its reward comes from (each term's mean per step in the last
//! iteration), its subpolicies' action std, and for pick-and-place how often its releases
//! succeed; read from the run directory's files alone.

use std::path::Path;
use std::time::{Duration, SystemTime};

use super::lifelong::{load_checkpoint, Run};
use super::results::{release_success, ResultsError, RunResults, RunStatus, RELEASE_WINDOW};
use crate::io::FileLock;

/// Iterations whose speed is averaged for the estimate.
const SPEED_WINDOW: usize = 10;

/// One run's health.
#[derive(Clone, Debug)]
pub struct RunHealth {
    /// The run's results (configuration, finished tasks, curve).
    pub results: RunResults,
    /// Moving success rate of the current task's last iteration (fraction; none before
    /// the task's first iteration: a run stopped at a task's end is at the next one).
    pub moving_success: Option<f64>,
    /// Mean return of the current task's last iteration in which episodes ended.
    pub last_return: Option<f64>,
    /// Mean speed of the last iterations (env steps/s of wall time).
    pub steps_per_second: Option<f64>,
    /// Wall time until the current task's budget is spent at that speed.
    pub to_budget: Option<Duration>,
    /// The pid of the process that trains the run now, if one does.
    pub holder: Option<String>,
    /// Age of `checkpoint.bin` (none: no checkpoint yet).
    pub checkpoint_age: Option<Duration>,
    /// Releases in the rollouts of the current task's last [`RELEASE_WINDOW`] iterations
    /// and the fraction that succeeded (pick-and-place; none without a release).
    pub releases: Option<(u64, f64)>,
    /// Each subpolicy's action standard deviation in the checkpoint, exp(log σ) averaged
    /// over the action dimensions (the actions' units; none without a readable
    /// checkpoint). With Table 1's entropy coefficient 0 nothing holds it up: a collapse
    /// is what a log-std floor (`agent.ppo.log_std_min`) would prevent.
    pub action_std: Option<Vec<f32>>,
}

impl RunHealth {
    /// Reads the run in `dir`.
    pub fn of(dir: &Path) -> Result<Self, ResultsError> {
        let results = RunResults::load(dir)?;
        let current = results.task_curve();
        let recent = &results.curve[results.curve.len().saturating_sub(SPEED_WINDOW)..];
        let steps_per_second = (!recent.is_empty())
            .then(|| recent.iter().map(|p| p.steps_per_second).sum::<f64>() / recent.len() as f64)
            .filter(|s| s.is_finite() && *s > 0.0);
        let to_budget = match (results.status(), steps_per_second) {
            (RunStatus::InProgress { task_timesteps, .. }, Some(speed)) => {
                let left = results
                    .config
                    .lifelong
                    .task_budget
                    .saturating_sub(task_timesteps);
                Some(Duration::from_secs_f64(left as f64 / speed))
            }
            _ => None,
        };
        let checkpoint_age = std::fs::metadata(Run::checkpoint_path(dir))
            .and_then(|m| m.modified())
            .ok()
            .map(|t| SystemTime::now().duration_since(t).unwrap_or_default());
        let action_std = load_checkpoint(dir).ok().map(|(_, agent)| {
            let log_std = &agent.policy.log_std;
            log_std
                .iter()
                .map(|l| l.iter().map(|x| x.exp()).sum::<f32>() / l.len().max(1) as f32)
                .collect()
        });
        Ok(Self {
            action_std,
            moving_success: current.last().map(|p| p.moving_success_rate),
            last_return: current
                .iter()
                .rev()
                .map(|p| p.mean_return)
                .find(|r| r.is_finite()),
            steps_per_second,
            to_budget,
            holder: FileLock::holder(&Run::lock_path(dir)),
            checkpoint_age,
            releases: current
                .len()
                .checked_sub(1)
                .and_then(|i| release_success(current, i)),
            results,
        })
    }
}

/// A duration as a person reads it: `45 s`, `12 min`, `3.2 h`, `2.1 d`.
pub fn human(d: Duration) -> String {
    let s = d.as_secs_f64();
    if s < 90.0 {
        format!("{s:.0} s")
    } else if s < 90.0 * 60.0 {
        format!("{:.0} min", s / 60.0)
    } else if s < 36.0 * 3600.0 {
        format!("{:.1} h", s / 3600.0)
    } else {
        format!("{:.1} d", s / 86_400.0)
    }
}

impl std::fmt::Display for RunHealth {
    /// One block per run: the directory and experiment, then where it is and how it goes.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let r = &self.results;
        let dash = || "–".to_string();
        let tasks = r.task_ids.len();
        writeln!(
            f,
            "{}  ({} seed {})",
            r.dir.display(),
            r.config.name,
            r.config.seed
        )?;
        let solved = r.tasks.iter().filter(|t| t.solved).count();
        match r.status() {
            RunStatus::Finished => writeln!(
                f,
                "  finished: {solved} of {tasks} task(s) solved, {} steps in all",
                r.total_timesteps()
            )?,
            RunStatus::InProgress {
                task,
                task_timesteps,
            } => writeln!(
                f,
                "  task {}/{tasks} ({}): {task_timesteps} of {} steps; {} steps in all; {solved} solved before it",
                task + 1,
                r.task_ids[task],
                r.config.lifelong.task_budget,
                r.total_timesteps()
            )?,
        }
        writeln!(
            f,
            "  moving success {} (threshold {}) | last return {} | {} steps/s | task budget after {} more training",
            self.moving_success.map_or_else(dash, |m| format!("{m:.2}")),
            r.config.lifelong.success_threshold,
            self.last_return.map_or_else(dash, |x| format!("{x:.1}")),
            self.steps_per_second.map_or_else(dash, |x| format!("{x:.0}")),
            self.to_budget.map_or_else(dash, human),
        )?;
        if !r.reward_terms.is_empty() {
            let terms: Vec<String> = r
                .reward_terms
                .iter()
                .map(|(n, v)| format!("{n} {v:+.3}"))
                .collect();
            writeln!(f, "  reward per step: {}", terms.join(", "))?;
        }
        if let Some(std) = &self.action_std {
            let std: Vec<String> = std.iter().map(|s| format!("{s:.3}")).collect();
            writeln!(f, "  action std per subpolicy: {}", std.join(", "))?;
        }
        if let Some((n, rate)) = self.releases {
            writeln!(
                f,
                "  releases in the last {RELEASE_WINDOW} iterations: {n}, {:.0} % succeeded",
                100.0 * rate
            )?;
        }
        write!(
            f,
            "  {} | checkpoint {}",
            match &self.holder {
                Some(pid) => format!("training now (pid {pid})"),
                None => "not running".to_string(),
            },
            self.checkpoint_age
                .map_or_else(|| "none yet".to_string(), |a| format!("{} old", human(a))),
        )
    }
}
