//! The moving bodies of a world as simple shapes in the world frame, for pictures
//! (`crate::render`): every collider of a non-fixed body, as a ball, a capsule or a box.

use rapier3d::prelude::ColliderSet;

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
}

/// The shapes of every collider attached to a dynamic body (robot links, free boxes; not
/// the floor or walls). Colliders of other shape types are left out.
pub fn body_shapes(world: &super::World) -> Vec<Shape> {
    let p = &world.physics;
    shapes_of(&p.colliders, |c| {
        c.parent()
            .and_then(|h| p.bodies.get(h))
            .is_some_and(|b| b.is_dynamic())
    })
}

fn shapes_of(
    colliders: &ColliderSet,
    keep: impl Fn(&rapier3d::prelude::Collider) -> bool,
) -> Vec<Shape> {
    let arr = |v: rapier3d::math::Vector| [v.x, v.y, v.z];
    colliders
        .iter()
        .filter(|(_, c)| keep(c))
        .filter_map(|(_, c)| {
            let pose = c.position();
            let shape = c.shape();
            if let Some(ball) = shape.as_ball() {
                Some(Shape::Ball {
                    center: arr(pose.translation),
                    radius: ball.radius,
                })
            } else if let Some(cap) = shape.as_capsule() {
                Some(Shape::Capsule {
                    a: arr(pose.transform_point(cap.segment.a)),
                    b: arr(pose.transform_point(cap.segment.b)),
                    radius: cap.radius,
                })
            } else {
                shape.as_cuboid().map(|cub| {
                    let h = cub.half_extents;
                    let mut corners = [[0.0; 3]; 8];
                    for (i, corner) in corners.iter_mut().enumerate() {
                        let sign = |bit: usize| if i & bit != 0 { 1.0 } else { -1.0 };
                        let local = rapier3d::math::Vector::new(
                            sign(4) * h.x,
                            sign(2) * h.y,
                            sign(1) * h.z,
                        );
                        *corner = arr(pose.transform_point(local));
                    }
                    Shape::Cuboid { corners }
                })
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{SimConfig, World};
    use rapier3d::prelude::{ColliderBuilder, RigidBodyBuilder};

    #[test]
    fn shapes_are_in_the_world_frame_and_skip_fixed_bodies() {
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
    }
}
