//! A world's colliders as simple shapes in the world frame, for pictures
//! (`crate::render`): balls, capsules, boxes and half-spaces, each marked as moving or
//! fixed scenery.

use rapier3d::prelude::{Collider, Pose};

/// One collider's shape and pose in the world frame (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// A sphere.
    Ball {
        /// Centre (m).
        center: [f32; 3],
        /// Radius (m).
        radius: f32,
    },
    /// A capsule: the points within `radius` of the segment `a`-`b`.
    Capsule {
        /// One end of the axis (m).
        a: [f32; 3],
        /// The other end (m).
        b: [f32; 3],
        /// Radius (m).
        radius: f32,
    },
    /// A box.
    Cuboid {
        /// Its eight corners (m), in the order (±x, ±y, ±z) of the box frame with x slowest.
        corners: [[f32; 3]; 8],
    },
    /// The half-space behind a plane (a floor, a slope).
    HalfSpace {
        /// A point of the plane (m).
        point: [f32; 3],
        /// The plane's outward unit normal.
        normal: [f32; 3],
    },
}

/// A collider of a scene: its shape and whether its body is fixed (floor, walls) or moves
/// (robot links, free boxes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Part {
    /// Shape and pose, world frame.
    pub shape: Shape,
    /// Whether the body is fixed scenery.
    pub fixed: bool,
}

/// The shapes of every collider attached to a dynamic body (robot links, free boxes; not
/// the floor or walls).
pub fn body_shapes(world: &super::World) -> Vec<Shape> {
    scene(world)
        .into_iter()
        .filter(|p| !p.fixed)
        .map(|p| p.shape)
        .collect()
}

/// Every collider of the world that has a body, fixed or moving. Colliders of other shape
/// types than ball, capsule, cuboid and half-space are left out.
pub fn scene(world: &super::World) -> Vec<Part> {
    let p = &world.physics;
    p.colliders
        .iter()
        .filter_map(|(_, c)| {
            let body = p.bodies.get(c.parent()?)?;
            // From the body, so a state just set (before a physics step) is drawn as set.
            let pose = *body.position() * c.position_wrt_parent().copied().unwrap_or_default();
            Some(Part {
                shape: shape_at(c, &pose)?,
                fixed: !body.is_dynamic(),
            })
        })
        .collect()
}

fn shape_at(c: &Collider, pose: &Pose) -> Option<Shape> {
    let arr = |v: rapier3d::math::Vector| [v.x, v.y, v.z];
    let shape = c.shape();
    if let Some(ball) = shape.as_ball() {
        return Some(Shape::Ball {
            center: arr(pose.translation),
            radius: ball.radius,
        });
    }
    if let Some(cap) = shape.as_capsule() {
        return Some(Shape::Capsule {
            a: arr(pose.transform_point(cap.segment.a)),
            b: arr(pose.transform_point(cap.segment.b)),
            radius: cap.radius,
        });
    }
    if let Some(half) = shape.as_halfspace() {
        return Some(Shape::HalfSpace {
            point: arr(pose.translation),
            normal: arr(pose.rotation * half.normal),
        });
    }
    let h = shape.as_cuboid()?.half_extents;
    let mut corners = [[0.0; 3]; 8];
    for (i, corner) in corners.iter_mut().enumerate() {
        let sign = |bit: usize| if i & bit != 0 { 1.0 } else { -1.0 };
        let local = rapier3d::math::Vector::new(sign(4) * h.x, sign(2) * h.y, sign(1) * h.z);
        *corner = arr(pose.transform_point(local));
    }
    Some(Shape::Cuboid { corners })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{SimConfig, World};
    use rapier3d::prelude::{ColliderBuilder, RigidBodyBuilder};

    #[test]
    fn shapes_are_in_the_world_frame_and_fixed_bodies_are_marked() {
        let mut w = World::new(&SimConfig::default());
        w.add_floor(1.0);
        let p = &mut w.physics;
        let body = p.insert_body(
            RigidBodyBuilder::dynamic().translation(rapier3d::math::Vector::new(1.0, 2.0, 3.0)),
        );
        p.insert_collider(
            ColliderBuilder::capsule_from_endpoints(
                rapier3d::math::Vector::ZERO,
                rapier3d::math::Vector::new(0.5, 0.0, 0.0),
                0.1,
            ),
            Some(body),
        );
        p.insert_collider(ColliderBuilder::ball(0.25), Some(body));
        let shapes = body_shapes(&w);
        assert_eq!(shapes.len(), 2, "the floor is left out: {shapes:?}");
        assert!(shapes.contains(&Shape::Ball {
            center: [1.0, 2.0, 3.0],
            radius: 0.25
        }));
        let Some(Shape::Capsule { a, b, radius }) = shapes
            .iter()
            .copied()
            .find(|s| matches!(s, Shape::Capsule { .. }))
        else {
            panic!("no capsule in {shapes:?}")
        };
        assert_eq!((a, b, radius), ([1.0, 2.0, 3.0], [1.5, 2.0, 3.0], 0.1));
        let fixed: Vec<Part> = scene(&w).into_iter().filter(|p| p.fixed).collect();
        assert_eq!(fixed.len(), 1, "{fixed:?}");
        let Shape::HalfSpace { point, normal } = fixed[0].shape else {
            panic!("the floor is not a half-space: {fixed:?}")
        };
        assert_eq!(normal, [0.0, 0.0, 1.0]);
        assert_eq!(point[2], 0.0);
    }
}
