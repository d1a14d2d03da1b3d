//! The outline of the free space: a simple rectilinear polygon around the corridor chain.

use super::direction::Direction;
use super::geometry::{add, cross, scale, sub};

/// The outline of the chain `waypoints` with segment directions `directions` and half
/// corridor width `h` (m). It is the clockwise polygon L_0..L_n, R_n..R_0 where, with n_i the
/// left normal of segment i, L_0 = p_0 − h·d_0 + h·n_0, L_i = p_i + h·(n_{i−1} + n_i),
/// L_n = p_n + h·d_{n−1} + h·n_{n−1}, and R is the same with −n.
pub(crate) fn outline(waypoints: &[[f32; 2]], directions: &[Direction], h: f32) -> Vec<[f32; 2]> {
    let n = directions.len();
    let side = |sign: f32| {
        (0..=n).map(move |i| {
            let p = waypoints[i];
            let normal = |k: usize| scale(sign * h, directions[k].left().unit());
            if i == 0 {
                add(sub(p, scale(h, directions[0].unit())), normal(0))
            } else if i == n {
                add(add(p, scale(h, directions[n - 1].unit())), normal(n - 1))
            } else {
                add(add(p, normal(i - 1)), normal(i))
            }
        })
    };
    let mut polygon: Vec<[f32; 2]> = side(1.0).collect();
    polygon.extend(side(-1.0).rev());
    polygon
}

/// Whether vertex `k` of the clockwise polygon `outline` is convex (a right turn, 90°
/// inside); otherwise it is reflex (270° inside), an inner corner of a turn.
pub(crate) fn is_convex(outline: &[[f32; 2]], k: usize) -> bool {
    let m = outline.len();
    let incoming = sub(outline[k], outline[(k + m - 1) % m]);
    let outgoing = sub(outline[(k + 1) % m], outline[k]);
    cross(incoming, outgoing) < 0.0
}

/// The edges of the closed polygon `outline`, each as (start, end).
pub(crate) fn edges(outline: &[[f32; 2]]) -> impl Iterator<Item = ([f32; 2], [f32; 2])> + '_ {
    let m = outline.len();
    (0..m).map(move |k| (outline[k], outline[(k + 1) % m]))
}
