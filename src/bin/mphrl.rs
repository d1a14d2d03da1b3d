//! The `mphrl` command line: mazes, robots, replays and benchmarks.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};

use mphrl::env::AntMazeConfig;
use mphrl::maze::{self, GenerateParams, Maze};
use mphrl::mphrl::model_primitive::{LearnPrimitivesConfig, PredictionLoss};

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

/// Writes a file atomically, naming it in the error.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    mphrl::io::write_atomic(path, bytes)
        .with_context(|| format!("{}: cannot write", path.display()))
}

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
    Maze {
        #[command(subcommand)]
        command: MazeCommand,
    },
    /// Robot files.
    Robot {
        #[command(subcommand)]
        command: RobotCommand,
    },
    /// Replays an action file on the ant (`--maze`) or on a pick-and-place task
    /// (`--pick-place`) and writes the states it went through.
    Replay {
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
    },
    /// Trains a preset or a configuration file (MPHRL or PPO, single task or lifelong).
    Train {
        /// A preset name (see `mphrl presets`) or a configuration file (TOML).
        #[arg(default_value = mphrl::experiment::presets::DEFAULT_PRESET)]
        what: String,
        /// The run's seed (overrides the configuration's).
        #[arg(long)]
        seed: Option<u64>,
        /// Run directory (default: runs/NAME/seed-SEED).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Continue the run in the directory from its checkpoint (a run stopped before its
        /// first checkpoint starts again from the beginning).
        #[arg(long)]
        resume: bool,
        /// Stop after this many environment steps in all (resumable).
        #[arg(long)]
        max_steps: Option<u64>,
        /// Actor threads (default: every core).
        #[arg(long)]
        threads: Option<usize>,
        /// Log lines instead of a progress bar.
        #[arg(long)]
        quiet: bool,
        /// Write no TensorBoard event files (by default they go beside metrics.csv).
        #[arg(long)]
        no_tensorboard: bool,
    },
    /// Learns the four corridor model primitives (E, N, W, S) on the corridor environments
    /// of mazes/corridors/ and writes them to a file (for `primitives.kind = "learned"`).
    LearnPrimitives {
        /// `point` (the point mass) or `ant`.
        #[arg(long, default_value = "point")]
        world: String,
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
        /// Prediction loss: `weighted` (each dimension by the next states' variance, the
        /// paper) or `unweighted` (raw squared error, the authors' code).
        #[arg(long, default_value = "weighted")]
        loss: String,
        /// Feed the networks raw (s, a), as the authors' code (default: standardized by
        /// the experience's running mean and std).
        #[arg(long)]
        raw_inputs: bool,
        #[arg(long, default_value_t = 0)]
        seed: u64,
    },
    /// Runs presets (or configuration files) × seeds, each in OUT/NAME/seed-S, resuming
    /// interrupted runs and skipping finished ones; or prints their commands (--list), or
    /// writes a Slurm job array that runs them (--slurm).
    Sweep {
        /// Preset names (see `mphrl presets`) or configuration files (TOML).
        #[arg(required = true)]
        what: Vec<String>,
        /// Seeds: a half-open range `A..B` (0..5 is 5 seeds) or a list `0,3,7`.
        #[arg(long)]
        seeds: String,
        /// Runs at once; each gets --threads max(1, cores / JOBS).
        #[arg(long)]
        jobs: Option<usize>,
        /// Root of the run directories.
        #[arg(long, default_value = "runs")]
        out: PathBuf,
        /// Print one `mphrl train` command per run instead of running them (for GNU parallel, Slurm).
        #[arg(long)]
        list: bool,
        /// Only the I-th of N parts (I 0-based): the runs i with i % N == I. `auto` (or
        /// `--shard` without a value) reads I and N from a job array's environment:
        /// SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT, or JOB_COMPLETION_INDEX
        /// (Kubernetes) with MPHRL_SHARD_COUNT.
        #[arg(long, num_args = 0..=1, default_missing_value = "auto")]
        shard: Option<String>,
        /// Stop each run after this many environment steps in all (a rerun continues it).
        #[arg(long)]
        max_steps: Option<u64>,
        /// Write an sbatch script to this file instead of running: a job array with one task
        /// per run, requeued when preempted or stopped before its time limit.
        #[arg(long, conflicts_with_all = ["list", "shard"])]
        slurm: Option<PathBuf>,
        /// Runs write no TensorBoard event files.
        #[arg(long)]
        no_tensorboard: bool,
    },
    /// Tables (Markdown, CSV), learning curves (SVG, PNG) and the MPHRL / PPO ratio of
    /// timesteps from run directories, grouped by preset.
    Report {
        /// Run directories (of one taskset).
        #[arg(required = true)]
        runs: Vec<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// Runs the scripted expert on a pick-and-place task and prints whether it succeeded.
    Expert {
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
    },
    /// Where pick-and-place boxes are let go and where they end, per drop type (box, slot,
    /// level): release height and offset from the target, completion, rest and place 0.5 s
    /// later, over many episodes of the scripted expert or of a run's agent.
    Releases {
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
    },
    /// Lists the presets, one line each; `--show PRESET` prints one preset's whole
    /// configuration as TOML, which `mphrl train FILE` takes back unchanged.
    Presets {
        /// The preset to print.
        #[arg(long)]
        show: Option<String>,
    },
    /// How runs are doing: task, steps, moving success, last return, speed, time to the
    /// task's budget, whether a process trains them now, the checkpoint's age.
    Status {
        /// Run directories (a directory holding run directories, such as a sweep's OUT, is
        /// searched for them).
        #[arg(required = true)]
        runs: Vec<PathBuf>,
    },
    /// Copies runs' resumable state (checkpoint, config, metrics and tasks as of that
    /// checkpoint, saved subpolicies) into INTO/NAME/seed-S, consistent even while they
    /// train; `mphrl train ... --out INTO/NAME/seed-S --resume` continues a copy exactly.
    Snapshot {
        /// Run directories (or directories holding them).
        #[arg(required = true)]
        runs: Vec<PathBuf>,
        /// Where the copies go.
        #[arg(long)]
        into: PathBuf,
    },
    /// Pictures of what a run learned: one episode of its agent in a maze, from above, the
    /// path coloured by the subpolicy that acted (PNG/SVG), or animated with the bodies (GIF).
    Render {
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
    },
    /// Measures throughput (env steps per second, lidar scans), next to the reference stack
    /// when given its figures measured on this machine (`benches/reference/run.sh`).
    Bench {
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
    },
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
        #[arg(long)]
        out: PathBuf,
    },
    /// Draws a maze (walls, corridors coloured by label, start, goal) to PNG or SVG.
    Show {
        /// A maze file (`.toml`) or a shipped maze's name (`d-maze`, `10-maze/01`, ...).
        file: String,
        #[arg(long)]
        out: PathBuf,
    },
}

#[derive(Subcommand)]
enum RobotCommand {
    /// Loads a URDF into Rapier and prints its links, joints, DoFs and masses.
    Show { file: PathBuf },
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
    if let Err(e) = run(Cli::parse()) {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Maze { command } => match command {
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
                Ok(())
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
                Ok(())
            }
            MazeCommand::Show { file, out } => {
                let m = Maze::load(&file)?;
                mphrl::render::maze::draw_maze(&m, &out)?;
                say!("wrote {}", out.display());
                Ok(())
            }
        },
        Command::Robot {
            command: RobotCommand::Show { file },
        } => {
            print!("{}", mphrl::robot::describe(&file)?);
            Ok(())
        }
        Command::Replay {
            maze,
            pick_place,
            actions,
            out,
            seed,
            physics,
        } => {
            if let Some(task) = pick_place {
                let task = parse_task(&task, "--pick-place")?;
                let actions = mphrl::replay::read_actions(
                    &actions,
                    5,
                    "root, shoulder, elbow, wrist, grasp",
                )?;
                let config = mphrl::env::PickPlaceConfig::default();
                let rows = mphrl::replay::replay_pick_place(task, &config, &actions, seed)
                    .map_err(|(i, e)| anyhow::anyhow!("action row {}: {e}", i + 1))?;
                let bytes = mphrl::replay::csv_bytes(
                    &mphrl::replay::PICK_PLACE_HEADER,
                    rows.iter().map(|r| r.fields()),
                )?;
                write_atomic(&out, &bytes)?;
                let success = rows.last().is_some_and(|r| r.done && r.stages == [-1, -1]);
                say!(
                    "replayed {} of {} steps on {}{}; wrote {}",
                    rows.len(),
                    actions.len(),
                    task.name(),
                    if success { " (solved)" } else { "" },
                    out.display()
                );
                return Ok(());
            }
            let maze = match maze.as_deref() {
                Some("none") | None => None,
                Some(reference) => Some(Maze::load(reference)?),
            };
            let actions: Vec<[f32; 8]> =
                mphrl::replay::read_actions(&actions, 8, "Gymnasium's Ant order")?
                    .into_iter()
                    .map(|v| std::array::from_fn(|k| v[k]))
                    .collect();
            let config = AntMazeConfig {
                sim: mphrl::sim::SimConfig::setting(&physics)?,
                ..AntMazeConfig::default()
            };
            let rows = mphrl::replay::replay_ant(maze, &config, &actions, seed);
            let bytes = mphrl::replay::csv_bytes(
                &mphrl::replay::REPLAY_HEADER,
                rows.iter().map(|r| r.fields()),
            )?;
            write_atomic(&out, &bytes)?;
            say!(
                "replayed {} of {} steps; wrote {}",
                rows.len(),
                actions.len(),
                out.display()
            );
            Ok(())
        }
        Command::Expert {
            task,
            seed,
            out,
            gif,
            actions,
        } => expert(&task, seed, out, gif, actions),
        Command::Releases {
            task,
            run,
            expert,
            early_release,
            start_drop,
            episodes,
            seed,
        } => releases(
            &task,
            run.as_deref(),
            expert || early_release,
            early_release,
            start_drop,
            episodes,
            seed,
        ),
        Command::Train {
            what,
            seed,
            out,
            resume,
            max_steps,
            threads,
            quiet,
            no_tensorboard,
        } => train(
            &what,
            seed,
            out,
            resume,
            max_steps,
            threads,
            quiet,
            !no_tensorboard,
        ),
        Command::LearnPrimitives {
            world,
            out,
            eval,
            steps,
            eval_steps,
            eval_mazes,
            loss,
            raw_inputs,
            seed,
        } => {
            let loss = match loss.as_str() {
                "weighted" => PredictionLoss::Weighted,
                "unweighted" => PredictionLoss::Unweighted,
                other => bail!("--loss {other}: expected `weighted` or `unweighted`"),
            };
            let config = LearnPrimitivesConfig {
                steps,
                loss,
                standardize_inputs: !raw_inputs,
                ..LearnPrimitivesConfig::default()
            };
            learn_primitives(
                &world,
                out.as_deref(),
                eval.as_deref(),
                config,
                eval_steps,
                &eval_mazes,
                seed,
            )
        }
        Command::Render {
            checkpoint,
            maze,
            task,
            out,
            seed,
            frame_every,
        } => render(
            &checkpoint,
            maze.as_deref(),
            task.as_deref(),
            &out,
            seed,
            frame_every,
        ),
        Command::Sweep {
            what,
            seeds,
            jobs,
            out,
            list,
            shard,
            max_steps,
            slurm,
            no_tensorboard,
        } => sweep(
            &what,
            &seeds,
            jobs,
            &out,
            SweepMode {
                list,
                slurm: slurm.as_deref(),
            },
            shard.as_deref(),
            max_steps,
            no_tensorboard,
        ),
        Command::Report { runs, out } => {
            let report = mphrl::experiment::report::Report::load(&runs)?;
            report.write(&out)?;
            print!("{}", report.markdown());
            say!(
                "wrote table.md, table.csv, curves.svg and curves.png in {}",
                out.display()
            );
            Ok(())
        }
        Command::Status { runs } => {
            for dir in run_dirs(&runs)? {
                say!("{}", mphrl::experiment::status::RunHealth::of(&dir)?);
            }
            Ok(())
        }
        Command::Snapshot { runs, into } => {
            for dir in run_dirs(&runs)? {
                let results = mphrl::experiment::results::RunResults::load(&dir)?;
                let c = &results.config;
                let dest = into.join(&c.name).join(format!("seed-{}", c.seed));
                let s = mphrl::lifelong::snapshot(&dir, &dest)?;
                say!(
                    "{} -> {}: iteration {}, {} steps, {:.1} MB",
                    dir.display(),
                    s.dir.display(),
                    s.iteration,
                    s.total_timesteps,
                    s.bytes as f64 / 1e6
                );
            }
            Ok(())
        }
        Command::Presets { show: None } => {
            for p in mphrl::experiment::presets::presets() {
                say!("{:<32} {}", p.name, p.description);
            }
            Ok(())
        }
        Command::Presets { show: Some(name) } => {
            let config = mphrl::experiment::presets::preset(&name)
                .with_context(|| format!("{name}: not a preset (`mphrl presets` lists them)"))?;
            print!("{}", config.to_toml());
            Ok(())
        }
        Command::Bench {
            seconds,
            reference,
            physics,
            fidelity,
            seeds,
            mujoco,
        } => {
            let window = mphrl::bench::parse_seconds("--seconds", &seconds)?;
            let extra = physics
                .iter()
                .map(|p| Ok((p, mphrl::sim::SimConfig::setting(p)?)))
                .collect::<Result<Vec<_>, mphrl::sim::PhysicsError>>()?;
            if fidelity {
                let mujoco = mujoco
                    .map(|p| mphrl::motion_reference::MotionReference::from_file(&p))
                    .transpose()?;
                let presets_name = "the ant presets'".to_string();
                let presets = (
                    &presets_name,
                    mphrl::experiment::presets::ant_maze_config().sim,
                );
                for (name, sim) in std::iter::once(&presets).chain(&extra) {
                    say!("{name} ({})", sim.describe());
                    let motion = mphrl::env::ant_motion::Motion::measure(sim, seeds, 1000);
                    say!("{motion}");
                    if let Some(mj) = &mujoco {
                        let checks = mphrl::motion_reference::checks(&motion, mj);
                        say!("{}", mphrl::motion_reference::table(&checks));
                    }
                }
                return Ok(());
            }
            let reference = reference
                .map(|p| mphrl::bench::Reference::from_file(&p))
                .transpose()?;
            match &reference {
                Some(r) => {
                    let m: Vec<String> =
                        r.measured.iter().map(|(k, v)| format!("{k} {v}")).collect();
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
    }
}

/// `mphrl learn-primitives`.
fn learn_primitives(
    world: &str,
    out: Option<&Path>,
    eval: Option<&Path>,
    mut config: LearnPrimitivesConfig,
    eval_steps: usize,
    eval_mazes: &[String],
    seed: u64,
) -> Result<()> {
    use mphrl::env::{AntMaze, AntMazeConfig, Env, PointMaze, PointMazeConfig};
    use mphrl::experiment::primitives::{
        corridor_experience, learn_corridor_primitives, maze_experience, PrimitiveScore, DIRECTIONS,
    };
    use mphrl::mphrl::model_primitive::Learned;
    use mphrl::mphrl::PpoConfig;
    use rand::SeedableRng;
    let build: Box<dyn Fn(Maze) -> Box<dyn Env>> = match world {
        "point" => {
            config.agent.ppo = PpoConfig {
                steps_per_actor: 256,
                minibatch_per_actor: 64,
                ..PpoConfig::default()
            };
            Box::new(|m| Box::new(PointMaze::new(m, PointMazeConfig::default())))
        }
        "ant" => Box::new(|m| Box::new(AntMaze::new(m, AntMazeConfig::default()))),
        other => bail!("--world {other}: expected `point` or `ant`"),
    };
    // Both observations start with the lidar rays, then the goal direction (2 values).
    let rays = match world {
        "ant" => AntMazeConfig::default().lidar.rays,
        _ => PointMazeConfig::default().lidar.rays,
    };
    config
        .validate()
        .map_err(|e| anyhow::anyhow!("learn-primitives: {e}"))?;
    let learned = match (eval, out) {
        (Some(file), _) => {
            let probe = build(Maze::shipped("corridors/e-1")?);
            Learned::load(file, probe.observation_dim(), probe.action_dim())?
        }
        (None, Some(out)) => {
            let mut last = String::new();
            let learned =
                learn_corridor_primitives(&*build, &config, seed, |dir, steps, loss, stats| {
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
                })?;
            learned.save(out)?;
            say!("wrote {}", out.display());
            learned
        }
        (None, None) => bail!("give --out FILE (learn) or --eval FILE (score a file)"),
    };
    // Held out: random actions, episodes seeded apart from the learning's streams.
    let (experience, next_std) = corridor_experience(&*build, eval_steps, seed ^ 0x4E1D)?;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let score = experience.score(&learned, &next_std, &mut rng);
    let per_direction = |score: &PrimitiveScore| {
        for (dir, (n, acc, margin)) in DIRECTIONS.iter().zip(&score.per_label) {
            say!(
                "  {}: {n} states, {:.1} %, margin {margin:.2} nats",
                dir.to_uppercase(),
                100.0 * acc
            );
        }
    };
    say!(
        "held-out score ({eval_steps} random-action steps per direction): the right primitive is the most likely on {:.1} % of states, margin {:.2} nats",
        100.0 * score.accuracy,
        score.margin
    );
    per_direction(&score);
    // In a corridor environment the goal direction points along the corridor, a cue a
    // maze does not offer: the score without it.
    let cue_free = experience.with_uninformative(&[rays, rays + 1], &mut rng);
    let score = cue_free.score(&learned, &next_std, &mut rng);
    say!(
        "without the goal direction (made uninformative): {:.1} % of states, margin {:.2} nats (chance {:.0} %)",
        100.0 * score.accuracy,
        score.margin,
        100.0 / DIRECTIONS.len() as f64
    );
    if !eval_mazes.is_empty() {
        let (experience, next_std) =
            maze_experience(&*build, eval_mazes, eval_steps, seed ^ 0x3A2E)?;
        let score = experience.score(&learned, &next_std, &mut rng);
        say!(
            "in the {} maze(s) given ({eval_steps} random-action steps each from the start): {:.1} % of states, margin {:.2} nats",
            eval_mazes.len(),
            100.0 * score.accuracy,
            score.margin
        );
        per_direction(&score);
    }
    Ok(())
}

/// Whether the agent of the checkpoint at `from` takes `obs` observations and `act` actions,
/// as the environment it is to act in does.
fn agent_fits(agent: &mphrl::mphrl::Agent, from: &Path, obs: usize, act: usize) -> Result<()> {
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

/// `mphrl render`.
fn render(
    checkpoint: &Path,
    maze: Option<&str>,
    task: Option<&str>,
    out: &Path,
    seed: u64,
    frame_every: usize,
) -> Result<()> {
    use mphrl::env::Env;
    use mphrl::experiment::EnvConfig;
    use mphrl::render::{draw_decomposition, record_episode, write_episode_gif};
    let (config, agent) = mphrl::lifelong::load_checkpoint(checkpoint)?;
    let fits = |obs: usize, act: usize| agent_fits(&agent, checkpoint, obs, act);
    let gif = out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gif"));
    // A pick-and-place episode starts from the first drop, as the evaluation's do: the
    // picture is of the whole sequence, whatever start distribution trained it.
    let trace = if let EnvConfig::PickPlace { config: pp, .. } = &config.env.standard_start() {
        let Some(task) = task else {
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
        mphrl::render::write_agent_pick_place_gif(&agent, &mut env, seed, frame_every, out)?
    } else {
        let Some(maze) = maze else {
            bail!("{}: a maze run: give --maze", checkpoint.display());
        };
        let maze = Maze::load(maze)?;
        let mut env = config
            .env
            .build(&mphrl::experiment::config::Task::Maze(Box::new(
                maze.clone(),
            )));
        fits(env.observation_dim(), env.action_dim())?;
        let every = if gif { frame_every } else { usize::MAX };
        let trace = record_episode(&agent, &mut *env, seed, Some(every), |_, _| {});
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

/// What `mphrl sweep` does instead of running the grid, if anything.
struct SweepMode<'a> {
    /// Print the commands.
    list: bool,
    /// Write an sbatch script here.
    slurm: Option<&'a Path>,
}

/// `mphrl sweep`.
#[allow(clippy::too_many_arguments)]
fn sweep(
    what: &[String],
    seeds_text: &str,
    jobs: Option<usize>,
    out: &Path,
    mode: SweepMode<'_>,
    shard: Option<&str>,
    max_steps: Option<u64>,
    no_tensorboard: bool,
) -> Result<()> {
    use mphrl::experiment::sweep::{self, Event, Outcome, Shard, SweepOptions};
    use mphrl::interrupt::{Interrupt, OnSecond, EXIT_STOPPED};
    if jobs == Some(0) {
        bail!("--jobs 0: expected at least 1");
    }
    let seeds = sweep::parse_seeds(seeds_text)?;
    let mut runs = sweep::plan(what, &seeds, out)?;
    let exe = std::env::current_exe().context("cannot find the mphrl executable")?;
    if let Some(file) = mode.slurm {
        let mut args = what.to_vec();
        args.extend(["--seeds".into(), seeds_text.into(), "--out".into()]);
        args.push(out.display().to_string());
        if let Some(m) = max_steps {
            args.extend(["--max-steps".into(), m.to_string()]);
        }
        if no_tensorboard {
            args.push("--no-tensorboard".into());
        }
        args.extend(["--shard".into(), "auto".into()]);
        let workdir = std::env::current_dir().context("cannot read the current directory")?;
        std::fs::create_dir_all(out)
            .with_context(|| format!("{}: cannot create", out.display()))?;
        let script = sweep::slurm_script(&exe, &workdir, out, &args, runs.len());
        write_atomic(file, script.as_bytes())?;
        say!(
            "wrote {}: a job array of {} task(s), one run each; submit it with: sbatch {}",
            file.display(),
            runs.len(),
            file.display()
        );
        return Ok(());
    }
    if let Some(s) = shard {
        let shard = match s {
            "auto" => Shard::from_env(|name| std::env::var(name).ok())?,
            s => s.parse::<Shard>()?,
        };
        runs = shard.select(runs);
    }
    let options = SweepOptions {
        max_steps,
        threads: jobs.map(sweep::threads_per_job),
        no_tensorboard,
    };
    if mode.list {
        for r in &runs {
            say!("{}", sweep::shell_command(&exe, &r.train_args(&options)));
        }
        return Ok(());
    }
    let interrupt =
        Interrupt::install(OnSecond::Count).context("cannot install the signal handlers")?;
    let name = |i: usize| format!("{} seed {}", runs[i].config.name, runs[i].config.seed);
    say!(
        "sweep: {} run(s), {} at a time",
        runs.len(),
        jobs.unwrap_or(1)
    );
    let jobs = jobs.unwrap_or(1);
    let outcomes = sweep::run(&exe, &runs, &options, jobs, Some(&interrupt), |e| match e {
        Event::Started { index, log } => {
            say!("started  {} (log: {})", name(*index), log.display())
        }
        Event::Ended { index, outcome } => say!("ended    {}: {outcome}", name(*index)),
    });
    let failed: Vec<String> = outcomes
        .iter()
        .enumerate()
        .filter(|(_, o)| matches!(o, Outcome::Failed { .. }))
        .map(|(i, _)| format!("{} ({})", name(i), runs[i].log_path().display()))
        .collect();
    if !failed.is_empty() {
        bail!("{} run(s) failed: {}", failed.len(), failed.join(", "));
    }
    if interrupt.requested() {
        say!(
            "sweep: stopped by a signal, every run resumable; run the same sweep again to continue"
        );
        std::process::exit(EXIT_STOPPED);
    }
    say!("sweep: every run ended; results under {}", out.display());
    Ok(())
}

/// The run directories named by `paths`: each path that holds a `config.toml`, else the
/// run directories below it (a sweep's `OUT/NAME/seed-S`), in name order.
fn run_dirs(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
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

/// `mphrl train`.
#[allow(clippy::too_many_arguments)]
fn train(
    what: &str,
    seed: Option<u64>,
    out: Option<PathBuf>,
    resume: bool,
    max_steps: Option<u64>,
    threads: Option<usize>,
    quiet: bool,
    tensorboard: bool,
) -> Result<()> {
    use mphrl::experiment::{presets, TrainConfig};
    use mphrl::interrupt::{Interrupt, OnSecond, EXIT_STOPPED};
    use mphrl::lifelong::Run;
    let interrupt =
        Interrupt::install(OnSecond::Exit).context("cannot install the signal handlers")?;
    let mut config = match presets::preset(what) {
        Some(c) => c,
        None if Path::new(what).exists() => TrainConfig::from_file(Path::new(what))?,
        None => bail!("{what}: neither a preset (see `mphrl presets`) nor a configuration file"),
    };
    if let Some(s) = seed {
        config.seed = s;
    }
    if threads.is_some() {
        config.threads = threads;
    }
    let dir =
        out.unwrap_or_else(|| PathBuf::from(format!("runs/{}/seed-{}", config.name, config.seed)));
    let mut run = Run::open(config.clone(), &dir, resume)?;
    run.set_tensorboard(tensorboard);
    let tasks = run.tasks().len();
    say!(
        "training {} (seed {}) on {} task(s); results in {}",
        config.name,
        config.seed,
        tasks,
        dir.display()
    );
    let mut observer =
        progress::Progress::new(&config, tasks, run.state(), max_steps, quiet, interrupt);
    let done = run.train(max_steps, &mut observer)?;
    observer.finish();
    let s = run.state();
    for t in &s.tasks {
        say!(
            "task {} {:<12} {:>10} steps  {}",
            t.index + 1,
            t.name,
            t.timesteps,
            if t.solved { "solved" } else { "budget spent" }
        );
    }
    if done {
        say!(
            "done: {} steps in all; metrics.csv and tasks.csv in {}",
            s.total_timesteps,
            dir.display()
        );
    } else {
        let why = match observer.interrupt.signal() {
            Some(signal) => mphrl::interrupt::signal_name(signal),
            None => "--max-steps".into(),
        };
        say!(
            "stopped at {} steps ({why}); continue with: mphrl train {what} --out {} --resume",
            s.total_timesteps,
            dir.display()
        );
        if observer.interrupt.requested() {
            std::process::exit(EXIT_STOPPED);
        }
    }
    Ok(())
}

mod progress {
    use indicatif::{ProgressBar, ProgressStyle};
    use mphrl::experiment::TrainConfig;
    use mphrl::interrupt::Interrupt;
    use mphrl::lifelong::{IterationRecord, Observer, RunInfo, RunState, TaskRecord};

    /// A progress bar on a terminal, log lines otherwise or with --quiet. The bar counts
    /// the run's steps, as the log lines do; its length is the most the run can still
    /// take (every remaining task spending its whole budget, or --max-steps), so it
    /// shortens when a task is solved early.
    pub struct Progress {
        bar: Option<ProgressBar>,
        budget: u64,
        tasks: usize,
        max_steps: Option<u64>,
        /// The signals that stop the run.
        pub interrupt: Interrupt,
    }

    impl Progress {
        pub fn new(
            config: &TrainConfig,
            tasks: usize,
            state: &RunState,
            max_steps: Option<u64>,
            quiet: bool,
            interrupt: Interrupt,
        ) -> Self {
            let mut progress = Self {
                bar: None,
                budget: config.lifelong.task_budget,
                tasks,
                max_steps,
                interrupt,
            };
            let bar = (!quiet).then(|| {
                let b = ProgressBar::new(0);
                b.set_style(
                    ProgressStyle::with_template(
                        "{bar:30} {percent:>3}% {msg} [{elapsed_precise}, ≤{eta_precise} left]",
                    )
                    .expect("a valid template"),
                );
                b
            });
            // Without a terminal the bar is hidden: log lines instead.
            progress.bar = bar.filter(|b| !b.is_hidden());
            progress.set_bar(state.task, state.task_timesteps, state.total_timesteps);
            tracing::info!(
                "success: the fraction of the episodes ended in the iteration that reached the goal \
                 (– when none ended); moving: its mean over the task's last {} iterations in which \
                 episodes ended (0 before any); the task is solved when moving ≥ {}",
                config.lifelong.success_window,
                config.lifelong.success_threshold
            );
            progress
        }

        /// Puts the bar at `total` steps of the run, in task `task` after `task_steps`.
        fn set_bar(&self, task: usize, task_steps: u64, total: u64) {
            let Some(b) = &self.bar else { return };
            let later_tasks = self.tasks.saturating_sub(task + 1) as u64;
            let most = total + self.budget.saturating_sub(task_steps) + self.budget * later_tasks;
            let length = self.max_steps.map_or(most, |m| most.min(m)).max(total);
            b.set_length(length);
            b.set_position(total);
        }

        pub fn finish(&self) {
            if let Some(b) = &self.bar {
                b.finish_and_clear();
            }
        }
    }

    /// `x` with `decimals` decimals, or – when no episode ended (`episodes` 0).
    fn per_episode(x: f32, episodes: usize, decimals: usize) -> String {
        if episodes == 0 {
            "–".to_string()
        } else {
            format!("{x:.decimals$}")
        }
    }

    impl Observer for Progress {
        fn iteration(&mut self, _run: &RunInfo<'_>, r: &IterationRecord) {
            let s = &r.stats;
            let line = format!(
                "task {}/{} it {} | {} steps | {} episodes, success {} (moving {:.2}), return {} | {:.0} steps/s",
                r.task + 1,
                self.tasks,
                r.iteration,
                r.timesteps,
                s.episodes,
                per_episode(s.success_rate, s.episodes, 2),
                r.moving_success_rate,
                per_episode(s.mean_return, s.episodes, 1),
                r.steps_per_second
            );
            match &self.bar {
                Some(b) => {
                    self.set_bar(r.task, r.task_timesteps, r.timesteps);
                    b.set_message(line);
                }
                None => tracing::info!("{line}"),
            }
        }

        fn task_end(&mut self, run: &RunInfo<'_>, t: &TaskRecord) {
            let line = format!(
                "task {} ({}) {} after {} steps",
                t.index + 1,
                run.tasks[t.index].name(),
                if t.solved {
                    "solved"
                } else {
                    "ran out of budget"
                },
                t.timesteps
            );
            match &self.bar {
                Some(b) => b.println(line),
                None => tracing::info!("{line}"),
            }
        }

        fn stop(&self) -> bool {
            self.interrupt.requested()
        }
    }
}

/// A pick-and-place task from a number 0-7 or a name `task-N`; `arg` names the option.
fn parse_task(text: &str, arg: &str) -> Result<mphrl::env::PickPlaceTask> {
    use mphrl::env::PickPlaceTask;
    match text.parse::<usize>() {
        Ok(n) => PickPlaceTask::new(n),
        Err(_) => PickPlaceTask::from_name(text),
    }
    .with_context(|| format!("{arg} {text}"))
}

/// `mphrl releases`.
fn releases(
    task: &str,
    run: Option<&Path>,
    expert: bool,
    early_release: bool,
    start_drop: Option<usize>,
    episodes: usize,
    seed: u64,
) -> Result<()> {
    use mphrl::env::releases::{record_releases, Controller};
    use mphrl::env::{PickPlace, PickPlaceConfig, StartDrop};
    use mphrl::experiment::EnvConfig;
    use rand::SeedableRng;

    struct AgentHand<'a> {
        acting: mphrl::mphrl::agent::Acting<'a>,
        scratch: mphrl::mphrl::agent::ActScratch,
        rng: rand_chacha::ChaCha8Rng,
    }
    impl Controller for AgentHand<'_> {
        fn reset(&mut self, _env: &PickPlace, seed: u64) {
            self.rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        }
        fn act(&mut self, env: &PickPlace, obs: &[f32], action: &mut [f32]) {
            use mphrl::env::Env;
            self.acting.act(
                obs,
                || env.labels(),
                &mut self.scratch,
                &mut self.rng,
                action,
            );
        }
    }

    let task = parse_task(task, "--task")?;
    let loaded = run.map(mphrl::lifelong::load_checkpoint).transpose()?;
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
    if let Some(k) = start_drop {
        if !(1..=drops).contains(&k) {
            bail!("--start-drop {k}: {} has drops 1 to {drops}", task.name());
        }
        config.start_drop =
            StartDrop::Weights((1..=drops).map(|i| (i == k) as u8 as f32).collect());
    } else if loaded.is_none() || expert {
        config.start_drop = StartDrop::First;
    }
    let mut env = PickPlace::new(task, config);
    let table = match &loaded {
        Some((_, agent)) if !expert => {
            use mphrl::env::Env;
            let from = run.unwrap_or(Path::new(""));
            agent_fits(agent, from, env.observation_dim(), env.action_dim())?;
            let acting = agent.acting();
            let mut hand = AgentHand {
                scratch: acting.scratch(),
                acting,
                rng: rand_chacha::ChaCha8Rng::seed_from_u64(0),
            };
            record_releases(&mut env, &mut hand, episodes, seed)
        }
        _ if early_release => {
            let mut hand = mphrl::expert::EarlyRelease(mphrl::expert::Expert::new(&env));
            record_releases(&mut env, &mut hand, episodes, seed)
        }
        _ => {
            let mut hand = mphrl::expert::Expert::new(&env);
            record_releases(&mut env, &mut hand, episodes, seed)
        }
    };
    let expert_name = if early_release {
        "the scripted expert, letting go as the drop stage begins,"
    } else {
        "the scripted expert"
    };
    let who = match (run, expert) {
        (Some(r), false) => format!("the agent of {}", r.display()),
        (Some(r), true) => format!("{expert_name} in the environment of {}", r.display()),
        (None, _) => expert_name.to_string(),
    };
    let start = match (start_drop, run.is_some() && !expert) {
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

/// `mphrl expert`.
fn expert(
    task: &str,
    seed: u64,
    out: Option<PathBuf>,
    gif: Option<PathBuf>,
    actions_out: Option<PathBuf>,
) -> Result<()> {
    use mphrl::env::PickPlaceConfig;
    use mphrl::replay::PickPlaceRow;
    const FRAME_EVERY: usize = 5;
    let task = parse_task(task, "--task")?;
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
    if let Some(out) = out {
        let bytes = mphrl::replay::csv_bytes(
            &mphrl::replay::PICK_PLACE_HEADER,
            rows.iter().map(|r| r.fields()),
        )?;
        write_atomic(&out, &bytes)?;
        say!("wrote {} ({} rows)", out.display(), rows.len());
    }
    if let Some(path) = actions_out {
        let header = ["root", "shoulder", "elbow", "wrist", "grasp"];
        write_atomic(&path, &mphrl::replay::csv_bytes(&header, actions)?)?;
        say!("wrote {}", path.display());
    }
    if let Some(path) = gif {
        let delay = (config.sim.env_dt() * FRAME_EVERY as f32 * 1000.0) as u32;
        mphrl::render::write_pick_place_gif(&frames, delay, &path)?;
        say!("wrote {} ({} frames)", path.display(), frames.len());
    }
    if !run.success {
        bail!("the expert did not solve {} (seed {seed})", task.name());
    }
    Ok(())
}
