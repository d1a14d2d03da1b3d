//! `mphrl presets`: lists the presets, or prints one's whole configuration as TOML.

use anyhow::{Context, Result};
use clap::Args;

use crate::shared::say;

/// `mphrl presets`'s arguments.
#[derive(Args)]
pub struct PresetsArgs {
    /// The preset to print.
    #[arg(long)]
    show: Option<String>,
}

impl PresetsArgs {
    /// Prints the list, or the preset's configuration.
    pub fn run(self) -> Result<()> {
        match self.show {
            None => {
                for p in mphrl::experiment::presets::presets() {
                    say!("{:<32} {}", p.name, p.description);
                }
            }
            Some(name) => {
                let config = mphrl::experiment::presets::preset(&name).with_context(|| {
                    format!("{name}: not a preset (`mphrl presets` lists them)")
                })?;
                print!("{}", config.to_toml());
            }
        }
        Ok(())
    }
}
