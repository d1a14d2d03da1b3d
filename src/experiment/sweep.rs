//! Sweeps: a grid of presets (or configuration files) × seeds, one `mphrl train` run
//! each in `OUT/NAME/seed-S`. The command line of a run is built in one place
//! ([`SweepRun::train_args`]): `mphrl sweep --list` prints it, and `mphrl sweep` runs
//! exactly it as a child process, so a grid can equally be spread over machines by an
//! existing scheduler (a Slurm job array, GNU parallel) or run here `--jobs` at a time.
//! Every command carries `--resume`: a rerun continues interrupted runs and skips
//! finished ones (a finished run of another configuration is reported, not skipped).
//! On a cluster, [`Shard::from_env`] takes a job array's index from the environment and
//! [`slurm_script`] writes the sbatch script of a whole sweep; a signal to the sweep is
//! forwarded to its runs, which stop resumably (src/interrupt.rs).

use std::fs::OpenOptions;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::str::FromStr;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;

use super::config::{ConfigError, TrainConfig};
use super::presets;
use super::results::{RunResults, RunStatus};
use crate::interrupt::{Interrupt, EXIT_STOPPED};

/// A sweep that cannot be planned or run.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// `--seeds` is not a range or a list.
    #[error("--seeds {text}: {message}")]
    Seeds {
        /// The argument.
        text: String,
        /// What is wrong.
        message: String,
    },
    /// `--shard` is not `I/N` with `I < N`.
    #[error("--shard {text}: expected I/N with 0 <= I < N (I is 0-based), e.g. 0/10, or auto")]
    Shard {
        /// The argument.
        text: String,
    },
    /// `--shard auto` without a job array's index in the environment, or with a bad one.
    #[error("--shard auto: {message}")]
    ShardEnv {
        /// What is missing or wrong.
        message: String,
    },
    /// Neither a preset nor a configuration file.
    #[error("{what}: neither a preset (see `mphrl presets`) nor a configuration file")]
    Unknown {
        /// The argument.
        what: String,
    },
    /// An entry without seeds of its own (`WHAT@SEEDS`) in a sweep without `--seeds`.
    #[error(
        "{what}: no seeds: give --seeds, or the entry's own as {what}@SEEDS (e.g. {what}@0..3)"
    )]
    NoSeeds {
        /// The entry.
        what: String,
    },
    /// A configuration file that cannot be used.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// Two entries of the grid have the same name but are not the same experiment, or share
    /// a seed, so their runs would share directories.
    #[error(
        "{first} and {second}: both are named `{name}` and are different experiments or share a seed; their runs would share directories under {dir}"
    )]
    SameName {
        /// The shared name.
        name: String,
        /// The first entry.
        first: String,
        /// The second entry.
        second: String,
        /// The shared directory.
        dir: String,
    },
    /// A run's directory or log could not be written, or the child could not start.
    #[error("{file}: {source}")]
    Io {
        /// The file or program.
        file: String,
        /// What failed.
        source: std::io::Error,
    },
}

/// Parses `--seeds`: a half-open range `A..B` (so `0..5` is 5 seeds) or a comma list
/// `0,3,7`. Returns the seeds in order, without repeats.
pub fn parse_seeds(text: &str) -> Result<Vec<u64>, SweepError> {
    let bad = |message: &str| SweepError::Seeds {
        text: text.to_string(),
        message: message.to_string(),
    };
    let number = |s: &str| {
        s.trim()
            .parse::<u64>()
            .map_err(|_| bad("expected a range A..B or a list 0,3,7 of non-negative integers"))
    };
    let seeds: Vec<u64> = match text.split_once("..") {
        Some((a, b)) => {
            let (a, b) = (number(a)?, number(b)?);
            if a >= b {
                return Err(bad("an empty range (A..B is half-open: B > A)"));
            }
            (a..b).collect()
        }
        None => text.split(',').map(number).collect::<Result<_, _>>()?,
    };
    let mut seen = std::collections::HashSet::new();
    if let Some(s) = seeds.iter().find(|s| !seen.insert(**s)) {
        return Err(bad(&format!("seed {s} is given twice")));
    }
    Ok(seeds)
}

/// `--shard I/N`: the `I`-th (0-based) of `N` parts of a grid: the runs `i` with
/// `i % N == I` (so `--shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT` fits a job array
/// `--array=0-(N-1)`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Which part (0-based).
    pub index: usize,
    /// How many parts.
    pub count: usize,
}

impl FromStr for Shard {
    type Err = SweepError;

    fn from_str(text: &str) -> Result<Self, SweepError> {
        let bad = || SweepError::Shard {
            text: text.to_string(),
        };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

impl Shard {
    /// The part a job array's task is, from its environment (`var` looks a variable up):
    /// Slurm's `SLURM_ARRAY_TASK_ID` and `SLURM_ARRAY_TASK_COUNT` (with
    /// `SLURM_ARRAY_TASK_MIN` and `SLURM_ARRAY_TASK_STEP`, so `--array=1-10` or `0-18:2`
    /// work too), or a Kubernetes Indexed Job's `JOB_COMPLETION_INDEX` with the count in
    /// `MPHRL_SHARD_COUNT` (the Job's `completions`, which Kubernetes does not pass on).
    pub fn from_env(var: impl Fn(&str) -> Option<String>) -> Result<Self, SweepError> {
        let number = |name: &str| -> Result<Option<usize>, SweepError> {
            var(name)
                .map(|v| {
                    v.trim().parse().map_err(|_| SweepError::ShardEnv {
                        message: format!("{name}={v}: expected a non-negative integer"),
                    })
                })
                .transpose()
        };
        let required = |name: &str, with: &str| {
            number(name)?.ok_or_else(|| SweepError::ShardEnv {
                message: format!("{with} is set but {name} is not"),
            })
        };
        let (index, count, from) = if let Some(id) = number("SLURM_ARRAY_TASK_ID")? {
            let count = required("SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_ID")?;
            let min = number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let step = number("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1).max(1);
            let index = id.checked_sub(min).map_or(usize::MAX, |d| d / step);
            (index, count, "SLURM_ARRAY_TASK_ID")
        } else if let Some(index) = number("JOB_COMPLETION_INDEX")? {
            let count = required("MPHRL_SHARD_COUNT", "JOB_COMPLETION_INDEX")?;
            (index, count, "JOB_COMPLETION_INDEX")
        } else {
            return Err(SweepError::ShardEnv {
                message: "neither SLURM_ARRAY_TASK_ID (a Slurm job array) nor JOB_COMPLETION_INDEX (a Kubernetes Indexed Job) is set; give --shard I/N"
                    .into(),
            });
        };
        if index >= count {
            return Err(SweepError::ShardEnv {
                message: format!("{from} gives part {index} of {count}: expected fewer"),
            });
        }
        Ok(Self { index, count })
    }

    /// The runs of this part, in grid order.
    pub fn select(&self, runs: Vec<SweepRun>) -> Vec<SweepRun> {
        runs.into_iter()
            .enumerate()
            .filter(|(i, _)| i % self.count == self.index)
            .map(|(_, r)| r)
            .collect()
    }
}

/// One run of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepRun {
    /// The preset name or configuration file, as `mphrl train` takes it.
    pub what: String,
    /// The run directory, `OUT/NAME/seed-S`.
    pub dir: PathBuf,
    /// The configuration the run trains (the preset or file with the run's seed; its
    /// name and seed name the run).
    pub config: TrainConfig,
}

/// What every run of a sweep is given.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SweepOptions {
    /// `--max-steps` of each run (it stops there and can be resumed).
    pub max_steps: Option<u64>,
    /// `--threads` of each run (default: the run's own, every core).
    pub threads: Option<usize>,
    /// `--no-tensorboard` for each run (no event files).
    pub no_tensorboard: bool,
}

impl SweepRun {
    /// The arguments of the run's `mphrl train` command (after the program).
    pub fn train_args(&self, options: &SweepOptions) -> Vec<String> {
        let mut args = vec![
            "train".to_string(),
            self.what.clone(),
            "--seed".into(),
            self.config.seed.to_string(),
            "--out".into(),
            self.dir.display().to_string(),
            "--resume".into(),
            "--quiet".into(),
        ];
        if let Some(m) = options.max_steps {
            args.extend(["--max-steps".into(), m.to_string()]);
        }
        if let Some(t) = options.threads {
            args.extend(["--threads".into(), t.to_string()]);
        }
        if options.no_tensorboard {
            args.push("--no-tensorboard".into());
        }
        args
    }

    /// Where the run's output goes when the sweep runs it.
    pub fn log_path(&self) -> PathBuf {
        self.dir.join("train.log")
    }

    /// Whether the run directory holds a finished run: `Ok(false)` when it holds none or
    /// one that is not finished; an error (the message) when it holds a finished run of
    /// another configuration, which `--resume` would refuse and skipping would pass off
    /// as this one.
    pub fn finished(&self) -> Result<bool, String> {
        match RunResults::load(&self.dir) {
            Ok(r) if r.status() == RunStatus::Finished => {
                if r.config.same_experiment(&self.config) {
                    Ok(true)
                } else {
                    Err(format!(
                        "{} holds a finished run of another configuration than {} seed {} \
                         (compare its config.toml); move it away or choose another --out",
                        self.dir.display(),
                        self.what,
                        self.config.seed
                    ))
                }
            }
            _ => Ok(false),
        }
    }
}

/// One entry of a sweep's list, `WHAT` or `WHAT@SEEDS`: the preset name or configuration
/// file, and its own seeds (`@0`, `@1,2`, `@0..5`) or, without them, the sweep's `seeds`.
/// A whole argument that is a preset or a file is taken as it is, even with an `@` in it.
fn entry(w: &str, seeds: Option<&[u64]>) -> Result<(String, Vec<u64>), SweepError> {
    let whole = presets::preset(w).is_some() || Path::new(w).is_file();
    match w.rsplit_once('@') {
        Some((what, own)) if !whole => Ok((what.to_string(), parse_seeds(own)?)),
        _ => seeds
            .map(|s| (w.to_string(), s.to_vec()))
            .ok_or_else(|| SweepError::NoSeeds {
                what: w.to_string(),
            }),
    }
}

/// The grid: every entry of `what` (preset names or configuration files, each perhaps with
/// its own seeds, `WHAT@SEEDS`) × its seeds (its own, or `seeds`), in that order
/// (entry-major), with directories under `out`. So a list is also a queue in priority
/// order: `a@0 b@0 a@1,2` runs seed 0 of both before seeds 1 and 2 of `a`. An entry may
/// come back with other seeds; two entries of one name must be the same experiment and
/// must not share a seed (their runs would share a directory).
pub fn plan(
    what: &[String],
    seeds: Option<&[u64]>,
    out: &Path,
) -> Result<Vec<SweepRun>, SweepError> {
    let mut runs: Vec<SweepRun> = Vec::new();
    for w in what {
        let (name, own) = entry(w, seeds)?;
        let config = match presets::preset(&name) {
            Some(c) => c,
            None if Path::new(&name).is_file() => TrainConfig::from_file(Path::new(&name))?,
            None => return Err(SweepError::Unknown { what: name }),
        };
        for seed in own {
            let run = SweepRun {
                what: name.clone(),
                dir: out.join(&config.name).join(format!("seed-{seed}")),
                config: TrainConfig {
                    seed,
                    ..config.clone()
                },
            };
            let clash = runs.iter().find(|r| {
                r.config.name == config.name
                    && (r.dir == run.dir
                        || !r.config.same_experiment(&TrainConfig {
                            seed: r.config.seed,
                            ..config.clone()
                        }))
            });
            if let Some(first) = clash {
                return Err(SweepError::SameName {
                    dir: out.join(&config.name).display().to_string(),
                    name: config.name,
                    first: first.what.clone(),
                    second: name,
                });
            }
            runs.push(run);
        }
    }
    Ok(runs)
}

/// Threads per run when `jobs` runs share the machine: max(1, cores / jobs).
pub fn threads_per_job(jobs: usize) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    (cores / jobs.max(1)).max(1)
}

/// A command line for a POSIX shell: words with characters the shell treats specially are
/// single-quoted.
pub fn shell_command(program: &Path, args: &[String]) -> String {
    let quote = |w: &str| {
        let plain = !w.is_empty()
            && w.chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c));
        if plain {
            w.to_string()
        } else {
            format!("'{}'", w.replace('\'', r"'\''"))
        }
    };
    std::iter::once(program.display().to_string().as_str())
        .chain(args.iter().map(String::as_str))
        .map(quote)
        .collect::<Vec<_>>()
        .join(" ")
}

/// How a run of the sweep ended.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// It had finished before the sweep started; not run again.
    Skipped,
    /// Every task has ended: `solved` of `tasks` reached the threshold, in `timesteps`
    /// steps in all.
    Done {
        /// Tasks solved.
        solved: usize,
        /// Tasks in the run.
        tasks: usize,
        /// Steps of the whole run (steps).
        timesteps: u64,
    },
    /// It stopped at `--max-steps` after `timesteps` steps; a rerun continues it.
    Stopped {
        /// Steps of the whole run so far (steps).
        timesteps: u64,
    },
    /// A signal stopped it after `timesteps` steps (its checkpoint written); a rerun
    /// continues it.
    Interrupted {
        /// Steps of the whole run as checkpointed (steps).
        timesteps: u64,
    },
    /// A signal stopped the sweep before this run started.
    NotStarted,
    /// The child failed (its exit status, or why it could not run).
    Failed {
        /// What happened.
        message: String,
    },
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Outcome::Skipped => write!(f, "finished already, skipped"),
            Outcome::Done {
                solved,
                tasks,
                timesteps,
            } => write!(
                f,
                "done: {solved}/{tasks} tasks solved in {timesteps} steps"
            ),
            Outcome::Stopped { timesteps } => write!(
                f,
                "stopped at {timesteps} steps (--max-steps); rerun the sweep to continue"
            ),
            Outcome::Interrupted { timesteps } => write!(
                f,
                "stopped by a signal at {timesteps} steps; rerun the sweep to continue"
            ),
            Outcome::NotStarted => write!(f, "not started (the sweep was stopped)"),
            Outcome::Failed { message } => write!(f, "FAILED: {message}"),
        }
    }
}

/// What the sweep reports as it goes.
#[derive(Clone, Debug)]
pub enum Event {
    /// Run `index` (into the runs given) started; its output goes to `log`.
    Started {
        /// Index into the runs.
        index: usize,
        /// Its log file.
        log: PathBuf,
    },
    /// Run `index` ended (or was skipped).
    Ended {
        /// Index into the runs.
        index: usize,
        /// How.
        outcome: Outcome,
    },
}

/// Runs `runs` as child processes of `program` (the `mphrl` executable), `jobs` at a time,
/// each with [`SweepRun::train_args`] and its stdout and stderr appended to
/// [`SweepRun::log_path`]. Finished runs are skipped. Each stop request of `interrupt` is
/// forwarded to the running children (which stop resumably), and no run starts after the
/// first. `on_event` sees every start and end, in the order they happen; returns the
/// outcome of every run, in the order of `runs`.
pub fn run(
    program: &Path,
    runs: &[SweepRun],
    options: &SweepOptions,
    jobs: usize,
    interrupt: Option<&Interrupt>,
    mut on_event: impl FnMut(&Event),
) -> Vec<Outcome> {
    let mut outcomes = vec![Outcome::Skipped; runs.len()];
    let next = AtomicUsize::new(0);
    let (send, receive) = mpsc::channel::<Event>();
    std::thread::scope(|scope| {
        for _ in 0..jobs.max(1).min(runs.len()) {
            let send = send.clone();
            let next = &next;
            scope.spawn(move || loop {
                let index = next.fetch_add(1, Ordering::Relaxed);
                let Some(r) = runs.get(index) else { break };
                let outcome = match r.finished() {
                    _ if interrupt.is_some_and(Interrupt::requested) => Outcome::NotStarted,
                    Ok(true) => Outcome::Skipped,
                    Err(message) => Outcome::Failed { message },
                    Ok(false) => {
                        // The receiver lives until every worker has ended.
                        let _ = send.send(Event::Started {
                            index,
                            log: r.log_path(),
                        });
                        run_one(program, r, options, interrupt)
                    }
                };
                let _ = send.send(Event::Ended { index, outcome });
            });
        }
        drop(send);
        for event in receive {
            if let Event::Ended { index, outcome } = &event {
                outcomes[*index] = outcome.clone();
            }
            on_event(&event);
        }
    });
    outcomes
}

/// Runs one child to its end, forwarding `interrupt`'s stop requests to it.
fn run_one(
    program: &Path,
    r: &SweepRun,
    options: &SweepOptions,
    interrupt: Option<&Interrupt>,
) -> Outcome {
    let args = r.train_args(options);
    let log_path = r.log_path();
    let spawned = std::fs::create_dir_all(&r.dir)
        .and_then(|()| OpenOptions::new().create(true).append(true).open(&log_path))
        .and_then(|mut log| {
            writeln!(log, "$ {}", shell_command(program, &args))?;
            let err = log.try_clone()?;
            let mut child = Command::new(program)
                .args(&args)
                .stdin(Stdio::null())
                .stdout(log)
                .stderr(err)
                .spawn()?;
            let mut forwarded = 0;
            loop {
                if let Some(status) = child.try_wait()? {
                    return Ok(status);
                }
                if let Some(i) = interrupt.filter(|i| i.requests() > forwarded) {
                    forwarded = i.requests();
                    let signal = i.signal().unwrap_or(signal_hook::consts::SIGTERM);
                    // A child that has just exited cannot be signalled; try_wait sees it.
                    let _ = crate::interrupt::send(child.id(), signal);
                }
                std::thread::sleep(std::time::Duration::from_millis(50));
            }
        });
    match spawned {
        Err(e) => Outcome::Failed {
            message: format!("{}: {e}", log_path.display()),
        },
        Ok(status) if status.code() == Some(EXIT_STOPPED) => match RunResults::load(&r.dir) {
            Ok(results) => Outcome::Interrupted {
                timesteps: results.total_timesteps(),
            },
            Err(e) => Outcome::Failed {
                message: format!("stopped by a signal, but its results cannot be read: {e}"),
            },
        },
        Ok(status) if !status.success() => Outcome::Failed {
            message: format!("{status}; see {}", log_path.display()),
        },
        Ok(_) => match RunResults::load(&r.dir) {
            Err(e) => Outcome::Failed {
                message: format!("exited normally, but its results cannot be read: {e}"),
            },
            Ok(results) => match results.status() {
                RunStatus::Finished => Outcome::Done {
                    solved: results.tasks.iter().filter(|t| t.solved).count(),
                    tasks: results.task_ids.len(),
                    timesteps: results.total_timesteps(),
                },
                RunStatus::InProgress { .. } => Outcome::Stopped {
                    timesteps: results.total_timesteps(),
                },
            },
        },
    }
}

/// The sbatch script of a sweep on a Slurm cluster: one array task per run (`runs` of
/// them), each `program sweep WHAT... --seeds SEEDS --out OUT --shard auto` in `workdir`
/// (`sweep_args` are the words after `sweep`, with `--shard auto` among them), its output
/// appended to `out/slurm-JOB_TASK.out` (`out` relative to `workdir`, and existing before
/// the job starts: Slurm does not create it). `--requeue`
/// puts a preempted task back in the queue, `--signal=B:USR1@90` warns the script 90 s
/// before the time limit; the script forwards that (and a SIGTERM) to the sweep, which
/// stops its run resumably, and requeues its task when the sweep exits with
/// [`EXIT_STOPPED`], so a run longer than the time limit continues in the next slot.
pub fn slurm_script(
    program: &Path,
    workdir: &Path,
    out: &Path,
    sweep_args: &[String],
    runs: usize,
) -> String {
    let mut args = vec!["sweep".to_string()];
    args.extend_from_slice(sweep_args);
    let command = shell_command(program, &args);
    let workdir = shell_command(workdir, &[]);
    let output = shell_command(&out.join("slurm-%A_%a.out"), &[]);
    format!(
        r#"#!/bin/bash
# Written by `mphrl sweep ... --slurm`: `sbatch` this file. One array task per run; each
# runs its part of the sweep (--shard auto reads SLURM_ARRAY_TASK_ID) and resumes it from
# its checkpoint when the task is requeued. Add your cluster's --time, --partition,
# --cpus-per-task and --mem below.
#SBATCH --job-name=mphrl-sweep
#SBATCH --array=0-{last}
#SBATCH --requeue
#SBATCH --signal=B:USR1@90
#SBATCH --open-mode=append
#SBATCH --output={output}
#SBATCH --chdir={workdir}

# Slurm signals this script; the sweep stops its run after the iteration in progress.
trap 'kill -USR1 "$pid" 2>/dev/null' USR1 TERM
{command} &
pid=$!
wait "$pid"
status=$?
# A trapped signal interrupts `wait`: wait again until the sweep has exited.
while kill -0 "$pid" 2>/dev/null; do
    wait "$pid"
    status=$?
done
# {stopped}: stopped by a signal, resumable. A preemption requeues the task already
# (--requeue); before a time limit, the task requeues itself.
# (This task only: the array's own job id would requeue every task.)
if [ "$status" -eq {stopped} ]; then
    scontrol requeue "${{SLURM_ARRAY_JOB_ID}}_${{SLURM_ARRAY_TASK_ID}}" 2>/dev/null || true
fi
exit "$status"
"#,
        last = runs.max(1) - 1,
        stopped = EXIT_STOPPED,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_from_ranges_and_lists() {
        assert_eq!(parse_seeds("0..5").unwrap(), vec![0, 1, 2, 3, 4]);
        assert_eq!(parse_seeds("3..4").unwrap(), vec![3]);
        assert_eq!(parse_seeds("0,3,7").unwrap(), vec![0, 3, 7]);
        assert_eq!(parse_seeds("9").unwrap(), vec![9]);
        for bad in ["5..5", "6..2", "a..3", "1,,2", "-1", "1,1", ""] {
            let e = parse_seeds(bad).unwrap_err().to_string();
            assert!(e.starts_with(&format!("--seeds {bad}:")), "{e}");
        }
    }

    #[test]
    fn shards_partition_the_grid() {
        assert_eq!(
            "2/10".parse::<Shard>().unwrap(),
            Shard {
                index: 2,
                count: 10
            }
        );
        for bad in ["3/3", "1", "a/2", "1/0", "-1/2"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
        let runs = plan(
            &["point-l-maze-mphrl".into(), "point-l-maze-ppo".into()],
            Some(&[0, 1, 2, 3, 4]),
            Path::new("runs"),
        )
        .unwrap();
        assert_eq!(runs.len(), 10);
        for count in 1..=4 {
            let mut seen: Vec<SweepRun> = (0..count)
                .flat_map(|index| Shard { index, count }.select(runs.clone()))
                .collect();
            assert_eq!(seen.len(), runs.len(), "{count} shards");
            seen.sort_by(|a, b| a.dir.cmp(&b.dir));
            seen.dedup();
            assert_eq!(seen.len(), runs.len(), "every run in exactly one shard");
        }
        let third = Shard { index: 1, count: 3 }.select(runs.clone());
        assert_eq!(
            third,
            vec![runs[1].clone(), runs[4].clone(), runs[7].clone()]
        );
    }

    #[test]
    fn shards_come_from_a_job_arrays_environment() {
        let env = |vars: &[(&str, &str)]| {
            let vars: Vec<(String, String)> = vars
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect();
            Shard::from_env(move |name| {
                vars.iter().find(|(k, _)| k == name).map(|(_, v)| v.clone())
            })
        };
        let slurm = env(&[
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ]);
        assert_eq!(slurm.unwrap(), Shard { index: 3, count: 4 });
        let offset = env(&[
            ("SLURM_ARRAY_TASK_ID", "14"),
            ("SLURM_ARRAY_TASK_COUNT", "5"),
            ("SLURM_ARRAY_TASK_MIN", "10"),
            ("SLURM_ARRAY_TASK_STEP", "2"),
        ]);
        assert_eq!(offset.unwrap(), Shard { index: 2, count: 5 });
        let k8s = env(&[("JOB_COMPLETION_INDEX", "0"), ("MPHRL_SHARD_COUNT", "2")]);
        assert_eq!(k8s.unwrap(), Shard { index: 0, count: 2 });
        for (vars, message) in [
            (&[][..], "neither SLURM_ARRAY_TASK_ID"),
            (
                &[("JOB_COMPLETION_INDEX", "1")][..],
                "MPHRL_SHARD_COUNT is not",
            ),
            (
                &[
                    ("SLURM_ARRAY_TASK_ID", "4"),
                    ("SLURM_ARRAY_TASK_COUNT", "4"),
                ][..],
                "part 4 of 4",
            ),
            (
                &[
                    ("SLURM_ARRAY_TASK_ID", "x"),
                    ("SLURM_ARRAY_TASK_COUNT", "4"),
                ][..],
                "SLURM_ARRAY_TASK_ID=x",
            ),
        ] {
            let e = env(vars).unwrap_err().to_string();
            assert!(
                e.starts_with("--shard auto: ") && e.contains(message),
                "{e}"
            );
        }
    }

    #[test]
    fn the_slurm_script_is_an_array_that_requeues_and_forwards_signals() {
        let args: Vec<String> = ["quickstart", "--seeds", "0..3", "--shard", "auto"]
            .map(String::from)
            .to_vec();
        let script = slurm_script(
            Path::new("/opt/mphrl"),
            Path::new("/my runs"),
            Path::new("runs"),
            &args,
            3,
        );
        for line in [
            "#SBATCH --array=0-2",
            "#SBATCH --requeue",
            "#SBATCH --signal=B:USR1@90",
            "#SBATCH --chdir='/my runs'",
            "#SBATCH --output=runs/slurm-%A_%a.out",
            "/opt/mphrl sweep quickstart --seeds 0..3 --shard auto &",
            "if [ \"$status\" -eq 75 ]; then",
            "    scontrol requeue \"${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}\" 2>/dev/null || true",
        ] {
            assert!(
                script.lines().any(|l| l == line),
                "{line} missing:\n{script}"
            );
        }
    }

    #[test]
    fn commands_quote_what_the_shell_would_split() {
        let args = vec!["train".to_string(), "my runs/a b".into(), "it's".into()];
        assert_eq!(
            shell_command(Path::new("/bin/mphrl"), &args),
            r"/bin/mphrl train 'my runs/a b' 'it'\''s'"
        );
    }

    #[test]
    fn plan_names_directories_and_refuses_unknown_or_clashing_entries() {
        let runs = plan(&["point-l-maze-ppo".into()], Some(&[4]), Path::new("out")).unwrap();
        assert_eq!(runs[0].dir, Path::new("out/point-l-maze-ppo/seed-4"));
        assert_eq!(
            runs[0].train_args(&SweepOptions {
                max_steps: Some(100),
                threads: Some(2),
                no_tensorboard: true,
            }),
            [
                "train",
                "point-l-maze-ppo",
                "--seed",
                "4",
                "--out",
                "out/point-l-maze-ppo/seed-4",
                "--resume",
                "--quiet",
                "--max-steps",
                "100",
                "--threads",
                "2",
                "--no-tensorboard"
            ]
        );
        let e = plan(&["no-such-preset".into()], Some(&[0]), Path::new("out")).unwrap_err();
        assert!(e.to_string().starts_with("no-such-preset: neither"), "{e}");
        let twice = ["quickstart".to_string(), "quickstart".into()];
        let e = plan(&twice, Some(&[0]), Path::new("out")).unwrap_err();
        assert!(e.to_string().contains("out/quickstart"), "{e}");
    }

    #[test]
    fn entries_with_their_own_seeds_make_a_queue_in_their_order() {
        let what = |w: &[&str]| w.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let queue = what(&["quickstart@0", "point-l-maze-ppo", "quickstart@1..3"]);
        let runs = plan(&queue, Some(&[5]), Path::new("q")).unwrap();
        let dirs: Vec<_> = runs.iter().map(|r| r.dir.display().to_string()).collect();
        assert_eq!(
            dirs,
            [
                "q/quickstart/seed-0",
                "q/point-l-maze-ppo/seed-5",
                "q/quickstart/seed-1",
                "q/quickstart/seed-2"
            ]
        );
        assert!(runs.iter().all(|r| !r.what.contains('@')));
        assert_eq!(
            runs[3].train_args(&SweepOptions::default())[1..4],
            ["quickstart", "--seed", "2"]
        );
        // Without --seeds every entry needs its own.
        let e = plan(
            &what(&["quickstart@0", "point-l-maze-ppo"]),
            None,
            Path::new("q"),
        )
        .unwrap_err();
        assert!(
            e.to_string().starts_with("point-l-maze-ppo: no seeds"),
            "{e}"
        );
        // One seed twice, and two experiments under one name, are refused.
        let e = plan(
            &what(&["quickstart@0,1", "quickstart@1"]),
            None,
            Path::new("q"),
        )
        .unwrap_err();
        assert!(e.to_string().contains("q/quickstart"), "{e}");
        let file = std::env::temp_dir().join(format!("mphrl-sweep-{}.toml", std::process::id()));
        let other = TrainConfig {
            lifelong: crate::experiment::config::LifelongConfig {
                task_budget: 12_345,
                ..presets::preset("quickstart").unwrap().lifelong
            },
            ..presets::preset("quickstart").unwrap()
        };
        std::fs::write(&file, other.to_toml()).unwrap();
        let e = plan(
            &what(&["quickstart@0", &format!("{}@1", file.display())]),
            None,
            Path::new("q"),
        )
        .unwrap_err();
        std::fs::remove_file(&file).unwrap();
        assert!(e.to_string().contains("different experiments"), "{e}");
        // Bad seeds after the `@` are the seeds' error.
        let e = plan(&what(&["quickstart@x"]), None, Path::new("q")).unwrap_err();
        assert!(e.to_string().starts_with("--seeds x"), "{e}");
    }
}
