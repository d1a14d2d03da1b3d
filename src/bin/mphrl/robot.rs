//! `mphrl robot`: describes a robot file as Rapier loads it.

use std::path::PathBuf;

use anyhow::Result;
use clap::{Args, Subcommand};

/// `mphrl robot`'s arguments: one of its subcommands.
#[derive(Args)]
pub struct RobotArgs {
    #[command(subcommand)]
    command: RobotCommand,
}

#[derive(Subcommand)]
enum RobotCommand {
    /// Loads a URDF into Rapier and prints its links, joints, DoFs and masses.
    Show {
        /// A URDF file (its sidecar `.toml` beside it, if any, is read too).
        file: PathBuf,
    },
}

impl RobotArgs {
    /// Runs the robot subcommand.
    pub fn run(self) -> Result<()> {
        match self.command {
            RobotCommand::Show { file } => print!("{}", mphrl::robot::describe(&file)?),
        }
        Ok(())
    }
}
