//! Path distance to the goal: the geodesic distance inside the free space.
//!
//! A shortest path through a rectilinear corridor chain bends only at the reflex vertices of
//! the outline (the inner corners of the turns). The distance from every such corner to the
//! goal is computed once, by Dijkstra over the visibility graph of {corners, goal}; a query
//! is then the minimum over the nodes visible from the point of straight distance plus the
//! node's distance. Queries allocate nothing.

use super::corridor::Region;
use super::geometry::{add, norm, scale, segments_cross_properly, sub};
use super::outline::{edges, is_convex};

/// Precomputed distances from the path's bend points to the goal.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PathDistance {
    /// The reflex corners of the outline, then the goal (m).
    nodes: Vec<[f32; 2]>,
    /// Geodesic distance from each node to the goal (m).
    to_goal: Vec<f32>,
}

/// Whether the straight segment `a`–`b` lies in the free space (the union of `regions`,
/// bounded by `outline`): it crosses no outline edge properly and its midpoint is free.
fn visible(a: [f32; 2], b: [f32; 2], outline: &[[f32; 2]], regions: &[Region]) -> bool {
    let mid = scale(0.5, add(a, b));
    regions.iter().any(|r| r.rect.contains(mid))
        && !edges(outline).any(|(c, d)| segments_cross_properly(a, b, c, d))
}

impl PathDistance {
    /// Builds the visibility graph of the outline's reflex corners and `goal` (m) and runs
    /// Dijkstra from the goal.
    pub(crate) fn new(outline: &[[f32; 2]], regions: &[Region], goal: [f32; 2]) -> PathDistance {
        let mut nodes: Vec<[f32; 2]> = (0..outline.len())
            .filter(|&k| !is_convex(outline, k))
            .map(|k| outline[k])
            .collect();
        nodes.push(goal);
        let count = nodes.len();
        let mut to_goal = vec![f32::INFINITY; count];
        let mut done = vec![false; count];
        to_goal[count - 1] = 0.0;
        // Dense Dijkstra: a maze has few corners, so O(count²) visibility tests are cheap.
        while let Some(u) = (0..count)
            .filter(|&i| !done[i] && to_goal[i].is_finite())
            .min_by(|&i, &j| to_goal[i].total_cmp(&to_goal[j]))
        {
            done[u] = true;
            for v in 0..count {
                if !done[v] && visible(nodes[u], nodes[v], outline, regions) {
                    let through_u = to_goal[u] + norm(sub(nodes[u], nodes[v]));
                    to_goal[v] = to_goal[v].min(through_u);
                }
            }
        }
        PathDistance { nodes, to_goal }
    }

    /// Geodesic distance (m) from `p`, a point of the free space, to the goal.
    pub(crate) fn eval(&self, p: [f32; 2], outline: &[[f32; 2]], regions: &[Region]) -> f32 {
        let mut best = f32::INFINITY;
        for (&node, &rest) in self.nodes.iter().zip(&self.to_goal) {
            // Test visibility, the expensive part, only for a node that would improve.
            let candidate = norm(sub(p, node)) + rest;
            if candidate < best && visible(p, node, outline, regions) {
                best = candidate;
            }
        }
        best
    }
}
