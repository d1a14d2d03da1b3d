//! `mphrl render`: one episode of a run's agent, drawn from above in a maze (the path
//! coloured by the subpolicy acting) or animated as a GIF.

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;

use mphrl::env::{Env, EnvConfig};
use mphrl::maze::Maze;
use mphrl::render::{draw_decomposition, record_episode, write_episode_gif};

use crate::shared::{agent_fits, parse_task, say};

/// `mphrl render`'s arguments.
#[derive(Args)]
pub struct RenderArgs {
    /// A run's checkpoint.bin, or its run directory.
    checkpoint: PathBuf,
    /// Maze runs: the maze to run the episode in, a shipped maze's name (`10-maze/10`) or
    /// a `.toml` file.
    #[arg(long, required_unless_present = "task")]
    maze: Option<String>,
    /// Pick-and-place runs: the task (0-7 or task-N); the output is a side-view GIF.
    #[arg(long, conflicts_with = "maze")]
    task: Option<String>,
    /// Output picture: .png or .svg (the decomposition) or .gif (the animated episode).
    #[arg(long)]
    out: PathBuf,
    /// Seed of the episode's initial state and actions.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// GIF: a frame every N environment steps.
    #[arg(long, default_value_t = 8)]
    frame_every: usize,
}

impl RenderArgs {
    /// Runs the episode, writes the picture and prints how the episode went.
    pub fn run(self) -> Result<()> {
        let (checkpoint, out) = (&self.checkpoint, &self.out);
        let (config, agent) = mphrl::experiment::lifelong::load_checkpoint(checkpoint)?;
        let fits = |obs: usize, act: usize| agent_fits(&agent, checkpoint, obs, act);
        let gif = out
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("gif"));
        // A pick-and-place episode starts from the first drop, as the evaluation's do: the
        // picture is of the whole sequence, whatever start distribution trained it.
        let trace = if let EnvConfig::PickPlace { config: pp, .. } = &config.env.standard_start() {
            let Some(task) = &self.task else {
                bail!(
                    "{}: a pick-and-place run: give --task",
                    checkpoint.display()
                );
            };
            if !gif {
                bail!(
                    "{}: pick-and-place episodes are drawn as a side-view GIF (.gif)",
                    out.display()
                );
            }
            let task = parse_task(task, "--task")?;
            let mut env = mphrl::env::PickPlace::new(task, pp.clone());
            fits(env.observation_dim(), env.action_dim())?;
            mphrl::render::write_agent_pick_place_gif(
                &agent,
                &mut env,
                self.seed,
                self.frame_every,
                out,
            )?
        } else {
            let Some(maze) = &self.maze else {
                bail!("{}: a maze run: give --maze", checkpoint.display());
            };
            let maze = Maze::load(maze)?;
            let mut env = config
                .env
                .build(&mphrl::env::Task::Maze(Box::new(maze.clone())));
            fits(env.observation_dim(), env.action_dim())?;
            let every = if gif { self.frame_every } else { usize::MAX };
            let trace = record_episode(&agent, &mut *env, self.seed, Some(every), |_, _| {});
            if gif {
                write_episode_gif(&maze, &trace, out, 50)?;
            } else {
                draw_decomposition(&maze, &trace, out)?;
            }
            trace
        };
        let shares: Vec<String> = trace
            .shares()
            .iter()
            .enumerate()
            .map(|(k, s)| format!("{}: {:.0} %", k + 1, 100.0 * s))
            .collect();
        say!(
            "{} steps, return {:.1}, {}; subpolicy shares {}; wrote {}",
            trace.steps.len(),
            trace.episode_return(),
            if trace.success {
                "goal reached"
            } else {
                "goal not reached"
            },
            shares.join(", "),
            out.display()
        );
        Ok(())
    }
}
