//! Evaluation: episodes of the current policy from the task's standard start (for
//! pick-and-place, the first drop, whatever `start_drop` training uses), on seeds that are
//! the same at every evaluation, so that a curve of it shows the policy and not the luck
//! of the draw. Training success (what the lifelong threshold reads, as the authors') and
//! this evaluation sit side by side in `metrics.csv`.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::env::releases::Controller;
use crate::env::{Env, EnvConfig, PickPlace, Step, Task};
use crate::mphrl::Agent;

/// When and how much to evaluate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EvaluationConfig {
    /// Evaluate after every this many iterations of the run (0: never).
    pub every: u64,
    /// Episodes per evaluation (each a full horizon unless it ends earlier).
    pub episodes: usize,
    /// Also run the same episodes (the same initial states) with the deterministic policy,
    /// [`ActionChoice::Mean`], in the `eval_mean_action_*` columns.
    pub mean_action: bool,
}

impl Default for EvaluationConfig {
    fn default() -> Self {
        Self {
            every: 0,
            episodes: 8,
            mean_action: false,
        }
    }
}

/// How an evaluated policy acts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ActionChoice {
    /// Sampled from the stochastic policy, as in training.
    Sampled,
    /// The deterministic policy: the mean action of the subpolicy the mixture weights
    /// favour most.
    Mean,
}

/// The outcome of one evaluation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Evaluation {
    /// Fraction of the episodes that succeeded (sampled actions).
    pub success_rate: f32,
    /// Mean undiscounted return (sampled actions).
    pub mean_return: f32,
    /// Release attempts that ended: failed, successful ([`crate::env::Info::release`]).
    pub releases: [usize; 2],
    /// The same episodes with the mean action: success rate and mean return, when the
    /// configuration asks for them.
    pub mean_action: Option<(f32, f32)>,
}

/// Runs one episode of `agent` in `env` from the initial state of `seed`, its actions as
/// `choice` says (sampled ones from an acting stream seeded by `seed`). `on_start(env)` is
/// called after the reset; `on_step(env, step, subpolicy, end)` after every step, `end`
/// being set at the last. Returns whether the episode succeeded.
pub fn run_episode<E: Env + ?Sized>(
    agent: &Agent,
    env: &mut E,
    seed: u64,
    choice: ActionChoice,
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
        let labels = || env.labels();
        let k = match choice {
            ActionChoice::Sampled => acting.act(&obs, labels, &mut scratch, &mut rng, &mut action),
            ActionChoice::Mean => acting.act_mean(&obs, labels, &mut scratch, &mut action),
        };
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
/// ([`EnvConfig::standard_start`]), with sampled actions and, if `mean_action`, again with
/// the mean action. Episode i's seed is the i-th draw of a stream of `seed`, so every
/// evaluation of a run sees the same initial states.
pub fn evaluate(
    agent: &Agent,
    env: &EnvConfig,
    task: &Task,
    episodes: usize,
    seed: u64,
    mean_action: bool,
) -> Evaluation {
    let mut env = env.standard_start().build(task);
    let mut seeds = ChaCha8Rng::seed_from_u64(seed);
    seeds.set_stream(2);
    let seeds: Vec<u64> = (0..episodes).map(|_| seeds.random()).collect();
    let n = episodes.max(1) as f32;
    let mut releases = [0; 2];
    let mut episodes_as = |choice: ActionChoice, releases: &mut [usize; 2]| {
        let (mut successes, mut total) = (0, 0.0);
        for &seed in &seeds {
            let success = run_episode(
                agent,
                &mut *env,
                seed,
                choice,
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
        (successes as f32 / n, total / n)
    };
    let (success_rate, mean_return) = episodes_as(ActionChoice::Sampled, &mut releases);
    let mean_action = mean_action.then(|| episodes_as(ActionChoice::Mean, &mut [0; 2]));
    Evaluation {
        success_rate,
        mean_return,
        releases,
        mean_action,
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

/// An agent acting with its stochastic policy, as in training, in the episodes of
/// [`record_releases`](crate::env::releases::record_releases) (`mphrl releases --run`):
/// its action noise a ChaCha8 stream of each episode's seed.
pub struct AgentController<'a> {
    acting: crate::mphrl::agent::Acting<'a>,
    scratch: crate::mphrl::agent::ActScratch,
    rng: ChaCha8Rng,
}

impl<'a> AgentController<'a> {
    /// `agent` as a controller.
    pub fn new(agent: &'a Agent) -> Self {
        let acting = agent.acting();
        Self {
            scratch: acting.scratch(),
            acting,
            rng: ChaCha8Rng::seed_from_u64(0),
        }
    }
}

impl Controller for AgentController<'_> {
    fn reset(&mut self, _env: &PickPlace, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
    }

    fn act(&mut self, env: &PickPlace, obs: &[f32], action: &mut [f32]) {
        self.acting.act(
            obs,
            || env.labels(),
            &mut self.scratch,
            &mut self.rng,
            action,
        );
    }
}
