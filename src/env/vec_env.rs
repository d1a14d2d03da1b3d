//! Runs N environments in parallel (rayon). Each actor owns its environment, its current
//! observation and its reset-seed stream, and results are gathered in actor order, so a
//! run gives the same numbers whatever the thread count.
//!
//! Two ways to drive it: [`VecEnv::step`] steps every actor once with a row of actions
//! (a barrier per step), and [`VecEnv::par_actors`] hands each actor to a closure that
//! runs a whole segment of steps on its own (no barrier: how rollouts are collected).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Mutex;

use serde::{Deserialize, Serialize};

use super::{Env, EnvStateError, Labels, Step};

/// Statistics of an episode that just ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeSummary {
    /// Sum of rewards.
    pub episode_return: f32,
    /// Number of steps.
    pub length: usize,
    /// Whether it ended in success.
    pub success: bool,
}

/// What one actor's step produced.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ActorStep {
    /// The environment's step (reward, termination, truncation, info).
    pub step: Step,
    /// Set when the episode ended at this step (the actor was then reset, and its
    /// observation is the next episode's first one).
    pub episode: Option<EpisodeSummary>,
}

/// A saved [`Actor`] (for checkpoints).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ActorState {
    env: Vec<u8>,
    seeds: ChaCha8Rng,
    episode_return: f32,
    length: usize,
    obs: Vec<f32>,
    final_obs: Vec<f32>,
}

/// One actor: an environment with automatic resets.
pub struct Actor<E> {
    env: E,
    seeds: ChaCha8Rng,
    episode_return: f32,
    length: usize,
    obs: Vec<f32>,
    final_obs: Vec<f32>,
}

impl<E: Env> Actor<E> {
    fn new(env: E, seeds: ChaCha8Rng) -> Self {
        let d = env.observation_dim();
        let mut a = Self {
            env,
            seeds,
            episode_return: 0.0,
            length: 0,
            obs: vec![0.0; d],
            final_obs: vec![0.0; d],
        };
        a.reset();
        a
    }

    /// Starts a new episode from the next seed of the actor's stream.
    pub fn reset(&mut self) {
        let seed = self.seeds.random::<u64>();
        self.env.reset(seed, &mut self.obs);
        self.episode_return = 0.0;
        self.length = 0;
    }

    /// The current observation.
    pub fn observation(&self) -> &[f32] {
        &self.obs
    }

    /// The observation that ended the last episode (meaningful right after a step that
    /// ended one: the value bootstrap at truncation needs it).
    pub fn final_observation(&self) -> &[f32] {
        &self.final_obs
    }

    /// Region labels of the current state.
    pub fn labels(&self) -> Labels {
        self.env.labels()
    }

    /// The environment.
    pub fn env(&self) -> &E {
        &self.env
    }

    /// The actor's whole state (environment, seed stream, episode so far, observations).
    pub fn save_state(&self) -> ActorState {
        ActorState {
            env: self.env.save_state(),
            seeds: self.seeds.clone(),
            episode_return: self.episode_return,
            length: self.length,
            obs: self.obs.clone(),
            final_obs: self.final_obs.clone(),
        }
    }

    /// Restores a state from [`Actor::save_state`] of an actor built the same way.
    pub fn load_state(&mut self, s: &ActorState) -> Result<(), EnvStateError> {
        if s.obs.len() != self.obs.len() || s.final_obs.len() != self.final_obs.len() {
            return Err(EnvStateError(format!(
                "observation of {} values, this environment has {}",
                s.obs.len(),
                self.obs.len()
            )));
        }
        self.env.load_state(&s.env)?;
        self.seeds = s.seeds.clone();
        self.episode_return = s.episode_return;
        self.length = s.length;
        self.obs.copy_from_slice(&s.obs);
        self.final_obs.copy_from_slice(&s.final_obs);
        Ok(())
    }

    /// Applies `action`; when the episode ends, records its summary and resets.
    pub fn step(&mut self, action: &[f32]) -> ActorStep {
        let step = self.env.step(action, &mut self.obs);
        self.episode_return += step.reward;
        self.length += 1;
        let mut episode = None;
        if step.terminated || step.truncated {
            self.final_obs.copy_from_slice(&self.obs);
            episode = Some(EpisodeSummary {
                episode_return: self.episode_return,
                length: self.length,
                success: step.info.success,
            });
            self.reset();
        }
        ActorStep { step, episode }
    }
}

/// Actor `i`'s reset-seed stream of a VecEnv seeded with `seed`: ChaCha8 stream (`seed`, i).
fn seed_stream(seed: u64, i: usize) -> ChaCha8Rng {
    let mut seeds = ChaCha8Rng::seed_from_u64(seed);
    seeds.set_stream(i as u64);
    seeds
}

thread_local! {
    /// A pool of one thread, for [`VecEnv::install`] with one thread: rayon work inside
    /// then runs sequentially instead of spreading over the global pool.
    static ONE_THREAD: rayon::ThreadPool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool");
}

/// A thread's share of [`VecEnv::par_actors`]: the index of its first actor, its actors
/// and their states.
type ActorGroup<'a, E, S> = (usize, &'a mut [Actor<E>], &'a mut [S]);

/// A vector of environments stepped in parallel with automatic resets.
pub struct VecEnv<E: Env> {
    actors: Vec<Actor<E>>,
    steps: Vec<ActorStep>,
    obs_dim: usize,
    act_dim: usize,
    threads: Option<usize>,
    pool: Option<rayon::ThreadPool>,
}

impl<E: Env> VecEnv<E> {
    /// Wraps `envs`; actor i draws its reset seeds from the ChaCha8 stream (`seed`, i).
    /// Steps run on rayon's global pool (see [`VecEnv::with_threads`]).
    pub fn new(envs: Vec<E>, seed: u64) -> Self {
        assert!(!envs.is_empty(), "a VecEnv needs at least one environment");
        let obs_dim = envs[0].observation_dim();
        let act_dim = envs[0].action_dim();
        let n = envs.len();
        let actors = envs
            .into_iter()
            .enumerate()
            .map(|(i, env)| Actor::new(env, seed_stream(seed, i)))
            .collect();
        Self {
            actors,
            steps: vec![ActorStep::default(); n],
            obs_dim,
            act_dim,
            threads: None,
            pool: None,
        }
    }

    /// Steps on a dedicated pool of `threads` threads instead of rayon's global one;
    /// one thread steps the actors in turn on the calling thread (no pool, no wake-ups).
    pub fn with_threads(mut self, threads: usize) -> Self {
        self.threads = Some(threads.max(1));
        self.pool = (threads > 1)
            .then(|| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .ok()
            })
            .flatten();
        self
    }

    /// Number of actors.
    pub fn len(&self) -> usize {
        self.actors.len()
    }

    /// Whether there is no actor (never: construction requires one).
    pub fn is_empty(&self) -> bool {
        self.actors.is_empty()
    }

    /// Observation length of each actor.
    pub fn observation_dim(&self) -> usize {
        self.obs_dim
    }

    /// Action length of each actor.
    pub fn action_dim(&self) -> usize {
        self.act_dim
    }

    /// The actors.
    pub fn actors(&self) -> &[Actor<E>] {
        &self.actors
    }

    /// Actor `i`'s current observation.
    pub fn observation(&self, i: usize) -> &[f32] {
        self.actors[i].observation()
    }

    /// Every actor's state (for checkpoints).
    pub fn save_state(&self) -> Vec<ActorState> {
        self.actors.iter().map(Actor::save_state).collect()
    }

    /// Restores the actors from [`VecEnv::save_state`] of a VecEnv built the same way.
    pub fn load_state(&mut self, states: &[ActorState]) -> Result<(), EnvStateError> {
        if states.len() != self.actors.len() {
            return Err(EnvStateError(format!(
                "{} actors saved, this run has {}",
                states.len(),
                self.actors.len()
            )));
        }
        for (a, s) in self.actors.iter_mut().zip(states) {
            a.load_state(s)?;
        }
        Ok(())
    }

    /// Resets every actor (new episode from its seed stream).
    pub fn reset_all(&mut self) {
        self.actors.iter_mut().for_each(Actor::reset);
    }

    /// Restarts every actor's reset-seed stream as [`VecEnv::new`] with `seed` does, then
    /// resets every actor: afterwards the VecEnv runs as a new one built with `seed`.
    pub fn reseed(&mut self, seed: u64) {
        for (i, a) in self.actors.iter_mut().enumerate() {
            a.seeds = seed_stream(seed, i);
            a.reset();
        }
    }

    /// Runs `f(i, actor, state)` for every actor i with its own `state[i]`, in parallel
    /// (on the configured threads). Each call may step its actor any number of times;
    /// what it computes depends only on its actor and its state, so results do not
    /// depend on the thread count.
    ///
    /// With T threads the actors are cut into T contiguous groups and thread t of the pool
    /// always runs group t (a rayon broadcast, no work stealing): an actor stays on one
    /// thread for the whole run, with its environment warm in that core's caches.
    pub fn par_actors<S: Send>(
        &mut self,
        state: &mut [S],
        f: impl Fn(usize, &mut Actor<E>, &mut S) + Sync,
    ) {
        assert_eq!(state.len(), self.actors.len(), "one state per actor");
        if self.threads == Some(1) {
            for (i, (a, s)) in self.actors.iter_mut().zip(state.iter_mut()).enumerate() {
                f(i, a, s);
            }
            return;
        }
        let threads = match &self.pool {
            Some(pool) => pool.current_num_threads(),
            None => rayon::current_num_threads(),
        };
        let per = self.actors.len().div_ceil(threads.max(1));
        // One group per thread; each lock is only ever taken by its own thread.
        let groups: Vec<Mutex<ActorGroup<'_, E, S>>> = self
            .actors
            .chunks_mut(per)
            .zip(state.chunks_mut(per))
            .enumerate()
            .map(|(g, (a, s))| Mutex::new((g * per, a, s)))
            .collect();
        let run = |ctx: rayon::BroadcastContext<'_>| {
            let Some(group) = groups.get(ctx.index()) else {
                return;
            };
            let mut group = group.lock().expect("no thread panicked holding it");
            let (start, actors, states) = &mut *group;
            for (j, (a, s)) in actors.iter_mut().zip(states.iter_mut()).enumerate() {
                f(*start + j, a, s);
            }
        };
        match &self.pool {
            Some(pool) => {
                pool.broadcast(run);
            }
            None => {
                rayon::broadcast(run);
            }
        }
    }

    /// Runs `f` on the VecEnv's threads (its pool, or rayon's global pool; on the calling
    /// thread alone with one thread), so that the rayon work inside `f`, such as the
    /// agent's update, uses the same threads as the actors.
    pub fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        match (&self.pool, self.threads) {
            (Some(pool), _) => pool.install(f),
            (None, Some(1)) => ONE_THREAD.with(|pool| pool.install(f)),
            (None, _) => f(),
        }
    }

    /// Steps every actor once with its row of `actions` (`len() × action_dim()`
    /// row-major); ended episodes are reset at once. Returns one [`ActorStep`] per actor.
    pub fn step(&mut self, actions: &[f32]) -> &[ActorStep] {
        assert_eq!(actions.len(), self.actors.len() * self.act_dim);
        let ad = self.act_dim;
        let mut steps = std::mem::take(&mut self.steps);
        self.par_actors(&mut steps, |i, actor, out| {
            *out = actor.step(&actions[i * ad..(i + 1) * ad]);
        });
        self.steps = steps;
        &self.steps
    }
}
