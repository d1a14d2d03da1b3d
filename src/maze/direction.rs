//! The four corridor directions of the floor plane (x east, y north).

use std::fmt;

/// Direction of a corridor, and the paper's direction label: E = 0, N = 1, W = 2, S = 3
/// (counter-clockwise from east, so `index + 1` is a left turn).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Direction {
    /// +x
    E,
    /// +y
    N,
    /// −x
    W,
    /// −y
    S,
}

impl Direction {
    /// All four directions in label order.
    pub const ALL: [Direction; 4] = [Direction::E, Direction::N, Direction::W, Direction::S];

    /// The label of this direction: E = 0, N = 1, W = 2, S = 3.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The direction with label `index`, or `None` when `index > 3`.
    pub fn from_index(index: usize) -> Option<Direction> {
        Self::ALL.get(index).copied()
    }

    /// The unit vector of this direction in the floor plane [x, y].
    pub fn unit(self) -> [f32; 2] {
        match self {
            Direction::E => [1.0, 0.0],
            Direction::N => [0.0, 1.0],
            Direction::W => [-1.0, 0.0],
            Direction::S => [0.0, -1.0],
        }
    }

    /// The direction on the left of this one (turned by +90°): its unit vector is the left
    /// normal of this direction.
    pub fn left(self) -> Direction {
        Self::ALL[(self.index() + 1) % 4]
    }

    /// The opposite direction.
    pub fn opposite(self) -> Direction {
        Self::ALL[(self.index() + 2) % 4]
    }

    /// The direction of the exact axis-aligned vector `v`, or `None` when `v` is zero or
    /// diagonal.
    pub fn of_vector(v: [f32; 2]) -> Option<Direction> {
        match (v[0] == 0.0, v[1] == 0.0) {
            (false, true) if v[0] > 0.0 => Some(Direction::E),
            (false, true) => Some(Direction::W),
            (true, false) if v[1] > 0.0 => Some(Direction::N),
            (true, false) => Some(Direction::S),
            _ => None,
        }
    }
}

impl fmt::Display for Direction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = match self {
            Direction::E => "E",
            Direction::N => "N",
            Direction::W => "W",
            Direction::S => "S",
        };
        f.write_str(name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_unit_and_turns_agree() {
        for (i, d) in Direction::ALL.into_iter().enumerate() {
            assert_eq!(d.index(), i);
            assert_eq!(Direction::from_index(i), Some(d));
            assert_eq!(Direction::of_vector(d.unit()), Some(d));
            let [x, y] = d.unit();
            assert_eq!(d.left().unit(), [-y, x]);
            assert_eq!(d.opposite().unit(), [-x, -y]);
        }
        assert_eq!(Direction::from_index(4), None);
        assert_eq!(Direction::of_vector([0.0, 0.0]), None);
        assert_eq!(Direction::of_vector([1.0, 2.0]), None);
        assert_eq!(Direction::of_vector([0.0, -3.5]), Some(Direction::S));
        assert_eq!(Direction::W.to_string(), "W");
    }
}
