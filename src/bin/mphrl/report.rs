//! `mphrl report`: tables, learning curves and the MPHRL / PPO ratio of timesteps from run
//! directories, grouped by preset.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use crate::shared::say;

/// `mphrl report`'s arguments.
#[derive(Args)]
pub struct ReportArgs {
    /// Run directories (of one taskset).
    #[arg(required = true)]
    runs: Vec<PathBuf>,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
}

impl ReportArgs {
    /// Writes the report's files and prints its table.
    pub fn run(self) -> Result<()> {
        let report = mphrl::experiment::report::Report::load(&self.runs)?;
        report.write(&self.out)?;
        print!("{}", report.markdown());
        say!(
            "wrote table.md, table.csv, curves.svg and curves.png in {}",
            self.out.display()
        );
        Ok(())
    }
}
