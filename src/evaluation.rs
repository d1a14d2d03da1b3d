//! Evaluation: episodes of the current policy from the task's standard start (for
//! pick-and-place, the first drop, whatever `start_drop` training uses), on seeds that are
//! the same at every evaluation, so that a curve of it shows the policy and not the luck
//! of the draw. Training success (what the lifelong threshold reads, as the authors') and
//! this evaluation sit side by side in `metrics.csv`.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::env::{Env, Step};
use crate::experiment::config::{EnvConfig, Task};
use crate::mphrl::Agent;

/// When and how much to evaluate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EvaluationConfig {
    /// Evaluate after every this many iterations of the run (0: never).
    pub every: u64,
    /// Episodes per evaluation (each a full horizon unless it ends earlier).
    pub episodes: usize,
}

impl Default for EvaluationConfig {
    fn default() -> Self {
        Self {
            every: 0,
            episodes: 8,
        }
    }
}

/// The outcome of one evaluation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Evaluation {
    /// Fraction of the episodes that succeeded.
    pub success_rate: f32,
    /// Mean undiscounted return.
    pub mean_return: f32,
    /// Release attempts that ended: failed, successful ([`crate::env::Info::release`]).
    pub releases: [usize; 2],
}

/// Runs one episode of `agent` (its stochastic policy, as in training, with an acting
/// stream seeded by `seed`) in `env` from the initial state of `seed`. `on_start(env)` is
/// called after the reset; `on_step(env, step, subpolicy, end)` after every step, `end`
/// being set at the last. Returns whether the episode succeeded.
pub fn run_episode<E: Env + ?Sized>(
    agent: &Agent,
    env: &mut E,
    seed: u64,
    on_start: impl FnOnce(&E),
    mut on_step: impl FnMut(&E, &Step, usize, bool),
) -> bool {
    let acting = agent.acting();
    let mut scratch = acting.scratch();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut obs = vec![0.0; env.observation_dim()];
    let mut action = vec![0.0; env.action_dim()];
    env.reset(seed, &mut obs);
    on_start(env);
    for t in 0..env.horizon() {
        let k = acting.act(&obs, || env.labels(), &mut scratch, &mut rng, &mut action);
        let step = env.step(&action, &mut obs);
        let end = step.terminated || step.truncated || t + 1 == env.horizon();
        on_step(env, &step, k, end);
        if end {
            return step.info.success;
        }
    }
    false
}

/// Evaluates `agent` on `task` over `episodes` episodes from the standard start
/// ([`EnvConfig::standard_start`]). Episode i's seed is the i-th draw of a stream of
/// `seed`, so every evaluation of a run sees the same initial states.
pub fn evaluate(
    agent: &Agent,
    env: &EnvConfig,
    task: &Task,
    episodes: usize,
    seed: u64,
) -> Evaluation {
    let mut env = env.standard_start().build(task);
    let mut seeds = ChaCha8Rng::seed_from_u64(seed);
    seeds.set_stream(2);
    let (mut successes, mut total, mut releases) = (0, 0.0, [0; 2]);
    for _ in 0..episodes {
        let success = run_episode(
            agent,
            &mut *env,
            seeds.random(),
            |_| {},
            |_, step, _, _| {
                total += step.reward;
                if let Some(ok) = step.info.release {
                    releases[usize::from(ok)] += 1;
                }
            },
        );
        successes += usize::from(success);
    }
    let n = episodes.max(1) as f32;
    Evaluation {
        success_rate: successes as f32 / n,
        mean_return: total / n,
        releases,
    }
}

/// Successful releases over all releases (NaN when there was none).
pub fn release_success_rate(releases: [usize; 2]) -> f32 {
    let all = releases[0] + releases[1];
    if all == 0 {
        f32::NAN
    } else {
        releases[1] as f32 / all as f32
    }
}
