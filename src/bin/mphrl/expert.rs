//! `mphrl expert`: runs the scripted expert on a pick-and-place task and writes its
//! states, actions or an animation; exits non-zero when it fails.

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;

use mphrl::env::PickPlaceConfig;
use mphrl::replay::PickPlaceRow;

use crate::shared::{parse_task, say, write_atomic};

/// A GIF frame every this many control steps.
const FRAME_EVERY: usize = 5;

/// `mphrl expert`'s arguments.
#[derive(Args)]
pub struct ExpertArgs {
    /// The task: its number 0-7 or its name (task-0 .. task-7).
    #[arg(long)]
    task: String,
    /// Seed of the start state's noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Write the states to this CSV (the `replay --pick-place` columns).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write an animated side view to this GIF (every 5th control step, real time).
    #[arg(long)]
    gif: Option<PathBuf>,
    /// Write the expert's actions to this CSV (5 per step, replayable).
    #[arg(long)]
    actions: Option<PathBuf>,
}

impl ExpertArgs {
    /// Runs one episode of the expert and writes what was asked for.
    pub fn run(self) -> Result<()> {
        let seed = self.seed;
        let task = parse_task(&self.task, "--task")?;
        let config = PickPlaceConfig::default();
        let mut rows = Vec::new();
        let mut actions = Vec::new();
        let mut frames = Vec::new();
        let run = mphrl::expert::run_expert(task, &config, seed, |env, action, step| {
            rows.push(PickPlaceRow::of(
                env,
                step.reward,
                step.terminated || step.truncated,
                rows.len() + 1,
            ));
            actions.push(action.map(|a| a.to_string()).to_vec());
            if rows.len() % FRAME_EVERY == 1 {
                let stage = env.stage().map_or("done", |s| s.name());
                let caption = format!(
                    "{} seed {seed}  step {}  drop {}/{}  {stage}",
                    task.name(),
                    rows.len(),
                    env.drops_done(),
                    task.drops().len()
                );
                frames.push(mphrl::render::ArmFrame::of(env, caption));
            }
        });
        let verdict = if run.success { "solved" } else { "failed" };
        say!(
            "{} seed {seed}: {verdict} in {} steps ({:.2} s simulated), return {:.2}",
            task.name(),
            run.steps,
            run.steps as f32 * config.sim.env_dt(),
            run.episode_return
        );
        if let Some(out) = &self.out {
            let bytes = mphrl::replay::csv_bytes(
                &mphrl::replay::PICK_PLACE_HEADER,
                rows.iter().map(|r| r.fields()),
            )?;
            write_atomic(out, &bytes)?;
            say!("wrote {} ({} rows)", out.display(), rows.len());
        }
        if let Some(path) = &self.actions {
            let header = ["root", "shoulder", "elbow", "wrist", "grasp"];
            write_atomic(path, &mphrl::replay::csv_bytes(&header, actions)?)?;
            say!("wrote {}", path.display());
        }
        if let Some(path) = &self.gif {
            let delay = (config.sim.env_dt() * FRAME_EVERY as f32 * 1000.0) as u32;
            mphrl::render::write_pick_place_gif(&frames, delay, path)?;
            say!("wrote {} ({} frames)", path.display(), frames.len());
        }
        if !run.success {
            bail!("the expert did not solve {} (seed {seed})", task.name());
        }
        Ok(())
    }
}
