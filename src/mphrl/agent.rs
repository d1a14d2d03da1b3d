//! The MPHRL agent, Algorithm 1 for one task: roll out the mixture policy, estimate
//! advantages, optimize L^PG over the subpolicies and L^BL over the value baseline with
//! PPO, then optimize L^GC over the gating controller against the posterior over model
//! primitives. With `method = ppo` it is the paper's PPO baseline: one Gaussian policy,
//! no gating controller, no model primitives.

use nalgebra::DMatrix;
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::gating::{self, GatingConfig, GatingController, GatingMode, Posterior};
use super::model_primitive::{
    HandDesigned, Learned, ModelPrimitives, Primitives, PrimitivesConfig, Transitions,
};
use super::policy::{mixture, MixturePolicy};
use super::ppo::{self, gae, gather_columns, PpoBatch, PpoConfig, PpoLearner, PpoStats, Rollout};
use crate::check::{self, InvalidValue};
use crate::env::{Env, EpisodeSummary, LabelScheme, VecEnv, MAX_REWARD_TERMS};
use crate::nn::{
    categorical, Adam, AdamConfig, Init, Mlp, MlpCache, MlpWorkspace, NnError, NormalizerConfig,
    RunningNormalizer,
};

/// MPHRL, or the PPO baseline.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Mixture of subpolicies with a gating controller trained from model primitives.
    Mphrl,
    /// A single Gaussian policy (the paper's baseline).
    Ppo,
}

/// Everything that defines the agent.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AgentConfig {
    /// MPHRL or the PPO baseline.
    pub method: Method,
    /// The regions of specialization (and so K, the number of primitives/subpolicies).
    pub labels: LabelScheme,
    /// The model primitives.
    pub primitives: PrimitivesConfig,
    /// Hidden layers of each subpolicy (MPHRL 16, 16; the PPO baseline 64, 64).
    pub policy_hidden: Vec<usize>,
    /// Hidden layers of the value baseline.
    pub value_hidden: Vec<usize>,
    /// Gating controller.
    pub gating: GatingConfig,
    /// PPO.
    pub ppo: PpoConfig,
    /// Observation normalizer.
    pub normalizer: NormalizerConfig,
}

impl Default for AgentConfig {
    fn default() -> Self {
        Self {
            method: Method::Mphrl,
            labels: LabelScheme::Corridor,
            primitives: PrimitivesConfig::HandDesigned {
                sigma_inside: 0.0,
                sigma_outside: 0.5,
            },
            policy_hidden: vec![16, 16],
            value_hidden: vec![64, 64],
            gating: GatingConfig::default(),
            ppo: PpoConfig::default(),
            normalizer: NormalizerConfig::default(),
        }
    }
}

impl AgentConfig {
    /// Checks every field's range (the key and range are in the error). Whether the label
    /// scheme fits the environment is the run configuration's check.
    pub fn validate(&self) -> Result<(), InvalidValue> {
        self.primitives
            .validate()
            .map_err(|e| e.within("primitives"))?;
        check::layer_sizes("policy_hidden", &self.policy_hidden)?;
        check::layer_sizes("value_hidden", &self.value_hidden)?;
        self.gating.validate().map_err(|e| e.within("gating"))?;
        self.ppo.validate().map_err(|e| e.within("ppo"))?;
        self.normalizer.validate().map_err(|e| match e {
            NnError::InvalidValue {
                field,
                expected,
                found,
            } => InvalidValue::new(&format!("normalizer.{field}"), expected, found),
            other => InvalidValue::new("normalizer", "valid settings", other),
        })
    }

    /// Number of subpolicies: K of the label scheme for MPHRL, 1 for PPO.
    pub fn num_subpolicies(&self) -> usize {
        match self.method {
            Method::Mphrl => self.labels.num_labels(),
            Method::Ppo => 1,
        }
    }
}

/// Where the agent is in its task (drives the schedules).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskProgress {
    /// Whether this is the first (source) task of the sequence.
    pub source_task: bool,
    /// Environment steps taken in this task before this iteration.
    pub timesteps: u64,
    /// The task's step budget (the annealing horizon).
    pub budget: u64,
}

/// What one iteration measured.
#[derive(Clone, Debug, Default, Serialize)]
pub struct IterationStats {
    /// Episodes that ended during the iteration.
    pub episodes: usize,
    /// Fraction of them that succeeded (0 when none ended).
    pub success_rate: f32,
    /// Mean return of the ended episodes (NaN when none ended).
    pub mean_return: f32,
    /// Mean length of the ended episodes.
    pub mean_length: f32,
    /// PPO health numbers.
    pub ppo: PpoStats,
    /// Mean gating cross-entropy against the posterior (after the gating update).
    pub gating_loss: f32,
    /// Fraction of samples where the mixture's most probable primitive equals the true
    /// label (NaN for the PPO baseline).
    pub gating_accuracy: f32,
    /// Learning-rate multiplier used.
    pub lr_mult: f32,
    /// Mean of each reward term per step of the rollout ([`Rollout::reward_terms`]).
    pub reward_terms: [f32; MAX_REWARD_TERMS],
}

/// The random streams of an agent (each seeded from the run seed and a purpose).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct AgentRngs {
    /// Network initializations.
    pub init: ChaCha8Rng,
    /// Acting, one per actor.
    pub act: Vec<ChaCha8Rng>,
    /// Model-primitive noise.
    pub noise: ChaCha8Rng,
    /// Minibatch shuffling.
    pub shuffle: ChaCha8Rng,
}

/// One actor's share of a rollout: its slices of the rollout's buffers and its stream.
struct ActorSlot<'a> {
    obs: &'a mut [f32],
    next_obs: &'a mut [f32],
    actions: &'a mut [f32],
    labels: &'a mut [f32],
    rewards: &'a mut [f32],
    terminated: &'a mut [bool],
    truncated: &'a mut [bool],
    last_obs: &'a mut [f32],
    rng: &'a mut ChaCha8Rng,
    episodes: Vec<EpisodeSummary>,
    releases: [usize; 2],
    /// Sum of each reward term over the actor's steps.
    reward_terms: [f64; MAX_REWARD_TERMS],
}

/// Stream numbers of the purposes (actors use `ACT + actor`).
const INIT: u64 = 1;
const NOISE: u64 = 2;
const SHUFFLE: u64 = 3;
const ACT: u64 = 1000;

fn stream(seed: u64, purpose: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(purpose);
    r
}

/// The agent: subpolicies, gating controller, value baseline, normalizers and optimizers.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Agent {
    /// Its configuration (not serialized: a checkpoint's run configuration holds it).
    #[serde(skip)]
    pub config: AgentConfig,
    /// Observation size.
    pub obs_dim: usize,
    /// Action size.
    pub act_dim: usize,
    /// The subpolicies.
    pub policy: MixturePolicy,
    /// The gating controller (MPHRL only).
    pub gating: Option<GatingController>,
    /// The value baseline.
    pub value: Mlp,
    /// Normalizer of the networks' inputs.
    pub normalizer: RunningNormalizer,
    /// Running statistics of the raw next states (the model primitives' Σ).
    pub next_state_stats: RunningNormalizer,
    /// Adam per subpolicy network.
    pub policy_opt: Vec<Adam>,
    /// Adam per subpolicy log-std.
    pub log_std_opt: Vec<Adam>,
    /// Adam of the value network.
    pub value_opt: Adam,
    /// Adam of the gating controller.
    pub gating_opt: Option<Adam>,
    /// The model primitives (MPHRL only), built once. A checkpoint holds learned ones;
    /// hand-designed ones are their configuration, rebuilt by [`Agent::restored`].
    #[serde(with = "learned_in_checkpoint")]
    pub primitives: Option<Primitives>,
    /// Random streams.
    pub rngs: AgentRngs,
}

/// Errors building an agent.
#[derive(Debug, thiserror::Error)]
pub enum AgentError {
    /// A network or optimizer setting is invalid.
    #[error(transparent)]
    Nn(#[from] NnError),
    /// The learned model primitives could not be loaded.
    #[error(transparent)]
    Primitives(#[from] super::model_primitive::PrimitiveFileError),
    /// Learned primitives without a file: only a run (which learns them first) can build
    /// this agent.
    #[error("primitives.kind = \"learned\" without a file: train it as a run (which learns them first) or give `file`")]
    PrimitivesNotLearned,
    /// The learned primitives file holds another number of primitives than the scheme.
    #[error("{file}: holds {found} primitives, the label scheme {scheme:?} needs {expected}")]
    PrimitiveCount {
        /// The file.
        file: String,
        /// Primitives in the file.
        found: usize,
        /// Primitives needed.
        expected: usize,
        /// The scheme.
        scheme: LabelScheme,
    },
}

impl Agent {
    /// A fresh agent for observations of `obs_dim` and actions of `act_dim`, acting for
    /// `config.ppo.actors` actors, with every random stream derived from `seed`.
    pub fn new(
        config: AgentConfig,
        obs_dim: usize,
        act_dim: usize,
        seed: u64,
    ) -> Result<Self, AgentError> {
        let mut rngs = AgentRngs {
            init: stream(seed, INIT),
            act: (0..config.ppo.actors as u64)
                .map(|a| stream(seed, ACT + a))
                .collect(),
            noise: stream(seed, NOISE),
            shuffle: stream(seed, SHUFFLE),
        };
        let k = config.num_subpolicies();
        let policy =
            MixturePolicy::new(k, obs_dim, act_dim, &config.policy_hidden, &mut rngs.init)?;
        let primitives = match config.method {
            Method::Mphrl => Some(build_primitives(&config, obs_dim, act_dim)?),
            Method::Ppo => None,
        };
        let value_sizes: Vec<usize> = std::iter::once(obs_dim)
            .chain(config.value_hidden.iter().copied())
            .chain(std::iter::once(1))
            .collect();
        let adam = adam_config(&config.ppo);
        let mut agent = Self {
            obs_dim,
            act_dim,
            policy_opt: policy
                .subpolicies
                .iter()
                .map(|p| Adam::new(p.num_params(), adam))
                .collect::<Result<_, _>>()?,
            log_std_opt: (0..k)
                .map(|_| Adam::new(act_dim, adam))
                .collect::<Result<_, _>>()?,
            value: Mlp::new(&value_sizes, Init::NormC(1.0), &mut rngs.init)?,
            value_opt: Adam::new(1, adam)?,
            policy,
            gating: None,
            gating_opt: None,
            normalizer: RunningNormalizer::new(obs_dim, config.normalizer)?,
            next_state_stats: super::model_primitive::next_state_stats(obs_dim)?,
            primitives,
            rngs,
            config,
        };
        agent.reset_task_parts(true)?;
        Ok(agent)
    }

    /// An agent read from a checkpoint, given the configuration of its run (which the
    /// checkpoint holds apart): its hand-designed primitives are rebuilt from it; learned
    /// ones come with the checkpoint.
    pub fn restored(mut self, config: AgentConfig) -> Self {
        if let (Method::Mphrl, PrimitivesConfig::HandDesigned { .. }) =
            (config.method, &config.primitives)
        {
            self.primitives = Some(Primitives::HandDesigned(hand_designed(&config)));
        }
        self.config = config;
        self
    }

    /// The learned model primitives, when the agent has them.
    pub fn learned_primitives(&self) -> Option<&Learned> {
        self.primitives.as_ref().and_then(Primitives::learned)
    }

    /// RESET of Algorithm 2: re-initializes the value baseline, the observation
    /// normalizer, the optimizers and (if `reset_gating`) the gating controller and its
    /// target; the subpolicies are kept.
    pub fn reset_task_parts(&mut self, reset_gating: bool) -> Result<(), AgentError> {
        let c = &self.config;
        let adam = adam_config(&c.ppo);
        let sizes = self.value.sizes().to_vec();
        self.value = Mlp::new(&sizes, Init::NormC(1.0), &mut self.rngs.init)?;
        self.value_opt = Adam::new(self.value.num_params(), adam)?;
        self.policy_opt.iter_mut().for_each(Adam::reset);
        self.log_std_opt.iter_mut().for_each(Adam::reset);
        self.normalizer.reset();
        if c.method == Method::Mphrl {
            if reset_gating || self.gating.is_none() {
                let k = c.num_subpolicies();
                self.gating = Some(GatingController::new(
                    self.obs_dim,
                    k,
                    &c.gating.hidden,
                    &mut self.rngs.init,
                )?);
            }
            let n = self.gating.as_ref().map_or(0, |g| g.net.num_params());
            self.gating_opt = Some(Adam::new(n, adam)?);
        }
        Ok(())
    }

    /// Re-initializes the subpolicies (the "re-initialize subpolicies" ablation).
    pub fn reinit_subpolicies(&mut self) -> Result<(), AgentError> {
        let c = &self.config;
        self.policy = MixturePolicy::new(
            c.num_subpolicies(),
            self.obs_dim,
            self.act_dim,
            &c.policy_hidden,
            &mut self.rngs.init,
        )?;
        Ok(())
    }

    /// Rolls out `steps_per_actor` steps on every actor of `envs` (which keeps its
    /// episodes across iterations), each actor on its own thread with its own acting
    /// stream, and returns the experience and the episodes that ended.
    pub fn collect<E: Env>(&mut self, envs: &mut VecEnv<E>) -> (Rollout, Vec<EpisodeSummary>) {
        let (n, t_len) = (envs.len(), self.config.ppo.steps_per_actor);
        assert_eq!(n, self.rngs.act.len(), "one acting stream per actor");
        let (d, ad) = (self.obs_dim, self.act_dim);
        let scheme = self.config.labels;
        let kl = scheme.num_labels();
        let m = n * t_len;
        let mut r = Rollout {
            actors: n,
            steps: t_len,
            obs: DMatrix::zeros(d, m),
            next_obs: DMatrix::zeros(d, m),
            actions: DMatrix::zeros(ad, m),
            labels: DMatrix::zeros(kl, m),
            rewards: vec![0.0; m],
            terminated: vec![false; m],
            truncated: vec![false; m],
            last_obs: DMatrix::zeros(d, n),
            releases: [0; 2],
            reward_terms: [0.0; MAX_REWARD_TERMS],
        };
        let mut slots: Vec<ActorSlot<'_>> = r
            .obs
            .as_mut_slice()
            .chunks_mut(t_len * d)
            .zip(r.next_obs.as_mut_slice().chunks_mut(t_len * d))
            .zip(r.actions.as_mut_slice().chunks_mut(t_len * ad))
            .zip(r.labels.as_mut_slice().chunks_mut(t_len * kl))
            .zip(r.rewards.chunks_mut(t_len))
            .zip(r.terminated.chunks_mut(t_len))
            .zip(r.truncated.chunks_mut(t_len))
            .zip(r.last_obs.as_mut_slice().chunks_mut(d))
            .zip(self.rngs.act.iter_mut())
            .map(
                |(
                    (
                        ((((((obs, next_obs), actions), labels), rewards), terminated), truncated),
                        last_obs,
                    ),
                    rng,
                )| ActorSlot {
                    obs,
                    next_obs,
                    actions,
                    labels,
                    rewards,
                    terminated,
                    truncated,
                    last_obs,
                    rng,
                    episodes: Vec::new(),
                    releases: [0; 2],
                    reward_terms: [0.0; MAX_REWARD_TERMS],
                },
            )
            .collect();
        let acting = Acting {
            policy: &self.policy,
            gating: self.gating.as_ref(),
            normalizer: &self.normalizer,
            mode: self.config.gating.mode,
            scheme,
        };
        envs.par_actors(&mut slots, |_, actor, slot| {
            let mut scratch = acting.scratch();
            for t in 0..t_len {
                slot.obs[t * d..(t + 1) * d].copy_from_slice(actor.observation());
                let action = &mut slot.actions[t * ad..(t + 1) * ad];
                acting.act(
                    actor.observation(),
                    || actor.labels(),
                    &mut scratch,
                    slot.rng,
                    action,
                );
                let s = actor.step(action);
                slot.rewards[t] = s.step.reward;
                slot.terminated[t] = s.step.terminated;
                slot.truncated[t] = s.step.truncated;
                if let Some(ok) = s.step.info.release {
                    slot.releases[usize::from(ok)] += 1;
                }
                for (sum, x) in slot.reward_terms.iter_mut().zip(s.step.info.reward_terms) {
                    *sum += f64::from(x);
                }
                if let Some(mask) = s.step.info.labels.mask(scheme) {
                    slot.labels[t * kl..(t + 1) * kl].copy_from_slice(mask);
                }
                let next = match s.episode {
                    Some(e) => {
                        slot.episodes.push(e);
                        actor.final_observation()
                    }
                    None => actor.observation(),
                };
                slot.next_obs[t * d..(t + 1) * d].copy_from_slice(next);
            }
            slot.last_obs.copy_from_slice(actor.observation());
        });
        let mut episodes = Vec::new();
        // Summed in actor order: the same figures whatever the thread count.
        let mut terms = [0.0f64; MAX_REWARD_TERMS];
        for s in slots {
            episodes.extend(s.episodes);
            for (total, n) in r.releases.iter_mut().zip(s.releases) {
                *total += n;
            }
            for (total, x) in terms.iter_mut().zip(s.reward_terms) {
                *total += x;
            }
        }
        r.reward_terms = terms.map(|t| (t / m.max(1) as f64) as f32);
        (r, episodes)
    }

    fn normalize_matrix(&self, raw: &DMatrix<f32>) -> DMatrix<f32> {
        let mut out = DMatrix::zeros(raw.nrows(), raw.ncols());
        for (src, dst) in raw.column_iter().zip(out.column_iter_mut()) {
            let mut dst = dst;
            self.normalizer
                .normalize(src.as_slice(), dst.as_mut_slice());
        }
        out
    }

    fn values(&self, x: &DMatrix<f32>) -> Vec<f32> {
        let mut cache = MlpCache::default();
        self.value.forward(x, &mut cache);
        cache.output().iter().copied().collect()
    }

    /// One update from `rollout`: the lines of Algorithm 1 after the rollout, each a stage
    /// below.
    pub fn update(
        &mut self,
        rollout: &Rollout,
        episodes: &[EpisodeSummary],
        progress: TaskProgress,
    ) -> IterationStats {
        let frac = progress.timesteps as f32 / progress.budget.max(1) as f32;
        let lr_mult = (1.0 - frac).max(self.config.ppo.anneal_floor);
        let gating_mult = (1.0 - frac).max(0.0);

        // "Compute advantage estimates", with the statistics the policy acted with.
        let advantages = self.advantages(rollout);
        // The normalizer and Σ learn from this batch before the gradient steps (the
        // authors' order); old log-probabilities are evaluated with the new statistics.
        self.normalizer.update(rollout.obs.as_slice());
        self.next_state_stats.update(rollout.next_obs.as_slice());
        let x = self.normalize_matrix(&rollout.obs);
        let weights = self.mixture_weights(&x, &rollout.labels);
        let mut densities = Densities::default();
        let old_log_pi = self.mixture_log_probs(&x, &rollout.actions, &weights, &mut densities);
        // The posterior over model primitives (decoupled: before the PPO step).
        let mut posterior = self.posterior(rollout, &x);
        let mask = self.safety_filter(&weights, posterior.as_ref(), progress.source_task);
        // "Optimize L^PG wrt θ_1..θ_K" and "Optimize L^BL wrt ψ".
        let ppo_stats = self.ppo_step(
            &PpoBatch {
                x: &x,
                actions: &rollout.actions,
                log_gating: &weights.log_g,
                old_log_pi: &old_log_pi,
                advantages: &advantages.advantages,
                returns: &advantages.returns,
                values: &advantages.values,
                policy_mask: mask.as_deref(),
            },
            lr_mult,
        );
        // "Optimize L^GC wrt φ".
        let gating_loss = match posterior.as_mut() {
            Some(p) => self.gating_step(
                &x,
                &rollout.actions,
                p,
                &mut densities,
                progress.source_task,
                gating_mult,
            ),
            None => f32::NAN,
        };
        iteration_stats(
            episodes,
            rollout,
            ppo_stats,
            gating_loss,
            weights.accuracy,
            lr_mult,
        )
    }

    /// The value baseline's predictions of the rollout's states and GAE(γ, λ) from them,
    /// bootstrapping from the next state where an actor's stretch ends without a
    /// termination (a time limit or the rollout's end).
    fn advantages(&self, rollout: &Rollout) -> Advantages {
        let m = rollout.len();
        let values = self.values(&self.normalize_matrix(&rollout.obs));
        let boot: Vec<usize> = (0..m)
            .filter(|&i| rollout.truncated[i] || (i + 1) % rollout.steps == 0)
            .filter(|&i| !rollout.terminated[i])
            .collect();
        let mut next_values = vec![0.0; m];
        if !boot.is_empty() {
            let mut nx = DMatrix::zeros(0, 0);
            gather_columns(&rollout.next_obs, &boot, &mut nx);
            let v = self.values(&self.normalize_matrix(&nx));
            for (&i, v) in boot.iter().zip(v) {
                next_values[i] = v;
            }
        }
        let ppo = &self.config.ppo;
        let (advantages, returns) = gae(rollout, &values, &next_values, ppo.gamma, ppo.lambda);
        Advantages {
            values,
            advantages,
            returns,
        }
    }

    /// The mixture weights PPO uses (fixed during its epochs): the gating controller's
    /// log-probabilities of the normalized states `x`, made one-hot in the hard and oracle
    /// modes; zeros (one subpolicy) for the PPO baseline.
    fn mixture_weights(&self, x: &DMatrix<f32>, labels: &DMatrix<f32>) -> MixtureWeights {
        let mut log_g = DMatrix::zeros(self.config.num_subpolicies(), x.ncols());
        let mut cache = MlpCache::default();
        let accuracy = match &self.gating {
            Some(g) => {
                gating::log_probs(&g.net, x, &mut cache, &mut log_g);
                match self.config.gating.mode {
                    GatingMode::Soft => {}
                    GatingMode::Hard => hard_columns(&mut log_g, None),
                    GatingMode::Oracle => hard_columns(&mut log_g, Some(labels)),
                }
                accuracy(&log_g, labels)
            }
            None => f32::NAN,
        };
        MixtureWeights {
            log_g,
            cache,
            accuracy,
        }
    }

    /// log π(a|s) of the mixture for every sample, leaving the subpolicies' densities in
    /// `densities`.
    fn mixture_log_probs(
        &self,
        x: &DMatrix<f32>,
        actions: &DMatrix<f32>,
        weights: &MixtureWeights,
        densities: &mut Densities,
    ) -> Vec<f32> {
        let (mut log_pi, mut resp) = (Vec::new(), DMatrix::zeros(0, 0));
        self.policy
            .log_densities(x, actions, &mut densities.caches, &mut densities.log_n);
        mixture(&weights.log_g, &densities.log_n, &mut log_pi, &mut resp);
        log_pi
    }

    /// The posterior over model primitives (Eq. 8) of every transition, from the target
    /// gating controller's prior and the primitives' likelihoods; none for the PPO baseline.
    fn posterior(&mut self, rollout: &Rollout, x: &DMatrix<f32>) -> Option<PrimitivePosterior> {
        let (Some(g), Some(primitives)) = (&self.gating, &self.primitives) else {
            return None;
        };
        let t = Transitions {
            obs: &rollout.obs,
            actions: &rollout.actions,
            next_obs: &rollout.next_obs,
            labels: &rollout.labels,
        };
        let mut p = PrimitivePosterior {
            log_lik: DMatrix::zeros(0, 0),
            log_prior: DMatrix::zeros(0, 0),
            post: DMatrix::zeros(0, 0),
        };
        let std = self.next_state_stats.std();
        primitives.log_likelihoods(&t, std, &mut self.rngs.noise, &mut p.log_lik);
        gating::log_probs(&g.target, x, &mut MlpCache::default(), &mut p.log_prior);
        gating::posterior(&p.log_prior, &p.log_lik, None, &mut p.post);
        Some(p)
    }

    /// The authors' safety filter on later tasks: which samples the subpolicy update keeps
    /// (those whose gating cross-entropy against the posterior is below the limit); none
    /// keeps all.
    fn safety_filter(
        &self,
        weights: &MixtureWeights,
        posterior: Option<&PrimitivePosterior>,
        source_task: bool,
    ) -> Option<Vec<bool>> {
        let (Some(p), Some(limit)) = (posterior, self.config.gating.safety_filter) else {
            return None;
        };
        if source_task {
            return None;
        }
        let logits = weights.cache.output();
        Some(
            (0..logits.ncols())
                .map(|i| {
                    categorical::cross_entropy(
                        logits.column(i).as_slice(),
                        p.post.column(i).as_slice(),
                    ) < limit
                })
                .collect(),
        )
    }

    /// PPO's epochs over the subpolicies (L^PG) and the value baseline (L^BL), with the
    /// learning rate and the clip range annealed by `lr_mult`.
    fn ppo_step(&mut self, batch: &PpoBatch<'_>, lr_mult: f32) -> PpoStats {
        let ppo = &self.config.ppo;
        ppo::update(
            &mut PpoLearner {
                policy: &mut self.policy,
                policy_opt: &mut self.policy_opt,
                log_std_opt: &mut self.log_std_opt,
                value: &mut self.value,
                value_opt: &mut self.value_opt,
            },
            batch,
            ppo,
            ppo.lr * lr_mult,
            ppo.clip * lr_mult,
            &mut self.rngs.shuffle,
        )
    }

    /// The gating controller's cross-entropy against the posterior (L^GC): one full-batch
    /// step on the source task, `epochs_target` passes of minibatches on later ones, at a
    /// rate annealed by `gating_mult`; then the target copy is refreshed. The coupled
    /// posterior (Eq. 1) is recomputed first with the just-updated subpolicies. Returns the
    /// mean loss.
    fn gating_step(
        &mut self,
        x: &DMatrix<f32>,
        actions: &DMatrix<f32>,
        p: &mut PrimitivePosterior,
        densities: &mut Densities,
        source_task: bool,
        gating_mult: f32,
    ) -> f32 {
        let (Some(g), Some(opt)) = (self.gating.as_mut(), self.gating_opt.as_mut()) else {
            return f32::NAN;
        };
        let c = &self.config.gating;
        if c.posterior == Posterior::Coupled {
            // The authors' `stable_old`: π_k(a|s) after the PPO step.
            self.policy
                .log_densities(x, actions, &mut densities.caches, &mut densities.log_n);
            gating::posterior(
                &p.log_prior,
                &p.log_lik,
                Some(&densities.log_n),
                &mut p.post,
            );
        }
        let mut grad = vec![0.0; g.net.num_params()];
        let mut d_logits = DMatrix::zeros(0, 0);
        let mut cache = MlpCache::default();
        let loss = if source_task {
            g.net.forward(x, &mut cache);
            let loss =
                gating::cross_entropy_step(&g.net, &mut cache, &p.post, &mut grad, &mut d_logits);
            opt.step(g.net.params_mut(), &grad, c.lr_source * gating_mult);
            loss
        } else {
            let m = x.ncols();
            let mb = self.config.ppo.minibatch_size().min(m);
            let mut order: Vec<usize> = (0..m).collect();
            let (mut xb, mut tb) = (DMatrix::zeros(0, 0), DMatrix::zeros(0, 0));
            let (mut total, mut steps) = (0.0, 0);
            for _ in 0..c.epochs_target {
                order.shuffle(&mut self.rngs.shuffle);
                for idx in order.chunks_exact(mb) {
                    gather_columns(x, idx, &mut xb);
                    gather_columns(&p.post, idx, &mut tb);
                    grad.fill(0.0);
                    g.net.forward(&xb, &mut cache);
                    total += gating::cross_entropy_step(
                        &g.net,
                        &mut cache,
                        &tb,
                        &mut grad,
                        &mut d_logits,
                    );
                    steps += 1;
                    opt.step(g.net.params_mut(), &grad, c.lr_target * gating_mult);
                }
            }
            total / steps.max(1) as f32
        };
        g.refresh_target();
        loss
    }
}

/// The value baseline's predictions V(s) of a rollout's states, the advantages Â and the
/// returns (targets of L^BL), one per sample.
struct Advantages {
    values: Vec<f32>,
    advantages: Vec<f32>,
    returns: Vec<f32>,
}

/// The mixture weights of a batch, `K × n` log-probabilities, with the gating network's
/// forward pass they came from (its logits feed the safety filter) and the fraction of
/// samples whose most probable primitive is the true label.
struct MixtureWeights {
    log_g: DMatrix<f32>,
    cache: MlpCache,
    accuracy: f32,
}

/// The subpolicies' log-densities log π_k(a|s) (`K × n`) and their forward passes.
#[derive(Default)]
struct Densities {
    caches: Vec<MlpCache>,
    log_n: DMatrix<f32>,
}

/// The posterior over model primitives of a batch (`K × n` each): the primitives' log
/// likelihoods, the target controller's log prior and the normalized posterior.
struct PrimitivePosterior {
    log_lik: DMatrix<f32>,
    log_prior: DMatrix<f32>,
    post: DMatrix<f32>,
}

/// The iteration's figures: its ended episodes' success, return and length, and the
/// update's health numbers.
fn iteration_stats(
    episodes: &[EpisodeSummary],
    rollout: &Rollout,
    ppo: PpoStats,
    gating_loss: f32,
    gating_accuracy: f32,
    lr_mult: f32,
) -> IterationStats {
    let ended = episodes.len();
    let mean = |f: &dyn Fn(&EpisodeSummary) -> f32| {
        if ended == 0 {
            f32::NAN
        } else {
            episodes.iter().map(f).sum::<f32>() / ended as f32
        }
    };
    IterationStats {
        episodes: ended,
        success_rate: if ended == 0 {
            0.0
        } else {
            mean(&|e| e.success as u8 as f32)
        },
        mean_return: mean(&|e| e.episode_return),
        mean_length: mean(&|e| e.length as f32),
        ppo,
        gating_loss,
        gating_accuracy,
        lr_mult,
        reward_terms: rollout.reward_terms,
    }
}

/// What acting needs of an agent (borrowed, so actors act in parallel): the
/// subpolicies, the gating controller, the observation normalizer and the gating mode.
pub struct Acting<'a> {
    /// The subpolicies.
    pub policy: &'a MixturePolicy,
    /// The gating controller (none for the PPO baseline).
    pub gating: Option<&'a GatingController>,
    /// Observation normalizer.
    pub normalizer: &'a RunningNormalizer,
    /// How the mixture weights are formed.
    pub mode: GatingMode,
    /// The label scheme (the oracle's labels).
    pub scheme: LabelScheme,
}

/// Per-thread buffers of [`Acting::act`]; after a step `probs` holds the mixture weights
/// used (length K).
pub struct ActScratch {
    ws: MlpWorkspace,
    gws: Option<MlpWorkspace>,
    x: Vec<f32>,
    logits: Vec<f32>,
    /// The mixture weights of the last step (K).
    pub probs: Vec<f32>,
    mean: Vec<f32>,
}

impl Acting<'_> {
    /// Buffers for one thread.
    pub fn scratch(&self) -> ActScratch {
        let k = self.policy.len();
        ActScratch {
            ws: MlpWorkspace::new(&self.policy.subpolicies[0]),
            gws: self.gating.map(|g| MlpWorkspace::new(&g.net)),
            x: vec![0.0; self.normalizer.dim()],
            logits: vec![0.0; k],
            probs: vec![1.0; k],
            mean: vec![0.0; self.policy.action_dim()],
        }
    }

    /// Samples an action for the raw observation `obs` into `action`; returns the
    /// subpolicy that acted. `labels` gives the state's labels (asked only by the oracle).
    /// Allocation-free.
    pub fn act(
        &self,
        obs: &[f32],
        labels: impl FnOnce() -> crate::env::Labels,
        s: &mut ActScratch,
        rng: &mut ChaCha8Rng,
        action: &mut [f32],
    ) -> usize {
        self.gate(obs, labels, s);
        self.policy
            .act(&s.x, &s.probs, &mut s.ws, &mut s.mean, rng, action)
    }

    /// The deterministic policy: the mean action of the subpolicy the mixture weights
    /// favour most (ties to the lower index) into `action`; returns that subpolicy.
    /// Allocation-free.
    pub fn act_mean(
        &self,
        obs: &[f32],
        labels: impl FnOnce() -> crate::env::Labels,
        s: &mut ActScratch,
        action: &mut [f32],
    ) -> usize {
        self.gate(obs, labels, s);
        let k = argmax(&s.probs);
        self.policy.mean_action(k, &s.x, &mut s.ws, action);
        k
    }

    /// Normalizes `obs` into `s.x` and writes the mixture weights into `s.probs`.
    fn gate(&self, obs: &[f32], labels: impl FnOnce() -> crate::env::Labels, s: &mut ActScratch) {
        self.normalizer.normalize(obs, &mut s.x);
        if let (Some(g), Some(gws)) = (self.gating, s.gws.as_mut()) {
            match self.mode {
                GatingMode::Soft => g.probs(&s.x, gws, &mut s.logits, &mut s.probs),
                GatingMode::Hard => {
                    g.probs(&s.x, gws, &mut s.logits, &mut s.probs);
                    one_hot(argmax(&s.probs), &mut s.probs);
                }
                GatingMode::Oracle => {
                    one_hot(labels().hard(self.scheme).unwrap_or(0), &mut s.probs)
                }
            }
        }
    }
}

impl Agent {
    /// The agent's acting part.
    pub fn acting(&self) -> Acting<'_> {
        Acting {
            policy: &self.policy,
            gating: self.gating.as_ref(),
            normalizer: &self.normalizer,
            mode: self.config.gating.mode,
            scheme: self.config.labels,
        }
    }
}

/// Adam with PPO's ε and gradient-norm clip (every network of the agent).
fn adam_config(ppo: &PpoConfig) -> AdamConfig {
    AdamConfig {
        eps: ppo.adam_eps,
        max_grad_norm: ppo.max_grad_norm,
        ..AdamConfig::default()
    }
}

/// The hand-designed primitives of an MPHRL configuration whose primitives are
/// hand-designed, one per label of its scheme.
fn hand_designed(config: &AgentConfig) -> HandDesigned {
    let PrimitivesConfig::HandDesigned {
        sigma_inside,
        sigma_outside,
    } = config.primitives
    else {
        unreachable!("called for hand-designed primitives only")
    };
    HandDesigned {
        k: config.num_subpolicies(),
        sigma_inside,
        sigma_outside,
    }
}

/// The configured model primitives of an MPHRL agent: hand-designed, or learned ones
/// loaded from their file (which must hold one network per label, for these sizes).
fn build_primitives(
    config: &AgentConfig,
    obs_dim: usize,
    act_dim: usize,
) -> Result<Primitives, AgentError> {
    let PrimitivesConfig::Learned { file } = &config.primitives else {
        return Ok(Primitives::HandDesigned(hand_designed(config)));
    };
    let file = file.as_ref().ok_or(AgentError::PrimitivesNotLearned)?;
    let learned = Learned::load(file, obs_dim, act_dim)?;
    let k = config.num_subpolicies();
    if learned.nets.len() != k {
        return Err(AgentError::PrimitiveCount {
            file: file.display().to_string(),
            found: learned.nets.len(),
            expected: k,
            scheme: config.labels,
        });
    }
    Ok(Primitives::Learned(learned))
}

/// A checkpoint's model primitives: the learned networks (`Option<Learned>`, the format
/// checkpoints have always had), none for hand-designed ones.
mod learned_in_checkpoint {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use super::{Learned, Primitives};

    pub fn serialize<S: Serializer>(p: &Option<Primitives>, s: S) -> Result<S::Ok, S::Error> {
        p.as_ref().and_then(Primitives::learned).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Primitives>, D::Error> {
        Ok(Option::<Learned>::deserialize(d)?.map(Primitives::Learned))
    }
}

fn argmax(v: &[f32]) -> usize {
    v.iter()
        .enumerate()
        .fold(
            (0, f32::NEG_INFINITY),
            |b, (i, &x)| if x > b.1 { (i, x) } else { b },
        )
        .0
}

fn one_hot(k: usize, out: &mut [f32]) {
    out.fill(0.0);
    out[k] = 1.0;
}

/// log of a one-hot: 0 at the chosen row, a very negative number elsewhere (so the
/// mixture ignores the other subpolicies).
const LOG_ZERO: f32 = -1e9;

/// Replaces each column of log-probabilities by the log of a one-hot: of its argmax, or
/// of the argmax of `labels` (the oracle).
fn hard_columns(log_g: &mut DMatrix<f32>, labels: Option<&DMatrix<f32>>) {
    for i in 0..log_g.ncols() {
        let k = match labels {
            Some(l) => argmax(l.column(i).as_slice()),
            None => argmax(log_g.column(i).as_slice()),
        };
        for j in 0..log_g.nrows() {
            log_g[(j, i)] = if j == k { 0.0 } else { LOG_ZERO };
        }
    }
}

/// Fraction of columns whose argmax agrees between the mixture weights and the labels.
fn accuracy(log_g: &DMatrix<f32>, labels: &DMatrix<f32>) -> f32 {
    let n = log_g.ncols();
    if n == 0 || labels.nrows() != log_g.nrows() {
        return f32::NAN;
    }
    let hits = (0..n)
        .filter(|&i| argmax(log_g.column(i).as_slice()) == argmax(labels.column(i).as_slice()))
        .count();
    hits as f32 / n as f32
}
