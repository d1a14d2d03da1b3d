//! `mphrl status`: one paragraph per run on how it is doing (task, steps, success, speed,
//! time to the task's budget, whether a process trains it now).

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use crate::shared::{run_dirs, say};

/// `mphrl status`'s arguments.
#[derive(Args)]
pub struct StatusArgs {
    /// Run directories (a directory holding run directories, such as a sweep's OUT, is
    /// searched for them).
    #[arg(required = true)]
    runs: Vec<PathBuf>,
}

impl StatusArgs {
    /// Prints each run's health.
    pub fn run(self) -> Result<()> {
        for dir in run_dirs(&self.runs)? {
            say!("{}", mphrl::experiment::status::RunHealth::of(&dir)?);
        }
        Ok(())
    }
}
