//! Throughput benchmarks shared by `cargo bench` and `mphrl bench`: each case runs a
//! closure for a fixed wall-clock budget after a warm-up and reports items per second,
//! next to the reference stack's figure (research/anchors.md) where there is one.

use std::time::{Duration, Instant};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::env::{
    AntMaze, AntMazeConfig, Env, PickPlace, PickPlaceConfig, PickPlaceTask, PointMaze,
    PointMazeConfig, VecEnv,
};
use crate::maze::Maze;
use crate::sim::SimConfig;

/// One measured figure.
#[derive(Clone, Debug)]
pub struct BenchResult {
    /// What was measured.
    pub name: String,
    /// Items per second (median of the measured windows).
    pub rate: f64,
    /// Unit of the items ("env steps/s", "scans/s").
    pub unit: &'static str,
    /// The reference stack's figure for the same thing, and what it is.
    pub reference: Option<(f64, &'static str)>,
}

impl std::fmt::Display for BenchResult {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:<48} {:>12.0} {}", self.name, self.rate, self.unit)?;
        if let Some((r, what)) = self.reference {
            write!(f, "   ({:.2}x {what}: {r:.0})", self.rate / r)?;
        }
        Ok(())
    }
}

/// Runs `step` (which does some work and returns how many items it did) for three windows
/// of `window` each after one warm-up window; returns the median rate [items/s].
pub fn measure(window: Duration, mut step: impl FnMut() -> usize) -> f64 {
    let mut run = || {
        let t = Instant::now();
        let mut items = 0;
        while t.elapsed() < window {
            items += step();
        }
        items as f64 / t.elapsed().as_secs_f64()
    };
    run();
    let mut rates = [run(), run(), run()];
    rates.sort_by(f64::total_cmp);
    rates[1]
}

/// The maze the environment benchmarks run in (10-Maze task 1: 22 walls).
pub fn bench_maze() -> Maze {
    Maze::from_toml_str(
        include_str!("../mazes/10-maze/01.toml"),
        "mazes/10-maze/01.toml",
    )
    .expect("the shipped maze is valid")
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
            let s = env.step(&act, &mut obs);
            if s.terminated || s.truncated {
                episode += 1;
                env.reset(episode, &mut obs);
            }
        }
        10
    })
}

/// The fast physics setting validated by `tests/ant_fidelity.rs`: dt 0.025 × 2 (the same
/// 0.05 s env step).
pub fn fast_sim() -> SimConfig {
    SimConfig {
        dt: 0.025,
        substeps: 2,
        ..SimConfig::default()
    }
}

/// The faithful timing with Rapier's default contacts (30 Hz, damping ratio 10, no skin)
/// instead of ours: the difference in speed is what our non-bouncing contacts cost.
/// (Rapier stiffens contacts with fixed bodies to 60 Hz by default; [`SimConfig`] gives
/// every contact one softness, as MuJoCo does.)
pub fn rapier_contacts() -> SimConfig {
    SimConfig {
        contact_frequency: 30.0,
        contact_damping_ratio: 10.0,
        contact_skin: 0.0,
        ..SimConfig::default()
    }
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
            let s = env.step(&a, &mut obs);
            if s.terminated || s.truncated {
                episode += 1;
                env.reset(episode, &mut obs);
                expert = crate::expert::Expert::new(&env);
            }
        }
        10
    })
}

/// Environment throughput: the ant maze (faithful setting with our contacts and with
/// Rapier's, fast setting), the point maze, pick-and-place (random and expert actions),
/// one lidar scan, and the VecEnv on 1 and 2 threads.
pub fn env_benchmarks(window: Duration) -> Vec<BenchResult> {
    let maze = bench_maze();
    let ant = |sim: SimConfig| {
        AntMaze::new(
            maze.clone(),
            AntMazeConfig {
                sim,
                ..AntMazeConfig::default()
            },
        )
    };
    let mut out = vec![
        BenchResult {
            name: "ant maze, faithful (dt 0.01 x 5), 1 core".into(),
            rate: random_steps(ant(SimConfig::default()), window),
            unit: "env steps/s",
            reference: Some((2370.0, "Gymnasium-Robotics AntMaze_UMaze-v5")),
        },
        BenchResult {
            name: "ant maze, faithful, Rapier's default contacts".into(),
            rate: random_steps(ant(rapier_contacts()), window),
            unit: "env steps/s",
            reference: Some((2370.0, "Gymnasium-Robotics AntMaze_UMaze-v5")),
        },
        BenchResult {
            name: "ant maze, fast (dt 0.025 x 2), 1 core".into(),
            rate: random_steps(ant(fast_sim()), window),
            unit: "env steps/s",
            reference: Some((4850.0, "raw MuJoCo ant.xml (RK4 0.01 x 5)")),
        },
        BenchResult {
            name: "point maze, 1 core".into(),
            rate: random_steps(
                PointMaze::new(maze.clone(), PointMazeConfig::default()),
                window,
            ),
            unit: "env steps/s",
            reference: None,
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
        reference: Some((2700.0, "dm_control stacker/stack_2")),
    });
    out.push(BenchResult {
        name: "pick and place, scripted expert, 1 core".into(),
        rate: expert_steps(&pick_place, window),
        unit: "env steps/s",
        reference: Some((2700.0, "dm_control stacker/stack_2")),
    });
    let env = ant(SimConfig::default());
    let lidar = crate::sim::Lidar::new(&crate::sim::LidarConfig {
        rays: 20,
        ..Default::default()
    });
    let mut scan = vec![0.0; lidar.len()];
    out.push(BenchResult {
        name: "lidar scan, 20 rays, 22 walls".into(),
        rate: measure(window, || {
            lidar.scan(env.ant().world(), [1.0, 0.5], 0.3, &mut scan);
            1
        }),
        unit: "scans/s",
        reference: None,
    });
    for threads in [1, 2] {
        let envs = (0..8).map(|_| ant(SimConfig::default())).collect();
        let mut v = VecEnv::new(envs, 0).with_threads(threads);
        // Each actor runs a segment of 32 steps with its own action stream, as rollout
        // collection does (no barrier between steps).
        let mut rngs: Vec<ChaCha8Rng> =
            (0..v.len() as u64).map(ChaCha8Rng::seed_from_u64).collect();
        out.push(BenchResult {
            name: format!("VecEnv 8 ant mazes, {threads} thread(s)"),
            rate: measure(window, || {
                v.par_actors(&mut rngs, |_, actor, rng| {
                    let mut a = [0.0; 8];
                    for _ in 0..32 {
                        a.iter_mut().for_each(|x| *x = rng.random_range(-1.0..1.0));
                        actor.step(&a);
                    }
                });
                v.len() * 32
            }),
            unit: "env steps/s",
            reference: None,
        });
    }
    out
}

/// Learning throughput: the full training iteration (collection + update) of MPHRL and
/// PPO on the ant maze and the point maze on every core, one act of the mixture policy,
/// and one PPO minibatch update.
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
    for (world, steps) in [("ant maze", 256), ("point maze", 2048)] {
        for method in [Method::Mphrl, Method::Ppo] {
            let config = agent_config(method, steps);
            let envs: Vec<Box<dyn Env>> = (0..config.ppo.actors)
                .map(|_| -> Box<dyn Env> {
                    if world == "ant maze" {
                        Box::new(AntMaze::new(maze.clone(), AntMazeConfig::default()))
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
                    agent.update(&r, &e, progress);
                    r.len()
                }),
                unit: "timesteps/s",
                reference: (world == "ant maze")
                    .then_some((850.0, "Stable-Baselines3 PPO on MuJoCo Ant")),
            });
        }
    }
    // The update alone on a stored ant-maze batch of 16 x 2048 samples: PPO's 10 epochs of
    // 8 minibatches of 4096, the posterior and the gating controller's 10 epochs.
    {
        let config = agent_config(Method::Mphrl, 2048);
        let envs: Vec<AntMaze> = (0..16)
            .map(|_| AntMaze::new(maze.clone(), AntMazeConfig::default()))
            .collect();
        let mut v = VecEnv::new(envs, 0);
        let mut agent =
            Agent::new(config, v.observation_dim(), v.action_dim(), 0).expect("valid settings");
        let (r, e) = agent.collect(&mut v);
        let samples = agent.config.ppo.epochs * r.len();
        out.push(BenchResult {
            name: "MPHRL update (PPO 10 x 8 minibatches of 4096, gating)".into(),
            rate: measure(window, || {
                agent.update(&r, &e, progress);
                samples
            }),
            unit: "samples/s",
            reference: Some((26_880.0, "Stable-Baselines3 minibatch updates, 420/s x 64")),
        });
    }
    // Acting, on the ant maze's observation (84 values).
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
        name: "act: gating (2x64) + subpolicy (2x16) + sample".into(),
        rate: measure(window, || {
            for _ in 0..100 {
                gating.probs(&obs, &mut gws, &mut logits, &mut probs);
                agent
                    .policy
                    .act(&obs, &probs, &mut ws, &mut mean, &mut rng, &mut act);
            }
            100
        }),
        unit: "acts/s",
        reference: None,
    });
    out
}
