//! Seeded random mazes: non-self-intersecting chains of corridors with 90° turns.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::direction::Direction;
use super::error::MazeError;
use super::geometry::{add, scale};
use super::spec::{
    check_positive, MazeSpec, DEFAULT_CORRIDOR_WIDTH, DEFAULT_WALL_HEIGHT, DEFAULT_WALL_THICKNESS,
};
use super::Maze;

/// The file name random mazes' errors carry.
const GENERATED: &str = "<generated>";
/// Corridor lengths are multiples of this (m).
const LENGTH_GRID: f32 = 0.5;
/// Chains drawn before giving up.
const MAX_TRIES: usize = 1000;

/// Parameters of [`generate`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GenerateParams {
    /// Number of corridors (segments of the chain).
    pub corridors: usize,
    /// Shortest corridor length, waypoint to waypoint (m); must exceed the corridor width.
    pub length_min: f32,
    /// Longest corridor length (m).
    pub length_max: f32,
    /// Width of every corridor (m).
    pub corridor_width: f32,
    /// Thickness of the walls (m).
    pub wall_thickness: f32,
    /// Height of the walls (m).
    pub wall_height: f32,
    /// Name of the generated maze.
    pub name: String,
}

impl Default for GenerateParams {
    /// 5 corridors of 8 to 12 m, 6 m wide, with the default walls.
    fn default() -> Self {
        GenerateParams {
            corridors: 5,
            length_min: 8.0,
            length_max: 12.0,
            corridor_width: DEFAULT_CORRIDOR_WIDTH,
            wall_thickness: DEFAULT_WALL_THICKNESS,
            wall_height: DEFAULT_WALL_HEIGHT,
            name: "random".to_string(),
        }
    }
}

/// A random maze: a chain from (0, 0) in a random first direction, turning left or right by
/// 90° at every waypoint, with corridor lengths uniform on the 0.5 m grid between
/// [`length_min`](GenerateParams::length_min) and [`length_max`](GenerateParams::length_max).
/// Chains whose corridors come too close are redrawn (up to a
/// bounded number of tries). The same `params` and `seed` give the same maze.
pub fn generate(params: &GenerateParams, seed: u64) -> Result<Maze, MazeError> {
    let invalid = |field: &str, value: String, expected| MazeError::InvalidValue {
        file: GENERATED.to_string(),
        field: field.to_string(),
        value,
        expected,
    };
    if params.corridors == 0 {
        return Err(invalid("corridors", "0".into(), "at least one corridor"));
    }
    check_positive(GENERATED, "corridor_width", params.corridor_width)?;
    check_positive(GENERATED, "length_min", params.length_min)?;
    check_positive(GENERATED, "length_max", params.length_max)?;
    if params.length_min <= params.corridor_width {
        let expected = "longer than corridor_width (the turn squares would overlap)";
        return Err(invalid(
            "length_min",
            params.length_min.to_string(),
            expected,
        ));
    }
    // Lengths in grid steps.
    let low = (params.length_min / LENGTH_GRID).ceil() as u32;
    let high = (params.length_max / LENGTH_GRID).floor() as u32;
    if low > high {
        let expected = "at least length_min, with a multiple of 0.5 m between them";
        return Err(invalid(
            "length_max",
            params.length_max.to_string(),
            expected,
        ));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for _ in 0..MAX_TRIES {
        let mut direction = Direction::ALL[rng.random_range(0..4u32) as usize];
        let mut waypoints = vec![[0.0f32, 0.0]];
        for i in 0..params.corridors {
            if i > 0 {
                let left = direction.left();
                direction = if rng.random_bool(0.5) {
                    left
                } else {
                    left.opposite()
                };
            }
            let length = rng.random_range(low..=high) as f32 * LENGTH_GRID;
            let last = waypoints[waypoints.len() - 1];
            waypoints.push(add(last, scale(length, direction.unit())));
        }
        let spec = MazeSpec {
            corridor_width: params.corridor_width,
            wall_thickness: params.wall_thickness,
            wall_height: params.wall_height,
            ..MazeSpec::new(params.name.clone(), waypoints)
        };
        match Maze::from_spec(spec, GENERATED) {
            Ok(maze) => return Ok(maze),
            // Bad luck: the chain ran into itself. Anything else is a bad parameter.
            Err(MazeError::CorridorsOverlap { .. } | MazeError::CorridorsTooClose { .. }) => {}
            Err(other) => return Err(other),
        }
    }
    Err(MazeError::GenerationFailed {
        file: GENERATED.to_string(),
        corridors: params.corridors,
        tries: MAX_TRIES,
    })
}
