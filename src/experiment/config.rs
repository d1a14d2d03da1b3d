//! A training run's whole configuration: the environment and its tasks, the agent, the
//! lifelong schedule, the evaluation, and how the run learns its model primitives first
//! when it does. Every hyperparameter can be set from a TOML file; unknown keys are errors
//! that name the file.
//!
//! The lifelong schedule's settings ([`LifelongConfig`]) are here rather than beside the
//! loop in `lifelong.rs`, which reads the whole configuration: so the imports point one
//! way, the loop down to its configuration.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::primitives::LearnPrimitivesConfig;
use crate::check::{self, InvalidValue};
use crate::env::{EnvConfig, LabelScheme};
use crate::evaluation::EvaluationConfig;
use crate::mphrl::{AgentConfig, PrimitivesConfig};

/// Everything a run is a function of (with its seed).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainConfig {
    /// Name of the experiment (the preset's name).
    pub name: String,
    /// The run's seed: every random stream derives from it.
    #[serde(default)]
    pub seed: u64,
    /// Worker threads for the actors (default: every core).
    #[serde(default)]
    pub threads: Option<usize>,
    /// Environment and tasks.
    pub env: EnvConfig,
    /// The agent (MPHRL or PPO) and its hyperparameters.
    #[serde(default)]
    pub agent: AgentConfig,
    /// The lifelong schedule.
    #[serde(default)]
    pub lifelong: LifelongConfig,
    /// Evaluation from the standard start beside training (columns of `metrics.csv`).
    #[serde(default)]
    pub evaluation: EvaluationConfig,
    /// How the run learns its model primitives before the first task, into its directory's
    /// `primitives.json`: it does when `agent.primitives` is `kind = "learned"` without a
    /// `file` (with these settings, or their defaults when absent). Not written when
    /// absent, so a configuration without it reads as it always did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub learn_primitives: Option<LearnPrimitivesConfig>,
}

/// The lifelong schedule (the paper's Algorithm 2 and its ablation switches).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LifelongConfig {
    /// Environment steps a task may take before it is given up (steps).
    pub task_budget: u64,
    /// Moving success rate at which a task counts as solved.
    pub success_threshold: f32,
    /// Iterations in the moving average (restarted per task; only iterations in which
    /// episodes ended count).
    pub success_window: usize,
    /// Iterations the moving average needs before a task can count as solved (1 to
    /// `success_window`). The default, the full window, is the paper's "moving average
    /// over 10 iterations"; 1 is the authors' code, which averages however many entries its
    /// list holds, so a task can pass on one lucky iteration.
    pub min_window: usize,
    /// RESET per task: re-initialize the gating controller, its target, the value
    /// baseline, the normalizer and the optimizers (the paper: on).
    pub reset: bool,
    /// Keep the gating controller across tasks (the "gating-controller transfer" ablation).
    pub transfer_gating: bool,
    /// Re-initialize the subpolicies for every task (the "subpolicy transfer" ablation;
    /// always on for the PPO baseline, as in the paper).
    pub reinit_subpolicies: bool,
    /// Start from the subpolicies saved in this file (`policy-after-task-N.json` of an
    /// earlier run).
    pub start_from: Option<PathBuf>,
    /// Every task after the N-th starts from the subpolicies saved after task N (the
    /// "experience" experiment: the taskset lists tasks 1..N, then the tasks to relearn).
    pub relearn_from: Option<usize>,
    /// End the run at the first task that ran out of budget (the paper's tables leave the
    /// tasks after an N/A empty); off: go on with the next task (the authors' code).
    pub stop_at_unsolved: bool,
}

impl Default for LifelongConfig {
    fn default() -> Self {
        Self {
            task_budget: 30_000_000,
            success_threshold: 0.8,
            success_window: 10,
            min_window: 10,
            reset: true,
            transfer_gating: false,
            reinit_subpolicies: false,
            start_from: None,
            relearn_from: None,
            stop_at_unsolved: true,
        }
    }
}

impl LifelongConfig {
    /// Checks every field's range for a run of `num_tasks` tasks (the key and range are in
    /// the error).
    pub fn validate(&self, num_tasks: usize) -> Result<(), InvalidValue> {
        check::in_range("task_budget", self.task_budget, 1, 1_000_000_000_000)?;
        check::in_range("success_threshold", self.success_threshold, 0.0, 1.0)?;
        check::in_range("success_window", self.success_window, 1, 1_000_000)?;
        check::in_range("min_window", self.min_window, 1, self.success_window)?;
        match self.relearn_from {
            Some(n) if n == 0 || n >= num_tasks => Err(InvalidValue::new(
                "relearn_from",
                format!("a task number in 1..{num_tasks} (tasks after it are relearned)"),
                n,
            )),
            _ => Ok(()),
        }
    }
}

/// A configuration file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read or written.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: String,
        /// What failed.
        source: std::io::Error,
    },
    /// The file is not a valid configuration (unknown key, wrong type, ...).
    #[error("{file}: {message}")]
    Invalid {
        /// The file.
        file: String,
        /// What is wrong, with the key or line.
        message: String,
    },
}

impl TrainConfig {
    /// Reads a configuration file.
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            file: file.clone(),
            source,
        })?;
        Self::from_toml_str(&text, &file)
    }

    /// Parses a configuration from TOML text; `file` names it in errors. The form written
    /// before `learn_primitives` had its own section (`[agent.primitives.learn]`) is read
    /// too, with the same meaning.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, ConfigError> {
        let parsed = match upgraded_legacy(text) {
            Some(table) => toml::Value::Table(table).try_into(),
            // Parsed from the text itself, so that errors say where in it.
            None => toml::from_str(text),
        };
        let config: TrainConfig = parsed.map_err(|e| ConfigError::Invalid {
            file: file.to_string(),
            message: e.to_string(),
        })?;
        config.validate(file)?;
        Ok(config)
    }

    /// The configuration as TOML (what a run directory's `config.toml` holds).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a configuration serializes")
    }

    /// Whether `self` and `other` describe the same experiment: equal but for `threads`,
    /// which is where a run happens to execute, not what it computes (results are the same
    /// for every thread count).
    pub fn same_experiment(&self, other: &TrainConfig) -> bool {
        self.compared(false) == other.compared(false)
    }

    /// Whether `self` continues the experiment `earlier`: the same in every key but the
    /// name, the thread count, the evaluation and the tasks, of which `earlier`'s are the
    /// first (compared as loaded, so a maze named by its path and by its shipped name is
    /// one task). A lifelong run so goes on to new tasks, after its own or during them,
    /// and may start or change its evaluation, which only observes: it acts on its own
    /// environments and seeds and never changes the training. The same experiment
    /// ([`TrainConfig::same_experiment`]) continues itself.
    pub fn continues(&self, earlier: &TrainConfig) -> bool {
        let (Ok(mine), Ok(theirs)) = (self.env.load_tasks(), earlier.env.load_tasks()) else {
            return false;
        };
        theirs.len() <= mine.len()
            && mine[..theirs.len()] == theirs[..]
            && self.compared(true) == earlier.compared(true)
    }

    /// The configuration as TOML without the keys an experiment's identity ignores: the
    /// thread count always; with `continuing`, also the name, the evaluation and the tasks
    /// ([`TrainConfig::continues`] compares those itself). The learn-first settings are
    /// those the run uses (an absent section is its defaults).
    fn compared(&self, continuing: bool) -> String {
        let mut c = TrainConfig {
            threads: None,
            learn_primitives: self.primitives_to_learn(),
            ..self.clone()
        };
        if continuing {
            c.name.clear();
            c.evaluation = EvaluationConfig::default();
            match &mut c.env {
                EnvConfig::PointMaze { tasks, .. }
                | EnvConfig::AntMaze { tasks, .. }
                | EnvConfig::PickPlace { tasks, .. } => tasks.clear(),
            }
        }
        c.to_toml()
    }

    /// How the run learns its model primitives first, if it does (`agent.primitives` is
    /// learned without a file): `learn_primitives`, or its defaults when absent.
    pub fn primitives_to_learn(&self) -> Option<LearnPrimitivesConfig> {
        matches!(
            self.agent.primitives,
            PrimitivesConfig::Learned { file: None }
        )
        .then(|| self.learn_primitives.clone().unwrap_or_default())
    }

    /// Checks values that parse but cannot run; the error names `file` and the key.
    pub fn validate(&self, file: &str) -> Result<(), ConfigError> {
        self.check().map_err(|e| ConfigError::Invalid {
            file: file.to_string(),
            message: e.to_string(),
        })
    }

    /// Every section's own checks, and the checks across sections.
    fn check(&self) -> Result<(), InvalidValue> {
        if let Some(t) = self.threads {
            check::in_range("threads", t, 1, 1024)?;
        }
        self.env.validate().map_err(|e| e.within("env"))?;
        let schemes = self.env.label_schemes();
        if !schemes.contains(&self.agent.labels) {
            let names: Vec<String> = schemes.iter().map(|s| scheme_name(*s)).collect();
            return Err(InvalidValue::new(
                "agent.labels",
                format!(
                    "a label scheme of the {} environment ({})",
                    self.env.kind(),
                    names.join(", ")
                ),
                scheme_name(self.agent.labels),
            ));
        }
        let learns = self.primitives_to_learn();
        if learns.is_some() && matches!(self.env, EnvConfig::PickPlace { .. }) {
            return Err(InvalidValue::new(
                "agent.primitives.file",
                "a primitives file (primitives are learned in corridor mazes only)",
                "none",
            ));
        }
        match (&self.learn_primitives, learns) {
            (Some(_), None) => {
                return Err(InvalidValue::new(
                    "learn_primitives",
                    "no such section unless agent.primitives is kind = \"learned\" without a \
                     file (the only primitives a run learns)",
                    "one",
                ))
            }
            (_, Some(learn)) => learn.validate().map_err(|e| e.within("learn_primitives"))?,
            (None, None) => {}
        }
        self.agent.validate().map_err(|e| e.within("agent"))?;
        self.lifelong
            .validate(self.env.num_tasks())
            .map_err(|e| e.within("lifelong"))
    }
}

/// A configuration (`text`) in the form written before the learn-first settings had their
/// own section: `[agent.primitives] kind = "learned"` with `[agent.primitives.learn]`.
/// Returns it in today's form: the settings moved to `[learn_primitives]`, where they mean
/// the same; beside a `file` they were never used, and are dropped. None for any other
/// text, and for one that has both sections (its error is then `learn`'s, a key unknown
/// today).
fn upgraded_legacy(text: &str) -> Option<toml::Table> {
    let mut table: toml::Table = text.parse().ok()?;
    if table.contains_key("learn_primitives") {
        return None;
    }
    let primitives = table
        .get_mut("agent")?
        .get_mut("primitives")?
        .as_table_mut()?;
    let learn = primitives.remove("learn")?;
    if !primitives.contains_key("file") {
        table.insert("learn_primitives".into(), learn);
    }
    Some(table)
}

/// A label scheme as a configuration file writes it (`box-stage`).
fn scheme_name(scheme: LabelScheme) -> String {
    serde_json::to_value(scheme)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_else(|| format!("{scheme:?}"))
}
