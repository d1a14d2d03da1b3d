//! Touch sensors (MuJoCo's `touch`): the sum of the normal contact forces on one body whose
//! contact points fall inside a box site fixed to that body.

use rapier3d::prelude::*;

use super::contact::for_each_normal_force;
use super::World;

/// A box site on a body; it reads the normal contact forces inside the box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TouchSensor {
    /// The body carrying the site.
    pub body: RigidBodyHandle,
    /// The site box's pose in the body frame.
    pub site: Pose,
    /// Half-extents of the site box (m).
    pub half_extents: Vector,
}

impl TouchSensor {
    /// Whether `point` (m, world) lies inside the site box when the body is at `body_pose`.
    pub fn contains(&self, body_pose: &Pose, point: Vector) -> bool {
        let local = (*body_pose * self.site).inverse_transform_point(point);
        local.abs().cmple(self.half_extents).all()
    }
}

/// Writes into `out` (one entry per sensor) the sum of the magnitudes of the normal contact
/// forces (N) of the world's last physics step that act on each sensor's body at points
/// inside its site box.
pub fn read_touch(world: &World, sensors: &[TouchSensor], out: &mut [f32]) {
    assert_eq!(out.len(), sensors.len(), "one output per sensor");
    out.fill(0.0);
    let p = &world.physics;
    let parent = |c: ColliderHandle| p.colliders.get(c).and_then(|c| c.parent());
    for_each_normal_force(world, |c1, c2, at, force| {
        let (b1, b2) = (parent(c1), parent(c2));
        for (sensor, out) in sensors.iter().zip(out.iter_mut()) {
            if b1 == Some(sensor.body) || b2 == Some(sensor.body) {
                let pose = p.bodies[sensor.body].position();
                if sensor.contains(pose, at) {
                    *out += force.length();
                }
            }
        }
    });
}
