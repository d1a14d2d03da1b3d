//! Reports in the paper's format from run directories: the table of timesteps to reach the
//! success threshold per task (mean ± std over seeds, N/A where the budget ran out, and
//! the total), the learning curves of every group over seeds, and the ratios of timesteps
//! MPHRL / PPO (the total and task 1's, with their spread over pairs of seeds), and per
//! task the timesteps to lower levels of the moving training success and to a successful
//! evaluation, with task 1's ratios at each. Runs are grouped by their configuration's
//! name (the preset).

use std::path::{Path, PathBuf};

use super::results::{
    release_success, CurvePoint, ResultsError, RunResults, RunStatus, RELEASE_WINDOW,
};
use crate::io::write_atomic;
use crate::maze::Maze;
use crate::mphrl::Method;
use crate::render::curves::{draw_curves, Band, CurveSeries, LearningCurves, TaskMarks};
use crate::render::task_bars::{draw_task_bars, TaskBarSeries, TaskBars};
use crate::render::RenderError;

/// A report that cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// No run directory was given.
    #[error("no run directory given")]
    NoRuns,
    /// A run directory cannot be read.
    #[error(transparent)]
    Results(#[from] ResultsError),
    /// Runs of different tasksets cannot share one table.
    #[error(
        "{second}: its tasks {second_tasks:?} differ from those of {first} ({first_tasks:?}); \
         runs of different tasksets cannot share one table: report them separately"
    )]
    Tasksets {
        /// A run directory.
        first: String,
        /// Its task files.
        first_tasks: Vec<String>,
        /// A run directory with other tasks.
        second: String,
        /// Its task files.
        second_tasks: Vec<String>,
    },
    /// Two run directories of one group have the same seed.
    #[error("{first} and {second}: both are seed {seed} of `{group}`; give each run once")]
    SameSeed {
        /// The group.
        group: String,
        /// The seed.
        seed: u64,
        /// A run directory.
        first: String,
        /// The other.
        second: String,
    },
    /// An output file could not be written.
    #[error("{file}: cannot write: {source}")]
    Io {
        /// The file.
        file: String,
        /// What failed.
        source: std::io::Error,
    },
    /// A figure could not be drawn.
    #[error(transparent)]
    Render(#[from] RenderError),
}

/// The seeds' timesteps for one task (or the whole taskset) of one group.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Cell {
    /// Timesteps of the seeds that reached the threshold (steps).
    pub solved: Vec<u64>,
    /// Steps of the seeds whose budget ran out (steps; the total: the run's steps in all).
    pub unsolved: Vec<u64>,
    /// Steps so far of the seeds still on it (steps).
    pub running: Vec<u64>,
    /// Seeds that have not reached it yet.
    pub pending: usize,
    /// Seeds whose task ran without the measure (an evaluation level in a task the run
    /// did not evaluate).
    pub unmeasured: usize,
}

impl Cell {
    /// Seeds in the group.
    pub fn seeds(&self) -> usize {
        self.solved.len()
            + self.unsolved.len()
            + self.running.len()
            + self.pending
            + self.unmeasured
    }

    /// Mean timesteps over the seeds that solved it (steps).
    pub fn mean(&self) -> Option<f64> {
        (!self.solved.is_empty())
            .then(|| self.solved.iter().map(|&t| t as f64).sum::<f64>() / self.solved.len() as f64)
    }

    /// Population standard deviation over the seeds that solved it (steps).
    pub fn std(&self) -> Option<f64> {
        let mean = self.mean()?;
        let var = self
            .solved
            .iter()
            .map(|&t| (t as f64 - mean).powi(2))
            .sum::<f64>()
            / self.solved.len() as f64;
        Some(var.sqrt())
    }

    /// The table entry, timesteps divided by `scale`.
    pub fn text(&self, scale: f64) -> String {
        let n = self.seeds();
        let of = |k: usize| {
            if k < n {
                format!(" ({k}/{n} seeds)")
            } else {
                String::new()
            }
        };
        let mut text = match (self.mean(), self.std()) {
            (Some(m), Some(s)) => format!(
                "{:.1} ± {:.1}{}",
                m / scale,
                s / scale,
                of(self.solved.len())
            ),
            _ if !self.unsolved.is_empty() => format!("N/A{}", of(self.unsolved.len())),
            _ => String::new(),
        };
        if let Some(&most) = self.running.iter().max() {
            let running = match self.running.len() {
                1 => format!("in progress ({most} steps)"),
                r => format!("in progress ({r} seeds, up to {most} steps)"),
            };
            text = if text.is_empty() {
                running
            } else {
                format!("{text}, {running}")
            };
        }
        match (text.is_empty(), self.unmeasured) {
            (true, 0) => "not reached".into(),
            (true, _) => "not measured".into(),
            (false, _) => text,
        }
    }
}

/// A level of a task's progress that a run reaches at some step of the task.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Level {
    /// The moving training success rate at this fraction, read as the lifelong loop reads
    /// its threshold (the mean over at least `min_window` iterations of the task in which
    /// episodes ended).
    MovingSuccess(f32),
    /// An evaluation (episodes from the task's standard start) whose success rate with the
    /// sampled action reached this fraction.
    Evaluation(f32),
    /// The same with the mean action.
    EvaluationMeanAction(f32),
}

impl Level {
    /// The steps into task `task` (0-based) after which `run` first stood at the level, if
    /// it did.
    pub fn reached(self, run: &RunResults, task: usize) -> Option<u64> {
        // The loop compares f32s, and metrics.csv holds them exactly.
        let at = |rate: f64, level: f32| rate as f32 >= level;
        let min_window = run.config.lifelong.min_window;
        let mut window = 0;
        run.curve
            .iter()
            .filter(|p| p.task == task)
            .find(|p| {
                window += usize::from(p.episodes > 0);
                match self {
                    Level::MovingSuccess(l) => window >= min_window && at(p.moving_success_rate, l),
                    Level::Evaluation(l) => at(p.eval_success_rate, l),
                    Level::EvaluationMeanAction(l) => at(p.eval_mean_action_success_rate, l),
                }
            })
            .map(|p| p.task_timesteps)
    }

    /// Whether `run` measured the level's quantity in task `task`: always for the moving
    /// success, for an evaluation level when some evaluation of the task logged it.
    pub fn measured(self, run: &RunResults, task: usize) -> bool {
        let column: fn(&CurvePoint) -> f64 = match self {
            Level::MovingSuccess(_) => return true,
            Level::Evaluation(_) => |p| p.eval_success_rate,
            Level::EvaluationMeanAction(_) => |p| p.eval_mean_action_success_rate,
        };
        run.curve
            .iter()
            .any(|p| p.task == task && column(p).is_finite())
    }
}

impl std::fmt::Display for Level {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let percent = |l: f32| 100.0 * l;
        match *self {
            Level::MovingSuccess(l) => write!(f, "moving {:.0}%", percent(l)),
            Level::Evaluation(l) => write!(f, "evaluation {:.0}%", percent(l)),
            Level::EvaluationMeanAction(l) => {
                write!(f, "evaluation {:.0}%, mean action", percent(l))
            }
        }
    }
}

/// The moving training success levels reported below a group's threshold.
const LOWER_LEVELS: [f32; 3] = [0.5, 0.6, 0.7];

/// Whether some run of `g` has a finite value of `column` (an evaluation's).
fn evaluates(g: &Group, column: fn(&CurvePoint) -> f64) -> bool {
    g.runs
        .iter()
        .any(|r| r.curve.iter().any(|p| column(p).is_finite()))
}

/// The runs of one configuration name.
#[derive(Clone, Debug)]
pub struct Group {
    /// The configuration's name (the preset).
    pub name: String,
    /// MPHRL or PPO.
    pub method: Method,
    /// Its runs, in the order given.
    pub runs: Vec<RunResults>,
}

impl Group {
    /// Whether some run has not finished.
    pub fn in_progress(&self) -> bool {
        self.runs.iter().any(|r| r.status() != RunStatus::Finished)
    }

    /// The cell of task `task` (0-based).
    pub fn task_cell(&self, task: usize) -> Cell {
        let mut cell = Cell::default();
        for r in &self.runs {
            match (r.tasks.get(task), r.status()) {
                (Some(t), _) if t.solved => cell.solved.push(t.timesteps),
                (Some(t), _) => cell.unsolved.push(t.timesteps),
                (
                    None,
                    RunStatus::InProgress {
                        task: now,
                        task_timesteps,
                    },
                ) if now == task => cell.running.push(task_timesteps),
                (None, _) => cell.pending += 1,
            }
        }
        cell
    }

    /// The cell of task `task` (0-based) at `level`: a seed whose task ended (solved or out
    /// of budget) before the level counts as out of budget there, one whose task ended
    /// without an evaluation as unmeasured at an evaluation level.
    pub fn level_cell(&self, task: usize, level: Level) -> Cell {
        let mut cell = Cell::default();
        for r in &self.runs {
            match (level.reached(r, task), r.tasks.get(task), r.status()) {
                (Some(steps), _, _) => cell.solved.push(steps),
                (None, Some(_), _) if !level.measured(r, task) => cell.unmeasured += 1,
                (None, Some(t), _) => cell.unsolved.push(t.timesteps),
                (
                    None,
                    None,
                    RunStatus::InProgress {
                        task: now,
                        task_timesteps,
                    },
                ) if now == task => cell.running.push(task_timesteps),
                _ => cell.pending += 1,
            }
        }
        cell
    }

    /// The levels reported for the group: the moving training success at 50, 60 and 70 %
    /// (those below its threshold) and at its threshold, then, when its runs evaluate, the
    /// first evaluation at its threshold (sampled action; mean action).
    pub fn levels(&self) -> Vec<Level> {
        let own = self.runs[0].config.lifelong.success_threshold;
        let mut levels: Vec<Level> = LOWER_LEVELS
            .into_iter()
            .filter(|&l| l < own)
            .chain([own])
            .map(Level::MovingSuccess)
            .collect();
        if evaluates(self, |p| p.eval_success_rate) {
            levels.push(Level::Evaluation(own));
        }
        if evaluates(self, |p| p.eval_mean_action_success_rate) {
            levels.push(Level::EvaluationMeanAction(own));
        }
        levels
    }

    /// The total: per seed the sum over its tasks, for the seeds that solved every task;
    /// the seeds still running count with their steps so far.
    pub fn total_cell(&self) -> Cell {
        let mut cell = Cell::default();
        for r in &self.runs {
            match r.status() {
                RunStatus::InProgress { .. } => cell.running.push(r.total_timesteps()),
                RunStatus::Finished if r.tasks.iter().all(|t| t.solved) => {
                    cell.solved.push(r.tasks.iter().map(|t| t.timesteps).sum())
                }
                RunStatus::Finished => cell.unsolved.push(r.total_timesteps()),
            }
        }
        cell
    }

    /// Mean over seeds of the total timesteps at which each task ended (over the seeds that
    /// ended it) (steps).
    pub fn task_ends(&self) -> Vec<f64> {
        let tasks = self.runs.iter().map(|r| r.tasks.len()).max().unwrap_or(0);
        (0..tasks)
            .map(|k| {
                let ends: Vec<f64> = self
                    .runs
                    .iter()
                    .filter(|r| r.tasks.len() > k)
                    .map(|r| r.tasks[..=k].iter().map(|t| t.timesteps).sum::<u64>() as f64)
                    .collect();
                ends.iter().sum::<f64>() / ends.len() as f64
            })
            .collect()
    }

    fn header(&self) -> String {
        format!(
            "{} ({}, {} seed{}{})",
            self.name,
            method_name(self.method),
            self.runs.len(),
            if self.runs.len() == 1 { "" } else { "s" },
            if self.in_progress() {
                ", in progress"
            } else {
                ""
            }
        )
    }
}

fn method_name(m: Method) -> &'static str {
    match m {
        Method::Mphrl => "MPHRL",
        Method::Ppo => "PPO",
    }
}

/// What a [`Ratio`] compares.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RatioOf {
    /// The total timesteps over the taskset.
    Total,
    /// Task 1's timesteps: the source task, where the paper's MPHRL is the slower.
    FirstTask,
    /// Task 1's timesteps to a level (the threshold's dependence on where it is set).
    FirstTaskAt(Level),
}

/// A bound on a [`Ratio`] while it has no value: the steps the seeds have spent so far.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    /// Every PPO seed has its figure and MPHRL's seeds have spent this many times PPO's
    /// mean, with some still training (or out of budget): the ratio is at least this.
    AtLeast(f64),
    /// The other way round: the ratio is at most this.
    AtMost(f64),
}

/// MPHRL's timesteps over PPO's, for an MPHRL group and a PPO group on the same tasks.
#[derive(Clone, Debug, PartialEq)]
pub struct Ratio {
    /// The MPHRL group.
    pub mphrl: String,
    /// The PPO group.
    pub ppo: String,
    /// The total or task 1.
    pub of: RatioOf,
    /// Mean of the MPHRL group / mean of the PPO group, over the seeds that solved (every
    /// task, for the total); `None` while a seed of either is still on it, or when a group
    /// has no seed that solved.
    pub value: Option<f64>,
    /// With a value and more than one pair of seeds: the smallest and the largest ratio of
    /// one MPHRL seed's steps to one PPO seed's, over every pair (the spread over seeds).
    pub pairs: Option<(f64, f64)>,
    /// Without a value: what the steps spent so far bound it by, if they do.
    pub bound: Option<Bound>,
}

/// Per seed: its steps on the figure and whether they are final (solved), or `None` for a
/// seed that has not reached it yet. A seed out of budget has spent its steps and would
/// need more.
fn seed_figures(cell: &Cell) -> Vec<Option<(u64, bool)>> {
    let done = cell.solved.iter().map(|&t| Some((t, true)));
    let open = cell
        .running
        .iter()
        .chain(&cell.unsolved)
        .map(|&t| Some((t, false)));
    done.chain(open)
        .chain(std::iter::repeat_n(None, cell.pending + cell.unmeasured))
        .collect()
}

impl Ratio {
    /// The ratio of `mphrl`'s to `ppo`'s `of`. A seed whose budget ran out counts toward
    /// a bound (it would have needed more than its steps), never toward the value.
    fn new(mphrl: &Group, ppo: &Group, of: RatioOf) -> Self {
        let cell = |g: &Group| match of {
            RatioOf::Total => g.total_cell(),
            RatioOf::FirstTask => g.task_cell(0),
            RatioOf::FirstTaskAt(level) => g.level_cell(0, level),
        };
        let (a, b) = (cell(mphrl), cell(ppo));
        // No seed still on it (for the total: no run in progress).
        let settled = |c: &Cell| c.running.is_empty() && c.pending == 0 && c.unmeasured == 0;
        let value = (settled(&a) && settled(&b))
            .then(|| a.mean().zip(b.mean()).map(|(x, y)| x / y))
            .flatten();
        let pairs = value.and_then(|_| {
            let r = a
                .solved
                .iter()
                .flat_map(|&x| b.solved.iter().map(move |&y| x as f64 / y as f64));
            let r: Vec<f64> = r.collect();
            (r.len() > 1).then(|| {
                r.iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                        (lo.min(v), hi.max(v))
                    })
            })
        });
        // A seed without a final figure will need at least the steps it has spent.
        let spent = |c: &Cell| {
            let f = seed_figures(c);
            f.iter().all(Option::is_some).then(|| {
                let steps: Vec<(u64, bool)> = f.into_iter().flatten().collect();
                let mean = steps.iter().map(|&(t, _)| t as f64).sum::<f64>() / steps.len() as f64;
                (mean, steps.iter().all(|&(_, exact)| exact))
            })
        };
        let bound = match (value, spent(&a), spent(&b)) {
            (None, Some((x, false)), Some((y, true))) => Some(Bound::AtLeast(x / y)),
            (None, Some((x, true)), Some((y, false))) => Some(Bound::AtMost(x / y)),
            _ => None,
        };
        Self {
            mphrl: mphrl.name.clone(),
            ppo: ppo.name.clone(),
            of,
            value,
            pairs,
            bound,
        }
    }
}

impl std::fmt::Display for Ratio {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let of = match self.of {
            RatioOf::Total => "total timesteps".to_string(),
            RatioOf::FirstTask => "task 1 timesteps".to_string(),
            RatioOf::FirstTaskAt(level) => format!("task 1 timesteps to {level}"),
        };
        write!(f, "{of} {} / {}: ", self.mphrl, self.ppo)?;
        match (self.value, self.pairs, self.bound) {
            (Some(v), Some((lo, hi)), _) => write!(f, "{v:.3} (seed pairs {lo:.3}-{hi:.3})"),
            (Some(v), None, _) => write!(f, "{v:.3}"),
            (None, _, Some(Bound::AtLeast(b))) => {
                write!(
                    f,
                    "above {b:.3} (the steps MPHRL's seeds spent, not all solved)"
                )
            }
            (None, _, Some(Bound::AtMost(b))) => {
                write!(
                    f,
                    "below {b:.3} (the steps PPO's seeds spent, not all solved)"
                )
            }
            (None, _, None) => write!(
                f,
                "N/A (a group has no figure: unsolved tasks or runs in progress)"
            ),
        }
    }
}

/// A task's name: the maze's name for a maze reference, else the id itself (pick-and-place,
/// or a maze file that is not there).
fn task_name(id: &str) -> String {
    Maze::load(id).map_or_else(|_| id.to_string(), |m| m.name().to_string())
}

/// Points of the common timestep grid of the curves.
const GRID_POINTS: usize = 400;

/// A report over run directories.
#[derive(Clone, Debug)]
pub struct Report {
    /// The groups, MPHRL groups first, otherwise in the order given.
    pub groups: Vec<Group>,
    /// Row labels of the tasks: number and maze name.
    pub tasks: Vec<String>,
    /// MPHRL / PPO for each pair of groups of different methods: the total, then task 1
    /// (for a taskset of more than one task).
    pub ratios: Vec<Ratio>,
    /// MPHRL / PPO of task 1 at each level both groups of a pair report, but the moving
    /// success at the threshold (that is task 1's ratio above).
    pub level_ratios: Vec<Ratio>,
}

impl Report {
    /// Groups `runs` by configuration name; all must share one taskset.
    pub fn new(runs: Vec<RunResults>) -> Result<Self, ReportError> {
        let first = runs.first().ok_or(ReportError::NoRuns)?.clone();
        let mut groups: Vec<Group> = Vec::new();
        for r in runs {
            if r.task_ids != first.task_ids {
                return Err(ReportError::Tasksets {
                    first: first.dir.display().to_string(),
                    first_tasks: first.task_ids.clone(),
                    second: r.dir.display().to_string(),
                    second_tasks: r.task_ids.clone(),
                });
            }
            match groups.iter_mut().find(|g| g.name == r.config.name) {
                Some(g) => {
                    if let Some(twin) = g.runs.iter().find(|o| o.config.seed == r.config.seed) {
                        return Err(ReportError::SameSeed {
                            group: g.name.clone(),
                            seed: r.config.seed,
                            first: twin.dir.display().to_string(),
                            second: r.dir.display().to_string(),
                        });
                    }
                    g.runs.push(r);
                }
                None => groups.push(Group {
                    name: r.config.name.clone(),
                    method: r.config.agent.method,
                    runs: vec![r],
                }),
            }
        }
        groups.sort_by_key(|g| g.method != Method::Mphrl);
        let tasks = (0..first.task_ids.len())
            .map(|k| {
                let name = groups
                    .iter()
                    .flat_map(|g| &g.runs)
                    .find_map(|r| r.tasks.get(k).map(|t| t.name.clone()))
                    .unwrap_or_else(|| task_name(&first.task_ids[k]));
                format!("{} ({name})", k + 1)
            })
            .collect();
        let mut ratios = Vec::new();
        let mut level_ratios = Vec::new();
        for a in groups.iter().filter(|g| g.method == Method::Mphrl) {
            for b in groups.iter().filter(|g| g.method == Method::Ppo) {
                ratios.push(Ratio::new(a, b, RatioOf::Total));
                if first.task_ids.len() > 1 {
                    ratios.push(Ratio::new(a, b, RatioOf::FirstTask));
                }
                let own = Level::MovingSuccess(a.runs[0].config.lifelong.success_threshold);
                let theirs = b.levels();
                for level in a.levels() {
                    if level != own && theirs.contains(&level) {
                        level_ratios.push(Ratio::new(a, b, RatioOf::FirstTaskAt(level)));
                    }
                }
            }
        }
        Ok(Self {
            groups,
            tasks,
            ratios,
            level_ratios,
        })
    }

    /// Reads every run directory and groups them.
    pub fn load(dirs: &[PathBuf]) -> Result<Self, ReportError> {
        let runs = dirs
            .iter()
            .map(|d| RunResults::load(d))
            .collect::<Result<Vec<_>, _>>()?;
        Self::new(runs)
    }

    /// The divisor of the table's timesteps: 10^6 as in the paper, 10^3 when every solved
    /// task took under a million steps (so that one decimal still tells the tasks apart).
    pub fn scale(&self) -> f64 {
        let largest = self
            .groups
            .iter()
            .flat_map(|g| &g.runs)
            .flat_map(|r| r.tasks.iter().filter(|t| t.solved).map(|t| t.timesteps))
            .max()
            .unwrap_or(0);
        if largest >= 1_000_000 {
            1e6
        } else {
            1e3
        }
    }

    /// The success thresholds of the groups, as percentages, without repeats.
    fn thresholds(&self) -> String {
        let mut t: Vec<String> = self
            .groups
            .iter()
            .map(|g| {
                format!(
                    "{:.0}%",
                    100.0 * g.runs[0].config.lifelong.success_threshold
                )
            })
            .collect();
        t.sort();
        t.dedup();
        t.join(", ")
    }

    /// `table.md`: rows = tasks and Total, columns = groups; notes; the ratios.
    pub fn markdown(&self) -> String {
        let scale = self.scale();
        let unit = if scale == 1e6 { "×10^6" } else { "×10^3" };
        let mut md = format!(
            "Timesteps to reach a moving success rate of {} ({unit}), mean ± std over seeds\n\n",
            self.thresholds()
        );
        md += "| Task |";
        for g in &self.groups {
            md += &format!(" {} |", g.header());
        }
        md += "\n|---|";
        md += &"---|".repeat(self.groups.len());
        md += "\n";
        for (k, label) in self.tasks.iter().enumerate() {
            md += &format!("| {label} |");
            for g in &self.groups {
                md += &format!(" {} |", g.task_cell(k).text(scale));
            }
            md += "\n";
        }
        md += "| Total |";
        for g in &self.groups {
            md += &format!(" {} |", g.total_cell().text(scale));
        }
        md += "\n\n";
        md += "Mean and std (population standard deviation) are over the seeds that reached \
               the threshold; \"(k/n seeds)\" says how many of the n seeds did when only some \
               did. N/A: the task's budget ran out before the threshold (in every seed, or in \
               k of n); a run ends at its first such task, so the later tasks count only the \
               seeds that got there. Total: per seed the sum over its tasks, for the seeds that solved \
               every task. \"in progress (N steps)\": a run has not finished that task yet \
               (N steps so far).\n";
        if !self.ratios.is_empty() {
            md += "\n";
            for r in &self.ratios {
                md += &format!("Ratio of {r}\n");
            }
        }
        md += &format!(
            "\nTimesteps into each task to lower levels of the moving training success and to \
             a successful evaluation ({unit}), mean ± std over seeds. \"moving X%\": the \
             moving training success rate at X %, read as the threshold is (over a full \
             window of iterations); \"evaluation X%\": the first evaluation (episodes from \
             the task's standard start) whose success rate reached X %, with the sampled or \
             the mean action. N/A: the task ended (solved or out of budget) before the level; \"not measured\": it \
             ended without an evaluation.\n"
        );
        for g in &self.groups {
            let levels = g.levels();
            md += &format!("\n{}:\n\n| Task |", g.header());
            for l in &levels {
                md += &format!(" {l} |");
            }
            md += "\n|---|";
            md += &"---|".repeat(levels.len());
            md += "\n";
            for (k, label) in self.tasks.iter().enumerate() {
                md += &format!("| {label} |");
                for &l in &levels {
                    md += &format!(" {} |", g.level_cell(k, l).text(scale));
                }
                md += "\n";
            }
        }
        if !self.level_ratios.is_empty() {
            md += "\n";
            for r in &self.level_ratios {
                md += &format!("Ratio of {r}\n");
            }
        }
        md
    }

    /// `table.csv`, long format: one row per group and task (and Total), timesteps in steps.
    pub fn csv(&self) -> String {
        let mut csv =
            String::from("group,method,task,mean,std,seeds_solved,seeds,seeds_in_progress\n");
        let rows = self.groups.iter().flat_map(|g| {
            (0..self.tasks.len())
                .map(|k| ((k + 1).to_string(), g.task_cell(k)))
                .chain(std::iter::once(("Total".to_string(), g.total_cell())))
                .map(move |(task, c)| (g, task, c))
        });
        for (g, task, c) in rows {
            csv += &format!(
                "{},{},{task},{}\n",
                g.name,
                method_name(g.method),
                csv_cell(&c)
            );
        }
        csv
    }

    /// `levels.csv`, long format: one row per group, task and level, timesteps in steps.
    pub fn levels_csv(&self) -> String {
        let mut csv =
            String::from("group,method,task,level,mean,std,seeds_solved,seeds,seeds_in_progress\n");
        for g in &self.groups {
            for k in 0..self.tasks.len() {
                for l in g.levels() {
                    csv += &format!(
                        "{},{},{},{l},{}\n",
                        g.name,
                        method_name(g.method),
                        k + 1,
                        csv_cell(&g.level_cell(k, l))
                    );
                }
            }
        }
        csv
    }

    /// The learning-curve figure: every group resampled on one timestep grid.
    pub fn curves(&self) -> LearningCurves {
        let end = self
            .groups
            .iter()
            .flat_map(|g| &g.runs)
            .map(|r| r.total_timesteps())
            .max()
            .unwrap_or(0)
            .max(1) as f64;
        let grid: Vec<f64> = (1..=GRID_POINTS)
            .map(|i| end * i as f64 / GRID_POINTS as f64)
            .collect();
        let evaluation = |g: &Group, column: fn(&CurvePoint) -> f64| {
            evaluates(g, column).then(|| resample(&g.runs, &grid, column))
        };
        let releases = |g: &Group| {
            g.runs
                .iter()
                .any(|r| r.curve.iter().any(|p| p.releases > 0))
        };
        let series: Vec<CurveSeries> = self
            .groups
            .iter()
            .map(|g| CurveSeries {
                label: g.header(),
                success: resample(&g.runs, &grid, |p| p.moving_success_rate),
                mean_return: resample(&g.runs, &grid, |p| p.mean_return),
                evaluation: evaluation(g, |p| p.eval_mean_return),
                evaluation_mean_action: evaluation(g, |p| p.eval_mean_action_return),
                release_success: releases(g).then(|| {
                    let values: Vec<Vec<f64>> = g.runs.iter().map(moving_release_success).collect();
                    resample_values(&g.runs, &values, &grid)
                }),
                tasks_solved: (self.tasks.len() > 1).then(|| tasks_solved(&g.runs, &grid)),
                task_ends: if self.tasks.len() > 1 {
                    g.task_ends()
                } else {
                    Vec::new()
                },
                marks: match g.method {
                    Method::Mphrl => TaskMarks::Lines,
                    Method::Ppo => TaskMarks::Dots,
                },
            })
            .collect();
        let mut caption = vec![
            "Line: mean over seeds; band: min to max over seeds. A seed leaves the mean and the band after its run ends (no extrapolation).".to_string(),
            "Task ends (mean total timesteps over the seeds that ended the task): dashed lines for MPHRL groups, dots along the top for PPO groups.".into(),
            "Tasks solved: a finished seed keeps its final count; the group that climbs fastest needs the fewest steps.".into(),
        ];
        if series.iter().any(|s| s.evaluation.is_some()) {
            caption.push("Evaluation: episodes from the task's standard start (pick-and-place: the first drop) on fixed seeds; each seed holds its last evaluation.".into());
        }
        if series.iter().any(|s| s.release_success.is_some()) {
            caption.push(format!("Release success: the training releases that succeeded in each seed's last {RELEASE_WINDOW} iterations of its task (last drop: pays above ≈ 77 %)."));
        }
        LearningCurves {
            title: format!(
                "{} task(s): {}",
                self.tasks.len(),
                self.groups
                    .iter()
                    .map(|g| g.name.as_str())
                    .collect::<Vec<_>>()
                    .join(" vs ")
            ),
            caption,
            series,
        }
    }

    /// Writes `table.md`, `table.csv`, `levels.csv`, `curves.svg`, `curves.png`, `tasks.svg`
    /// and `tasks.png` into `dir` (created if needed).
    pub fn write(&self, dir: &Path) -> Result<(), ReportError> {
        std::fs::create_dir_all(dir).map_err(|source| ReportError::Io {
            file: dir.display().to_string(),
            source,
        })?;
        let files = [
            ("table.md", self.markdown()),
            ("table.csv", self.csv()),
            ("levels.csv", self.levels_csv()),
        ];
        for (name, text) in files {
            let file = dir.join(name);
            write_atomic(&file, text.as_bytes()).map_err(|source| ReportError::Io {
                file: file.display().to_string(),
                source,
            })?;
        }
        let curves = self.curves();
        let bars = self.task_bars();
        for ext in ["svg", "png"] {
            draw_curves(&curves, &dir.join(format!("curves.{ext}")))?;
            draw_task_bars(&bars, &dir.join(format!("tasks.{ext}")))?;
        }
        Ok(())
    }

    /// The per-task bar chart: each group's mean ± std timesteps to the threshold.
    pub fn task_bars(&self) -> TaskBars {
        let scale = self.scale();
        TaskBars {
            title: format!(
                "Timesteps to the success threshold per task: {}",
                self.groups
                    .iter()
                    .map(|g| g.name.as_str())
                    .collect::<Vec<_>>()
                    .join(" vs ")
            ),
            tasks: (1..=self.tasks.len()).map(|k| k.to_string()).collect(),
            series: self
                .groups
                .iter()
                .map(|g| TaskBarSeries {
                    label: format!("{} ({} seeds)", g.name, g.runs.len()),
                    tasks: (0..self.tasks.len())
                        .map(|k| {
                            let c = g.task_cell(k);
                            c.mean().zip(c.std())
                        })
                        .collect(),
                })
                .collect(),
            scale: if scale >= 1e6 {
                (1e6, "millions")
            } else {
                (1e3, "thousands")
            },
        }
    }
}

/// A cell's CSV fields: mean and std (steps, one decimal; empty without a figure), seeds
/// that reached it, seeds, seeds still on it.
fn csv_cell(c: &Cell) -> String {
    let number = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.1}"));
    format!(
        "{},{},{},{},{}",
        number(c.mean()),
        number(c.std()),
        c.solved.len(),
        c.seeds(),
        c.running.len()
    )
}

/// Tasks solved by each point of `grid` (steps), over `runs`: a seed counts the tasks
/// whose threshold it reached by then; a finished seed keeps its final count after its
/// end, a seed still running leaves the band after its last iteration.
pub fn tasks_solved(runs: &[RunResults], grid: &[f64]) -> Band {
    let per_seed: Vec<(Vec<f64>, f64, bool)> = runs
        .iter()
        .map(|r| {
            let mut end = 0u64;
            let solved_at = r
                .tasks
                .iter()
                .filter_map(|t| {
                    end += t.timesteps;
                    t.solved.then_some(end as f64)
                })
                .collect();
            let finished = r.status() == RunStatus::Finished;
            (solved_at, r.total_timesteps() as f64, finished)
        })
        .collect();
    band_over(grid, |t| {
        per_seed
            .iter()
            .filter(|(_, last, finished)| *finished || *last >= t)
            .map(|(solved_at, _, _)| solved_at.iter().filter(|&&e| e <= t).count() as f64)
            .collect()
    })
}

/// The mean, minimum and maximum of `values(t)` at each point `t` of `grid` (NaN where
/// there is no value).
fn band_over(grid: &[f64], values: impl Fn(f64) -> Vec<f64>) -> Band {
    let mut band = Band {
        x: grid.to_vec(),
        ..Band::default()
    };
    for &t in grid {
        let values = values(t);
        let (mean, lo, hi) = if values.is_empty() {
            (f64::NAN, f64::NAN, f64::NAN)
        } else {
            (
                values.iter().sum::<f64>() / values.len() as f64,
                values.iter().copied().fold(f64::INFINITY, f64::min),
                values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            )
        };
        band.mean.push(mean);
        band.lo.push(lo);
        band.hi.push(hi);
    }
    band
}

/// One quantity of `runs` on `grid` (steps): at each grid point, each seed whose curve
/// covers it (its first iteration at or before, its last at or after) gives its value of
/// the last iteration at or before the point that has a finite value.
pub fn resample(runs: &[RunResults], grid: &[f64], value: impl Fn(&CurvePoint) -> f64) -> Band {
    let values: Vec<Vec<f64>> = runs
        .iter()
        .map(|r| r.curve.iter().map(&value).collect())
        .collect();
    resample_values(runs, &values, grid)
}

/// [`resample`] of values computed beforehand, `values[r][i]` for iteration i of run r
/// (for quantities of a window of iterations rather than of one).
fn resample_values(runs: &[RunResults], values: &[Vec<f64>], grid: &[f64]) -> Band {
    band_over(grid, |t| {
        runs.iter()
            .zip(values)
            .filter(|(r, _)| r.curve.last().is_some_and(|p| p.timesteps as f64 >= t))
            .filter_map(|(r, v)| {
                r.curve
                    .iter()
                    .zip(v)
                    .take_while(|(p, _)| p.timesteps as f64 <= t)
                    .map(|(_, &v)| v)
                    .filter(|v| v.is_finite())
                    .last()
            })
            .collect()
    })
}

/// Per iteration of `run`, the fraction of releases that succeeded over its task's last
/// [`RELEASE_WINDOW`] iterations (NaN without a release).
fn moving_release_success(run: &RunResults) -> Vec<f64> {
    (0..run.curve.len())
        .map(|i| release_success(&run.curve, i).map_or(f64::NAN, |(_, rate)| rate))
        .collect()
}
