//! `mphrl learn-primitives`: learns the four corridor model primitives into a file, or
//! scores a file, and prints their held-out score.

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::{Args, ValueEnum};

use mphrl::env::Env;
use mphrl::experiment::presets::World;
use mphrl::experiment::primitives::{
    learn_corridor_primitives, HeldOut, LearnPrimitivesConfig, PredictionLoss,
};
use mphrl::maze::Maze;
use mphrl::mphrl::model_primitive::Learned;

use crate::shared::say;

/// `mphrl learn-primitives`'s arguments.
#[derive(Args)]
pub struct LearnPrimitivesArgs {
    /// The body whose primitives are learned, in its maze presets' environment (the ant on
    /// `mujoco-motion`).
    #[arg(long, value_enum, default_value_t = WorldArg::Point)]
    world: WorldArg,
    /// Output file (JSON).
    #[arg(long, required_unless_present = "eval")]
    out: Option<PathBuf>,
    /// Score this primitives file instead of learning (the held-out measure that is
    /// also printed after learning).
    #[arg(long, conflicts_with = "out")]
    eval: Option<PathBuf>,
    /// Environment steps per primitive.
    #[arg(long, default_value_t = 1_000_000)]
    steps: u64,
    /// Held-out random-action transitions per direction for the score.
    #[arg(long, default_value_t = 6000)]
    eval_steps: usize,
    /// Also score the primitives on random-action transitions in these mazes (from
    /// each maze's start, `--eval-steps` per maze), labelled by the maze's corridors:
    /// the states of a lifelong run's tasks, whose goal direction does not point along
    /// the corridor as it does in a corridor environment.
    /// Each a shipped maze's name (`10-maze/01`) or a `.toml` file.
    #[arg(long, num_args = 1..)]
    eval_mazes: Vec<String>,
    /// Prediction loss.
    #[arg(long, value_enum, default_value_t = LossArg::Weighted)]
    loss: LossArg,
    /// Feed the networks raw (s, a), as the authors' code (default: standardized by
    /// the experience's running mean and std).
    #[arg(long)]
    raw_inputs: bool,
    /// Seed of the learning and of the held-out score's episodes.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

/// `--world`: the library's [`World`] (which knows nothing of clap).
#[derive(Clone, Copy, ValueEnum)]
enum WorldArg {
    /// The point mass.
    Point,
    /// MuJoCo's ant.
    Ant,
}

impl From<WorldArg> for World {
    fn from(w: WorldArg) -> Self {
        match w {
            WorldArg::Point => World::Point,
            WorldArg::Ant => World::Ant,
        }
    }
}

/// `--loss`: the library's [`PredictionLoss`].
#[derive(Clone, Copy, ValueEnum)]
enum LossArg {
    /// Each dimension by the next states' variance (the paper).
    Weighted,
    /// Raw squared error (the authors' code).
    Unweighted,
}

impl From<LossArg> for PredictionLoss {
    fn from(l: LossArg) -> Self {
        match l {
            LossArg::Weighted => PredictionLoss::Weighted,
            LossArg::Unweighted => PredictionLoss::Unweighted,
        }
    }
}

impl LearnPrimitivesArgs {
    /// Learns (or loads) the primitives, then prints their held-out score.
    pub fn run(self) -> Result<()> {
        let world = World::from(self.world);
        let config = LearnPrimitivesConfig {
            steps: self.steps,
            loss: self.loss.into(),
            standardize_inputs: !self.raw_inputs,
            ..world.learn_primitives()
        };
        config
            .validate()
            .map_err(|e| anyhow::anyhow!("learn-primitives: {e}"))?;
        let build = world
            .env()
            .map_err(|e| anyhow::anyhow!("learn-primitives --world: {e}"))?;
        let learned = match (&self.eval, &self.out) {
            (Some(file), _) => {
                let probe = build(Maze::shipped("corridors/e-1")?);
                Learned::load(file, probe.observation_dim(), probe.action_dim())?
            }
            (None, Some(out)) => {
                let mut last = String::new();
                let learned = learn_corridor_primitives(
                    &build,
                    &config,
                    self.seed,
                    |dir, steps, loss, stats| {
                        tracing::info!(
                            "primitive {}: {steps} steps, prediction error {loss:.4}, success {:.2}",
                            dir.to_uppercase(),
                            stats.success_rate
                        );
                        if steps >= config.steps && last != dir {
                            say!(
                                "primitive {}: mean squared prediction error {loss:.4}",
                                dir.to_uppercase()
                            );
                            last = dir.to_string();
                        }
                    },
                )?;
                learned.save(out)?;
                say!("wrote {}", out.display());
                learned
            }
            (None, None) => bail!("give --out FILE (learn) or --eval FILE (score a file)"),
        };
        let mut held_out = HeldOut::new(&build, &learned, self.eval_steps, self.seed);
        say!("{}", held_out.corridors()?);
        if !self.eval_mazes.is_empty() {
            say!("{}", held_out.mazes(&self.eval_mazes)?);
        }
        Ok(())
    }
}
