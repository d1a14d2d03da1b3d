//! The ant in its physics world: MuJoCo's ant (robots/ant.urdf) on a floor, optionally
//! inside maze walls, stepped with joint torques. This is the physical half of
//! [`super::AntMaze`] (no reward, no task), also used to replay action files.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rapier3d::prelude::*;

use super::EnvStateError;
use crate::maze::WallBox;
use crate::robot::{self, InsertOptions, RobotHandles};
use crate::sim::{robot_groups, ContactForces, SimConfig, World, WorldSnapshot};

/// The ant's generalized state in MuJoCo's conventions.
#[derive(Clone, Debug, PartialEq)]
pub struct AntState {
    /// Torso centre (m, world).
    pub position: Vector,
    /// Torso orientation.
    pub rotation: Rotation,
    /// Torso linear velocity (m/s, world).
    pub linvel: Vector,
    /// Torso angular velocity (rad/s, world).
    pub angvel: Vector,
    /// Hinge angles (rad), qpos order (hip_1, ankle_1, ..., hip_4, ankle_4).
    pub q: [f32; 8],
    /// Hinge rates (rad/s), qpos order.
    pub qd: [f32; 8],
}

/// The ant, its floor and walls.
pub struct AntBody {
    world: World,
    robot: RobotHandles,
    contacts: ContactForces,
    initial: WorldSnapshot,
    start: AntState,
    substeps: usize,
    /// Whether start states are clamped into the joint limits (Rapier's stiff limits).
    clamp_start: bool,
}

impl AntBody {
    /// Builds the world: the ant standing at `start_xy` (torso at 0.75 m, hips at 0), on the
    /// floor, among `walls`. With `sim.mujoco_limits` the ankles start at 0 as MuJoCo's
    /// (outside their limits, which throw the legs down within 0.15 s); with Rapier's stiff
    /// limits, which would snap them, at their nearest limit.
    pub fn new(sim: &SimConfig, walls: &[WallBox], start_xy: [f32; 2]) -> Self {
        let mut world = World::new(sim);
        world.add_floor(sim.ground_friction);
        if !walls.is_empty() {
            world.add_walls(walls, sim.ground_friction);
        }
        let model = robot::ant::model().expect("the compiled-in ant files are valid");
        let options = InsertOptions {
            collision_groups: robot_groups(),
            contact_skin: sim.contact_skin,
            ..robot::ant::insert_options()
        };
        let p = &mut world.physics;
        let robot = robot::insert(
            &model,
            &mut p.bodies,
            &mut p.colliders,
            &mut p.multibody_joints,
            &options,
        )
        .expect("the shipped ant inserts");
        let mut q = [0.0; 8];
        let clamp_start = !sim.mujoco_limits;
        if clamp_start {
            robot.clamp_to_limits(&mut q);
        }
        let start = AntState {
            position: Vector::new(start_xy[0], start_xy[1], robot::ant::INITIAL_HEIGHT),
            rotation: Rotation::IDENTITY,
            linvel: Vector::ZERO,
            angvel: Vector::ZERO,
            q,
            qd: [0.0; 8],
        };
        let contacts = ContactForces::new(robot.bodies.iter().map(|b| b.handle).collect());
        let initial = world.snapshot();
        let mut body = Self {
            world,
            robot,
            contacts,
            initial,
            start,
            substeps: sim.substeps,
            clamp_start,
        };
        body.set_state(&body.start.clone());
        body.initial = body.world.snapshot();
        body
    }

    /// The Rapier world (bodies, colliders, the ant's multibody).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Mutable access to the world, e.g. to push the ant in a test.
    pub fn world_mut(&mut self) -> &mut World {
        &mut self.world
    }

    /// The ant's Rapier handles (bodies, joints, actuators).
    pub fn robot(&self) -> &RobotHandles {
        &self.robot
    }

    /// The noise-free start state.
    pub fn start_state(&self) -> &AntState {
        &self.start
    }

    /// Restores the start state, then adds Gymnasium Ant's reset noise drawn from `seed`
    /// (`noise` = 0.1: U(±noise) on the 15 qpos entries, torso position, quaternion
    /// (renormalized) and hinge angles (kept inside stiff limits); noise·N(0, 1) on the 14
    /// qvel entries, the angular part in the torso frame). `noise` 0 gives the start state.
    /// The recorded contact wrenches are cleared.
    pub fn reset(&mut self, seed: u64, noise: f32) {
        self.world.restore(&self.initial);
        // No contact has been measured in the new episode yet (the first observation
        // must not carry the last episode's).
        let untouched = vec![[0.0; 6]; self.contacts.wrenches().len()];
        self.contacts.set_wrenches(&untouched);
        if noise == 0.0 {
            self.world.refresh_collisions();
            return;
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut u = || rng.random_range(-noise..=noise);
        let s = &self.start;
        let position = s.position + Vector::new(u(), u(), u());
        let quat = Rotation::from_xyzw(
            s.rotation.x + u(),
            s.rotation.y + u(),
            s.rotation.z + u(),
            s.rotation.w + u(),
        );
        // MuJoCo's qpos order draws w first; the order of draws only has to be fixed.
        let rotation = quat.normalize();
        let mut q = s.q;
        q.iter_mut().for_each(|qi| *qi += u());
        if self.clamp_start {
            self.robot.clamp_to_limits(&mut q);
        }
        let mut n = || noise * rng.sample::<f32, _>(StandardNormal);
        let linvel = s.linvel + Vector::new(n(), n(), n());
        let angvel_local = Vector::new(n(), n(), n());
        let mut qd = s.qd;
        for v in &mut qd {
            *v += n();
        }
        self.set_state(&AntState {
            position,
            rotation,
            linvel,
            angvel: rotation * angvel_local,
            q,
            qd,
        });
    }

    /// Teleports the ant to `state` (velocities included).
    pub fn set_state(&mut self, state: &AntState) {
        let p = &mut self.world.physics;
        self.robot.set_state(
            &mut p.bodies,
            &mut p.multibody_joints,
            Pose::from_parts(state.position, state.rotation),
            state.linvel,
            state.angvel,
            &state.q,
            &state.qd,
        );
        self.world.refresh_collisions();
    }

    /// The current state.
    pub fn state(&self) -> AntState {
        let p = &self.world.physics;
        let torso = &p.bodies[self.robot.root];
        let mut q = [0.0; 8];
        let mut qd = [0.0; 8];
        self.robot.joint_positions(&p.multibody_joints, &mut q);
        self.robot.joint_velocities(&p.multibody_joints, &mut qd);
        AntState {
            position: torso.translation(),
            rotation: *torso.rotation(),
            linvel: torso.linvel(),
            angvel: torso.angvel(),
            q,
            qd,
        }
    }

    /// One environment step: the torques gear × clip(u, −1, 1) (u in action order:
    /// hip_4, ankle_4, hip_1, ankle_1, hip_2, ankle_2, hip_3, ankle_3) held for `substeps`
    /// physics steps; then the contact forces of the last physics step are recorded.
    pub fn step(&mut self, action: &[f32]) {
        for _ in 0..self.substeps {
            let robot = &self.robot;
            self.world
                .step_with(|bodies| robot.apply_joint_torques(bodies, action));
        }
        let com = self.center_of_mass();
        self.contacts.update(&self.world, com);
    }

    /// Whole-ant centre of mass (m, world).
    pub fn center_of_mass(&self) -> Vector {
        let bodies = &self.world.physics.bodies;
        let (mut m, mut c) = (0.0, Vector::ZERO);
        for b in &self.robot.bodies {
            let rb = &bodies[b.handle];
            m += rb.mass();
            c += rb.mass() * rb.center_of_mass();
        }
        c / m
    }

    /// Contact wrenches `[torque, force]` of each ant body (torso, then thigh and shin of
    /// legs 1..4, as `robot().bodies`) from the last physics step, torques about the
    /// whole-ant centre of mass (N·m, N, world).
    pub fn contact_forces(&self) -> &[[f32; 6]] {
        self.contacts.wrenches()
    }

    /// The physical state (the whole Rapier world and the last contact wrenches).
    pub fn save_state(&self) -> Vec<u8> {
        postcard::to_stdvec(&(self.world.snapshot(), self.contacts.wrenches()))
            .expect("the world serializes")
    }

    /// Restores a state from [`AntBody::save_state`] of an ant built the same way.
    pub fn load_state(&mut self, bytes: &[u8]) -> Result<(), EnvStateError> {
        let (snapshot, wrenches): (WorldSnapshot, Vec<[f32; 6]>) =
            postcard::from_bytes(bytes).map_err(|e| EnvStateError(format!("ant world: {e}")))?;
        if wrenches.len() != self.contacts.wrenches().len() {
            return Err(EnvStateError(format!(
                "ant world: {} contact wrenches, this ant has {} bodies",
                wrenches.len(),
                self.contacts.wrenches().len()
            )));
        }
        self.world.restore(&snapshot);
        self.contacts.set_wrenches(&wrenches);
        Ok(())
    }

    /// Whether the simulation state is finite.
    pub fn is_finite(&self) -> bool {
        self.world.is_finite()
    }
}
