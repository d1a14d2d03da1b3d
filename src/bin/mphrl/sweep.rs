//! `mphrl sweep`: runs presets × seeds in parallel, resumably; or prints their `mphrl
//! train` commands, or writes a Slurm job array that runs them.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;

use mphrl::experiment::sweep::{self, Event, Outcome, Shard, SweepOptions};
use mphrl::interrupt::{Interrupt, OnSecond, EXIT_STOPPED};

use crate::shared::{say, write_atomic};

/// `mphrl sweep`'s arguments.
#[derive(Args)]
pub struct SweepArgs {
    /// Preset names (see `mphrl presets`) or configuration files (TOML), each perhaps with
    /// its own seeds, `WHAT@SEEDS` (`a@0 b@0 a@1,2`: a queue in priority order).
    #[arg(required = true)]
    what: Vec<String>,
    /// Seeds of the entries without their own: a half-open range `A..B` (0..5 is 5 seeds) or
    /// a list `0,3,7`.
    #[arg(long)]
    seeds: Option<String>,
    /// Runs at once; each gets --threads max(1, cores / JOBS).
    #[arg(long)]
    jobs: Option<usize>,
    /// Root of the run directories.
    #[arg(long, default_value = "runs")]
    out: PathBuf,
    /// Print one `mphrl train` command per run instead of running them (for GNU parallel, Slurm).
    #[arg(long)]
    list: bool,
    /// Only the I-th of N parts (I 0-based): the runs i with i % N == I. `auto` (or
    /// `--shard` without a value) reads I and N from a job array's environment:
    /// SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT, or JOB_COMPLETION_INDEX
    /// (Kubernetes) with MPHRL_SHARD_COUNT.
    #[arg(long, num_args = 0..=1, default_missing_value = "auto")]
    shard: Option<String>,
    /// Stop each run after this many environment steps in all (a rerun continues it).
    #[arg(long)]
    max_steps: Option<u64>,
    /// Write an sbatch script to this file instead of running: a job array with one task
    /// per run, requeued when preempted or stopped before its time limit.
    #[arg(long, conflicts_with_all = ["list", "shard"])]
    slurm: Option<PathBuf>,
    /// Runs write no TensorBoard event files.
    #[arg(long)]
    no_tensorboard: bool,
}

impl SweepArgs {
    /// Plans the runs, then writes the Slurm script, lists them or runs them.
    pub fn run(self) -> Result<()> {
        if self.jobs == Some(0) {
            bail!("--jobs 0: expected at least 1");
        }
        let seeds = self.seeds.as_deref().map(sweep::parse_seeds).transpose()?;
        let mut runs = sweep::plan(&self.what, seeds.as_deref(), &self.out)?;
        let exe = std::env::current_exe().context("cannot find the mphrl executable")?;
        if let Some(file) = &self.slurm {
            return self.write_slurm(file, &exe, runs.len());
        }
        if let Some(s) = &self.shard {
            let shard = match s.as_str() {
                "auto" => Shard::from_env(|name| std::env::var(name).ok())?,
                s => s.parse::<Shard>()?,
            };
            runs = shard.select(runs);
        }
        let options = SweepOptions {
            max_steps: self.max_steps,
            threads: self.jobs.map(sweep::threads_per_job),
            no_tensorboard: self.no_tensorboard,
        };
        if self.list {
            for r in &runs {
                say!("{}", sweep::shell_command(&exe, &r.train_args(&options)));
            }
            return Ok(());
        }
        let interrupt =
            Interrupt::install(OnSecond::Count).context("cannot install the signal handlers")?;
        let name = |i: usize| format!("{} seed {}", runs[i].config.name, runs[i].config.seed);
        let jobs = self.jobs.unwrap_or(1);
        say!("sweep: {} run(s), {jobs} at a time", runs.len());
        let outcomes = sweep::run(&exe, &runs, &options, jobs, Some(&interrupt), |e| match e {
            Event::Started { index, log } => {
                say!("started  {} (log: {})", name(*index), log.display())
            }
            Event::Ended { index, outcome } => say!("ended    {}: {outcome}", name(*index)),
        });
        let failed: Vec<String> = outcomes
            .iter()
            .enumerate()
            .filter(|(_, o)| matches!(o, Outcome::Failed { .. }))
            .map(|(i, _)| format!("{} ({})", name(i), runs[i].log_path().display()))
            .collect();
        if !failed.is_empty() {
            bail!("{} run(s) failed: {}", failed.len(), failed.join(", "));
        }
        if interrupt.requested() {
            say!(
                "sweep: stopped by a signal, every run resumable; run the same sweep again to continue"
            );
            std::process::exit(EXIT_STOPPED);
        }
        say!(
            "sweep: every run ended; results under {}",
            self.out.display()
        );
        Ok(())
    }

    /// Writes an sbatch script to `file`: a job array of `runs` tasks, each running this
    /// sweep's shard of one run with `exe`.
    fn write_slurm(&self, file: &Path, exe: &Path, runs: usize) -> Result<()> {
        let mut args = self.what.clone();
        if let Some(seeds) = &self.seeds {
            args.extend(["--seeds".into(), seeds.clone()]);
        }
        args.extend(["--out".into(), self.out.display().to_string()]);
        if let Some(m) = self.max_steps {
            args.extend(["--max-steps".into(), m.to_string()]);
        }
        if self.no_tensorboard {
            args.push("--no-tensorboard".into());
        }
        args.extend(["--shard".into(), "auto".into()]);
        let workdir = std::env::current_dir().context("cannot read the current directory")?;
        std::fs::create_dir_all(&self.out)
            .with_context(|| format!("{}: cannot create", self.out.display()))?;
        let script = sweep::slurm_script(exe, &workdir, &self.out, &args, runs);
        write_atomic(file, script.as_bytes())?;
        say!(
            "wrote {}: a job array of {runs} task(s), one run each; submit it with: sbatch {}",
            file.display(),
            file.display()
        );
        Ok(())
    }
}
