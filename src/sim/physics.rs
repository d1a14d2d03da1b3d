//! Physics settings a user can name and check: `faithful` (the default [`SimConfig`],
//! MuJoCo's ant timing), `fast`, `rapier-contacts`, `mass-matrix-per-step` (the ant maze
//! presets'), `mujoco-limits` (that with MuJoCo's soft joint limits), `mujoco-motion`
//! (that with the ground friction that matches MuJoCo's ant in motion), or a TOML file
//! holding the keys of
//! `[env.config.sim]` (the same keys a run's configuration takes), so a setting compared
//! against MuJoCo with `mphrl replay --physics` can be pasted into a run as it is.

use std::path::Path;

use super::SimConfig;

/// A named setting: its name, and the function that makes it.
pub type Named = (&'static str, fn() -> SimConfig);

/// The named settings.
pub const NAMED: [Named; 6] = [
    ("faithful", SimConfig::faithful),
    ("fast", SimConfig::fast),
    ("rapier-contacts", SimConfig::rapier_contacts),
    ("mass-matrix-per-step", SimConfig::mass_matrix_per_step),
    ("mujoco-limits", SimConfig::mujoco_limits),
    ("mujoco-motion", SimConfig::mujoco_motion),
];

/// A physics setting that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum PhysicsError {
    /// Not a named setting and no such file.
    #[error("{0}: not a physics setting ({names}) nor a readable TOML file", names = NAMED.map(|(n, _)| n).join(", "))]
    Unknown(String),
    /// A file that cannot be read.
    #[error("{file}: {error}")]
    Io {
        /// The file.
        file: String,
        /// The OS's reason.
        error: std::io::Error,
    },
    /// A file whose TOML is malformed, has an unknown key or a value out of range.
    #[error("{file}: {message}")]
    Invalid {
        /// The file.
        file: String,
        /// What was wrong (the key and, for a range, the allowed values).
        message: String,
    },
}

impl PhysicsError {
    fn invalid(file: &str, message: String) -> Self {
        Self::Invalid {
            file: file.to_string(),
            message,
        }
    }
}

impl SimConfig {
    /// The faithful setting: MuJoCo's ant timing (0.01 s × 5 per env step) with contacts
    /// that do not bounce; the default of [`SimConfig`].
    pub fn faithful() -> Self {
        Self::default()
    }

    /// The fast setting validated by `tests/ant_fidelity.rs`: dt 0.025 s × 2 (the same
    /// 0.05 s env step), otherwise faithful.
    pub fn fast() -> Self {
        Self {
            dt: 0.025,
            substeps: 2,
            ..Self::default()
        }
    }

    /// The faithful timing with Rapier's default contacts (30 Hz, damping ratio 10, no
    /// skin): the difference in speed is what our non-bouncing contacts cost. (Rapier
    /// stiffens contacts with fixed bodies to 60 Hz by default; [`SimConfig`] gives every
    /// contact one softness, as MuJoCo does.)
    pub fn rapier_contacts() -> Self {
        Self {
            contact_frequency: 30.0,
            contact_damping_ratio: 10.0,
            contact_skin: 0.0,
            ..Self::default()
        }
    }

    /// The faithful timing and contacts with each multibody's mass matrix computed once per
    /// physics step instead of after each of its 4 solver iterations (the patched Rapier's
    /// per-step freeze; `tests/ant_fidelity.rs` checks it). Not exact: the later iterations'
    /// free accelerations use the step's first mass matrix and Coriolis terms. What every
    /// ant maze preset uses.
    pub fn mass_matrix_per_step() -> Self {
        Self {
            mass_matrix_per_step: true,
            ..Self::default()
        }
    }

    /// The ant presets' setting ([`SimConfig::mass_matrix_per_step`]) with MuJoCo's soft
    /// joint limits (solref 0.02 s / 1, solimp 0.9 / 0.95 / 0.001, as `ant.xml`), which also
    /// start the ankles at 0 as MuJoCo does: the ankles' swing and hop at the start are
    /// MuJoCo's, but under random actions the ant still lives about 7× as long.
    pub fn mujoco_limits() -> Self {
        Self {
            mujoco_limits: true,
            ..Self::mass_matrix_per_step()
        }
    }

    /// [`SimConfig::mujoco_limits`] with the floor's and walls' friction at 2 (`ant.xml`
    /// says 1): MuJoCo's ant in motion, within every bound of `mphrl bench --fidelity`
    /// but the rest height after 60 s (MuJoCo's feet creep, ours hold). The 2 is a fit of
    /// one number to the random-action statistics, reported as such (README, Physics
    /// fidelity). What every ant maze preset uses.
    pub fn mujoco_motion() -> Self {
        Self {
            ground_friction: 2.0,
            ..Self::mujoco_limits()
        }
    }

    /// The named setting `name` (see [`NAMED`]), if it is one.
    pub fn named(name: &str) -> Option<Self> {
        NAMED.iter().find(|(n, _)| *n == name).map(|(_, f)| f())
    }

    /// Parses the TOML `text` of `[env.config.sim]` keys (missing keys keep the faithful
    /// values) and checks their ranges; errors name `file` and the key.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, PhysicsError> {
        let invalid = |message| PhysicsError::invalid(file, message);
        let sim: SimConfig =
            toml::from_str(text).map_err(|e| invalid(e.to_string().trim_end().to_string()))?;
        sim.validate().map_err(|e| invalid(e.to_string()))?;
        Ok(sim)
    }

    /// A named setting, or else the TOML file at that path ([`SimConfig::from_toml_str`]).
    /// Either is checked ([`SimConfig::validate`]: without the `rapier-patch` feature the
    /// settings of the patched Rapier are refused).
    pub fn setting(arg: &str) -> Result<Self, PhysicsError> {
        if let Some(sim) = Self::named(arg) {
            return sim
                .validate()
                .map(|()| sim)
                .map_err(|e| PhysicsError::invalid(arg, e.to_string()));
        }
        let path = Path::new(arg);
        if !path.is_file() {
            return Err(PhysicsError::Unknown(arg.to_string()));
        }
        let text = std::fs::read_to_string(path).map_err(|error| PhysicsError::Io {
            file: arg.to_string(),
            error,
        })?;
        Self::from_toml_str(&text, arg)
    }

    /// One line: step, substeps, solver iterations, contacts and the mass-matrix rule.
    pub fn describe(&self) -> String {
        format!(
            "dt {} s x {}, {} solver iterations, contacts {} Hz / damping ratio {} / skin {} m, ground friction {}{}{}",
            self.dt,
            self.substeps,
            self.solver_iterations,
            self.contact_frequency,
            self.contact_damping_ratio,
            self.contact_skin,
            self.ground_friction,
            if self.mass_matrix_per_step {
                ", mass matrix per step"
            } else {
                ""
            },
            if self.mujoco_limits {
                let [t, z] = self.limit_solref;
                let [d0, d1, w] = self.limit_solimp;
                format!(", MuJoCo limits solref {t} {z} solimp {d0} {d1} {w}")
            } else {
                String::new()
            }
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_named_setting_is_valid_and_keeps_the_env_step() {
        for (name, _) in NAMED {
            let sim = SimConfig::named(name).unwrap();
            sim.validate().unwrap();
            assert!((sim.env_dt() - 0.05).abs() < 1e-6, "{name}");
        }
        assert_eq!(SimConfig::named("faithful"), Some(SimConfig::default()));
        assert_eq!(SimConfig::named("Fast"), None);
    }

    #[test]
    fn a_file_of_sim_keys_is_a_setting_and_bad_files_are_errors_naming_file_and_key() {
        let sim = SimConfig::from_toml_str("dt = 0.025\nsubsteps = 2\n", "s.toml").unwrap();
        assert_eq!(sim, SimConfig::fast());
        let e = SimConfig::from_toml_str("dt = 0.025\nsubstep = 2\n", "s.toml").unwrap_err();
        let m = e.to_string();
        assert!(m.starts_with("s.toml: ") && m.contains("substep"), "{m}");
        let e = SimConfig::from_toml_str("dt = -1.0\n", "s.toml").unwrap_err();
        let m = e.to_string();
        assert!(m.starts_with("s.toml: ") && m.contains("dt"), "{m}");
        let e = SimConfig::from_toml_str("limit_solimp = [0.9, 0.5, 0.001]\n", "s.toml");
        let m = e.unwrap_err().to_string();
        assert!(m.contains("limit_solimp[1]"), "{m}");
        let e = SimConfig::from_toml_str("ground_friction = 0\n", "s.toml").unwrap_err();
        assert!(e.to_string().contains("ground_friction"), "{e}");
        let keys = "mass_matrix_per_step = true\nmujoco_limits = true\nground_friction = 2\n";
        let sim = SimConfig::from_toml_str(keys, "s.toml").unwrap();
        assert_eq!(sim, SimConfig::mujoco_motion());
        let e = SimConfig::setting("no/such/file.toml").unwrap_err();
        assert!(e.to_string().contains("no/such/file.toml"), "{e}");
    }
}
