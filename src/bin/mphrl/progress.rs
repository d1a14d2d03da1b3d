//! `mphrl train`'s display of a run's progress: a progress bar on a terminal, log lines
//! otherwise; it also holds the signals that stop the run.

use indicatif::{ProgressBar, ProgressStyle};
use mphrl::experiment::lifelong::{IterationRecord, Observer, RunInfo, RunState, TaskRecord};
use mphrl::experiment::TrainConfig;
use mphrl::interrupt::Interrupt;

/// A progress bar on a terminal, log lines otherwise or with --quiet. The bar counts
/// the run's steps, as the log lines do; its length is the most the run can still
/// take (every remaining task spending its whole budget, or --max-steps), so it
/// shortens when a task is solved early.
pub struct Progress {
    bar: Option<ProgressBar>,
    budget: u64,
    tasks: usize,
    max_steps: Option<u64>,
    /// The signals that stop the run.
    pub interrupt: Interrupt,
}

impl Progress {
    /// The display of a run of `tasks` tasks from `state`, stopping at `max_steps`; a
    /// bar unless `quiet` or stderr is no terminal.
    pub fn new(
        config: &TrainConfig,
        tasks: usize,
        state: &RunState,
        max_steps: Option<u64>,
        quiet: bool,
        interrupt: Interrupt,
    ) -> Self {
        let mut progress = Self {
            bar: None,
            budget: config.lifelong.task_budget,
            tasks,
            max_steps,
            interrupt,
        };
        let bar = (!quiet).then(|| {
            let b = ProgressBar::new(0);
            b.set_style(
                ProgressStyle::with_template(
                    "{bar:30} {percent:>3}% {msg} [{elapsed_precise}, ≤{eta_precise} left]",
                )
                .expect("a valid template"),
            );
            b
        });
        // Without a terminal the bar is hidden: log lines instead.
        progress.bar = bar.filter(|b| !b.is_hidden());
        progress.set_bar(state.task, state.task_timesteps, state.total_timesteps);
        tracing::info!(
            "success: the fraction of the episodes ended in the iteration that reached the goal \
             (– when none ended); moving: its mean over the task's last {} iterations in which \
             episodes ended (0 before any); the task is solved when moving ≥ {}",
            config.lifelong.success_window,
            config.lifelong.success_threshold
        );
        progress
    }

    /// Puts the bar at `total` steps of the run, in task `task` after `task_steps`.
    fn set_bar(&self, task: usize, task_steps: u64, total: u64) {
        let Some(b) = &self.bar else { return };
        let later_tasks = self.tasks.saturating_sub(task + 1) as u64;
        let most = total + self.budget.saturating_sub(task_steps) + self.budget * later_tasks;
        let length = self.max_steps.map_or(most, |m| most.min(m)).max(total);
        b.set_length(length);
        b.set_position(total);
    }

    /// Clears the bar (before the summary is printed).
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// `x` with `decimals` decimals, or – when no episode ended (`episodes` 0).
fn per_episode(x: f32, episodes: usize, decimals: usize) -> String {
    if episodes == 0 {
        "–".to_string()
    } else {
        format!("{x:.decimals$}")
    }
}

impl Observer for Progress {
    fn iteration(&mut self, _run: &RunInfo<'_>, r: &IterationRecord) {
        let s = &r.stats;
        let line = format!(
            "task {}/{} it {} | {} steps | {} episodes, success {} (moving {:.2}), return {} | {:.0} steps/s",
            r.task + 1,
            self.tasks,
            r.iteration,
            r.timesteps,
            s.episodes,
            per_episode(s.success_rate, s.episodes, 2),
            r.moving_success_rate,
            per_episode(s.mean_return, s.episodes, 1),
            r.steps_per_second
        );
        match &self.bar {
            Some(b) => {
                self.set_bar(r.task, r.task_timesteps, r.timesteps);
                b.set_message(line);
            }
            None => tracing::info!("{line}"),
        }
    }

    fn task_end(&mut self, run: &RunInfo<'_>, t: &TaskRecord) {
        let line = format!(
            "task {} ({}) {} after {} steps",
            t.index + 1,
            run.tasks[t.index].name(),
            if t.solved {
                "solved"
            } else {
                "ran out of budget"
            },
            t.timesteps
        );
        match &self.bar {
            Some(b) => b.println(line),
            None => tracing::info!("{line}"),
        }
    }

    fn stop(&self) -> bool {
        self.interrupt.requested()
    }
}
