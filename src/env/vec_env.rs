//! Runs N environments in parallel (rayon). Each actor owns its environment and its
//! reset-seed stream, and results are gathered in actor order, so a run gives the same
//! numbers whatever the thread count.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::{Env, Labels, Step};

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

struct Actor<E> {
    env: E,
    seeds: ChaCha8Rng,
    episode_return: f32,
    length: usize,
}

/// One actor's share of a step: (((actor, observation), final observation), result), action.
type ActorWork<'a, E> = (
    (
        ((&'a mut Actor<E>, &'a mut [f32]), &'a mut [f32]),
        &'a mut ActorStep,
    ),
    &'a [f32],
);

/// A vector of environments stepped in parallel with automatic resets.
pub struct VecEnv<E: Env> {
    actors: Vec<Actor<E>>,
    obs: Vec<f32>,
    /// The observation each actor saw when its episode ended (for value bootstrapping at
    /// truncation); only meaningful where the last step ended an episode.
    final_obs: Vec<f32>,
    steps: Vec<ActorStep>,
    obs_dim: usize,
    act_dim: usize,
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
            .map(|(i, env)| {
                let mut seeds = ChaCha8Rng::seed_from_u64(seed);
                seeds.set_stream(i as u64);
                Actor {
                    env,
                    seeds,
                    episode_return: 0.0,
                    length: 0,
                }
            })
            .collect();
        let mut v = Self {
            actors,
            obs: vec![0.0; n * obs_dim],
            final_obs: vec![0.0; n * obs_dim],
            steps: vec![ActorStep::default(); n],
            obs_dim,
            act_dim,
            pool: None,
        };
        v.reset_all();
        v
    }

    /// Steps on a dedicated pool of `threads` threads instead of the global one.
    pub fn with_threads(mut self, threads: usize) -> Self {
        self.pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.max(1))
            .build()
            .ok();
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

    /// The actors' environments.
    pub fn envs(&self) -> impl Iterator<Item = &E> {
        self.actors.iter().map(|a| &a.env)
    }

    /// Current observations, `len() × observation_dim()` row-major.
    pub fn observations(&self) -> &[f32] {
        &self.obs
    }

    /// Region labels of actor `actor`'s current state.
    pub fn labels(&self, actor: usize) -> Labels {
        self.actors[actor].env.labels()
    }

    /// For actors whose last step ended an episode: the observation that ended it.
    pub fn final_observation(&self, actor: usize) -> &[f32] {
        &self.final_obs[actor * self.obs_dim..(actor + 1) * self.obs_dim]
    }

    /// Resets every actor (new episode from its seed stream).
    pub fn reset_all(&mut self) {
        let d = self.obs_dim;
        for (a, o) in self.actors.iter_mut().zip(self.obs.chunks_mut(d)) {
            let seed = a.seeds.random::<u64>();
            a.env.reset(seed, o);
            a.episode_return = 0.0;
            a.length = 0;
        }
    }

    /// Steps every actor with its row of `actions` (`len() × action_dim()` row-major);
    /// ended episodes are reset at once. Returns one [`ActorStep`] per actor.
    pub fn step(&mut self, actions: &[f32]) -> &[ActorStep] {
        assert_eq!(actions.len(), self.actors.len() * self.act_dim);
        let (d, ad) = (self.obs_dim, self.act_dim);
        let work = |((((a, o), f), s), act): ActorWork<'_, E>| {
            let step = a.env.step(act, o);
            a.episode_return += step.reward;
            a.length += 1;
            let mut episode = None;
            if step.terminated || step.truncated {
                f.copy_from_slice(o);
                episode = Some(EpisodeSummary {
                    episode_return: a.episode_return,
                    length: a.length,
                    success: step.info.success,
                });
                let seed = a.seeds.random::<u64>();
                a.env.reset(seed, o);
                a.episode_return = 0.0;
                a.length = 0;
            }
            *s = ActorStep { step, episode };
        };
        let iter = self
            .actors
            .par_iter_mut()
            .zip(self.obs.par_chunks_mut(d))
            .zip(self.final_obs.par_chunks_mut(d))
            .zip(self.steps.par_iter_mut())
            .zip(actions.par_chunks(ad));
        match &self.pool {
            Some(pool) => pool.install(|| iter.for_each(work)),
            None => iter.for_each(work),
        }
        &self.steps
    }
}
