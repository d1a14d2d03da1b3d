//! Throughput benchmarks shared by `cargo bench` and `mphrl bench`: each case runs a
//! closure for a fixed wall-clock budget after a warm-up and reports items per second,
//! next to the reference stack's figure for the same thing when a `reference.json`
//! written by `benches/reference/reference.py` on the same machine is given.

use std::collections::BTreeMap;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

use crate::env::ant_fidelity::AntFidelity;
use crate::env::{
    AntMaze, AntMazeConfig, Env, PickPlace, PickPlaceConfig, PickPlaceTask, PointMaze,
    PointMazeConfig, VecEnv,
};
use crate::experiment::presets::ant_maze_config;
use crate::maze::Maze;
use crate::sim::SimConfig;

/// Bad benchmark input.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// A window length that is not a positive finite number of seconds.
    #[error("{what}: {value:?} is not a positive finite number of seconds")]
    Seconds {
        /// Where the value came from (`--seconds`, `MPHRL_BENCH_SECONDS`).
        what: String,
        /// The value as given.
        value: String,
    },
    /// A reference file that cannot be read.
    #[error("{path}: cannot read it")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A reference file that is not `reference.py`'s JSON.
    #[error("{path}: not a reference file written by benches/reference/reference.py: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// What was wrong.
        message: String,
    },
}

/// Parses a window length in seconds (from `what`, named in the error): a positive finite
/// number no larger than one hour.
pub fn parse_seconds(what: &str, value: &str) -> Result<Duration, BenchError> {
    let bad = || BenchError::Seconds {
        what: what.into(),
        value: value.into(),
    };
    let s: f64 = value.trim().parse().map_err(|_| bad())?;
    if !(s.is_finite() && s > 0.0 && s <= 3600.0) {
        return Err(bad());
    }
    Ok(Duration::from_secs_f64(s))
}

/// The window of `cargo bench`: `MPHRL_BENCH_SECONDS` if set (an error if it is not a valid
/// number of seconds), else 1 s.
pub fn window_from_env() -> Result<Duration, BenchError> {
    match std::env::var("MPHRL_BENCH_SECONDS") {
        Ok(v) => parse_seconds("MPHRL_BENCH_SECONDS", &v),
        Err(std::env::VarError::NotPresent) => Ok(Duration::from_secs(1)),
        Err(std::env::VarError::NotUnicode(v)) => Err(BenchError::Seconds {
            what: "MPHRL_BENCH_SECONDS".into(),
            value: v.to_string_lossy().into_owned(),
        }),
    }
}

/// One figure of the reference stack, as `reference.py` writes it.
#[derive(Clone, Debug, Deserialize)]
pub struct ReferenceFigure {
    /// Items per second.
    pub value: f64,
    /// Unit of the items ("env steps/s", "timesteps/s", ...).
    pub unit: String,
    /// What was measured, in words.
    pub what: String,
}

/// The reference stack measured by `benches/reference/reference.py` (`reference.json`).
#[derive(Clone, Debug, Deserialize)]
pub struct Reference {
    /// When and where it was measured, and the package versions.
    pub measured: BTreeMap<String, serde_json::Value>,
    /// Figures by key (`mujoco_raw_ant_rk4`, `gym_antmaze_umaze`, ...).
    pub figures: BTreeMap<String, ReferenceFigure>,
}

impl Reference {
    /// Reads a `reference.json`.
    pub fn from_file(path: &Path) -> Result<Self, BenchError> {
        let text = std::fs::read_to_string(path).map_err(|source| BenchError::Read {
            path: path.into(),
            source,
        })?;
        let r: Reference = serde_json::from_str(&text).map_err(|e| BenchError::Parse {
            path: path.into(),
            message: e.to_string(),
        })?;
        if let Some((k, f)) = r
            .figures
            .iter()
            .find(|(_, f)| !(f.value.is_finite() && f.value > 0.0))
        {
            return Err(BenchError::Parse {
                path: path.into(),
                message: format!("figure {k} is {}", f.value),
            });
        }
        Ok(r)
    }
}

/// One measured figure.
#[derive(Clone, Debug)]
pub struct BenchResult {
    /// What was measured.
    pub name: String,
    /// Items per second (median of the measured windows).
    pub rate: f64,
    /// Unit of the items ("env steps/s", "scans/s").
    pub unit: &'static str,
    /// The keys of the reference stack's figures for the same thing in `reference.json`.
    pub reference: &'static [&'static str],
    /// What else describes the case (the ant's fidelity figures at its physics setting),
    /// printed on the line below.
    pub detail: Option<String>,
}

impl BenchResult {
    /// One line: our figure, and the reference's figure and the ratio when `reference`
    /// has this case's figure; then the detail, if any, indented on a second line.
    pub fn line(&self, reference: Option<&Reference>) -> String {
        let mut s = format!("{:<52} {:>12.0} {}", self.name, self.rate, self.unit);
        let figures = self
            .reference
            .iter()
            .filter_map(|k| reference.and_then(|r| r.figures.get(*k)));
        for f in figures {
            s += &format!(
                "   {:.2}x {}: {:.0} {}",
                self.rate / f.value,
                f.what,
                f.value,
                f.unit
            );
        }
        if let Some(d) = &self.detail {
            s += &format!("\n    {d}");
        }
        s
    }
}

/// The line `mphrl bench` and `cargo bench` print when no reference file is given.
pub const NO_REFERENCE: &str = "ours only; for ratios measured side by side, run \
     benches/reference/run.sh (writes reference.json) and `mphrl bench --reference reference.json`";

/// Runs `step` (which does some work and returns how many items it did) for three windows
/// of `window` each after one warm-up window; returns the median rate [items/s].
pub fn measure(window: Duration, mut step: impl FnMut() -> usize) -> f64 {
    window_rate(&mut step, window);
    let mut rates = [(); 3].map(|_| window_rate(&mut step, window));
    rates.sort_by(f64::total_cmp);
    rates[1]
}

/// Runs `step` for one window; its rate [items/s].
fn window_rate(step: &mut dyn FnMut() -> usize, window: Duration) -> f64 {
    let t = Instant::now();
    let mut items = 0;
    while t.elapsed() < window {
        items += black_box(step());
    }
    items as f64 / t.elapsed().as_secs_f64()
}

/// Two cases measured in alternating windows ([`measure_pair`]).
#[derive(Clone, Debug)]
pub struct PairRates {
    /// The first case's median rate over its windows [items/s].
    pub a: f64,
    /// The second case's median rate [items/s].
    pub b: f64,
    /// `b / a` of each pair of adjacent windows, sorted.
    pub ratios: Vec<f64>,
}

impl PairRates {
    /// The ratio's median and range, against the first case called `a_name`.
    pub fn ratio_detail(&self, a_name: &str) -> String {
        let n = self.ratios.len();
        format!(
            "{:.2}x {a_name} (median of {n} alternating window pairs; range {:.2}-{:.2})",
            self.ratios[n / 2],
            self.ratios[0],
            self.ratios[n - 1]
        )
    }
}

/// Runs `a` and `b` (each does some work and returns how many items) in alternating
/// windows, 15 of each of a fifth of `window` after one warm-up window each, so that a
/// change of the host's speed during the measurement moves both alike.
pub fn measure_pair(
    window: Duration,
    mut a: impl FnMut() -> usize,
    mut b: impl FnMut() -> usize,
) -> PairRates {
    const PAIR_ROUNDS: usize = 15;
    window_rate(&mut a, window);
    window_rate(&mut b, window);
    let short = window / 5;
    let (mut ra, mut rb): (Vec<f64>, Vec<f64>) = (0..PAIR_ROUNDS)
        .map(|_| (window_rate(&mut a, short), window_rate(&mut b, short)))
        .unzip();
    let mut ratios: Vec<f64> = ra.iter().zip(&rb).map(|(a, b)| b / a).collect();
    for v in [&mut ra, &mut rb, &mut ratios] {
        v.sort_by(f64::total_cmp);
    }
    PairRates {
        a: ra[PAIR_ROUNDS / 2],
        b: rb[PAIR_ROUNDS / 2],
        ratios,
    }
}

/// The maze the environment benchmarks run in (10-Maze task 1: 22 walls).
pub fn bench_maze() -> Maze {
    Maze::shipped("10-maze/01").expect("the shipped maze is valid")
}

/// Steps `env` with uniform random actions in [−1, 1], resetting when episodes end.
fn random_steps<E: Env>(mut env: E, window: Duration) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut obs = vec![0.0; env.observation_dim()];
    let mut act = vec![0.0; env.action_dim()];
    env.reset(0, &mut obs);
    let mut episode = 0;
    measure(window, || {
        for _ in 0..10 {
            act.iter_mut()
                .for_each(|a| *a = rng.random_range(-1.0..1.0));
            let s = black_box(env.step(&act, &mut obs));
            black_box(&obs);
            if s.terminated || s.truncated {
                episode += 1;
                env.reset(episode, &mut obs);
            }
        }
        10
    })
}

/// Steps pick-and-place task 0 with the scripted expert's actions (the contact-rich
/// stepping a trained policy does: grasps, carries, drops), restarting after each episode.
fn expert_steps(config: &PickPlaceConfig, window: Duration) -> f64 {
    let mut env = PickPlace::new(
        PickPlaceTask::all().next().expect("8 tasks"),
        config.clone(),
    );
    let mut obs = vec![0.0; env.observation_dim()];
    env.reset(0, &mut obs);
    let mut expert = crate::expert::Expert::new(&env);
    let mut episode = 0;
    measure(window, || {
        for _ in 0..10 {
            let a = expert.act(&env);
            let s = black_box(env.step(&a, &mut obs));
            black_box(&obs);
            if s.terminated || s.truncated {
                episode += 1;
                env.reset(episode, &mut obs);
                expert = crate::expert::Expert::new(&env);
            }
        }
        10
    })
}

/// The benchmarks' ant maze ([`bench_maze`]) at the physics setting `sim`.
fn bench_ant(sim: &SimConfig) -> AntMaze {
    let config = AntMazeConfig {
        sim: sim.clone(),
        ..AntMazeConfig::default()
    };
    AntMaze::new(bench_maze(), config)
}

/// The ant maze at the physics setting `sim` (called `label`) on one core, random actions,
/// with the ant's fidelity figures at that setting ([`AntFidelity`]) as its detail.
pub fn ant_setting(
    label: &str,
    sim: &SimConfig,
    window: Duration,
    reference: &'static [&'static str],
) -> BenchResult {
    BenchResult {
        name: format!("ant maze, {label}"),
        rate: random_steps(bench_ant(sim), window),
        unit: "env steps/s",
        reference,
        detail: Some(AntFidelity::measure(sim).to_string()),
    }
}

/// Environment throughput: the ant maze (faithful setting with our contacts and with
/// Rapier's, fast setting, faithful with the mass matrix per step), the point maze,
/// pick-and-place (random and expert actions), one lidar scan, and the VecEnv on 1 and 2
/// threads (the ant presets' setting).
pub fn env_benchmarks(window: Duration) -> Vec<BenchResult> {
    let maze = bench_maze();
    let mut out = vec![
        ant_setting(
            "faithful (dt 0.01 x 5), 1 core",
            &SimConfig::faithful(),
            window,
            &["mujoco_raw_ant_rk4", "gym_antmaze_umaze"],
        ),
        ant_setting(
            "faithful, Rapier's default contacts",
            &SimConfig::rapier_contacts(),
            window,
            &["mujoco_raw_ant_rk4", "gym_antmaze_umaze"],
        ),
        ant_setting(
            "fast (dt 0.025 x 2), 1 core",
            &SimConfig::fast(),
            window,
            &["mujoco_raw_ant_euler", "mujoco_raw_ant_rk4"],
        ),
        ant_setting(
            "faithful, mass matrix per step, 1 core",
            &SimConfig::mass_matrix_per_step(),
            window,
            &[
                "mujoco_raw_ant_euler",
                "mujoco_raw_ant_rk4",
                "gym_antmaze_umaze",
            ],
        ),
        ant_setting(
            "mujoco-motion (the ant presets'), 1 core",
            &SimConfig::mujoco_motion(),
            window,
            &[
                "mujoco_raw_ant_euler",
                "mujoco_raw_ant_rk4",
                "gym_antmaze_umaze",
            ],
        ),
        BenchResult {
            name: "point maze, 1 core".into(),
            rate: random_steps(
                PointMaze::new(maze.clone(), PointMazeConfig::default()),
                window,
            ),
            unit: "env steps/s",
            reference: &[],
            detail: None,
        },
    ];
    let pick_place = PickPlaceConfig::default();
    out.push(BenchResult {
        name: "pick and place (dt 0.005 x 2), random, 1 core".into(),
        rate: random_steps(
            PickPlace::new(
                PickPlaceTask::all().next().expect("8 tasks"),
                pick_place.clone(),
            ),
            window,
        ),
        unit: "env steps/s",
        reference: &["dmc_stacker_stack_2"],
        detail: None,
    });
    out.push(BenchResult {
        name: "pick and place, scripted expert, 1 core".into(),
        rate: expert_steps(&pick_place, window),
        unit: "env steps/s",
        reference: &["dmc_stacker_stack_2"],
        detail: None,
    });
    let env = bench_ant(&SimConfig::default());
    let lidar = crate::sim::Lidar::new(&crate::sim::LidarConfig {
        rays: 20,
        ..Default::default()
    });
    let mut scan = vec![0.0; lidar.len()];
    out.push(BenchResult {
        name: "lidar scan, 20 rays, 22 walls".into(),
        rate: measure(window, || {
            lidar.scan(env.ant().world(), black_box([1.0, 0.5]), 0.3, &mut scan);
            black_box(&scan);
            1
        }),
        unit: "scans/s",
        reference: &[],
        detail: None,
    });
    // 1 and 2 threads in alternating windows, so that the host's drift (often larger than
    // the ratio's margin here) moves both alike.
    let vec_env = |threads| {
        let envs = (0..8)
            .map(|_| AntMaze::new(maze.clone(), ant_maze_config()))
            .collect();
        let v = VecEnv::new(envs, 0).with_threads(threads);
        let rngs: Vec<ChaCha8Rng> = (0..v.len() as u64).map(ChaCha8Rng::seed_from_u64).collect();
        (v, rngs)
    };
    let (mut one, mut two) = (vec_env(1), vec_env(2));
    // Each actor runs a segment of 32 steps with its own action stream, as rollout
    // collection does (no barrier between steps).
    let segment = |(v, rngs): &mut (VecEnv<AntMaze>, Vec<ChaCha8Rng>)| {
        v.par_actors(rngs, |_, actor, rng| {
            let mut a = [0.0; 8];
            for _ in 0..32 {
                a.iter_mut().for_each(|x| *x = rng.random_range(-1.0..1.0));
                black_box(actor.step(&a));
            }
        });
        v.len() * 32
    };
    let pair = measure_pair(window, || segment(&mut one), || segment(&mut two));
    for (threads, rate) in [(1, pair.a), (2, pair.b)] {
        out.push(BenchResult {
            name: format!("VecEnv 8 ant mazes (presets' setting), {threads} thread(s)"),
            rate,
            unit: "env steps/s",
            reference: &[],
            detail: (threads == 2).then(|| pair.ratio_detail("1 thread")),
        });
    }
    out
}

/// Learning throughput: the full training iteration (collection + update) of MPHRL and
/// PPO on the ant maze (the presets' physics setting) and the point maze on every core,
/// one act of the mixture policy, and one PPO minibatch update.
pub fn learning_benchmarks(window: Duration) -> Vec<BenchResult> {
    use crate::mphrl::{Agent, AgentConfig, Method, PpoConfig, TaskProgress};
    use crate::nn::MlpWorkspace;
    let maze = bench_maze();
    let agent_config = |method: Method, steps: usize| AgentConfig {
        method,
        policy_hidden: if method == Method::Ppo {
            vec![64, 64]
        } else {
            vec![16, 16]
        },
        ppo: PpoConfig {
            steps_per_actor: steps,
            ..PpoConfig::default()
        },
        ..AgentConfig::default()
    };
    let mut out = Vec::new();
    let progress = TaskProgress {
        source_task: false,
        timesteps: 0,
        budget: 30_000_000,
    };
    for (world, steps) in [("ant maze (presets' setting)", 256), ("point maze", 2048)] {
        for method in [Method::Mphrl, Method::Ppo] {
            let config = agent_config(method, steps);
            let envs: Vec<Box<dyn Env>> = (0..config.ppo.actors)
                .map(|_| -> Box<dyn Env> {
                    if world.starts_with("ant") {
                        Box::new(AntMaze::new(maze.clone(), ant_maze_config()))
                    } else {
                        Box::new(PointMaze::new(maze.clone(), PointMazeConfig::default()))
                    }
                })
                .collect();
            let mut v = VecEnv::new(envs, 0);
            let mut agent =
                Agent::new(config, v.observation_dim(), v.action_dim(), 0).expect("valid settings");
            out.push(BenchResult {
                name: format!(
                    "{method:?} iteration (collect + update), {world}, 16 x {steps}, all cores"
                ),
                rate: measure(window, || {
                    let (r, e) = agent.collect(&mut v);
                    black_box(agent.update(&r, &e, progress));
                    r.len()
                }),
                unit: "timesteps/s",
                reference: if world.starts_with("ant") {
                    &["sb3_ppo_ant_v5"]
                } else {
                    &[]
                },
                detail: None,
            });
        }
    }
    // The update alone on a stored ant-maze batch of 16 x 2048 samples: PPO's 10 epochs of
    // 8 minibatches of 4096, the posterior and the gating controller's 10 epochs.
    {
        let config = agent_config(Method::Mphrl, 2048);
        let envs: Vec<AntMaze> = (0..16)
            .map(|_| AntMaze::new(maze.clone(), ant_maze_config()))
            .collect();
        let mut v = VecEnv::new(envs, 0);
        let mut agent =
            Agent::new(config, v.observation_dim(), v.action_dim(), 0).expect("valid settings");
        let (r, e) = agent.collect(&mut v);
        let samples = agent.config.ppo.epochs * r.len();
        out.push(BenchResult {
            name: "MPHRL update (PPO 10 x 8 minibatches of 4096, gating)".into(),
            rate: measure(window, || {
                black_box(agent.update(&r, &e, progress));
                samples
            }),
            unit: "samples/s",
            reference: &["sb3_ppo_update_samples"],
            detail: None,
        });
    }
    // Acting, on the ant maze's observation.
    let env = AntMaze::new(maze, AntMazeConfig::default());
    let (d, a) = (env.observation_dim(), env.action_dim());
    let agent = Agent::new(agent_config(Method::Mphrl, 256), d, a, 0).expect("valid settings");
    let gating = agent
        .gating
        .as_ref()
        .expect("MPHRL has a gating controller");
    let (mut ws, mut gws) = (
        MlpWorkspace::new(&agent.policy.subpolicies[0]),
        MlpWorkspace::new(&gating.net),
    );
    let (mut logits, mut probs, mut mean, mut act) =
        (vec![0.0; 4], vec![0.0; 4], vec![0.0; a], vec![0.0; a]);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let obs: Vec<f32> = (0..d).map(|i| (i as f32 * 0.37).sin()).collect();
    out.push(BenchResult {
        name: format!("act: gating (2x64) + subpolicy (2x16) + sample, {d} inputs"),
        rate: measure(window, || {
            for _ in 0..100 {
                gating.probs(black_box(&obs), &mut gws, &mut logits, &mut probs);
                agent
                    .policy
                    .act(&obs, &probs, &mut ws, &mut mean, &mut rng, &mut act);
                black_box(&act);
            }
            100
        }),
        unit: "acts/s",
        reference: &[],
        detail: None,
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_must_be_positive_finite_and_bounded() {
        assert_eq!(
            parse_seconds("--seconds", "0.25").unwrap(),
            Duration::from_millis(250)
        );
        for bad in ["-1", "0", "NaN", "inf", "1e9", "", "two"] {
            let e = parse_seconds("--seconds", bad).expect_err(bad).to_string();
            assert!(e.contains("--seconds") && e.contains(bad), "{e}");
        }
    }

    #[test]
    fn reference_file_gives_ratios_and_bad_files_are_errors() {
        let dir = std::env::temp_dir().join(format!("mphrl-bench-ref-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let good = dir.join("reference.json");
        std::fs::write(
            &good,
            r#"{"measured": {"date_utc": "x"}, "figures": {"gym_antmaze_umaze":
               {"value": 2000.0, "unit": "env steps/s", "what": "AntMaze", "foreign_cores": 0.1}}}"#,
        )
        .unwrap();
        let r = Reference::from_file(&good).unwrap();
        let result = BenchResult {
            name: "ant".into(),
            rate: 3000.0,
            unit: "env steps/s",
            reference: &["mujoco_raw_ant_rk4", "gym_antmaze_umaze"],
            detail: None,
        };
        let line = result.line(Some(&r));
        assert!(line.contains("1.50x AntMaze: 2000"), "{line}");
        assert!(!result.line(None).contains('x'), "{}", result.line(None));
        let bad = dir.join("bad.json");
        for text in [
            "",
            "{}",
            r#"{"measured": {}, "figures": {"k": {"value": -1, "unit": "u", "what": "w"}}}"#,
        ] {
            std::fs::write(&bad, text).unwrap();
            let e = Reference::from_file(&bad).expect_err(text).to_string();
            assert!(e.contains("bad.json"), "{e}");
        }
        assert!(Reference::from_file(&dir.join("missing.json")).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
