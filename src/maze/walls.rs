//! Wall boxes around the outline of the free space.

use super::geometry::{add, scale, sub, Rect};
use super::outline::{edges, is_convex};

/// An axis-aligned wall box standing on the floor z = 0 (world frame, metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallBox {
    /// Centre [x, y, z] (m); z is half the wall height.
    pub center: [f32; 3],
    /// Half extents along x, y, z (m).
    pub half_extents: [f32; 3],
}

impl WallBox {
    /// The wall's footprint on the floor (m).
    pub fn footprint(&self) -> Rect {
        let [x, y, _] = self.center;
        let [hx, hy, _] = self.half_extents;
        Rect {
            min: [x - hx, y - hy],
            max: [x + hx, y + hy],
        }
    }
}

/// One wall per edge of the clockwise polygon `outline`: `thickness` thick on the outside of
/// the edge, `height` tall, extended by one thickness past each convex vertex so the outer
/// corners are closed (not at reflex vertices, where the next wall starts). Sizes in metres.
pub(crate) fn walls(outline: &[[f32; 2]], thickness: f32, height: f32) -> Vec<WallBox> {
    let m = outline.len();
    edges(outline)
        .enumerate()
        .map(|(k, (a, b))| {
            let along = sub(b, a);
            // Edges are axis-aligned; the unit vector is that of the dominant axis.
            let u = if along[0].abs() >= along[1].abs() {
                [along[0].signum(), 0.0]
            } else {
                [0.0, along[1].signum()]
            };
            // Clockwise polygon: the outside is on the left of every edge.
            let outward = [-u[1], u[0]];
            let extend = |vertex: usize| {
                if is_convex(outline, vertex) {
                    thickness
                } else {
                    0.0
                }
            };
            let start = sub(a, scale(extend(k), u));
            let end = add(
                add(b, scale(extend((k + 1) % m), u)),
                scale(thickness, outward),
            );
            let footprint = Rect::spanning(start, end);
            let [cx, cy] = footprint.center();
            let [sx, sy] = footprint.size();
            WallBox {
                center: [cx, cy, 0.5 * height],
                half_extents: [0.5 * sx, 0.5 * sy, 0.5 * height],
            }
        })
        .collect()
}
