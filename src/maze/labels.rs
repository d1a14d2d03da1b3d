//! Region labels of a state: the ground truth the model primitives are scored against, for
//! the paper's default regions and its ablations.

use super::Maze;

/// Labels of one state, from the torso position and velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MazeLabels {
    /// Direction label (E = 0, N = 1, W = 2, S = 3) of the region containing the position.
    pub corridor: u8,
    /// Horizontal-vertical label: E, W → 0; N, S → 1.
    pub hv: u8,
    /// Dominant velocity axis: 0 when |vx| ≥ |vy|, else 1.
    pub velocity: u8,
    /// The "extra primitive" mask: one-hot of the corridor direction, plus a fifth entry 1
    /// when |vy| > |vx|.
    pub extra: [f32; 5],
    /// The corner-confusion mask: 0.5 on each of the incoming and outgoing corridors'
    /// directions inside a turn square, else one-hot of the corridor direction.
    pub corner: [f32; 4],
}

impl Maze {
    /// The labels of the state with torso position `p` (m) and torso velocity `v` (m/s),
    /// both in the world floor plane. A position outside the free space takes the nearest
    /// region's labels.
    pub fn labels(&self, p: [f32; 2], v: [f32; 2]) -> MazeLabels {
        let corridor = self.regions()[self.region(p)].direction.index();
        let vertical_motion = v[1].abs() > v[0].abs();
        let mut extra = [0.0; 5];
        extra[corridor] = 1.0;
        extra[4] = if vertical_motion { 1.0 } else { 0.0 };
        let mut corner = [0.0; 4];
        match self.turn_at(p) {
            Some(i) => {
                corner[self.corridors()[i - 1].direction.index()] = 0.5;
                corner[self.corridors()[i].direction.index()] = 0.5;
            }
            None => corner[corridor] = 1.0,
        }
        MazeLabels {
            corridor: corridor as u8,
            hv: (corridor % 2) as u8,
            velocity: u8::from(vertical_motion),
            extra,
            corner,
        }
    }
}
