//! `mphrl releases`: where pick-and-place boxes are let go and where they end, per drop
//! type, over many episodes of the scripted expert or of a run's agent.

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};
use clap::Args;

use mphrl::env::releases::record_releases;
use mphrl::env::EnvConfig;
use mphrl::env::{Env, PickPlace, PickPlaceConfig, StartDrop};
use mphrl::evaluation::AgentController;
use mphrl::expert::{EarlyRelease, Expert};

use crate::shared::{agent_fits, parse_task, say};

/// `mphrl releases`'s arguments.
#[derive(Args)]
pub struct ReleasesArgs {
    /// The task: its number 0-7 or its name (task-0 .. task-7).
    #[arg(long)]
    task: String,
    /// A pick-and-place run (its directory or checkpoint.bin) whose agent acts, with its
    /// stochastic policy as in training, in its environment; without it, the scripted
    /// expert in the default one.
    #[arg(long)]
    run: Option<PathBuf>,
    /// The scripted expert acts, in the run's environment when `--run` is given.
    #[arg(long)]
    expert: bool,
    /// The expert opens its hand as soon as the drop stage begins (about three box
    /// sizes above the target), as the trained agents do.
    #[arg(long)]
    early_release: bool,
    /// Start every episode at this drop (1-based); default: the agent's run's start-drop
    /// distribution, the first drop for the expert.
    #[arg(long)]
    start_drop: Option<usize>,
    /// Episodes.
    #[arg(long, default_value_t = 100)]
    episodes: usize,
    /// Seed of the episodes' start states (and the agent's action noise).
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

impl ReleasesArgs {
    /// Records the episodes' releases and prints their table.
    pub fn run(self) -> Result<()> {
        let run = self.run.as_deref();
        // `--early-release` is the expert's.
        let expert = self.expert || self.early_release;
        let task = parse_task(&self.task, "--task")?;
        let loaded = run
            .map(mphrl::experiment::lifelong::load_checkpoint)
            .transpose()?;
        let mut config = match &loaded {
            None => PickPlaceConfig::default(),
            Some((c, _)) => match &c.env {
                EnvConfig::PickPlace { config, .. } => config.clone(),
                other => bail!(
                    "{}: a {} run, expected a pick-place run",
                    run.unwrap_or(Path::new("")).display(),
                    other.kind()
                ),
            },
        };
        let drops = task.drops().len();
        if let Some(k) = self.start_drop {
            if !(1..=drops).contains(&k) {
                bail!("--start-drop {k}: {} has drops 1 to {drops}", task.name());
            }
            config.start_drop =
                StartDrop::Weights((1..=drops).map(|i| (i == k) as u8 as f32).collect());
        } else if loaded.is_none() || expert {
            config.start_drop = StartDrop::First;
        }
        let mut env = PickPlace::new(task, config);
        let (episodes, seed) = (self.episodes, self.seed);
        let table = match &loaded {
            Some((_, agent)) if !expert => {
                let from = run.unwrap_or(Path::new(""));
                agent_fits(agent, from, env.observation_dim(), env.action_dim())?;
                let mut hand = AgentController::new(agent);
                record_releases(&mut env, &mut hand, episodes, seed)
            }
            _ if self.early_release => {
                let mut hand = EarlyRelease(Expert::new(&env));
                record_releases(&mut env, &mut hand, episodes, seed)
            }
            _ => {
                let mut hand = Expert::new(&env);
                record_releases(&mut env, &mut hand, episodes, seed)
            }
        };
        let expert_name = if self.early_release {
            "the scripted expert, letting go as the drop stage begins,"
        } else {
            "the scripted expert"
        };
        let who = match (run, expert) {
            (Some(r), false) => format!("the agent of {}", r.display()),
            (Some(r), true) => format!("{expert_name} in the environment of {}", r.display()),
            (None, _) => expert_name.to_string(),
        };
        let start = match (self.start_drop, run.is_some() && !expert) {
            (Some(k), _) => format!("every episode from drop {k} of {drops}"),
            (None, true) => "from the run's start-drop distribution".to_string(),
            (None, false) => "from the first drop".to_string(),
        };
        say!(
            "{}, {who}, {start}: {} episodes, {} solved",
            task.name(),
            table.episodes,
            table.solved,
        );
        say!("{}", table.markdown());
        Ok(())
    }
}
