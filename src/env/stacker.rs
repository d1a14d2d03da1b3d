//! The stacker world: dm_control's stacker arm (robots/stacker.urdf) with two boxes in this
//! project's arena, stepped with joint torques. This is the physical half of
//! [`super::PickPlace`] (no reward, no task).
//!
//! Everything moves in the world x-z plane (y = 0): the arm's hinges turn about −y and
//! the boxes slide in x and z and turn about +y. Positions below are `[x, z]` (m, world).
//!
//! The arena (the authors' modified task is unpublished, so this layout is the project's):
//!
//! | part | where |
//! |---|---|
//! | arm root hinge | (0, 0.4) |
//! | floor (table) | half-space z ≤ 0 |
//! | dm_control's slopes | half-spaces x + z ≥ −0.4 and z − x ≥ −0.4 (45°, from x = ±0.4) |
//! | the stack: two short walls | cuboids 0.01 thick, 0.055 tall, centred at x = −0.03 and x = −0.31 |
//! | target slots (between the walls) | x = −0.11 (slot 0), x = −0.23 (slot 1) |
//! | box starts (other side) | box 0 at x = 0.11, box 1 at x = 0.23, on the table |
//!
//! A target is a slot and a level: level 0 on the table (box centre z = 0.022), level 1 on
//! top of the other box (z = 0.066). Every start and target is within the hand-down reach of
//! the arm (the grasp site reaches |x| ≤ 0.32 m at table height) with at least 0.09 m to
//! spare; the walls are lower than a carried box's bottom at the carry height (3 box sizes
//! above a table target), and their faces are 0.075 m from each slot centre, so the open
//! gripper (0.048 m half-span) goes down between them with 0.027 m to spare. Targets are marks, not colliders.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d::prelude::*;

use super::EnvStateError;
use crate::robot::{self, stacker, RobotHandles};
use crate::sim::{
    insert_fixed_cuboid, insert_halfspace, insert_planar_box, read_touch, SimConfig, Surface,
    TouchSensor, World, WorldSnapshot,
};

/// Box half-size (m): dm_control's 4.4 cm cubes.
pub const BOX_HALF: f32 = 0.022;
/// Box mass (kg): density 1000.
pub const BOX_MASS: f32 = 0.085184;
/// Number of boxes.
pub const NUM_BOXES: usize = 2;
/// Target slot centres x (m).
pub const SLOT_X: [f32; 2] = [-0.11, -0.23];
/// Centres x of the two short walls of the stack (m).
pub const WALL_X: [f32; 2] = [-0.03, -0.31];
/// Height of the stack's walls (m).
pub const WALL_HEIGHT: f32 = 0.055;
/// Half-thickness of the stack's walls along x (m).
pub const WALL_HALF_THICKNESS: f32 = 0.005;
/// Box start centres x (m), on the table.
pub const BOX_START_X: [f32; NUM_BOXES] = [0.11, 0.23];

/// Centre `[x, z]` (m) of the target at `slot` and `level` (0: on the table, 1: on top of
/// the other box).
pub fn target_position(slot: usize, level: usize) -> [f32; 2] {
    [SLOT_X[slot], BOX_HALF * (2 * level + 1) as f32]
}

/// A planar box's state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BoxState {
    /// Centre `[x, z]` (m, world).
    pub position: [f32; 2],
    /// Rotation about +y (rad).
    pub angle: f32,
    /// Centre velocity `[vx, vz]` (m/s).
    pub velocity: [f32; 2],
    /// Angular velocity about +y (rad/s).
    pub angular_velocity: f32,
}

/// The generalized state of the stacker world.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StackerState {
    /// Joint angles (rad) in [`stacker::JOINTS`] order.
    pub q: [f32; 8],
    /// Joint rates (rad/s) in [`stacker::JOINTS`] order.
    pub qd: [f32; 8],
    /// The boxes.
    pub boxes: [BoxState; NUM_BOXES],
}

/// The arm, the boxes and the arena.
pub struct Stacker {
    world: World,
    robot: RobotHandles,
    boxes: [RigidBodyHandle; NUM_BOXES],
    hand: RigidBodyHandle,
    tips: [RigidBodyHandle; 2],
    sensors: [TouchSensor; 5],
    touch: [f32; 5],
    initial: WorldSnapshot,
    start: StackerState,
    substeps: usize,
}

impl Stacker {
    /// Builds the world with the arm upright (every joint 0) and the boxes resting at their
    /// starts.
    pub fn new(sim: &SimConfig) -> Self {
        let mut world = World::new(sim);
        let surface = Surface {
            friction: stacker::FRICTION,
            contact_skin: sim.contact_skin,
            groups: InteractionGroups::all(),
        };
        let p = &mut world.physics;
        let (b, c, j) = (&mut p.bodies, &mut p.colliders, &mut p.impulse_joints);
        insert_halfspace(b, c, Vector::ZERO, Vector::Z, &surface);
        for side in [-1.0f32, 1.0] {
            let at = Vector::new(0.4 * side, 0.0, 0.0);
            insert_halfspace(b, c, at, Vector::new(-side, 0.0, 1.0), &surface);
        }
        for x in WALL_X {
            let center = Vector::new(x, 0.0, WALL_HEIGHT / 2.0);
            let half = Vector::new(WALL_HALF_THICKNESS, 0.05, WALL_HEIGHT / 2.0);
            insert_fixed_cuboid(b, c, center, half, &surface);
        }
        let boxes = BOX_START_X.map(|x| {
            let center = Vector::new(x, 0.0, BOX_HALF);
            insert_planar_box(b, c, j, center, BOX_HALF, BOX_MASS, &surface)
        });
        let model = stacker::model().expect("the compiled-in stacker files are valid");
        let options = stacker::insert_options(InteractionGroups::all(), sim.contact_skin);
        let robot = robot::insert(
            &model,
            &mut p.bodies,
            &mut p.colliders,
            &mut p.multibody_joints,
            &options,
        )
        .expect("the shipped stacker inserts");
        let body = |link: &str| robot.body(link).expect("a stacker link").handle;
        let (hand, tips) = (body("hand"), [body("thumbtip"), body("fingertip")]);
        let sensors = stacker::TOUCH_SITES.map(|s| TouchSensor {
            body: body(s.link),
            site: Pose::from_parts(Vector::from(s.center), Rotation::from_rotation_y(s.angle_y)),
            half_extents: Vector::from(s.half_extents),
        });
        let start = StackerState {
            boxes: BOX_START_X.map(|x| BoxState {
                position: [x, BOX_HALF],
                ..BoxState::default()
            }),
            ..StackerState::default()
        };
        let initial = world.snapshot();
        let mut s = Self {
            world,
            robot,
            boxes,
            hand,
            tips,
            sensors,
            touch: [0.0; 5],
            initial,
            start,
            substeps: sim.substeps,
        };
        s.set_state(&s.start.clone());
        s.initial = s.world.snapshot();
        s
    }

    /// The Rapier world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Mutable access to the world, e.g. to push a box in a test.
    pub fn world_mut(&mut self) -> &mut World {
        &mut self.world
    }

    /// The arm's Rapier handles.
    pub fn robot(&self) -> &RobotHandles {
        &self.robot
    }

    /// The boxes' rigid bodies.
    pub fn box_bodies(&self) -> &[RigidBodyHandle; NUM_BOXES] {
        &self.boxes
    }

    /// The start state: arm upright, boxes resting at [`BOX_START_X`].
    pub fn start_state(&self) -> &StackerState {
        &self.start
    }

    /// Restores the start state, then adds noise drawn from `seed`: U(±`joint_noise`) rad on
    /// the four arm joints and U(±`box_noise`) m on each box's x. Zero noise gives the start.
    pub fn reset(&mut self, seed: u64, joint_noise: f32, box_noise: f32) {
        self.world.restore(&self.initial);
        self.touch = [0.0; 5];
        if joint_noise == 0.0 && box_noise == 0.0 {
            self.world.refresh_collisions();
            return;
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut state = self.start.clone();
        for q in &mut state.q[..4] {
            *q += joint_noise * rng.random_range(-1.0f32..=1.0);
        }
        for b in &mut state.boxes {
            b.position[0] += box_noise * rng.random_range(-1.0f32..=1.0);
        }
        self.set_state(&state);
    }

    /// Teleports the boxes to `positions` (`[x, z]`, m; upright, at rest), lets the world
    /// settle for `settle_steps` control steps with no torque, then puts the arm back in
    /// the joint state it had (the boxes keep their settled state). Used to start an
    /// episode with boxes already resting at targets.
    pub fn place_boxes(&mut self, positions: &[[f32; 2]; NUM_BOXES], settle_steps: usize) {
        let mut state = self.state();
        let arm = (state.q, state.qd);
        for (b, &p) in state.boxes.iter_mut().zip(positions) {
            *b = BoxState {
                position: p,
                ..BoxState::default()
            };
        }
        self.set_state(&state);
        for _ in 0..settle_steps {
            self.step(&[0.0; 5]);
        }
        let mut settled = self.state();
        (settled.q, settled.qd) = arm;
        self.set_state(&settled);
        self.touch = [0.0; 5];
    }

    /// Teleports the world to `state`; the finger is set to the thumb's angle (the
    /// coupling), whatever `state.q` holds for it.
    pub fn set_state(&mut self, state: &StackerState) {
        let (mut q, mut qd) = (state.q, state.qd);
        let (thumb, finger) = (4, 6);
        q[finger] = q[thumb];
        qd[finger] = qd[thumb];
        let p = &mut self.world.physics;
        self.robot.set_state(
            &mut p.bodies,
            &mut p.multibody_joints,
            Pose::IDENTITY,
            Vector::ZERO,
            Vector::ZERO,
            &q,
            &qd,
        );
        for (&h, b) in self.boxes.iter().zip(&state.boxes) {
            let body = &mut p.bodies[h];
            body.set_position(
                Pose::from_parts(
                    Vector::new(b.position[0], 0.0, b.position[1]),
                    Rotation::from_rotation_y(b.angle),
                ),
                true,
            );
            body.set_linvel(Vector::new(b.velocity[0], 0.0, b.velocity[1]), true);
            body.set_angvel(Vector::new(0.0, b.angular_velocity, 0.0), true);
        }
        self.world.refresh_collisions();
    }

    /// The current state.
    pub fn state(&self) -> StackerState {
        let p = &self.world.physics;
        let mut s = StackerState::default();
        self.robot.joint_positions(&p.multibody_joints, &mut s.q);
        self.robot.joint_velocities(&p.multibody_joints, &mut s.qd);
        s.boxes = self.boxes.map(|h| self.box_state(h));
        s
    }

    fn box_state(&self, h: RigidBodyHandle) -> BoxState {
        let b = &self.world.physics.bodies[h];
        let (t, r, v) = (b.translation(), b.rotation(), b.linvel());
        BoxState {
            position: [t.x, t.z],
            angle: 2.0 * r.y.atan2(r.w),
            velocity: [v.x, v.z],
            angular_velocity: b.angvel().y,
        }
    }

    /// Box `i`'s centre `[x, z]` (m).
    pub fn box_position(&self, i: usize) -> [f32; 2] {
        xz(self.world.physics.bodies[self.boxes[i]].translation())
    }

    /// The hand: its origin (the wrist) `[x, z]` (m) and its angle (rad, about −y from +z:
    /// the sum of the four arm joint angles; π points the hand straight down).
    pub fn hand_pose(&self) -> ([f32; 2], f32) {
        let hand = self.world.physics.bodies[self.hand].position();
        let up = hand.rotation * Vector::Z;
        (xz(hand.translation), (-up.x).atan2(up.z))
    }

    /// A point on the hand's z axis, `offset` (m) from the wrist, `[x, z]` (m).
    fn hand_point(&self, offset: f32) -> [f32; 2] {
        let hand = self.world.physics.bodies[self.hand].position();
        xz(hand.transform_point(Vector::new(0.0, 0.0, offset)))
    }

    /// The grasp site `[x, z]` (m).
    pub fn grasp_site(&self) -> [f32; 2] {
        self.hand_point(stacker::GRASP_SITE)
    }

    /// The pinch site `[x, z]` (m).
    pub fn pinch_site(&self) -> [f32; 2] {
        self.hand_point(stacker::PINCH_SITE)
    }

    /// The thumbtip and fingertip body origins (their hinges) `[x, z]` (m).
    pub fn tip_positions(&self) -> [[f32; 2]; 2] {
        self.tips
            .map(|h| xz(self.world.physics.bodies[h].translation()))
    }

    /// The five touch sensors (N, sums of normal forces) of the last physics step, in
    /// [`stacker::TOUCH_SITES`] order.
    pub fn touch(&self) -> &[f32; 5] {
        &self.touch
    }

    /// One control step: torques gear × clip(u, −1, 1) (u: root, shoulder, elbow, wrist,
    /// grasp) held for `substeps` physics steps; then the touch sensors are read.
    pub fn step(&mut self, action: &[f32]) {
        for _ in 0..self.substeps {
            let robot = &self.robot;
            self.world
                .step_with(|bodies| robot.apply_joint_torques(bodies, action));
        }
        read_touch(&self.world, &self.sensors, &mut self.touch);
    }

    /// Whether the simulation state is finite.
    pub fn is_finite(&self) -> bool {
        self.world.is_finite()
    }

    /// The physical state (the whole Rapier world and the touch readings).
    pub fn save_state(&self) -> Vec<u8> {
        postcard::to_stdvec(&(self.world.snapshot(), self.touch)).expect("the world serializes")
    }

    /// Restores a state from [`Stacker::save_state`] of a world built the same way.
    pub fn load_state(&mut self, bytes: &[u8]) -> Result<(), EnvStateError> {
        let (snapshot, touch): (WorldSnapshot, [f32; 5]) = postcard::from_bytes(bytes)
            .map_err(|e| EnvStateError(format!("stacker world: {e}")))?;
        self.world.restore(&snapshot);
        self.touch = touch;
        Ok(())
    }
}

fn xz(v: Vector) -> [f32; 2] {
    [v.x, v.z]
}
