//! The maze file's contents ([`MazeSpec`]) and the checks that make a chain of waypoints a
//! valid maze.

use serde::{Deserialize, Deserializer, Serialize};

use super::corridor::Corridor;
use super::direction::Direction;
use super::error::MazeError;
use super::geometry::{norm, sub};

/// Default corridor width (m): the authors' E/N width, here for every direction.
pub const DEFAULT_CORRIDOR_WIDTH: f32 = 6.0;
/// Default wall thickness (m).
pub const DEFAULT_WALL_THICKNESS: f32 = 0.25;
/// Default wall height (m).
pub const DEFAULT_WALL_HEIGHT: f32 = 0.8;

/// A maze as written in its TOML file (see the [module docs](super) for the format). Optional
/// fields are `None` when the file leaves them to their defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MazeSpec {
    /// Name shown in titles and logs.
    pub name: String,
    /// Axis-aligned chain (m): the start corridor's first point first, the goal last.
    #[serde(deserialize_with = "points")]
    pub waypoints: Vec<[f32; 2]>,
    /// Width of every corridor (m).
    #[serde(default = "default_corridor_width")]
    pub corridor_width: f32,
    /// Thickness of the walls (m).
    #[serde(default = "default_wall_thickness")]
    pub wall_thickness: f32,
    /// Height of the walls above the floor z = 0 (m).
    #[serde(default = "default_wall_height")]
    pub wall_height: f32,
    /// Success when the path distance to the goal is below this (m); `None`: half the
    /// corridor width.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub success_radius: Option<f32>,
    /// Start position (m); `None`: the first waypoint.
    #[serde(
        default,
        deserialize_with = "optional_point",
        skip_serializing_if = "Option::is_none"
    )]
    pub start: Option<[f32; 2]>,
}

/// Reads a list of `[x, y]` points. Serde's fixed-size arrays would silently drop extra
/// numbers, so every point is read as a list and its length checked.
fn points<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Vec<[f32; 2]>, D::Error> {
    let lists = Vec::<Vec<f32>>::deserialize(deserializer)?;
    lists.into_iter().map(point).collect()
}

/// Reads one `[x, y]` point, as [`points`] does.
fn optional_point<'de, D: Deserializer<'de>>(
    deserializer: D,
) -> Result<Option<[f32; 2]>, D::Error> {
    Vec::<f32>::deserialize(deserializer)
        .and_then(point)
        .map(Some)
}

fn point<E: serde::de::Error>(list: Vec<f32>) -> Result<[f32; 2], E> {
    <[f32; 2]>::try_from(list).map_err(|list| E::invalid_length(list.len(), &"a point [x, y]"))
}

fn default_corridor_width() -> f32 {
    DEFAULT_CORRIDOR_WIDTH
}

fn default_wall_thickness() -> f32 {
    DEFAULT_WALL_THICKNESS
}

fn default_wall_height() -> f32 {
    DEFAULT_WALL_HEIGHT
}

impl MazeSpec {
    /// A spec with the given name and waypoints (m) and every optional field at its default.
    pub fn new(name: impl Into<String>, waypoints: Vec<[f32; 2]>) -> MazeSpec {
        MazeSpec {
            name: name.into(),
            waypoints,
            corridor_width: DEFAULT_CORRIDOR_WIDTH,
            wall_thickness: DEFAULT_WALL_THICKNESS,
            wall_height: DEFAULT_WALL_HEIGHT,
            success_radius: None,
            start: None,
        }
    }

    /// Checks that every size is positive and finite and every coordinate finite.
    pub(crate) fn check_numbers(&self, file: &str) -> Result<(), MazeError> {
        check_positive(file, "corridor_width", self.corridor_width)?;
        check_positive(file, "wall_thickness", self.wall_thickness)?;
        check_positive(file, "wall_height", self.wall_height)?;
        if let Some(radius) = self.success_radius {
            check_positive(file, "success_radius", radius)?;
        }
        let waypoints = self.waypoints.iter().enumerate().map(|(i, p)| (Some(i), p));
        for (index, p) in waypoints.chain(self.start.iter().map(|p| (None, p))) {
            if !p.iter().all(|c| c.is_finite()) {
                return Err(MazeError::InvalidValue {
                    file: file.to_string(),
                    field: index.map_or("start".to_string(), |i| format!("waypoints[{i}]")),
                    value: format!("{p:?}"),
                    expected: "finite coordinates [x, y] in metres",
                });
            }
        }
        Ok(())
    }

    /// The direction of every segment, after checking that the chain has at least two
    /// waypoints, turns by 90° at every interior waypoint and has every segment longer than
    /// the corridor width.
    pub(crate) fn segment_directions(&self, file: &str) -> Result<Vec<Direction>, MazeError> {
        let w = &self.waypoints;
        if w.len() < 2 {
            return Err(MazeError::TooFewWaypoints {
                file: file.to_string(),
                count: w.len(),
            });
        }
        let mut directions: Vec<Direction> = Vec::with_capacity(w.len() - 1);
        for (segment, pair) in w.windows(2).enumerate() {
            let (from, to) = (pair[0], pair[1]);
            let file = file.to_string();
            let step = sub(to, from);
            let direction = match Direction::of_vector(step) {
                Some(d) => d,
                None if step == [0.0, 0.0] => {
                    return Err(MazeError::ZeroLengthSegment {
                        file,
                        segment,
                        from,
                        to,
                    })
                }
                None => {
                    return Err(MazeError::DiagonalSegment {
                        file,
                        segment,
                        from,
                        to,
                    })
                }
            };
            if let Some(&previous) = directions.last() {
                if direction == previous {
                    return Err(MazeError::StraightContinuation {
                        file,
                        index: segment,
                        point: from,
                    });
                }
                if direction == previous.opposite() {
                    return Err(MazeError::Reversal {
                        file,
                        segment,
                        from,
                        to,
                    });
                }
            }
            let length = norm(step);
            if length <= self.corridor_width {
                return Err(MazeError::SegmentTooShort {
                    file,
                    segment,
                    from,
                    to,
                    length,
                    corridor_width: self.corridor_width,
                });
            }
            directions.push(direction);
        }
        Ok(directions)
    }
}

/// Checks that `value` (the field `field`) is a positive finite number.
pub(crate) fn check_positive(file: &str, field: &str, value: f32) -> Result<(), MazeError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(MazeError::InvalidValue {
            file: file.to_string(),
            field: field.to_string(),
            value: value.to_string(),
            expected: "a positive finite number",
        })
    }
}

/// Checks that no two non-neighbouring corridors overlap or come closer than one wall
/// thickness, so that no wall stands in another corridor's free space.
pub(crate) fn check_separation(
    corridors: &[Corridor],
    wall_thickness: f32,
    file: &str,
) -> Result<(), MazeError> {
    for (first, a) in corridors.iter().enumerate() {
        for (second, b) in corridors.iter().enumerate().skip(first + 2) {
            let gap = a.rect.gap(&b.rect);
            let file = file.to_string();
            if gap < 0.0 {
                return Err(MazeError::CorridorsOverlap {
                    file,
                    first,
                    second,
                    wall_thickness,
                });
            }
            if gap < wall_thickness {
                return Err(MazeError::CorridorsTooClose {
                    file,
                    first,
                    second,
                    gap,
                    wall_thickness,
                });
            }
        }
    }
    Ok(())
}
