//! The results of one run directory as the report and the sweep read them: the resolved
//! configuration (`config.toml`), the finished tasks (`tasks.csv`) and the learning curve
//! (`metrics.csv`), and whether the run has finished.

use std::path::{Path, PathBuf};

use super::config::{ConfigError, TrainConfig};
use super::lifelong::TaskRecord;

/// A run directory whose results cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum ResultsError {
    /// The directory does not hold a run (no `config.toml`).
    #[error("{dir}: not a run directory (no config.toml; expected the output of `mphrl train`)")]
    NotARun {
        /// The directory.
        dir: String,
    },
    /// `config.toml` cannot be used.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A results file could not be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// The file.
        file: String,
        /// What failed.
        source: std::io::Error,
    },
    /// A results file is not what `mphrl train` writes.
    #[error("{file}: line {line}: {message}")]
    Malformed {
        /// The file.
        file: String,
        /// The 1-based line.
        line: usize,
        /// What is wrong and what was expected.
        message: String,
    },
}

/// One iteration of the learning curve (a row of `metrics.csv`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvePoint {
    /// Task index (0-based).
    pub task: usize,
    /// Environment steps in the whole run after the iteration (steps).
    pub timesteps: u64,
    /// Environment steps in the task after the iteration (steps).
    pub task_timesteps: u64,
    /// Moving success rate of the task (fraction in 0..=1).
    pub moving_success_rate: f64,
    /// Mean return of the episodes that ended in the iteration (NaN when none ended).
    pub mean_return: f64,
    /// Environment steps per second of wall time in the iteration (steps/s).
    pub steps_per_second: f64,
    /// Episodes that ended in the iteration (only iterations with some count towards the
    /// moving success rate's window).
    pub episodes: u64,
    /// Mean return of the evaluation after the iteration (`crate::evaluation`; NaN when
    /// the iteration had none).
    pub eval_mean_return: f64,
    /// Releases in the iteration's rollouts (pick-and-place; 0 for other environments and
    /// older files).
    pub releases: u64,
    /// Fraction of those releases that succeeded (NaN when there was none).
    pub release_success_rate: f64,
    /// Mean return of the evaluation with the mean action (NaN when the iteration had none,
    /// and in older files).
    pub eval_mean_action_return: f64,
    /// Fraction of the evaluation's episodes that succeeded, sampled action (NaN when the
    /// iteration had none).
    pub eval_success_rate: f64,
    /// The same with the mean action (NaN when the iteration had none, and in older files).
    pub eval_mean_action_success_rate: f64,
}

/// Iterations over which a release success rate is measured (the success window's length).
pub const RELEASE_WINDOW: usize = 10;

/// Releases in the rollouts of the window of iterations ending at `curve[i]` (its task's
/// last [`RELEASE_WINDOW`] iterations up to it) and the fraction of them that succeeded;
/// none when the window had no release.
pub fn release_success(curve: &[CurvePoint], i: usize) -> Option<(u64, f64)> {
    let task = curve[i].task;
    let window = curve[..=i]
        .iter()
        .rev()
        .take(RELEASE_WINDOW)
        .take_while(|p| p.task == task)
        .filter(|p| p.releases > 0);
    let (n, succeeded) = window.fold((0, 0.0), |(n, s), p| {
        (
            n + p.releases,
            s + p.releases as f64 * p.release_success_rate,
        )
    });
    (n > 0).then(|| (n, succeeded / n as f64))
}

/// Where a run is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunStatus {
    /// The run is over: every task has ended, or it stopped at an unsolved one
    /// (`lifelong.stop_at_unsolved`).
    Finished,
    /// The run stopped (or is running) in task `task` (0-based) after `task_timesteps`
    /// steps of it.
    InProgress {
        /// The current task.
        task: usize,
        /// Steps taken in it so far (steps).
        task_timesteps: u64,
    },
}

/// What a run directory holds.
#[derive(Clone, Debug)]
pub struct RunResults {
    /// The directory.
    pub dir: PathBuf,
    /// The run's resolved configuration.
    pub config: TrainConfig,
    /// The tasks as the configuration names them (`env.tasks`: maze files or task names).
    pub task_ids: Vec<String>,
    /// The finished tasks, in order.
    pub tasks: Vec<TaskRecord>,
    /// The learning curve, one point per iteration.
    pub curve: Vec<CurvePoint>,
    /// Each reward term's mean per step in the last iteration that logged them
    /// (`reward_NAME` columns of metrics.csv), by name; empty when none did.
    pub reward_terms: Vec<(String, f64)>,
}

impl RunResults {
    /// Reads the run in `dir`. A run that has not written `metrics.csv` or `tasks.csv` yet
    /// has an empty curve or no finished task.
    pub fn load(dir: &Path) -> Result<Self, ResultsError> {
        let config_path = dir.join("config.toml");
        if !config_path.is_file() {
            return Err(ResultsError::NotARun {
                dir: dir.display().to_string(),
            });
        }
        let config = TrainConfig::from_file(&config_path)?;
        let task_ids = config.env.task_ids();
        let tasks = match read_optional(&dir.join("tasks.csv"))? {
            Some(text) => parse_tasks(&text, &dir.join("tasks.csv"))?,
            None => Vec::new(),
        };
        let (curve, reward_terms) = match read_optional(&dir.join("metrics.csv"))? {
            Some(text) => (
                parse_metrics(&text, &dir.join("metrics.csv"))?,
                last_reward_terms(&text),
            ),
            None => (Vec::new(), Vec::new()),
        };
        Ok(Self {
            dir: dir.to_path_buf(),
            config,
            task_ids,
            tasks,
            curve,
            reward_terms,
        })
    }

    /// Whether the run has finished, or where it is.
    pub fn status(&self) -> RunStatus {
        let task = self.tasks.len();
        if super::lifelong::run_over(&self.tasks, self.task_ids.len(), &self.config.lifelong) {
            return RunStatus::Finished;
        }
        let task_timesteps = self
            .curve
            .last()
            .filter(|p| p.task == task)
            .map_or(0, |p| p.task_timesteps);
        RunStatus::InProgress {
            task,
            task_timesteps,
        }
    }

    /// The iterations of the task the run stands at (in progress) or ended in (finished):
    /// the curve's trailing points of that task, empty before the task's first iteration.
    pub fn task_curve(&self) -> &[CurvePoint] {
        let task = match self.status() {
            RunStatus::InProgress { task, .. } => task,
            RunStatus::Finished => match self.curve.last() {
                Some(p) => p.task,
                None => return &[],
            },
        };
        let start = self.curve.len()
            - self
                .curve
                .iter()
                .rev()
                .take_while(|p| p.task == task)
                .count();
        &self.curve[start..]
    }

    /// Environment steps of the whole run so far (steps).
    pub fn total_timesteps(&self) -> u64 {
        self.curve.last().map_or(0, |p| p.timesteps)
    }
}

fn read_optional(path: &Path) -> Result<Option<String>, ResultsError> {
    match std::fs::read_to_string(path) {
        Ok(text) => Ok(Some(text)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(source) => Err(ResultsError::Io {
            file: path.display().to_string(),
            source,
        }),
    }
}

/// Rows of a CSV file with a header naming at least `columns`; each non-blank row as the
/// values of `columns`, then of `optional` (empty where the header lacks the column), in
/// that order, with its 1-based line number.
fn columns<'t>(
    text: &'t str,
    path: &Path,
    columns: &[&str],
    optional: &[&str],
) -> Result<Vec<(usize, Vec<&'t str>)>, ResultsError> {
    let malformed = |line: usize, message: String| ResultsError::Malformed {
        file: path.display().to_string(),
        line,
        message,
    };
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let header: Vec<&str> = match lines.next() {
        Some((_, h)) => h.split(',').collect(),
        None => return Err(malformed(1, "empty file, expected a header row".into())),
    };
    let index: Vec<usize> = columns
        .iter()
        .map(|c| {
            header.iter().position(|h| h == c).ok_or_else(|| {
                malformed(
                    1,
                    format!("no `{c}` column in the header (expected {columns:?})"),
                )
            })
        })
        .collect::<Result<_, _>>()?;
    let optional: Vec<Option<usize>> = optional
        .iter()
        .map(|c| header.iter().position(|h| h == c))
        .collect();
    lines
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(n, l)| {
            let fields: Vec<&str> = l.split(',').collect();
            if fields.len() != header.len() {
                return Err(malformed(
                    n,
                    format!("{} fields, the header has {}", fields.len(), header.len()),
                ));
            }
            let required = index.iter().map(|&i| fields[i]);
            let optional = optional.iter().map(|i| i.map_or("", |i| fields[i]));
            Ok((n, required.chain(optional).collect()))
        })
        .collect()
}

fn parse<T: std::str::FromStr>(
    value: &str,
    path: &Path,
    line: usize,
    column: &str,
    expected: &str,
) -> Result<T, ResultsError> {
    value.trim().parse().map_err(|_| ResultsError::Malformed {
        file: path.display().to_string(),
        line,
        message: format!("{column} = `{value}`: expected {expected}"),
    })
}

fn parse_tasks(text: &str, path: &Path) -> Result<Vec<TaskRecord>, ResultsError> {
    columns(text, path, &["task", "name", "timesteps", "solved"], &[])?
        .into_iter()
        .map(|(n, f)| {
            Ok(TaskRecord {
                index: parse(f[0], path, n, "task", "a task index")?,
                name: f[1].to_string(),
                timesteps: parse(f[2], path, n, "timesteps", "a step count")?,
                solved: parse(f[3], path, n, "solved", "true or false")?,
            })
        })
        .collect()
}

/// The `reward_NAME` columns of the last row of metrics.csv `text` (already checked by
/// [`parse_metrics`]) that has them filled, as (NAME, value).
fn last_reward_terms(text: &str) -> Vec<(String, f64)> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let terms: Vec<(usize, &str)> = header
        .iter()
        .enumerate()
        .filter_map(|(i, h)| h.strip_prefix("reward_").map(|n| (i, n)))
        .collect();
    if terms.is_empty() {
        return Vec::new();
    }
    // Each row split and parsed once; the first from the end with every term filled.
    lines
        .rev()
        .find_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            terms
                .iter()
                .map(|&(i, n)| Some((n.to_string(), f.get(i)?.parse::<f64>().ok()?)))
                .collect::<Option<Vec<_>>>()
        })
        .unwrap_or_default()
}

fn parse_metrics(text: &str, path: &Path) -> Result<Vec<CurvePoint>, ResultsError> {
    let names = [
        "task",
        "timesteps",
        "task_timesteps",
        "moving_success_rate",
        "mean_return",
        "steps_per_second",
        "episodes",
        "eval_mean_return",
        "releases",
        "release_success_rate",
        "eval_mean_action_return",
        "eval_success_rate",
        "eval_mean_action_success_rate",
    ];
    // The evaluations' columns are empty between evaluations; they and the release columns
    // are absent in older files.
    fn optional<T: std::str::FromStr>(
        v: &str,
        path: &Path,
        n: usize,
        column: &str,
        expected: &str,
    ) -> Result<Option<T>, ResultsError> {
        match v.trim() {
            "" => Ok(None),
            v => parse(v, path, n, column, expected).map(Some),
        }
    }
    columns(text, path, &names[..7], &names[7..])?
        .into_iter()
        .map(|(n, f)| {
            Ok(CurvePoint {
                task: parse(f[0], path, n, names[0], "a task index")?,
                timesteps: parse(f[1], path, n, names[1], "a step count")?,
                task_timesteps: parse(f[2], path, n, names[2], "a step count")?,
                moving_success_rate: parse(f[3], path, n, names[3], "a number")?,
                mean_return: parse(f[4], path, n, names[4], "a number or NaN")?,
                steps_per_second: parse(f[5], path, n, names[5], "a number")?,
                episodes: parse(f[6], path, n, names[6], "a count")?,
                eval_mean_return: optional(f[7], path, n, names[7], "a number, NaN or empty")?
                    .unwrap_or(f64::NAN),
                releases: optional(f[8], path, n, names[8], "a count or empty")?.unwrap_or(0),
                release_success_rate: optional(f[9], path, n, names[9], "a number or NaN")?
                    .unwrap_or(f64::NAN),
                eval_mean_action_return: optional(f[10], path, n, names[10], "a number or empty")?
                    .unwrap_or(f64::NAN),
                eval_success_rate: optional(f[11], path, n, names[11], "a number or empty")?
                    .unwrap_or(f64::NAN),
                eval_mean_action_success_rate: optional(
                    f[12],
                    path,
                    n,
                    names[12],
                    "a number or empty",
                )?
                .unwrap_or(f64::NAN),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(task: usize, releases: u64, release_success_rate: f64) -> CurvePoint {
        CurvePoint {
            task,
            timesteps: 0,
            task_timesteps: 0,
            moving_success_rate: 0.0,
            mean_return: f64::NAN,
            steps_per_second: 1.0,
            episodes: 1,
            eval_mean_return: f64::NAN,
            releases,
            release_success_rate,
            eval_mean_action_return: f64::NAN,
            eval_success_rate: f64::NAN,
            eval_mean_action_success_rate: f64::NAN,
        }
    }

    #[test]
    fn release_success_weights_iterations_by_releases_within_the_task_window() {
        // 10 releases at 20 % and 30 at 50 %: 17 of 40; an iteration without one counts
        // nothing (its rate is NaN).
        let curve = [point(0, 10, 0.2), point(0, 0, f64::NAN), point(0, 30, 0.5)];
        let (n, rate) = release_success(&curve, 2).unwrap();
        assert_eq!(n, 40);
        assert!((rate - 17.0 / 40.0).abs() < 1e-12, "{rate}");
        assert_eq!(release_success(&curve, 1).map(|(n, _)| n), Some(10));
        assert_eq!(release_success(&[point(0, 0, f64::NAN)], 0), None);
        // The window stops at the task's start and after RELEASE_WINDOW iterations.
        let next = [point(0, 10, 1.0), point(1, 4, 0.25)];
        assert_eq!(release_success(&next, 1), Some((4, 0.25)));
        let mut long = vec![point(0, 100, 0.0)];
        long.extend((0..RELEASE_WINDOW).map(|_| point(0, 1, 1.0)));
        assert_eq!(release_success(&long, RELEASE_WINDOW), Some((10, 1.0)));
    }
}
