//! What several subcommands share: printing to a closed pipe, atomic writes, finding run
//! directories, parsing a pick-and-place task, checking an agent fits an environment.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

/// `println!` that ends the program quietly when the reader of stdout has gone
/// (`mphrl presets | head`) instead of panicking.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        if let Err(e) = writeln!(std::io::stdout(), $($arg)*) {
            if e.kind() == std::io::ErrorKind::BrokenPipe {
                std::process::exit(0);
            }
            eprintln!("error: cannot write to stdout: {e}");
            std::process::exit(1);
        }
    }};
}
pub(crate) use say;

/// Writes a file atomically, naming it in the error.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    mphrl::io::write_atomic(path, bytes)
        .with_context(|| format!("{}: cannot write", path.display()))
}

/// The run directories named by `paths`: each path that holds a `config.toml`, else the
/// run directories below it (a sweep's `OUT/NAME/seed-S`), in name order.
pub fn run_dirs(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    fn walk(dir: &Path, found: &mut Vec<PathBuf>) -> std::io::Result<()> {
        if dir.join("config.toml").is_file() {
            found.push(dir.to_path_buf());
            return Ok(());
        }
        let mut children: Vec<PathBuf> = std::fs::read_dir(dir)?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_dir())
            .collect();
        children.sort();
        for c in children {
            walk(&c, found)?;
        }
        Ok(())
    }
    let mut found = Vec::new();
    for p in paths {
        let before = found.len();
        walk(p, &mut found).with_context(|| format!("{}: cannot read", p.display()))?;
        if found.len() == before {
            bail!(
                "{}: holds no run directory (no config.toml in it or below it)",
                p.display()
            );
        }
    }
    Ok(found)
}

/// A pick-and-place task from a number 0-7 or a name `task-N`; `arg` names the option.
pub fn parse_task(text: &str, arg: &str) -> Result<mphrl::env::PickPlaceTask> {
    use mphrl::env::PickPlaceTask;
    match text.parse::<usize>() {
        Ok(n) => PickPlaceTask::new(n),
        Err(_) => PickPlaceTask::from_name(text),
    }
    .with_context(|| format!("{arg} {text}"))
}

/// Whether the agent of the checkpoint at `from` takes `obs` observations and `act` actions,
/// as the environment it is to act in does.
pub fn agent_fits(agent: &mphrl::mphrl::Agent, from: &Path, obs: usize, act: usize) -> Result<()> {
    if obs != agent.obs_dim || act != agent.act_dim {
        bail!(
            "{}: the agent takes {} observations and {} actions, this environment {obs} and {act}",
            from.display(),
            agent.obs_dim,
            agent.act_dim,
        );
    }
    Ok(())
}
