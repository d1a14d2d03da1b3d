//! The learning side of MPHRL: the mixture policy, the gating controller, model
//! primitives, PPO and the agent running Algorithm 1. It knows nothing of Rapier: it sees
//! environments only through [`crate::env::Env`] and [`crate::env::VecEnv`].

pub mod agent;
pub mod gating;
pub mod model_primitive;
pub mod policy;
pub mod ppo;

pub use agent::{Agent, AgentConfig, IterationStats, Method, TaskProgress};
pub use gating::{GatingConfig, GatingController, GatingMode, Posterior};
pub use model_primitive::{HandDesigned, Learned, ModelPrimitives, Primitives, PrimitivesConfig};
pub use policy::MixturePolicy;
pub use ppo::{PpoConfig, PpoStats, Rollout};
