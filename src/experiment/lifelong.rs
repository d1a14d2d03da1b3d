//! The lifelong loop, Algorithm 2: for each task in turn, keep the subpolicies, RESET the
//! gating controller, its target, the value baseline, the normalizer and the optimizers,
//! and train (Algorithm 1) until the moving success rate reaches the threshold or the
//! task's budget is spent; record the timesteps each task took.
//!
//! A run lives in a directory: `config.toml` (the resolved configuration), `metrics.csv`
//! (one row per iteration), `tasks.csv` (timesteps per task), `checkpoint.bin` (everything
//! needed to continue exactly, written atomically after every iteration) and
//! `policy-after-task-N.json` (the subpolicies after each task, for the "experience"
//! experiment) and TensorBoard event files (`events.out.tfevents.*`, the same numbers as
//! metrics.csv: src/tensorboard.rs). An interrupted run resumes from its checkpoint and
//! continues as if it had not stopped.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::config::{ConfigError, LifelongConfig, TrainConfig};
use super::primitives::{learn_corridor_primitives, LearnError};
use crate::env::{ActorState, Env, Task, TaskError, VecEnv};
use crate::evaluation::{evaluate, release_success_rate, Evaluation};
use crate::io::{write_atomic, FileLock, LockError};
use crate::mphrl::{
    Agent, AgentConfig, IterationStats, Method, MixturePolicy, PrimitivesConfig, TaskProgress,
};
use crate::tensorboard::{self, metric_tag, task_tag, EventWriter, Payload};

/// How a task ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskRecord {
    /// Task index (0-based).
    pub index: usize,
    /// The task's name (its maze's, or `task-N` for pick-and-place).
    pub name: String,
    /// Environment steps it took.
    pub timesteps: u64,
    /// Whether the threshold was reached (else the budget ran out).
    pub solved: bool,
}

/// Where the run is.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RunState {
    /// Current task index.
    pub task: usize,
    /// Steps in the current task.
    pub task_timesteps: u64,
    /// Steps in the whole run.
    pub total_timesteps: u64,
    /// Iterations in the whole run.
    pub iteration: u64,
    /// Success rates of the current task's last iterations in which episodes ended (the
    /// moving window).
    pub window: Vec<f32>,
    /// Finished tasks.
    pub tasks: Vec<TaskRecord>,
    /// Whether the agent was prepared (RESET) for the current task.
    pub task_prepared: bool,
}

impl RunState {
    /// Whether the run is over: every task has ended, or (with `stop_at_unsolved`) the
    /// last one ran out of budget.
    pub fn finished(&self, tasks: usize, lifelong: &LifelongConfig) -> bool {
        run_over(&self.tasks, tasks, lifelong)
    }
}

/// Whether a run whose `ended` tasks are these, of `tasks` in all, is over: every task has
/// ended, or (with `stop_at_unsolved`) the last one ran out of budget.
pub fn run_over(ended: &[TaskRecord], tasks: usize, lifelong: &LifelongConfig) -> bool {
    ended.len() >= tasks || (lifelong.stop_at_unsolved && ended.last().is_some_and(|t| !t.solved))
}

/// The moving success rate of a task's `window` (the success rates of its last
/// iterations in which episodes ended; 0 when empty) and whether the task counts as
/// solved: the window holds at least `min_window` entries and its mean reaches the
/// threshold.
pub fn moving_success(window: &[f32], lifelong: &LifelongConfig) -> (f32, bool) {
    let moving = if window.is_empty() {
        0.0
    } else {
        window.iter().sum::<f32>() / window.len() as f32
    };
    let solved = window.len() >= lifelong.min_window && moving >= lifelong.success_threshold;
    (moving, solved)
}

/// One row of `metrics.csv`.
#[derive(Clone, Debug, Serialize)]
pub struct IterationRecord {
    /// Task index.
    pub task: usize,
    /// Iteration of the run (1-based).
    pub iteration: u64,
    /// Steps in the whole run after this iteration.
    pub timesteps: u64,
    /// Steps in this task after this iteration.
    pub task_timesteps: u64,
    /// Moving success rate of the task.
    pub moving_success_rate: f32,
    /// The iteration's statistics.
    #[serde(flatten)]
    pub stats: IterationStats,
    /// Environment steps per second of wall time in this iteration (the only column that
    /// depends on the machine).
    pub steps_per_second: f64,
    /// Release attempts that ended in the iteration's rollout: failed, successful.
    pub releases: [usize; 2],
    /// The evaluation from the standard start, on the iterations where one ran.
    pub evaluation: Option<Evaluation>,
}

/// What watches a run (a progress bar, a log).
pub trait Observer {
    /// After every iteration.
    fn iteration(&mut self, run: &RunInfo<'_>, record: &IterationRecord);
    /// When a task ends.
    fn task_end(&mut self, run: &RunInfo<'_>, record: &TaskRecord);
    /// Asked before each iteration: whether the run should stop there (after the last
    /// iteration's checkpoint, so it can be resumed), as a signal asks `mphrl train` to.
    fn stop(&self) -> bool {
        false
    }
}

/// Read-only facts about a run for observers.
pub struct RunInfo<'a> {
    /// The configuration.
    pub config: &'a TrainConfig,
    /// The tasks.
    pub tasks: &'a [Task],
}

/// Errors of a run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// A configuration problem.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A task's maze file or name.
    #[error(transparent)]
    Task(#[from] TaskError),
    /// Building the agent.
    #[error(transparent)]
    Agent(#[from] crate::mphrl::agent::AgentError),
    /// Learning the model primitives the run needs.
    #[error(transparent)]
    Primitives(#[from] LearnError),
    /// Another process trains in the run directory.
    #[error(transparent)]
    Lock(#[from] LockError),
    /// A TensorBoard event file of the run directory.
    #[error(transparent)]
    Events(#[from] crate::tensorboard::EventFileError),
    /// A file of the run directory.
    #[error("{file}: {message}")]
    File {
        /// The file.
        file: String,
        /// What went wrong.
        message: String,
    },
}

/// Creates `dir` if needed and takes its run lock.
fn lock_dir(dir: &Path) -> Result<FileLock, RunError> {
    std::fs::create_dir_all(dir).map_err(|e| file_error(dir, e))?;
    Ok(FileLock::acquire(&Run::lock_path(dir))?)
}

fn file_error(path: &Path, message: impl std::fmt::Display) -> RunError {
    RunError::File {
        file: path.display().to_string(),
        message: message.to_string(),
    }
}

const MAGIC: &[u8; 8] = b"MPHRLCK2";
/// The header of checkpoints written before they carried a checksum (still read).
const MAGIC_UNCHECKED: &[u8; 8] = b"MPHRLCK1";

/// What `checkpoint.bin` holds (postcard after an 8-byte magic). The configuration is
/// kept as its TOML text: its tagged enums need a self-describing format.
#[derive(Serialize, Deserialize)]
struct Checkpoint {
    config: String,
    agent: Agent,
    state: RunState,
    actors: Vec<ActorState>,
}

/// A training run bound to its directory.
pub struct Run {
    config: TrainConfig,
    dir: PathBuf,
    tasks: Vec<Task>,
    agent: Agent,
    state: RunState,
    envs: Option<VecEnv<Box<dyn Env>>>,
    /// Whether to write TensorBoard event files ([`Run::set_tensorboard`]).
    tensorboard: bool,
    /// This session's event file, opened at its first iteration.
    events: Option<EventWriter>,
    /// Held while the run is open: a second process on the directory is refused.
    _lock: FileLock,
}

impl Run {
    /// The checkpoint file of a run directory.
    pub fn checkpoint_path(dir: &Path) -> PathBuf {
        dir.join("checkpoint.bin")
    }

    /// The lock file of a run directory (it holds the pid of the process training it).
    pub fn lock_path(dir: &Path) -> PathBuf {
        dir.join("run.lock")
    }

    /// Opens the run in `dir`: with `resume`, continues it from its checkpoint, or starts
    /// it cleanly if it was stopped before its first checkpoint (it has nothing to lose);
    /// without, starts a new run ([`Run::create`]).
    pub fn open(config: TrainConfig, dir: &Path, resume: bool) -> Result<Self, RunError> {
        if resume && Self::checkpoint_path(dir).exists() {
            Self::resume(config, dir)
        } else if resume {
            Self::restart_unstarted(config, dir)
        } else {
            Self::create(config, dir)
        }
    }

    /// Starts a new run in `dir` (created if needed; refused if it already holds a run,
    /// so nothing is overwritten).
    pub fn create(config: TrainConfig, dir: &Path) -> Result<Self, RunError> {
        config.validate("<config>")?;
        let lock = lock_dir(dir)?;
        if Self::checkpoint_path(dir).exists() || dir.join("metrics.csv").exists() {
            return Err(file_error(
                dir,
                "holds a run already: resume it (--resume) or choose another directory",
            ));
        }
        Self::start(config, dir, lock)
    }

    /// A run stopped before its first checkpoint (its directory has `config.toml` and
    /// headers, at most the first iteration's metrics row, perhaps learned primitives, but
    /// no `checkpoint.bin`) starts again from the beginning, reusing what it had learned
    /// before its first iteration. A directory of another experiment, or one whose
    /// checkpoint was lost after more iterations, is refused.
    fn restart_unstarted(config: TrainConfig, dir: &Path) -> Result<Self, RunError> {
        config.validate("<config>")?;
        let lock = lock_dir(dir)?;
        // The first iteration appends its row before the first checkpoint is written: more
        // rows without a checkpoint mean the checkpoint was lost, and starting over would
        // destroy them.
        let metrics = dir.join("metrics.csv");
        if let Ok(text) = std::fs::read_to_string(&metrics) {
            let rows = text
                .lines()
                .skip(1)
                .filter(|l| !l.trim().is_empty())
                .count();
            if rows > 1 {
                return Err(file_error(
                    &metrics,
                    format!(
                        "has {rows} iterations but there is no checkpoint.bin beside it: the \
                         checkpoint was lost; move the directory away to start the run again"
                    ),
                ));
            }
        }
        let config_path = dir.join("config.toml");
        if config_path.exists() {
            let theirs = TrainConfig::from_file(&config_path)?;
            if !theirs.same_experiment(&config) {
                return Err(file_error(
                    &config_path,
                    "belongs to a run of another configuration: choose another directory",
                ));
            }
        }
        Self::start(config, dir, lock)
    }

    fn start(config: TrainConfig, dir: &Path, lock: FileLock) -> Result<Self, RunError> {
        let tasks = config.env.load_tasks()?;
        let probe = config.env.build(&tasks[0]);
        let mut agent = Agent::new(
            learned_primitives_file(&config, dir)?,
            probe.observation_dim(),
            probe.action_dim(),
            config.seed,
        )?;
        if let Some(file) = &config.lifelong.start_from {
            agent.policy = load_policy(file, &agent.policy)?;
        }
        write_atomic(&dir.join("config.toml"), config.to_toml().as_bytes())
            .map_err(|e| file_error(&dir.join("config.toml"), e))?;
        let run = Self {
            config,
            dir: dir.to_path_buf(),
            tasks,
            agent,
            state: RunState::default(),
            envs: None,
            tensorboard: true,
            events: None,
            _lock: lock,
        };
        // Event files of an earlier start that never reached its first checkpoint.
        tensorboard::keep_through(dir, 0)?;
        run.write_metrics_header()?;
        run.write_tasks()?;
        Ok(run)
    }

    /// Continues the run in `dir` from its checkpoint. `config` must be the run's own
    /// (the one in its `config.toml`); another is refused.
    pub fn resume(config: TrainConfig, dir: &Path) -> Result<Self, RunError> {
        let lock = lock_dir(dir)?;
        let path = Self::checkpoint_path(dir);
        let ck = read_checkpoint(&path)?;
        let theirs = TrainConfig::from_toml_str(&ck.config, &path.display().to_string());
        match theirs {
            // The same experiment needs no task loaded to tell (a missing maze file is then
            // reported as itself, below).
            Ok(c) if c.same_experiment(&config) => {}
            Ok(c) if config.continues(&c) => tracing::info!(
                "{}: the run ({}, {} task(s)) continues as {} ({} task(s), its evaluation)",
                dir.display(),
                c.name,
                c.env.num_tasks(),
                config.name,
                config.env.num_tasks()
            ),
            _ => {
                return Err(file_error(
                    &path,
                    "was written by a run with another configuration (compare with config.toml beside it)",
                ))
            }
        }
        let tasks = config.env.load_tasks()?;
        let probe = config.env.build(&tasks[0]);
        if ck.agent.obs_dim != probe.observation_dim() || ck.agent.act_dim != probe.action_dim() {
            return Err(file_error(
                &path,
                "networks do not fit the environment's observation and action sizes",
            ));
        }
        let agent = ck.agent.restored(config.agent.clone());
        let mut run = Self {
            config,
            dir: dir.to_path_buf(),
            tasks,
            agent,
            state: ck.state,
            envs: None,
            tensorboard: true,
            events: None,
            _lock: lock,
        };
        // A checkpoint written as a task ended has no actors: the next task's are built
        // fresh, as in a run that never stopped.
        if !ck.actors.is_empty() && !run.state.finished(run.tasks.len(), &run.config.lifelong) {
            let mut envs = run.build_envs();
            envs.load_state(&ck.actors)
                .map_err(|e| file_error(&path, e))?;
            run.envs = Some(envs);
        }
        run.truncate_metrics()?;
        tensorboard::keep_through(dir, run.state.total_timesteps)?;
        // The same experiment, perhaps on another thread count: config.toml says which.
        let config_path = dir.join("config.toml");
        write_atomic(&config_path, run.config.to_toml().as_bytes())
            .map_err(|e| file_error(&config_path, e))?;
        Ok(run)
    }

    /// Whether the run writes TensorBoard event files (on unless turned off here, before
    /// [`Run::train`]; the files of earlier sessions are kept either way).
    pub fn set_tensorboard(&mut self, on: bool) {
        self.tensorboard = on;
        if !on {
            self.events = None;
        }
    }

    /// The run's state.
    pub fn state(&self) -> &RunState {
        &self.state
    }

    /// The agent.
    pub fn agent(&self) -> &Agent {
        &self.agent
    }

    /// The tasks.
    pub fn tasks(&self) -> &[Task] {
        &self.tasks
    }

    fn build_envs(&self) -> VecEnv<Box<dyn Env>> {
        let task = &self.tasks[self.state.task];
        let envs = (0..self.config.agent.ppo.actors)
            .map(|_| self.config.env.build(task))
            .collect();
        // Each task's reset seeds: a stream of the run seed and the task.
        let seed =
            self.config.seed ^ (0x9E37_79B9_7F4A_7C15u64.wrapping_mul(self.state.task as u64 + 1));
        let v = VecEnv::new(envs, seed);
        match self.config.threads {
            Some(t) => v.with_threads(t),
            None => v,
        }
    }

    /// Trains until every task has ended, or until the run has taken `max_steps` steps in
    /// all (then it can be resumed). Returns whether every task has ended.
    pub fn train(
        &mut self,
        max_steps: Option<u64>,
        observer: &mut dyn Observer,
    ) -> Result<bool, RunError> {
        let lc = self.config.lifelong.clone();
        while !self.state.finished(self.tasks.len(), &lc) {
            if max_steps.is_some_and(|m| self.state.total_timesteps >= m) || observer.stop() {
                return Ok(false);
            }
            if self.tensorboard && self.events.is_none() {
                self.open_events()?;
            }
            if !self.state.task_prepared {
                self.prepare_task()?;
            }
            let mut envs = match self.envs.take() {
                Some(e) => e,
                None => self.build_envs(),
            };
            let t0 = Instant::now();
            let progress = TaskProgress {
                source_task: self.state.task == 0 && lc.start_from.is_none(),
                timesteps: self.state.task_timesteps,
                budget: lc.task_budget,
            };
            let (rollout, episodes) = self.agent.collect(&mut envs);
            // The update on the actors' threads (its subpolicies and value network in
            // parallel; the numbers do not depend on the thread count).
            let agent = &mut self.agent;
            let stats = envs.install(|| agent.update(&rollout, &episodes, progress));
            let steps = rollout.len() as u64;
            let s = &mut self.state;
            s.task_timesteps += steps;
            s.total_timesteps += steps;
            s.iteration += 1;
            // Iterations in which no episode ended carry no success rate.
            if stats.episodes > 0 {
                s.window.push(stats.success_rate);
                if s.window.len() > lc.success_window {
                    s.window.remove(0);
                }
            }
            let (moving, solved) = moving_success(&s.window, &lc);
            // Timed before the evaluation: the column is the training's speed.
            let (elapsed, iteration) = (t0.elapsed(), s.iteration);
            let evaluation = self.evaluation(iteration);
            let s = &self.state;
            let record = IterationRecord {
                task: s.task,
                iteration: s.iteration,
                timesteps: s.total_timesteps,
                task_timesteps: s.task_timesteps,
                moving_success_rate: moving,
                stats,
                steps_per_second: steps as f64 / elapsed.as_secs_f64(),
                releases: rollout.releases,
                evaluation,
            };
            let row = self.metrics_row(&record);
            self.append_metrics(&row)?;
            self.write_iteration_events(&record, &row)?;
            let info = RunInfo {
                config: &self.config,
                tasks: &self.tasks,
            };
            observer.iteration(&info, &record);
            if solved || self.state.task_timesteps >= lc.task_budget {
                let task = TaskRecord {
                    index: self.state.task,
                    name: self.tasks[self.state.task].name(),
                    timesteps: self.state.task_timesteps,
                    solved,
                };
                let policy_file = self
                    .dir
                    .join(format!("policy-after-task-{}.json", self.state.task + 1));
                let text = serde_json::to_string(&self.agent.policy).expect("a policy serializes");
                write_atomic(&policy_file, text.as_bytes())
                    .map_err(|e| file_error(&policy_file, e))?;
                self.state.tasks.push(task.clone());
                self.state.task += 1;
                self.state.task_timesteps = 0;
                self.state.window.clear();
                self.state.task_prepared = false;
                self.write_tasks()?;
                self.write_task_events(&task)?;
                observer.task_end(
                    &RunInfo {
                        config: &self.config,
                        tasks: &self.tasks,
                    },
                    &task,
                );
                self.envs = None;
            } else {
                self.envs = Some(envs);
            }
            self.write_checkpoint()?;
        }
        Ok(true)
    }

    /// The evaluation due after the run's `iteration`-th iteration, if any: the current
    /// task from its standard start, on seeds fixed per run and task.
    fn evaluation(&self, iteration: u64) -> Option<Evaluation> {
        let c = &self.config.evaluation;
        (c.every > 0 && iteration.is_multiple_of(c.every)).then(|| {
            let task = self.state.task;
            let seed = self.config.seed ^ 0xE7A1_0000_0000_0001u64.wrapping_mul(task as u64 + 1);
            evaluate(
                &self.agent,
                &self.config.env,
                &self.tasks[task],
                c.episodes,
                seed,
                c.mean_action,
            )
        })
    }

    /// RESET (and the ablations) at the start of a task after the first.
    fn prepare_task(&mut self) -> Result<(), RunError> {
        let lc = &self.config.lifelong;
        if self.state.task > 0 {
            let ppo = self.config.agent.method == Method::Ppo;
            if lc.reset || ppo {
                self.agent.reset_task_parts(!lc.transfer_gating || ppo)?;
            }
            if lc.reinit_subpolicies || ppo {
                self.agent.reinit_subpolicies()?;
            }
            if let Some(n) = lc.relearn_from.filter(|&n| self.state.task >= n) {
                let file = self.dir.join(format!("policy-after-task-{n}.json"));
                self.agent.policy = load_policy(&file, &self.agent.policy)?;
            }
        }
        self.state.task_prepared = true;
        Ok(())
    }

    fn write_checkpoint(&self) -> Result<(), RunError> {
        let ck = Checkpoint {
            config: self.config.to_toml(),
            agent: self.agent.clone(),
            state: self.state.clone(),
            actors: self
                .envs
                .as_ref()
                .map(|e| e.save_state())
                .unwrap_or_default(),
        };
        let payload = postcard::to_stdvec(&ck).expect("a checkpoint serializes");
        let bytes = crate::io::frame(MAGIC, &payload);
        let path = Self::checkpoint_path(&self.dir);
        write_atomic(&path, &bytes).map_err(|e| file_error(&path, e))
    }

    fn metrics_path(&self) -> PathBuf {
        self.dir.join("metrics.csv")
    }

    /// The header line of this run's metrics.csv.
    fn metrics_header(&self) -> String {
        metrics_header(self.config.env.reward_terms())
    }

    fn write_metrics_header(&self) -> Result<(), RunError> {
        let path = self.metrics_path();
        write_atomic(&path, (self.metrics_header() + "\n").as_bytes())
            .map_err(|e| file_error(&path, e))
    }

    /// The fields of `metrics.csv`'s row of `r`, in [`Run::metrics_header`]'s order.
    fn metrics_row(&self, r: &IterationRecord) -> Vec<String> {
        let s = &r.stats;
        let p = &s.ppo;
        let row = [
            r.task.to_string(),
            r.iteration.to_string(),
            r.timesteps.to_string(),
            r.task_timesteps.to_string(),
            s.success_rate.to_string(),
            r.moving_success_rate.to_string(),
            s.mean_return.to_string(),
            s.mean_length.to_string(),
            s.episodes.to_string(),
            p.policy_loss.to_string(),
            p.value_loss.to_string(),
            p.approx_kl.to_string(),
            p.clip_fraction.to_string(),
            p.explained_variance.to_string(),
            s.gating_loss.to_string(),
            s.gating_accuracy.to_string(),
            s.lr_mult.to_string(),
            format!("{:.1}", r.steps_per_second),
            (r.releases[0] + r.releases[1]).to_string(),
            release_success_rate(r.releases).to_string(),
        ];
        let e = r.evaluation.as_ref();
        let eval = |f: fn(&Evaluation) -> String| e.map_or(String::new(), f);
        let row = row.into_iter().chain([
            eval(|e| e.success_rate.to_string()),
            eval(|e| e.mean_return.to_string()),
            eval(|e| (e.releases[0] + e.releases[1]).to_string()),
            eval(|e| release_success_rate(e.releases).to_string()),
        ]);
        let terms = self.config.env.reward_terms().len();
        let row = row.chain(s.reward_terms[..terms].iter().map(|x| x.to_string()));
        let mean = |f: fn((f32, f32)) -> f32| {
            e.and_then(|e| e.mean_action)
                .map_or(String::new(), |m| f(m).to_string())
        };
        row.chain([mean(|m| m.0), mean(|m| m.1)]).collect()
    }

    fn append_metrics(&self, row: &[String]) -> Result<(), RunError> {
        let path = self.metrics_path();
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .map_err(|e| file_error(&path, e))?;
        writeln!(f, "{}", row.join(",")).map_err(|e| file_error(&path, e))
    }

    /// Starts this session's event file with the configuration as a text summary (at the
    /// step the session starts from).
    fn open_events(&mut self) -> Result<(), RunError> {
        let s = &self.state;
        let mut events = EventWriter::create(&self.dir, s.iteration, s.total_timesteps)?;
        // Indented: a code block in the text plugin's Markdown.
        let text: String = self
            .config
            .to_toml()
            .lines()
            .map(|l| format!("    {l}\n"))
            .collect();
        events.write(
            self.state.total_timesteps,
            Payload::Text {
                tag: "config".into(),
                text,
            },
        )?;
        self.events = Some(events);
        Ok(())
    }

    /// One scalar per field of the iteration's metrics row (those that hold a finite
    /// number), under [`metric_tag`]'s names, and the task's own moving success, at the
    /// run's timesteps.
    fn write_iteration_events(
        &mut self,
        r: &IterationRecord,
        row: &[String],
    ) -> Result<(), RunError> {
        let header = self.metrics_header();
        let Some(events) = &mut self.events else {
            return Ok(());
        };
        let mut scalars: Vec<(String, f32)> = header
            .split(',')
            .zip(row)
            .filter_map(|(column, field)| {
                let x: f64 = field.parse().ok()?;
                x.is_finite().then(|| (metric_tag(column), x as f32))
            })
            .collect();
        let task = task_tag(r.task, &self.tasks[r.task].name());
        scalars.push((format!("{task}/moving_success"), r.moving_success_rate));
        Ok(events.write(r.timesteps, Payload::Scalars(scalars))?)
    }

    /// The steps the ended task took (`tasks/NN-NAME/timesteps`) and the tasks solved so
    /// far, at the run's timesteps.
    fn write_task_events(&mut self, t: &TaskRecord) -> Result<(), RunError> {
        let Some(events) = &mut self.events else {
            return Ok(());
        };
        let solved = self.state.tasks.iter().filter(|t| t.solved).count();
        let scalars = vec![
            (
                format!("{}/timesteps", task_tag(t.index, &t.name)),
                t.timesteps as f32,
            ),
            ("mphrl/tasks_solved".into(), solved as f32),
        ];
        Ok(events.write(self.state.total_timesteps, Payload::Scalars(scalars))?)
    }

    /// Drops metrics rows written after the checkpoint (an iteration that ran but whose
    /// checkpoint was not written is redone, and rewrites the same row).
    fn truncate_metrics(&self) -> Result<(), RunError> {
        let path = self.metrics_path();
        let text = std::fs::read_to_string(&path).map_err(|e| file_error(&path, e))?;
        let header = self.metrics_header();
        let kept = metrics_through(&text, self.state.iteration, &path, Some(&header))?;
        write_atomic(&path, kept.as_bytes()).map_err(|e| file_error(&path, e))
    }

    fn write_tasks(&self) -> Result<(), RunError> {
        let path = self.dir.join("tasks.csv");
        write_atomic(&path, tasks_csv(&self.state.tasks).as_bytes())
            .map_err(|e| file_error(&path, e))
    }
}

/// The header line of `metrics.csv` for an environment whose reward terms are `terms`:
/// [`METRICS_HEADER`], then `reward_NAME` per term, then [`MEAN_ACTION_COLUMNS`] (last, so
/// that the header of a file written before them is a prefix of it).
pub fn metrics_header(terms: &[&str]) -> String {
    let terms = terms.iter().map(|t| format!("reward_{t}"));
    let columns: Vec<String> = METRICS_HEADER.iter().map(|c| c.to_string()).collect();
    columns
        .into_iter()
        .chain(terms)
        .chain(MEAN_ACTION_COLUMNS.iter().map(|c| c.to_string()))
        .collect::<Vec<_>>()
        .join(",")
}

/// The columns of the evaluation with the mean action (`evaluation.mean_action`): success
/// rate and mean return, empty where none ran.
pub const MEAN_ACTION_COLUMNS: [&str; 2] =
    ["eval_mean_action_success_rate", "eval_mean_action_return"];

/// The header and the first `iteration` rows of `metrics.csv` (`text`, read from `path`):
/// the rows a checkpoint at that iteration accounts for. Fewer rows are an error: the file
/// lost rows the checkpoint counts. With `header` (a resume), the file's header must be
/// it, or a prefix of it (a run started before its last columns existed), whose rows then
/// get empty fields for the columns it lacks (nothing is lost);
/// any other header is an error (a run started by another version of mphrl, whose rows
/// would not line up with new ones). Without (a snapshot, which copies the file as it
/// is), the header must begin with [`METRICS_HEADER`].
fn metrics_through(
    text: &str,
    iteration: u64,
    path: &Path,
    header: Option<&str>,
) -> Result<String, RunError> {
    let rows = 1 + iteration as usize;
    let mut kept: Vec<String> = text.lines().take(rows).map(str::to_string).collect();
    let before_terms = METRICS_HEADER.join(",");
    let found = kept.first().cloned();
    let expected = header.unwrap_or(&before_terms);
    let fits = match (found.as_deref(), header) {
        (None, _) => true,
        (Some(h), Some(want)) if h == want => true,
        // A file written before some of the last columns existed (the reward terms, the
        // mean-action evaluation): its rows get empty fields for them, nothing is lost.
        (Some(h), Some(want)) if want.starts_with(&(h.to_string() + ",")) => {
            let added = want.split(',').count() - h.split(',').count();
            for row in &mut kept[1..] {
                row.push_str(&",".repeat(added));
            }
            kept[0] = want.to_string();
            true
        }
        (Some(_), Some(_)) => false,
        (Some(h), None) => h == before_terms || h.starts_with(&(before_terms.clone() + ",")),
    };
    if !fits {
        return Err(file_error(
            path,
            format!(
                "its header is not the columns this mphrl writes ({expected}): the run was \
                 started by another version; continue it with that version"
            ),
        ));
    }
    if kept.len() < rows {
        return Err(file_error(
            path,
            format!(
                "has {} rows, the checkpoint is at iteration {iteration}: rows are missing \
                 (copy a live run with `mphrl snapshot`, which keeps the two consistent)",
                kept.len().saturating_sub(1)
            ),
        ));
    }
    Ok(kept.join("\n") + "\n")
}

/// `tasks.csv`: one row per finished task.
fn tasks_csv(tasks: &[TaskRecord]) -> String {
    let mut text = String::from("task,name,timesteps,solved\n");
    for t in tasks {
        text += &format!("{},{},{},{}\n", t.index, t.name, t.timesteps, t.solved);
    }
    text
}

/// What [`snapshot`] copied.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// The directory written.
    pub dir: PathBuf,
    /// Iterations the copy holds (the checkpoint's).
    pub iteration: u64,
    /// Steps of the whole run the copy holds (steps).
    pub total_timesteps: u64,
    /// Bytes written.
    pub bytes: u64,
}

/// Copies the resumable state of the run in `src` (perhaps still training) to `dest`:
/// `checkpoint.bin`, and `config.toml`, `tasks.csv` and `metrics.csv` as of that
/// checkpoint (rows a live run appended after it are left out, so the copy is consistent),
/// the TensorBoard event files as of it too, the saved subpolicies and learned primitives.
/// `mphrl train ... --out DEST --resume`
/// continues the copy exactly as the original would have. Refused while another process
/// trains in `dest`.
pub fn snapshot(src: &Path, dest: &Path) -> Result<Snapshot, RunError> {
    let ck_path = Run::checkpoint_path(src);
    // The checkpoint first: metrics.csv is appended before each checkpoint is written, so
    // read after it, it holds at least the checkpoint's rows.
    let ck_bytes = std::fs::read(&ck_path).map_err(|e| file_error(&ck_path, e))?;
    let ck = decode_checkpoint(&ck_bytes, &ck_path)?;
    let metrics_path = src.join("metrics.csv");
    let metrics =
        std::fs::read_to_string(&metrics_path).map_err(|e| file_error(&metrics_path, e))?;
    let metrics = metrics_through(&metrics, ck.state.iteration, &metrics_path, None)?;
    let _lock = lock_dir(dest)?;
    let mut files: Vec<(String, Vec<u8>)> = vec![
        ("config.toml".into(), ck.config.clone().into_bytes()),
        ("tasks.csv".into(), tasks_csv(&ck.state.tasks).into_bytes()),
        ("metrics.csv".into(), metrics.into_bytes()),
    ];
    let mut extra: Vec<String> = (1..=ck.state.tasks.len())
        .map(|n| format!("policy-after-task-{n}.json"))
        .collect();
    extra.push("primitives.json".into());
    // The event files as of the checkpoint, as metrics.csv.
    for path in tensorboard::event_files(src)? {
        let kept = tensorboard::through(&path, ck.state.total_timesteps)?;
        let name = path.file_name().expect("an event file has a name");
        files.push((name.to_string_lossy().into_owned(), kept));
    }
    for name in extra {
        let path = src.join(&name);
        match std::fs::read(&path) {
            Ok(bytes) => files.push((name, bytes)),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(file_error(&path, e)),
        }
    }
    // The checkpoint last: a copy interrupted half-way has no checkpoint newer than its
    // metrics.
    files.push(("checkpoint.bin".into(), ck_bytes));
    let mut bytes = 0;
    for (name, content) in &files {
        let path = dest.join(name);
        write_atomic(&path, content).map_err(|e| file_error(&path, e))?;
        bytes += content.len() as u64;
    }
    // The copy's checkpoint keeps the original's time, so `mphrl status` on the copy tells
    // how old the state is, not when it was copied.
    let copied = dest.join("checkpoint.bin");
    std::fs::metadata(&ck_path)
        .and_then(|m| m.modified())
        .and_then(|t| {
            std::fs::File::options()
                .write(true)
                .open(&copied)?
                .set_modified(t)
        })
        .map_err(|e| file_error(&copied, e))?;
    Ok(Snapshot {
        dir: dest.to_path_buf(),
        iteration: ck.state.iteration,
        total_timesteps: ck.state.total_timesteps,
        bytes,
    })
}

/// Column names of `metrics.csv`.
pub const METRICS_HEADER: [&str; 24] = [
    "task",
    "iteration",
    "timesteps",
    "task_timesteps",
    "success_rate",
    "moving_success_rate",
    "mean_return",
    "mean_length",
    "episodes",
    "policy_loss",
    "value_loss",
    "approx_kl",
    "clip_fraction",
    "explained_variance",
    "gating_loss",
    "gating_accuracy",
    "lr_mult",
    "steps_per_second",
    "releases",
    "release_success_rate",
    "eval_success_rate",
    "eval_mean_return",
    "eval_releases",
    "eval_release_success_rate",
];

fn read_checkpoint(path: &Path) -> Result<Checkpoint, RunError> {
    let bytes = std::fs::read(path).map_err(|e| file_error(path, e))?;
    decode_checkpoint(&bytes, path)
}

fn decode_checkpoint(bytes: &[u8], path: &Path) -> Result<Checkpoint, RunError> {
    let payload = match bytes.strip_prefix(MAGIC_UNCHECKED) {
        Some(payload) => payload,
        None => crate::io::unframe(MAGIC, bytes)
            .map_err(|e| file_error(path, format!("not an mphrl checkpoint ({e})")))?,
    };
    postcard::from_bytes(payload).map_err(|e| {
        file_error(
            path,
            format!("corrupt or from another version of mphrl ({e})"),
        )
    })
}

/// The configuration and the agent of a checkpoint (`checkpoint.bin`, or a run directory
/// holding one), to act with what a run has learned so far.
pub fn load_checkpoint(path: &Path) -> Result<(TrainConfig, Agent), RunError> {
    let file = if path.is_dir() {
        Run::checkpoint_path(path)
    } else {
        path.to_path_buf()
    };
    let ck = read_checkpoint(&file)?;
    let config = TrainConfig::from_toml_str(&ck.config, &file.display().to_string())?;
    let agent = ck.agent.restored(config.agent.clone());
    Ok((config, agent))
}

/// The agent configuration a run in `dir` builds its agent from: `config.agent`, with
/// learned primitives that have no file learned first (on the corridor environments, seeded
/// by the run's seed, as [`TrainConfig::primitives_to_learn`] says) into
/// `dir/primitives.json`, which an interrupted start reuses.
fn learned_primitives_file(config: &TrainConfig, dir: &Path) -> Result<AgentConfig, RunError> {
    let mut agent = config.agent.clone();
    if let Some(learn) = config.primitives_to_learn() {
        let path = dir.join("primitives.json");
        if !path.exists() {
            let learned = learn_corridor_primitives(
                &|m| config.env.build(&Task::Maze(Box::new(m))),
                &learn,
                config.seed,
                |d, steps, loss, stats| {
                    tracing::info!(
                        "learning primitive {}: {steps}/{} steps, prediction error {loss:.4}, success {:.2}",
                        d.to_uppercase(),
                        learn.steps,
                        stats.success_rate
                    )
                },
            )?;
            learned.save(&path).map_err(|e| file_error(&path, e))?;
        }
        agent.primitives = PrimitivesConfig::Learned { file: Some(path) };
    }
    Ok(agent)
}

/// Loads subpolicies saved by a run (`policy-after-task-N.json`), checking they fit.
pub fn load_policy(path: &Path, like: &MixturePolicy) -> Result<MixturePolicy, RunError> {
    let text = std::fs::read_to_string(path).map_err(|e| file_error(path, e))?;
    let p: MixturePolicy = serde_json::from_str(&text)
        .map_err(|e| file_error(path, format!("not a saved policy ({e})")))?;
    let sizes = |m: &MixturePolicy| {
        m.subpolicies
            .iter()
            .map(|s| s.sizes().to_vec())
            .collect::<Vec<_>>()
    };
    if sizes(&p) != sizes(like) {
        return Err(file_error(
            path,
            format!(
                "subpolicies of sizes {:?}, this run needs {:?}",
                sizes(&p),
                sizes(like)
            ),
        ));
    }
    Ok(p)
}
