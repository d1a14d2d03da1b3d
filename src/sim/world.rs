//! A Rapier world with the project's conventions: Z up, gravity −9.81 m/s², a half-space
//! floor, box walls, user torques cleared every physics step, and snapshots.

use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

use super::{scenery_groups, FLOOR_GROUP, WALL_GROUP};
use crate::check::{self, InvalidValue};
use crate::maze::WallBox;

/// Physics timing and contact settings. The defaults are the faithful setting (MuJoCo's
/// ant: 0.01 s × 5 per 0.05 s env step) with contacts tuned not to bounce (see
/// `tests/ant_fidelity.rs` and the README's benchmark table for what each setting costs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimConfig {
    /// Physics time step (s).
    pub dt: f32,
    /// Physics steps per environment step.
    pub substeps: usize,
    /// Rapier solver iterations (TGS substeps) per physics step; cost grows linearly.
    pub solver_iterations: usize,
    /// Natural frequency of the contact constraint softness (Hz) (Rapier's default 30).
    pub contact_frequency: f32,
    /// Damping ratio of the contact constraint softness (Rapier's default 10).
    pub contact_damping_ratio: f32,
    /// Contact skin per collider (m): resting contacts settle this far apart per collider
    /// (MuJoCo's geom margin: 0.005 per collider reproduces MuJoCo 2.3.7's rest height).
    pub contact_skin: f32,
    /// Compute each multibody's mass matrix once per physics step instead of after every
    /// solver iteration (the patched Rapier's per-step freeze, `vendor/rapier3d.patch`):
    /// cheaper, not exact; `false` (Rapier's behaviour) in the faithful setting. `true`
    /// needs the `rapier-patch` feature.
    pub mass_matrix_per_step: bool,
    /// Joint limits with MuJoCo's soft-constraint law (the patched Rapier's
    /// `MujocoSoftLimits`, from `limit_solref` and `limit_solimp`) instead of Rapier's stiff
    /// multibody limits; `false` (Rapier's limits) in the faithful setting. `true` needs the
    /// `rapier-patch` feature.
    pub mujoco_limits: bool,
    /// MuJoCo's `solreflimit` when `mujoco_limits`: time constant (s) and damping ratio.
    pub limit_solref: [f32; 2],
    /// MuJoCo's `solimplimit` when `mujoco_limits`: dmin, dmax and width (rad or m); the
    /// sigmoid's midpoint 0.5 and power 2 are MuJoCo's defaults.
    pub limit_solimp: [f32; 3],
    /// Friction coefficient of the floor and the maze walls in the ant's world, combined
    /// with the ant's own (1) by maximum, MuJoCo's rule: `ant.xml` says 1 (the faithful
    /// value); 2 reproduces MuJoCo's ant in motion (README, Physics fidelity: a fit).
    pub ground_friction: f32,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            dt: 0.01,
            substeps: 5,
            solver_iterations: 4,
            contact_frequency: 8.0,
            contact_damping_ratio: 2.0,
            contact_skin: 0.005,
            mass_matrix_per_step: false,
            mujoco_limits: false,
            limit_solref: [0.02, 1.0],
            limit_solimp: [0.9, 0.95, 0.001],
            ground_friction: 1.0,
        }
    }
}

impl SimConfig {
    /// Checks every field's range: a step of at most 0.1 s, 1-100 substeps and solver
    /// iterations, contact softness finite and positive, a skin of at most 0.1 m.
    pub fn validate(&self) -> Result<(), InvalidValue> {
        check::positive("dt", self.dt, 0.1)?;
        check::in_range("substeps", self.substeps, 1, 100)?;
        check::in_range("solver_iterations", self.solver_iterations, 1, 100)?;
        check::positive("contact_frequency", self.contact_frequency, 1e4)?;
        check::positive("contact_damping_ratio", self.contact_damping_ratio, 1e3)?;
        check::in_range("contact_skin", self.contact_skin, 0.0, 0.1)?;
        let [timeconst, dampratio] = self.limit_solref;
        check::positive("limit_solref[0]", timeconst, 1.0)?;
        check::positive("limit_solref[1]", dampratio, 100.0)?;
        let [dmin, dmax, width] = self.limit_solimp;
        check::in_range("limit_solimp[0]", dmin, 1e-4, 0.9999)?;
        check::in_range("limit_solimp[1]", dmax, dmin, 0.9999)?;
        check::in_range("limit_solimp[2]", width, 0.0, 1.0)?;
        check::positive("ground_friction", self.ground_friction, 10.0)?;
        self.check_rapier()
    }

    /// Without the `rapier-patch` feature (mphrl on crates.io Rapier), the settings that
    /// only the patched Rapier implements are refused, by name.
    fn check_rapier(&self) -> Result<(), InvalidValue> {
        if cfg!(feature = "rapier-patch") {
            return Ok(());
        }
        let needs_patch = |key: &str| {
            InvalidValue::new(
                key,
                "false (true needs the patched Rapier of mphrl's `vendor/`: its `rapier-patch` feature)",
                true,
            )
        };
        if self.mass_matrix_per_step {
            return Err(needs_patch("mass_matrix_per_step"));
        }
        if self.mujoco_limits {
            return Err(needs_patch("mujoco_limits"));
        }
        Ok(())
    }

    /// The patched Rapier's limit law for this setting: `None` unless `mujoco_limits`.
    #[cfg(feature = "rapier-patch")]
    pub fn limit_law(&self) -> Option<MujocoSoftLimits> {
        let [timeconst, dampratio] = self.limit_solref;
        let [dmin, dmax, width] = self.limit_solimp;
        self.mujoco_limits.then_some(MujocoSoftLimits {
            timeconst,
            dampratio,
            dmin,
            dmax,
            width,
            ..MujocoSoftLimits::default()
        })
    }

    /// Duration of one environment step (s).
    pub fn env_dt(&self) -> f32 {
        self.dt * self.substeps as f32
    }
}

/// Inserts maze walls into any Rapier sets, as axis-aligned cuboids on one new fixed body:
/// in [`WALL_GROUP`] (the group the lidar sees), colliding only with colliders that are
/// members of [`super::ROBOT_GROUP`] (as robots here are, and Rapier's default groups), with
/// `friction` combined by maximum (MuJoCo's rule), restitution 0 and `contact_skin` (m).
/// Returns the wall colliders in `walls` order.
pub fn insert_walls(
    bodies: &mut RigidBodySet,
    colliders: &mut ColliderSet,
    walls: &[WallBox],
    friction: f32,
    contact_skin: f32,
) -> Vec<ColliderHandle> {
    let body = bodies.insert(RigidBodyBuilder::fixed());
    walls
        .iter()
        .map(|w| {
            let [hx, hy, hz] = w.half_extents;
            let collider = ColliderBuilder::cuboid(hx, hy, hz)
                .translation(Vector::from(w.center))
                .friction(friction)
                .friction_combine_rule(CoefficientCombineRule::Max)
                .restitution(0.0)
                .contact_skin(contact_skin)
                .collision_groups(scenery_groups(WALL_GROUP));
            colliders.insert_with_parent(collider, body, bodies)
        })
        .collect()
}

/// The Rapier state that a snapshot restores (everything but the stateless pipelines).
#[derive(Clone, Serialize, Deserialize)]
pub struct WorldSnapshot {
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    ccd_solver: CCDSolver,
}

/// A physics world. All Rapier state is public in [`World::physics`] so embedding code
/// can add its own bodies, query it, or render it.
pub struct World {
    /// The Rapier world (bodies, colliders, joints, pipelines).
    pub physics: PhysicsWorld,
    config: SimConfig,
}

impl World {
    /// An empty world (no floor) with `config`'s timing and contact softness. `config` is
    /// taken as valid ([`SimConfig::validate`]); without the `rapier-patch` feature, one
    /// that asks for the patched Rapier's settings panics (validation refuses it first).
    pub fn new(config: &SimConfig) -> Self {
        let mut physics = PhysicsWorld {
            gravity: Vector::new(0.0, 0.0, -9.81),
            ..PhysicsWorld::default()
        };
        let p = &mut physics.integration_parameters;
        p.dt = config.dt;
        p.num_solver_iterations = config.solver_iterations.max(1);
        #[cfg(feature = "rapier-patch")]
        {
            p.multibody_mass_matrix_per_step = config.mass_matrix_per_step;
            p.multibody_limits_mujoco = config.limit_law();
        }
        #[cfg(not(feature = "rapier-patch"))]
        if let Err(e) = config.check_rapier() {
            panic!("an unvalidated physics setting: {e}");
        }
        p.contact_softness =
            SpringCoefficients::new(config.contact_frequency, config.contact_damping_ratio);
        // Against fixed bodies (floor, walls) too: MuJoCo has one softness for every contact.
        p.static_contact_softness = p.contact_softness;
        Self {
            physics,
            config: config.clone(),
        }
    }

    /// The timing and contact settings this world was built with.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// Adds the floor: the half-space z ≤ 0 (infinite, so a fast robot never runs off an
    /// edge), with friction `friction` combined by maximum (MuJoCo's rule).
    pub fn add_floor(&mut self, friction: f32) -> ColliderHandle {
        let body = self.physics.insert_body(RigidBodyBuilder::fixed());
        let collider = ColliderBuilder::halfspace(nalgebra::Unit::new_unchecked(Vector::Z))
            .friction(friction)
            .friction_combine_rule(CoefficientCombineRule::Max)
            .restitution(0.0)
            .contact_skin(self.config.contact_skin)
            .collision_groups(scenery_groups(FLOOR_GROUP));
        self.physics.insert_collider(collider, Some(body))
    }

    /// Adds maze walls (see [`insert_walls`]) with this world's contact skin.
    pub fn add_walls(&mut self, walls: &[WallBox], friction: f32) -> Vec<ColliderHandle> {
        let p = &mut self.physics;
        insert_walls(
            &mut p.bodies,
            &mut p.colliders,
            walls,
            friction,
            self.config.contact_skin,
        )
    }

    /// One physics step of `dt`: `apply` adds user forces and torques, the world steps,
    /// then every user force and torque is cleared (Rapier keeps them otherwise).
    pub fn step_with(&mut self, apply: impl FnOnce(&mut RigidBodySet)) {
        apply(&mut self.physics.bodies);
        self.physics.step();
        for (_, body) in self.physics.bodies.iter_mut() {
            if body.is_dynamic() {
                body.reset_forces(false);
                body.reset_torques(false);
            }
        }
    }

    /// Runs collision detection only, so queries and contacts see bodies that were
    /// teleported (after a reset) without advancing time.
    pub fn refresh_collisions(&mut self) {
        self.physics.detect_collisions(&(), &());
    }

    /// Whether every dynamic body has a finite pose and velocity and none was quarantined
    /// by Rapier for going non-finite.
    pub fn is_finite(&self) -> bool {
        let q = self.physics.quarantine();
        q.bodies().is_empty()
            && self.physics.bodies.iter().all(|(_, b)| {
                !b.is_dynamic()
                    || (b.translation().is_finite()
                        && b.rotation().is_finite()
                        && b.linvel().is_finite()
                        && b.angvel().is_finite())
            })
    }

    /// Captures the whole physical state.
    pub fn snapshot(&self) -> WorldSnapshot {
        let p = &self.physics;
        WorldSnapshot {
            islands: p.islands.clone(),
            broad_phase: p.broad_phase.clone(),
            narrow_phase: p.narrow_phase.clone(),
            bodies: p.bodies.clone(),
            colliders: p.colliders.clone(),
            impulse_joints: p.impulse_joints.clone(),
            multibody_joints: p.multibody_joints.clone(),
            ccd_solver: p.ccd_solver.clone(),
        }
    }

    /// Restores a state captured by [`World::snapshot`] of this world (reusing buffers).
    pub fn restore(&mut self, s: &WorldSnapshot) {
        let p = &mut self.physics;
        p.islands.clone_from(&s.islands);
        p.broad_phase.clone_from(&s.broad_phase);
        p.narrow_phase.clone_from(&s.narrow_phase);
        p.bodies.clone_from(&s.bodies);
        p.colliders.clone_from(&s.colliders);
        p.impulse_joints.clone_from(&s.impulse_joints);
        p.multibody_joints.clone_from(&s.multibody_joints);
        p.ccd_solver.clone_from(&s.ccd_solver);
    }
}
