//! `mphrl snapshot`: copies runs' resumable state into INTO/NAME/seed-S, consistent even
//! while they train.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use crate::shared::{run_dirs, say};

/// `mphrl snapshot`'s arguments.
#[derive(Args)]
pub struct SnapshotArgs {
    /// Run directories (or directories holding them).
    #[arg(required = true)]
    runs: Vec<PathBuf>,
    /// Where the copies go.
    #[arg(long)]
    into: PathBuf,
}

impl SnapshotArgs {
    /// Copies each run and prints what was copied.
    pub fn run(self) -> Result<()> {
        for dir in run_dirs(&self.runs)? {
            let results = mphrl::experiment::results::RunResults::load(&dir)?;
            let c = &results.config;
            let dest = self.into.join(&c.name).join(format!("seed-{}", c.seed));
            let s = mphrl::experiment::lifelong::snapshot(&dir, &dest)?;
            say!(
                "{} -> {}: iteration {}, {} steps, {:.1} MB",
                dir.display(),
                s.dir.display(),
                s.iteration,
                s.total_timesteps,
                s.bytes as f64 / 1e6
            );
        }
        Ok(())
    }
}
