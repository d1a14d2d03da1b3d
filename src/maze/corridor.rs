//! Corridors (the free space of each segment) and regions of specialization (the paper's
//! model-primitive regions, which split the free space without overlap).

use super::direction::Direction;
use super::geometry::{add, scale, sub, Rect};

/// The free space of one segment of the chain: the rectangle from `from − h·d` to
/// `to + h·d` along the segment's direction `d` and ±h across it (h = corridor width / 2).
/// Neighbouring corridors overlap in the turn square around their shared waypoint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Corridor {
    /// The segment's first waypoint (m).
    pub from: [f32; 2],
    /// The segment's last waypoint (m).
    pub to: [f32; 2],
    /// Direction from `from` to `to`.
    pub direction: Direction,
    /// The corridor's free space (m).
    pub rect: Rect,
}

/// A region of specialization: the part of corridor i from `p_i − h·d_i` to
/// `p_{i+1} − h·d_i` (the last region runs to the end of its corridor), so every turn square
/// belongs to the outgoing corridor and the regions tile the free space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Region {
    /// Direction of the corridor; its [`Direction::index`] is the region's label.
    pub direction: Direction,
    /// The region (m).
    pub rect: Rect,
}

/// The rectangle reaching `back` behind `from` and `ahead` beyond `to` along `d`, and the
/// half-width `h` across it.
fn span(from: [f32; 2], to: [f32; 2], d: Direction, back: f32, ahead: f32, h: f32) -> Rect {
    let (u, n) = (d.unit(), d.left().unit());
    Rect::spanning(
        add(sub(from, scale(back, u)), scale(h, n)),
        sub(add(to, scale(ahead, u)), scale(h, n)),
    )
}

/// The corridors of the chain `waypoints` with segment directions `directions` and half
/// corridor width `h` (m).
pub(crate) fn corridors(waypoints: &[[f32; 2]], directions: &[Direction], h: f32) -> Vec<Corridor> {
    waypoints
        .windows(2)
        .zip(directions)
        .map(|(pair, &direction)| Corridor {
            from: pair[0],
            to: pair[1],
            direction,
            rect: span(pair[0], pair[1], direction, h, h, h),
        })
        .collect()
}

/// The regions of specialization of `corridors`, with half corridor width `h` (m).
pub(crate) fn regions(corridors: &[Corridor], h: f32) -> Vec<Region> {
    let last = corridors.len().saturating_sub(1);
    corridors
        .iter()
        .enumerate()
        .map(|(i, c)| Region {
            direction: c.direction,
            rect: span(
                c.from,
                c.to,
                c.direction,
                h,
                if i == last { h } else { -h },
                h,
            ),
        })
        .collect()
}

/// The turn square around an interior waypoint `p`: side `2h` (m), where the incoming and
/// outgoing corridors overlap.
pub(crate) fn turn_square(p: [f32; 2], h: f32) -> Rect {
    Rect::spanning(sub(p, [h, h]), add(p, [h, h]))
}
