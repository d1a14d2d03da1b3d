//! Errors of loading, validating and generating mazes.

use std::fmt;

/// What a maze reference may be, for error messages (public as `shipped::EXPECTED`).
pub const EXPECTED: &str = "a maze file (a path ending in .toml) or a shipped maze (l-maze, d-maze, 10-maze/01 .. 10-maze/10, 10-maze-v2/01 .. 10-maze-v2/10, corridors/e-1 .. corridors/s-3)";

/// Why a maze could not be read, validated or generated. Display always starts with the
/// file the maze came from (`<string>`, `<spec>` or `<generated>` when there is none), then
/// names the field and says what was expected.
#[derive(Debug, thiserror::Error)]
pub enum MazeError {
    /// The file could not be read.
    #[error("{file}: cannot read the maze file: {error}")]
    Io { file: String, error: std::io::Error },
    /// A maze reference that is neither a `.toml` path nor a shipped maze's name.
    #[error("{file}: no such maze: expected {EXPECTED}")]
    Unknown { file: String },
    /// The text is not valid TOML for a maze (syntax, unknown key, wrong type); `message`
    /// is the TOML parser's, which names the line, column and key.
    #[error("{file}: {message}")]
    Parse { file: String, message: String },
    /// A number is out of range (non-positive or non-finite size, bad generator parameter).
    #[error("{file}: field `{field}` is {value}, expected {expected}")]
    InvalidValue {
        file: String,
        field: String,
        value: String,
        expected: &'static str,
    },
    /// Fewer than two waypoints.
    #[error("{file}: field `waypoints` has {count} waypoint(s), expected at least two (start corridor first, goal last)")]
    TooFewWaypoints { file: String, count: usize },
    /// A segment that is neither horizontal nor vertical.
    #[error("{file}: field `waypoints`: segment {segment} from {} to {} is diagonal, expected an axis-aligned segment", Pt(.from), Pt(.to))]
    DiagonalSegment {
        file: String,
        segment: usize,
        from: [f32; 2],
        to: [f32; 2],
    },
    /// Two equal consecutive waypoints.
    #[error("{file}: field `waypoints`: segment {segment} from {} to {} has zero length, expected distinct consecutive waypoints", Pt(.from), Pt(.to))]
    ZeroLengthSegment {
        file: String,
        segment: usize,
        from: [f32; 2],
        to: [f32; 2],
    },
    /// A segment going back along the previous one.
    #[error("{file}: field `waypoints`: segment {segment} from {} to {} goes back along the previous segment, expected a 90° turn", Pt(.from), Pt(.to))]
    Reversal {
        file: String,
        segment: usize,
        from: [f32; 2],
        to: [f32; 2],
    },
    /// A waypoint between two segments of the same direction.
    #[error("{file}: field `waypoints`: waypoint {index} at {} continues straight on (its segments have the same direction), expected a 90° turn: remove it", Pt(.point))]
    StraightContinuation {
        file: String,
        index: usize,
        point: [f32; 2],
    },
    /// A segment not longer than the corridor width.
    #[error("{file}: field `waypoints`: segment {segment} from {} to {} is {length} m long, expected longer than corridor_width = {corridor_width} m (the turn squares would overlap)", Pt(.from), Pt(.to))]
    SegmentTooShort {
        file: String,
        segment: usize,
        from: [f32; 2],
        to: [f32; 2],
        length: f32,
        corridor_width: f32,
    },
    /// Two non-neighbouring corridors share free space.
    #[error("{file}: field `waypoints`: corridors {first} and {second} overlap, expected non-neighbouring corridors at least wall_thickness = {wall_thickness} m apart")]
    CorridorsOverlap {
        file: String,
        first: usize,
        second: usize,
        wall_thickness: f32,
    },
    /// Two non-neighbouring corridors closer than one wall thickness (a wall would stand in
    /// the other corridor).
    #[error("{file}: field `waypoints`: corridors {first} and {second} are {gap} m apart, expected non-neighbouring corridors at least wall_thickness = {wall_thickness} m apart")]
    CorridorsTooClose {
        file: String,
        first: usize,
        second: usize,
        gap: f32,
        wall_thickness: f32,
    },
    /// The start is not in the free space.
    #[error("{file}: field `start` {} lies outside the corridors, expected a point in the free space", Pt(.start))]
    StartOutside { file: String, start: [f32; 2] },
    /// The generator found no valid chain within its budget of tries.
    #[error("{file}: no non-self-intersecting chain of {corridors} corridors found in {tries} tries, expected a longer length range or fewer corridors")]
    GenerationFailed {
        file: String,
        corridors: usize,
        tries: usize,
    },
}

impl MazeError {
    /// The file (or `<string>`, `<spec>`, `<generated>`) the error is about.
    pub fn file(&self) -> &str {
        match self {
            MazeError::Io { file, .. }
            | MazeError::Unknown { file }
            | MazeError::Parse { file, .. }
            | MazeError::InvalidValue { file, .. }
            | MazeError::TooFewWaypoints { file, .. }
            | MazeError::DiagonalSegment { file, .. }
            | MazeError::ZeroLengthSegment { file, .. }
            | MazeError::Reversal { file, .. }
            | MazeError::StraightContinuation { file, .. }
            | MazeError::SegmentTooShort { file, .. }
            | MazeError::CorridorsOverlap { file, .. }
            | MazeError::CorridorsTooClose { file, .. }
            | MazeError::StartOutside { file, .. }
            | MazeError::GenerationFailed { file, .. } => file,
        }
    }
}

/// A point written as `(x, y)`, as in the maze files' notation.
struct Pt<'a>(&'a [f32; 2]);

impl fmt::Display for Pt<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({}, {})", self.0[0], self.0[1])
    }
}
