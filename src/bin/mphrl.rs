//! The `mphrl` command line: mazes, robots, replays and benchmarks.

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};

use mphrl::env::AntMazeConfig;
use mphrl::maze::{self, GenerateParams, Maze};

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
        /// Maze file, or `none` for a flat floor.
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
    },
    /// Trains a preset or a configuration file (MPHRL or PPO, single task or lifelong).
    Train {
        /// A preset name (see `mphrl presets`) or a configuration file (TOML).
        #[arg(default_value = mphrl::experiment::presets::DEFAULT_PRESET)]
        what: String,
        /// The run's seed (overrides the configuration's).
        #[arg(long)]
        seed: Option<u64>,
        /// Run directory (default: runs/NAME-seedSEED).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Continue the run in the directory from its checkpoint.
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
    },
    /// Learns the four corridor model primitives (E, N, W, S) on the corridor environments
    /// of mazes/corridors/ and writes them to a file (for `primitives.kind = "learned"`).
    LearnPrimitives {
        /// `point` (the point mass) or `ant`.
        #[arg(long, default_value = "point")]
        world: String,
        /// Output file (JSON).
        #[arg(long)]
        out: PathBuf,
        /// Environment steps per primitive.
        #[arg(long, default_value_t = 1_000_000)]
        steps: u64,
        #[arg(long, default_value_t = 0)]
        seed: u64,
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
    /// Lists the presets, one line each.
    Presets,
    /// Measures throughput (env steps per second, lidar scans) next to the reference stack.
    Bench {
        /// Seconds per measured window (three windows after a warm-up).
        #[arg(long, default_value_t = 1.0)]
        seconds: f64,
    },
}

#[derive(Subcommand)]
enum MazeCommand {
    /// Checks maze files; exits non-zero on the first invalid one.
    Validate {
        /// Maze files (TOML).
        files: Vec<PathBuf>,
    },
    /// Writes a random valid maze.
    Generate {
        #[arg(long)]
        seed: u64,
        /// Number of corridors.
        #[arg(long, default_value_t = 5)]
        corridors: usize,
        /// Shortest corridor [m].
        #[arg(long, default_value_t = 8.0)]
        length_min: f32,
        /// Longest corridor [m].
        #[arg(long, default_value_t = 12.0)]
        length_max: f32,
        /// Corridor width [m].
        #[arg(long, default_value_t = 6.0)]
        width: f32,
        #[arg(long)]
        out: PathBuf,
    },
    /// Draws a maze (walls, corridors coloured by label, start, goal) to PNG or SVG.
    Show {
        file: PathBuf,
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
                    let m = Maze::from_file(f)?;
                    println!(
                        "{}: ok ({}, {} corridors, path length {:.2} m)",
                        f.display(),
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
                println!("wrote {} ({} corridors)", out.display(), corridors);
                Ok(())
            }
            MazeCommand::Show { file, out } => {
                let m = Maze::from_file(&file)?;
                mphrl::render::maze::draw_maze(&m, &out)?;
                println!("wrote {}", out.display());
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
        } => {
            if let Some(task) = pick_place {
                let task = parse_task(&task, "--pick-place")?;
                let actions = read_actions(&actions, 5, "root, shoulder, elbow, wrist, grasp")?;
                let config = mphrl::env::PickPlaceConfig::default();
                let rows = mphrl::replay::replay_pick_place(task, &config, &actions, seed)
                    .map_err(|(i, e)| anyhow::anyhow!("action row {}: {e}", i + 1))?;
                let bytes = mphrl::replay::csv_bytes(
                    &mphrl::replay::PICK_PLACE_HEADER,
                    rows.iter().map(|r| r.fields()),
                )?;
                write_atomic(&out, &bytes)?;
                let success = rows.last().is_some_and(|r| r.done && r.stages == [-1, -1]);
                println!(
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
                Some(path) => Some(Maze::from_file(path)?),
            };
            let actions: Vec<[f32; 8]> = read_actions(&actions, 8, "Gymnasium's Ant order")?
                .into_iter()
                .map(|v| std::array::from_fn(|k| v[k]))
                .collect();
            let rows = mphrl::replay::replay_ant(maze, &AntMazeConfig::default(), &actions, seed);
            let bytes = mphrl::replay::csv_bytes(
                &mphrl::replay::REPLAY_HEADER,
                rows.iter().map(|r| r.fields()),
            )?;
            write_atomic(&out, &bytes)?;
            println!(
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
        Command::Train {
            what,
            seed,
            out,
            resume,
            max_steps,
            threads,
            quiet,
        } => train(&what, seed, out, resume, max_steps, threads, quiet),
        Command::LearnPrimitives {
            world,
            out,
            steps,
            seed,
        } => learn_primitives(&world, &out, steps, seed),
        Command::Presets => {
            for p in mphrl::experiment::presets::presets() {
                println!("{:<22} {}", p.name, p.description);
            }
            Ok(())
        }
        Command::Bench { seconds } => {
            println!(
                "environment throughput (one figure per line; reference from research/anchors.md)"
            );
            let window = Duration::from_secs_f64(seconds);
            for r in mphrl::bench::env_benchmarks(window) {
                println!("{r}");
            }
            println!("learning throughput");
            for r in mphrl::bench::learning_benchmarks(window) {
                println!("{r}");
            }
            Ok(())
        }
    }
}

/// `mphrl learn-primitives`.
fn learn_primitives(world: &str, out: &Path, steps: u64, seed: u64) -> Result<()> {
    use mphrl::env::{AntMaze, AntMazeConfig, Env, PointMaze, PointMazeConfig, VecEnv};
    use mphrl::mphrl::model_primitive::{learn_primitive, LearnPrimitivesConfig, Learned};
    use mphrl::mphrl::PpoConfig;
    let mut config = LearnPrimitivesConfig {
        steps,
        ..LearnPrimitivesConfig::default()
    };
    let point = match world {
        "point" => true,
        "ant" => false,
        other => bail!("--world {other}: expected `point` or `ant`"),
    };
    if point {
        config.agent.ppo = PpoConfig {
            steps_per_actor: 256,
            minibatch_per_actor: 64,
            ..PpoConfig::default()
        };
    }
    let mut nets = Vec::new();
    for dir in ["e", "n", "w", "s"] {
        let mazes: Vec<Maze> = (1..=3)
            .map(|i| Maze::from_file(format!("mazes/corridors/{dir}-{i}.toml")))
            .collect::<Result<_, _>>()?;
        let envs: Vec<Box<dyn Env>> = (0..config.agent.ppo.actors)
            .map(|i| -> Box<dyn Env> {
                let m = mazes[i % mazes.len()].clone();
                if point {
                    Box::new(PointMaze::new(m, PointMazeConfig::default()))
                } else {
                    Box::new(AntMaze::new(m, AntMazeConfig::default()))
                }
            })
            .collect();
        let mut v = VecEnv::new(envs, seed);
        let (net, loss) = learn_primitive(&mut v, &config, seed, |steps, loss, stats| {
            tracing::info!(
                "primitive {}: {steps} steps, prediction error {loss:.4}, success {:.2}",
                dir.to_uppercase(),
                stats.success_rate
            );
        })?;
        println!(
            "primitive {}: mean squared prediction error {loss:.4}",
            dir.to_uppercase()
        );
        nets.push(net);
    }
    Learned { nets }.save(out)?;
    println!("wrote {}", out.display());
    Ok(())
}

/// `mphrl train`.
fn train(
    what: &str,
    seed: Option<u64>,
    out: Option<PathBuf>,
    resume: bool,
    max_steps: Option<u64>,
    threads: Option<usize>,
    quiet: bool,
) -> Result<()> {
    use mphrl::experiment::{presets, TrainConfig};
    use mphrl::lifelong::Run;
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
        out.unwrap_or_else(|| PathBuf::from(format!("runs/{}-seed{}", config.name, config.seed)));
    let mut run = if resume && Run::checkpoint_path(&dir).exists() {
        Run::resume(config.clone(), &dir)?
    } else {
        Run::create(config.clone(), &dir)?
    };
    let tasks = run.tasks().len();
    println!(
        "training {} (seed {}) on {} task(s); results in {}",
        config.name,
        config.seed,
        tasks,
        dir.display()
    );
    let mut observer = progress::Progress::new(&config, tasks, run.state(), max_steps, quiet);
    let done = run.train(max_steps, &mut observer)?;
    observer.finish();
    let s = run.state();
    for t in &s.tasks {
        println!(
            "task {} {:<12} {:>10} steps  {}",
            t.index + 1,
            t.name,
            t.timesteps,
            if t.solved { "solved" } else { "budget spent" }
        );
    }
    if done {
        println!(
            "done: {} steps in all; metrics.csv and tasks.csv in {}",
            s.total_timesteps,
            dir.display()
        );
    } else {
        println!(
            "stopped at {} steps (--max-steps); continue with: mphrl train {what} --out {} --resume",
            s.total_timesteps,
            dir.display()
        );
    }
    Ok(())
}

mod progress {
    use indicatif::{ProgressBar, ProgressStyle};
    use mphrl::experiment::TrainConfig;
    use mphrl::lifelong::{IterationRecord, Observer, RunInfo, RunState, TaskRecord};

    /// A progress bar on a terminal, log lines otherwise or with --quiet.
    pub struct Progress {
        bar: Option<ProgressBar>,
        budget: u64,
        tasks: usize,
        done_budget: u64,
    }

    impl Progress {
        pub fn new(
            config: &TrainConfig,
            tasks: usize,
            state: &RunState,
            max_steps: Option<u64>,
            quiet: bool,
        ) -> Self {
            let budget = config.lifelong.task_budget;
            let done_budget = budget * state.tasks.len() as u64;
            let total = max_steps
                .unwrap_or(budget * tasks as u64)
                .min(budget * tasks as u64);
            let bar = (!quiet).then(|| {
                let b = ProgressBar::new(total);
                b.set_style(
                    ProgressStyle::with_template(
                        "{bar:30} {percent:>3}% {msg} [{elapsed_precise}, ≤{eta_precise} left]",
                    )
                    .expect("a valid template"),
                );
                b.set_position(done_budget + state.task_timesteps);
                b
            });
            // Without a terminal the bar is hidden: log lines instead.
            let bar = bar.filter(|b| !b.is_hidden());
            Self {
                bar,
                budget,
                tasks,
                done_budget,
            }
        }

        pub fn finish(&self) {
            if let Some(b) = &self.bar {
                b.finish_and_clear();
            }
        }
    }

    impl Observer for Progress {
        fn iteration(&mut self, _run: &RunInfo<'_>, r: &IterationRecord) {
            let line = format!(
                "task {}/{} it {} | {} steps | success {:.2} (moving {:.2}) | return {:.1} | {:.0} steps/s",
                r.task + 1,
                self.tasks,
                r.iteration,
                r.timesteps,
                r.stats.success_rate,
                r.moving_success_rate,
                r.stats.mean_return,
                r.steps_per_second
            );
            match &self.bar {
                Some(b) => {
                    b.set_position(self.done_budget + r.task_timesteps);
                    b.set_message(line);
                }
                None => tracing::info!("{line}"),
            }
        }

        fn task_end(&mut self, run: &RunInfo<'_>, t: &TaskRecord) {
            self.done_budget += self.budget;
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
    }
}

/// Reads an action CSV: rows of `width` finite numbers (in the `order` named in errors);
/// a first row that is not numeric is a header.
fn read_actions(path: &Path, width: usize, order: &str) -> Result<Vec<Vec<f32>>> {
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_path(path)
        .with_context(|| format!("{}: cannot read the action file", path.display()))?;
    let mut rows = Vec::new();
    for (i, rec) in r.records().enumerate() {
        let rec = rec.with_context(|| format!("{}: line {}", path.display(), i + 1))?;
        let parsed: Result<Vec<f32>, _> = rec.iter().map(str::parse::<f32>).collect();
        match parsed {
            Err(_) if i == 0 => continue, // header
            Err(e) => bail!("{}: line {}: not a number ({e})", path.display(), i + 1),
            Ok(v) if v.len() != width => bail!(
                "{}: line {}: expected {width} actions ({order}), found {}",
                path.display(),
                i + 1,
                v.len()
            ),
            Ok(v) if v.iter().any(|x| !x.is_finite()) => {
                bail!("{}: line {}: actions must be finite", path.display(), i + 1)
            }
            Ok(v) => rows.push(v),
        }
    }
    Ok(rows)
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

/// `mphrl expert`.
fn expert(
    task: &str,
    seed: u64,
    out: Option<PathBuf>,
    gif: Option<PathBuf>,
    actions_out: Option<PathBuf>,
) -> Result<()> {
    use mphrl::env::stacker::{target_position, BOX_HALF};
    use mphrl::env::{PickPlace, PickPlaceConfig};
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
            let target = env.current_drop().map(|d| target_position(d.slot, d.level));
            let stage = env.stage().map_or("done", |s| s.name());
            let caption = format!(
                "{} seed {seed}  step {}  drop {}/{}  {stage}",
                task.name(),
                rows.len(),
                env.drops_done(),
                task.drops().len()
            );
            frames.push((env.stacker().state(), target, caption));
        }
    });
    let verdict = if run.success { "solved" } else { "failed" };
    println!(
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
        println!("wrote {} ({} rows)", out.display(), rows.len());
    }
    if let Some(path) = actions_out {
        let header = ["root", "shoulder", "elbow", "wrist", "grasp"];
        write_atomic(&path, &mphrl::replay::csv_bytes(&header, actions)?)?;
        println!("wrote {}", path.display());
    }
    if let Some(path) = gif {
        let mut env = PickPlace::new(task, config.clone());
        let delay = (config.sim.env_dt() * FRAME_EVERY as f32 * 1000.0) as u32;
        mphrl::render::write_gif(&path, (360, 360), delay, frames.len(), |i, area| {
            let (state, target, caption) = &frames[i];
            env.stacker_mut().set_state(state);
            let targets: Vec<[f32; 2]> = target.iter().copied().collect();
            mphrl::render::draw_side_view(
                area,
                &env.stacker().world().physics,
                &mphrl::render::SideView::STACKER,
                &targets,
                BOX_HALF,
                caption,
            )
        })?;
        println!("wrote {} ({} frames)", path.display(), frames.len());
    }
    if !run.success {
        bail!("the expert did not solve {} (seed {seed})", task.name());
    }
    Ok(())
}
