//! Plane geometry shared by the maze code: axis-aligned rectangles, vector arithmetic and
//! segment crossing, all in `f32` metres in the floor plane (x east, y north).

/// Axis-aligned rectangle `[min, max]` in the floor plane (m); closed (its boundary belongs
/// to it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Lower-left corner (smallest x and y) (m).
    pub min: [f32; 2],
    /// Upper-right corner (largest x and y) (m).
    pub max: [f32; 2],
}

impl Rect {
    /// The smallest rectangle holding both points.
    pub fn spanning(a: [f32; 2], b: [f32; 2]) -> Rect {
        Rect {
            min: [a[0].min(b[0]), a[1].min(b[1])],
            max: [a[0].max(b[0]), a[1].max(b[1])],
        }
    }

    /// Whether `p` lies in the rectangle or on its boundary.
    pub fn contains(&self, p: [f32; 2]) -> bool {
        (0..2).all(|k| self.min[k] <= p[k] && p[k] <= self.max[k])
    }

    /// The point of the rectangle nearest to `p` (`p` itself when inside).
    pub fn clamp(&self, p: [f32; 2]) -> [f32; 2] {
        [
            p[0].clamp(self.min[0], self.max[0]),
            p[1].clamp(self.min[1], self.max[1]),
        ]
    }

    /// Euclidean distance from `p` to the rectangle (m); 0 inside.
    pub fn distance(&self, p: [f32; 2]) -> f32 {
        norm(sub(p, self.clamp(p)))
    }

    /// The axis-aligned gap between two rectangles (m): the larger of the gaps along x and
    /// along y, negative when they overlap. Unlike the Euclidean distance it also bounds
    /// how far a square wall corner reaches diagonally.
    pub fn gap(&self, other: &Rect) -> f32 {
        (0..2)
            .map(|k| (other.min[k] - self.max[k]).max(self.min[k] - other.max[k]))
            .fold(f32::NEG_INFINITY, f32::max)
    }

    /// The smallest rectangle holding both rectangles.
    pub fn union(&self, other: &Rect) -> Rect {
        Rect {
            min: [self.min[0].min(other.min[0]), self.min[1].min(other.min[1])],
            max: [self.max[0].max(other.max[0]), self.max[1].max(other.max[1])],
        }
    }

    /// Centre of the rectangle (m).
    pub fn center(&self) -> [f32; 2] {
        [
            0.5 * (self.min[0] + self.max[0]),
            0.5 * (self.min[1] + self.max[1]),
        ]
    }

    /// Size (width along x, height along y) (m).
    pub fn size(&self) -> [f32; 2] {
        [self.max[0] - self.min[0], self.max[1] - self.min[1]]
    }
}

pub(crate) fn add(a: [f32; 2], b: [f32; 2]) -> [f32; 2] {
    [a[0] + b[0], a[1] + b[1]]
}

pub(crate) fn sub(a: [f32; 2], b: [f32; 2]) -> [f32; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

pub(crate) fn scale(s: f32, a: [f32; 2]) -> [f32; 2] {
    [s * a[0], s * a[1]]
}

pub(crate) fn norm(a: [f32; 2]) -> f32 {
    a[0].hypot(a[1])
}

pub(crate) fn cross(a: [f32; 2], b: [f32; 2]) -> f32 {
    a[0] * b[1] - a[1] * b[0]
}

/// Whether segments `a`–`b` and `c`–`d` cross at a single point interior to both (touching
/// at an endpoint or running along each other is not a proper crossing).
pub(crate) fn segments_cross_properly(a: [f32; 2], b: [f32; 2], c: [f32; 2], d: [f32; 2]) -> bool {
    let strictly_opposite = |u: f32, v: f32| (u > 0.0 && v < 0.0) || (u < 0.0 && v > 0.0);
    let (ab, cd) = (sub(b, a), sub(d, c));
    strictly_opposite(cross(ab, sub(c, a)), cross(ab, sub(d, a)))
        && strictly_opposite(cross(cd, sub(a, c)), cross(cd, sub(b, c)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rect_queries() {
        let r = Rect::spanning([2.0, 1.0], [-1.0, 3.0]);
        assert_eq!(r.min, [-1.0, 1.0]);
        assert_eq!(r.max, [2.0, 3.0]);
        assert!(r.contains([2.0, 3.0]) && !r.contains([2.1, 3.0]));
        assert_eq!(r.clamp([5.0, 0.0]), [2.0, 1.0]);
        assert_eq!(r.distance([5.0, -3.0]), 5.0);
        assert_eq!(r.distance([0.0, 2.0]), 0.0);
        assert_eq!(r.center(), [0.5, 2.0]);
        assert_eq!(r.size(), [3.0, 2.0]);
        let u = r.union(&Rect::spanning([4.0, 0.0], [5.0, 0.5]));
        assert_eq!((u.min, u.max), ([-1.0, 0.0], [5.0, 3.0]));
        // 1 m apart along x, overlapping along y: the gap is 1.
        let s = Rect::spanning([3.0, 0.0], [4.0, 2.0]);
        assert_eq!(r.gap(&s), 1.0);
        assert_eq!(s.gap(&r), 1.0);
        // Diagonal neighbours: the larger axis gap, not the Euclidean distance.
        let t = Rect::spanning([3.0, 5.0], [4.0, 6.0]);
        assert_eq!(r.gap(&t), 2.0);
        // Overlap is negative.
        assert_eq!(r.gap(&Rect::spanning([1.0, 2.0], [5.0, 5.0])), -1.0);
    }

    #[test]
    fn proper_crossings_only() {
        let (a, b) = ([0.0, 0.0], [2.0, 2.0]);
        assert!(segments_cross_properly(a, b, [0.0, 2.0], [2.0, 0.0]));
        // Touching at an endpoint or at a vertex is not proper.
        assert!(!segments_cross_properly(a, b, [1.0, 1.0], [2.0, 0.0]));
        assert!(!segments_cross_properly(a, b, [2.0, 2.0], [3.0, 0.0]));
        // Collinear overlap is not proper; disjoint segments do not cross.
        assert!(!segments_cross_properly(a, b, [1.0, 1.0], [3.0, 3.0]));
        assert!(!segments_cross_properly(a, b, [3.0, 0.0], [4.0, 1.0]));
    }
}
