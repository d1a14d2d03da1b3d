//! `mphrl bench`: environment and learning throughput (next to the reference stack's when
//! given), or with `--fidelity` the ant in motion against MuJoCo's figures.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use mphrl::sim::SimConfig;

use crate::shared::say;

/// `mphrl bench`'s arguments.
#[derive(Args)]
pub struct BenchArgs {
    /// Seconds per measured window (three windows after a warm-up): positive, at most 3600.
    #[arg(long, default_value = "1", allow_hyphen_values = true)]
    seconds: String,
    /// The reference stack's figures (`reference.json` from `benches/reference/run.sh`).
    #[arg(long)]
    reference: Option<PathBuf>,
    /// Also measure the ant at this physics setting (a TOML file of `[env.config.sim]`
    /// keys, or a named one), its speed and fidelity figures; repeatable.
    #[arg(long)]
    physics: Vec<String>,
    /// Instead of speeds: the ant in motion at each `--physics` setting (default: the
    /// ant presets'), as `benches/reference/fidelity.py` measures MuJoCo's.
    #[arg(long)]
    fidelity: bool,
    /// With `--fidelity`: random-action episodes (seeds 0..N).
    #[arg(long, default_value_t = 100)]
    seeds: u64,
    /// With `--fidelity`: MuJoCo's figures (`fidelity.json` from
    /// `benches/reference/fidelity.py`), checked against ours.
    #[arg(long)]
    mujoco: Option<PathBuf>,
}

impl BenchArgs {
    /// Measures and prints the figures.
    pub fn run(self) -> Result<()> {
        let window = mphrl::bench::parse_seconds("--seconds", &self.seconds)?;
        let extra = self
            .physics
            .iter()
            .map(|p| Ok((p, SimConfig::setting(p)?)))
            .collect::<Result<Vec<_>, mphrl::sim::PhysicsError>>()?;
        if self.fidelity {
            return self.fidelity(&extra);
        }
        let reference = self
            .reference
            .as_ref()
            .map(|p| mphrl::bench::Reference::from_file(p))
            .transpose()?;
        match &reference {
            Some(r) => {
                let m: Vec<String> = r.measured.iter().map(|(k, v)| format!("{k} {v}")).collect();
                say!("reference stack measured with {}", m.join(", "))
            }
            None => say!("{}", mphrl::bench::NO_REFERENCE),
        }
        say!("environment throughput");
        for r in mphrl::bench::env_benchmarks(window) {
            say!("{}", r.line(reference.as_ref()));
        }
        for (name, sim) in &extra {
            let label = format!("{name} ({}), 1 core", sim.describe());
            say!(
                "{}",
                mphrl::bench::ant_setting(&label, sim, window, &[]).line(None)
            );
        }
        say!("learning throughput");
        for r in mphrl::bench::learning_benchmarks(window) {
            say!("{}", r.line(reference.as_ref()));
        }
        Ok(())
    }

    /// The ant's motion at the presets' physics and at each of `extra` (name, setting),
    /// each checked against MuJoCo's figures when `--mujoco` gives them.
    fn fidelity(&self, extra: &[(&String, SimConfig)]) -> Result<()> {
        let mujoco = self
            .mujoco
            .as_ref()
            .map(|p| mphrl::motion_reference::MotionReference::from_file(p))
            .transpose()?;
        let presets_name = "the ant presets'".to_string();
        let presets = (
            &presets_name,
            mphrl::experiment::presets::ant_maze_config().sim,
        );
        for (name, sim) in std::iter::once(&presets).chain(extra) {
            say!("{name} ({})", sim.describe());
            let motion = mphrl::env::ant_motion::Motion::measure(sim, self.seeds, 1000);
            say!("{motion}");
            if let Some(mj) = &mujoco {
                let checks = mphrl::motion_reference::checks(&motion, mj);
                say!("{}", mphrl::motion_reference::table(&checks));
            }
        }
        Ok(())
    }
}
