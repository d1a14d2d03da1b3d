//! Bodies for planar worlds (everything moves in the world x-z plane, as dm_control's
//! stacker): tilted half-spaces and boxes locked to the plane.

use rapier3d::prelude::*;

/// Friction, contact skin and groups shared by the colliders of a planar world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surface {
    /// Friction coefficient, combined by maximum (MuJoCo's rule).
    pub friction: f32,
    /// Contact skin per collider (m).
    pub contact_skin: f32,
    /// Collision groups.
    pub groups: InteractionGroups,
}

impl Surface {
    fn apply(&self, collider: ColliderBuilder) -> ColliderBuilder {
        collider
            .friction(self.friction)
            .friction_combine_rule(CoefficientCombineRule::Max)
            .restitution(0.0)
            .contact_skin(self.contact_skin)
            .collision_groups(self.groups)
    }
}

/// Inserts, on a new fixed body, the solid half-space behind the plane through `point`
/// (m, world) with outward `normal` (world, normalized here).
pub fn insert_halfspace(
    bodies: &mut RigidBodySet,
    colliders: &mut ColliderSet,
    point: Vector,
    normal: Vector,
    surface: &Surface,
) -> ColliderHandle {
    let body = bodies.insert(RigidBodyBuilder::fixed().translation(point));
    let collider = ColliderBuilder::halfspace(nalgebra::Unit::new_unchecked(normal.normalize()));
    colliders.insert_with_parent(surface.apply(collider), body, bodies)
}

/// Inserts a fixed cuboid with `half_extents` (m) centred at `center` (m, world).
pub fn insert_fixed_cuboid(
    bodies: &mut RigidBodySet,
    colliders: &mut ColliderSet,
    center: Vector,
    half_extents: Vector,
    surface: &Surface,
) -> ColliderHandle {
    let body = bodies.insert(RigidBodyBuilder::fixed().translation(center));
    let collider = ColliderBuilder::cuboid(half_extents.x, half_extents.y, half_extents.z);
    colliders.insert_with_parent(surface.apply(collider), body, bodies)
}

/// Inserts a dynamic cube of half-size `half` (m) and `mass` (kg) centred at `center`
/// (m, world; y is ignored: the box lives at y = 0) that moves only in the x-z plane:
/// translations x and z, rotation about y (dm_control's slide x, slide z and hinge y
/// joints). It never sleeps.
///
/// The plane is held by an impulse joint to a fixed body that locks translation y and
/// rotations x and z. Rapier 0.36's locked axes (`enabled_translations`) would be simpler,
/// but a body with locked axes gets no contact friction at all (a box sliding at 0.5 m/s on
/// a μ = 0.7 floor never slows down), and they do not stop velocities set by the user.
pub fn insert_planar_box(
    bodies: &mut RigidBodySet,
    colliders: &mut ColliderSet,
    impulse_joints: &mut ImpulseJointSet,
    center: Vector,
    half: f32,
    mass: f32,
    surface: &Surface,
) -> RigidBodyHandle {
    let body = bodies.insert(
        RigidBodyBuilder::dynamic()
            .translation(Vector::new(center.x, 0.0, center.z))
            .can_sleep(false),
    );
    let collider = ColliderBuilder::cuboid(half, half, half).mass(mass);
    colliders.insert_with_parent(surface.apply(collider), body, bodies);
    let anchor = bodies.insert(RigidBodyBuilder::fixed());
    let plane = GenericJointBuilder::new(
        JointAxesMask::LIN_Y | JointAxesMask::ANG_X | JointAxesMask::ANG_Z,
    )
    .contacts_enabled(false)
    .build();
    impulse_joints.insert(anchor, body, plane, true);
    body
}
