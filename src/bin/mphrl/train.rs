//! `mphrl train`: trains a preset or a configuration file in a run directory, resumably;
//! a run stopped by a signal exits with `EXIT_STOPPED`.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;

use mphrl::experiment::lifelong::Run;
use mphrl::experiment::{presets, TrainConfig};
use mphrl::interrupt::{Interrupt, OnSecond, EXIT_STOPPED};

use crate::progress::Progress;
use crate::shared::say;

/// `mphrl train`'s arguments.
#[derive(Args)]
pub struct TrainArgs {
    /// A preset name (see `mphrl presets`) or a configuration file (TOML).
    #[arg(default_value = presets::DEFAULT_PRESET)]
    what: String,
    /// The run's seed (overrides the configuration's).
    #[arg(long)]
    seed: Option<u64>,
    /// Run directory (default: runs/NAME/seed-SEED).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Continue the run in the directory from its checkpoint (a run stopped before its
    /// first checkpoint starts again from the beginning).
    #[arg(long)]
    resume: bool,
    /// Stop after this many environment steps in all (resumable).
    #[arg(long)]
    max_steps: Option<u64>,
    /// Actor threads (default: every core).
    #[arg(long)]
    threads: Option<usize>,
    /// Log lines instead of a progress bar.
    #[arg(long)]
    quiet: bool,
    /// Write no TensorBoard event files (by default they go beside metrics.csv).
    #[arg(long)]
    no_tensorboard: bool,
}

impl TrainArgs {
    /// Trains until the run is done, `--max-steps` or a signal.
    pub fn run(self) -> Result<()> {
        let what = &self.what;
        let interrupt =
            Interrupt::install(OnSecond::Exit).context("cannot install the signal handlers")?;
        let mut config = match presets::preset(what) {
            Some(c) => c,
            None if Path::new(what).exists() => TrainConfig::from_file(Path::new(what))?,
            None => {
                bail!("{what}: neither a preset (see `mphrl presets`) nor a configuration file")
            }
        };
        if let Some(s) = self.seed {
            config.seed = s;
        }
        if self.threads.is_some() {
            config.threads = self.threads;
        }
        let dir = self
            .out
            .unwrap_or_else(|| PathBuf::from(format!("runs/{}/seed-{}", config.name, config.seed)));
        let mut run = Run::open(config.clone(), &dir, self.resume)?;
        run.set_tensorboard(!self.no_tensorboard);
        let tasks = run.tasks().len();
        say!(
            "training {} (seed {}) on {} task(s); results in {}",
            config.name,
            config.seed,
            tasks,
            dir.display()
        );
        let mut observer = Progress::new(
            &config,
            tasks,
            run.state(),
            self.max_steps,
            self.quiet,
            interrupt,
        );
        let done = run.train(self.max_steps, &mut observer)?;
        observer.finish();
        let s = run.state();
        for t in &s.tasks {
            say!(
                "task {} {:<12} {:>10} steps  {}",
                t.index + 1,
                t.name,
                t.timesteps,
                if t.solved { "solved" } else { "budget spent" }
            );
        }
        if done {
            say!(
                "done: {} steps in all; metrics.csv and tasks.csv in {}",
                s.total_timesteps,
                dir.display()
            );
        } else {
            let why = match observer.interrupt.signal() {
                Some(signal) => mphrl::interrupt::signal_name(signal),
                None => "--max-steps".into(),
            };
            say!(
                "stopped at {} steps ({why}); continue with: mphrl train {what} --out {} --resume",
                s.total_timesteps,
                dir.display()
            );
            if observer.interrupt.requested() {
                std::process::exit(EXIT_STOPPED);
            }
        }
        Ok(())
    }
}
