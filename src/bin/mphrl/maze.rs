//! `mphrl maze`: checks maze files, writes random valid ones, draws them.

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::{Args, Subcommand};

use mphrl::maze::{self, GenerateParams, Maze};

use crate::shared::{say, write_atomic};

/// `mphrl maze`'s arguments: one of its subcommands.
#[derive(Args)]
pub struct MazeArgs {
    #[command(subcommand)]
    command: MazeCommand,
}

#[derive(Subcommand)]
enum MazeCommand {
    /// Checks mazes; exits non-zero on the first invalid one.
    Validate {
        /// Maze files (`.toml`) or shipped mazes' names (`l-maze`, `10-maze/01`, ...).
        files: Vec<String>,
    },
    /// Writes a random valid maze.
    Generate {
        /// Seed of the maze's random corridors.
        #[arg(long)]
        seed: u64,
        /// Number of corridors.
        #[arg(long, default_value_t = 5)]
        corridors: usize,
        /// Shortest corridor (m).
        #[arg(long, default_value_t = 8.0)]
        length_min: f32,
        /// Longest corridor (m).
        #[arg(long, default_value_t = 12.0)]
        length_max: f32,
        /// Corridor width (m).
        #[arg(long, default_value_t = 6.0)]
        width: f32,
        /// Output maze file (TOML).
        #[arg(long)]
        out: PathBuf,
    },
    /// Draws a maze (walls, corridors coloured by label, start, goal) to PNG or SVG.
    Show {
        /// A maze file (`.toml`) or a shipped maze's name (`d-maze`, `10-maze/01`, ...).
        file: String,
        /// Output picture: .png or .svg.
        #[arg(long)]
        out: PathBuf,
    },
}

impl MazeArgs {
    /// Runs the maze subcommand.
    pub fn run(self) -> Result<()> {
        match self.command {
            MazeCommand::Validate { files } => {
                if files.is_empty() {
                    bail!("no maze file given");
                }
                for f in &files {
                    let m = Maze::load(f)?;
                    say!(
                        "{}: ok ({}, {} corridors, path length {:.2} m)",
                        f,
                        m.name(),
                        m.waypoints().len() - 1,
                        m.path_distance(m.start())
                    );
                }
            }
            MazeCommand::Generate {
                seed,
                corridors,
                length_min,
                length_max,
                width,
                out,
            } => {
                let params = GenerateParams {
                    corridors,
                    length_min,
                    length_max,
                    corridor_width: width,
                    name: format!("generated-{seed}"),
                    ..GenerateParams::default()
                };
                let m = maze::generate(&params, seed)?;
                write_atomic(&out, m.to_toml().as_bytes())?;
                say!("wrote {} ({} corridors)", out.display(), corridors);
            }
            MazeCommand::Show { file, out } => {
                let m = Maze::load(&file)?;
                mphrl::render::maze::draw_maze(&m, &out)?;
                say!("wrote {}", out.display());
            }
        }
        Ok(())
    }
}
