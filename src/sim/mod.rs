//! The physics world: Rapier stepping with joint torques, the floor and maze walls,
//! lidar ray casts, per-body contact forces, touch sensors, planar bodies and snapshots
//! for cheap resets.
//!
//! Frames and units: world frame, Z up, SI units (m, kg, s, N, N·m). Nothing here knows
//! about learning; environments (`crate::env`) drive it.

pub mod contact;
pub mod lidar;
pub mod physics;
pub mod planar;
pub mod sketch;
pub mod touch;
pub mod world;

pub use contact::{for_each_normal_force, BodyContactForces, ContactForces};
pub use lidar::{Lidar, LidarConfig, RayFrame};
pub use physics::PhysicsError;
pub use planar::{insert_fixed_cuboid, insert_halfspace, insert_planar_box, Surface};
pub use sketch::{body_shapes, scene, Part, Shape};
pub use touch::{read_touch, TouchSensor};
pub use world::{insert_walls, SimConfig, World, WorldSnapshot};

use rapier3d::prelude::{Group, InteractionGroups, InteractionTestMode};

/// Collision group of robot links. Robot links touch the floor and walls, never each
/// other (MuJoCo's ant: contype 1, conaffinity 0).
pub const ROBOT_GROUP: Group = Group::GROUP_1;
/// Collision group of the floor half-space.
pub const FLOOR_GROUP: Group = Group::GROUP_2;
/// Collision group of maze walls; the lidar sees only this group.
pub const WALL_GROUP: Group = Group::GROUP_3;

/// Interaction groups for robot colliders: members of [`ROBOT_GROUP`], colliding with
/// the floor and the walls.
pub const fn robot_groups() -> InteractionGroups {
    InteractionGroups::new(
        ROBOT_GROUP,
        FLOOR_GROUP.union(WALL_GROUP),
        InteractionTestMode::And,
    )
}

/// Interaction groups for static scenery (floor or walls) of group `member`: it
/// collides with robots only.
pub const fn scenery_groups(member: Group) -> InteractionGroups {
    InteractionGroups::new(member, ROBOT_GROUP, InteractionTestMode::And)
}
