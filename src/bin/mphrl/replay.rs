//! `mphrl replay`: drives the ant or a pick-and-place task with a file of actions and
//! writes the states it went through.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use mphrl::env::AntMazeConfig;
use mphrl::maze::Maze;

use crate::shared::{parse_task, say, write_atomic};

/// `mphrl replay`'s arguments.
#[derive(Args)]
pub struct ReplayArgs {
    /// Maze: a shipped maze's name (`l-maze`, `10-maze/01`, ...) or a `.toml` file; `none`
    /// for a flat floor.
    #[arg(
        long,
        required_unless_present = "pick_place",
        conflicts_with = "pick_place"
    )]
    maze: Option<String>,
    /// Pick-and-place task: its number 0-7 or its name (task-0 .. task-7).
    #[arg(long)]
    pick_place: Option<String>,
    /// CSV with one row of actions per env step (a header row is allowed): 8 for the ant
    /// (Gymnasium's Ant order), 5 for pick-and-place (root, shoulder, elbow, wrist, grasp).
    #[arg(long)]
    actions: PathBuf,
    /// Output CSV. Ant: time, torso position, quaternion w x y z, 8 joint angles (qpos
    /// order), reward, done. Pick-and-place: time, 8 joint angles, per box x z angle,
    /// per box stage (−1: not the current box), reward, done.
    #[arg(long)]
    out: PathBuf,
    /// Start from a noisy initial pose drawn from this seed (default: the noise-free pose).
    #[arg(long)]
    seed: Option<u64>,
    /// The ant's physics setting: `faithful` (MuJoCo's timing, Rapier's mass matrix
    /// per solver iteration), `mass-matrix-per-step` (the ant maze presets'), `fast`,
    /// `rapier-contacts`, or a TOML file of `[env.config.sim]` keys (dt, substeps,
    /// solver_iterations, contact_frequency, contact_damping_ratio, contact_skin,
    /// mass_matrix_per_step).
    #[arg(long, default_value = "faithful", conflicts_with = "pick_place")]
    physics: String,
}

impl ReplayArgs {
    /// Replays the actions and writes the states.
    pub fn run(self) -> Result<()> {
        match &self.pick_place {
            Some(task) => self.pick_place(task),
            None => self.ant(),
        }
    }

    fn pick_place(&self, task: &str) -> Result<()> {
        let task = parse_task(task, "--pick-place")?;
        let actions =
            mphrl::replay::read_actions(&self.actions, 5, "root, shoulder, elbow, wrist, grasp")?;
        let config = mphrl::env::PickPlaceConfig::default();
        let rows = mphrl::replay::replay_pick_place(task, &config, &actions, self.seed)
            .map_err(|(i, e)| anyhow::anyhow!("action row {}: {e}", i + 1))?;
        let bytes = mphrl::replay::csv_bytes(
            &mphrl::replay::PICK_PLACE_HEADER,
            rows.iter().map(|r| r.fields()),
        )?;
        write_atomic(&self.out, &bytes)?;
        let solved = rows.last().is_some_and(|r| r.solved());
        say!(
            "replayed {} of {} steps on {}{}; wrote {}",
            rows.len(),
            actions.len(),
            task.name(),
            if solved { " (solved)" } else { "" },
            self.out.display()
        );
        Ok(())
    }

    fn ant(&self) -> Result<()> {
        let maze = match self.maze.as_deref() {
            Some("none") | None => None,
            Some(reference) => Some(Maze::load(reference)?),
        };
        let actions: Vec<[f32; 8]> =
            mphrl::replay::read_actions(&self.actions, 8, "Gymnasium's Ant order")?
                .into_iter()
                .map(|v| std::array::from_fn(|k| v[k]))
                .collect();
        let config = AntMazeConfig {
            sim: mphrl::sim::SimConfig::setting(&self.physics)?,
            ..AntMazeConfig::default()
        };
        let rows = mphrl::replay::replay_ant(maze, &config, &actions, self.seed);
        let bytes = mphrl::replay::csv_bytes(
            &mphrl::replay::REPLAY_HEADER,
            rows.iter().map(|r| r.fields()),
        )?;
        write_atomic(&self.out, &bytes)?;
        say!(
            "replayed {} of {} steps; wrote {}",
            rows.len(),
            actions.len(),
            self.out.display()
        );
        Ok(())
    }
}
