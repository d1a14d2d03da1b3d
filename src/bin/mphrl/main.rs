//! The `mphrl` command line: mazes, robots, replays and benchmarks. One module per
//! subcommand parses its arguments and prints what the library computes.

mod bench;
mod expert;
mod learn_primitives;
mod maze;
mod presets;
mod progress;
mod releases;
mod render;
mod replay;
mod report;
mod robot;
mod shared;
mod snapshot;
mod status;
mod sweep;
mod train;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "mphrl",
    version,
    about = "Model Primitive Hierarchical Lifelong RL on Rapier worlds"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Maze files: validate, generate, draw.
    Maze(maze::MazeArgs),
    /// Robot files.
    Robot(robot::RobotArgs),
    /// Replays an action file on the ant (`--maze`) or on a pick-and-place task
    /// (`--pick-place`) and writes the states it went through.
    Replay(replay::ReplayArgs),
    /// Trains a preset or a configuration file (MPHRL or PPO, single task or lifelong).
    Train(train::TrainArgs),
    /// Learns the four corridor model primitives (E, N, W, S) on the corridor environments
    /// of mazes/corridors/ and writes them to a file (for `primitives.kind = "learned"`).
    LearnPrimitives(learn_primitives::LearnPrimitivesArgs),
    /// Runs presets (or configuration files) × seeds, each in OUT/NAME/seed-S, resuming
    /// interrupted runs and skipping finished ones; or prints their commands (--list), or
    /// writes a Slurm job array that runs them (--slurm).
    Sweep(sweep::SweepArgs),
    /// Tables (Markdown, CSV), learning curves (SVG, PNG) and the MPHRL / PPO ratio of
    /// timesteps from run directories, grouped by preset.
    Report(report::ReportArgs),
    /// Runs the scripted expert on a pick-and-place task and prints whether it succeeded.
    Expert(expert::ExpertArgs),
    /// Where pick-and-place boxes are let go and where they end, per drop type (box, slot,
    /// level): release height and offset from the target, completion, rest and place 0.5 s
    /// later, over many episodes of the scripted expert or of a run's agent.
    Releases(releases::ReleasesArgs),
    /// Lists the presets, one line each; `--show PRESET` prints one preset's whole
    /// configuration as TOML, which `mphrl train FILE` takes back unchanged.
    Presets(presets::PresetsArgs),
    /// How runs are doing: task, steps, moving success, last return, speed, time to the
    /// task's budget, whether a process trains them now, the checkpoint's age.
    Status(status::StatusArgs),
    /// Copies runs' resumable state (checkpoint, config, metrics and tasks as of that
    /// checkpoint, saved subpolicies) into INTO/NAME/seed-S, consistent even while they
    /// train; `mphrl train ... --out INTO/NAME/seed-S --resume` continues a copy exactly.
    Snapshot(snapshot::SnapshotArgs),
    /// Pictures of what a run learned: one episode of its agent in a maze, from above, the
    /// path coloured by the subpolicy that acted (PNG/SVG), or animated with the bodies (GIF).
    Render(render::RenderArgs),
    /// Measures throughput (env steps per second, lidar scans), next to the reference stack
    /// when given its figures measured on this machine (`benches/reference/run.sh`).
    Bench(bench::BenchArgs),
}

fn main() {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info")),
        )
        .with_writer(std::io::stderr)
        // Colour codes only on a terminal, not in log files (sweep logs, batch jobs).
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .init();
    let result = match Cli::parse().command {
        Command::Maze(a) => a.run(),
        Command::Robot(a) => a.run(),
        Command::Replay(a) => a.run(),
        Command::Train(a) => a.run(),
        Command::LearnPrimitives(a) => a.run(),
        Command::Sweep(a) => a.run(),
        Command::Report(a) => a.run(),
        Command::Expert(a) => a.run(),
        Command::Releases(a) => a.run(),
        Command::Presets(a) => a.run(),
        Command::Status(a) => a.run(),
        Command::Snapshot(a) => a.run(),
        Command::Render(a) => a.run(),
        Command::Bench(a) => a.run(),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
