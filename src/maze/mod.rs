//! Mazes: chains of axis-aligned corridors, their walls, regions of specialization, labels,
//! path distance to the goal, and a random generator.
//!
//! Everything here is plane geometry in `f32` metres in the floor plane (x east, y north);
//! nothing knows the physics engine. Walls are boxes standing on z = 0.
//!
//! The mazes of the paper ship compiled in ([`shipped`]): [`Maze::load`] takes a shipped
//! maze's name or a file path, [`Maze::shipped`] a name.
//!
//! # File format (TOML)
//!
//! ```toml
//! name = "L-Maze"
//! waypoints = [[0, 0], [12, 0], [12, 12]]  # axis-aligned chain (m), start corridor first, goal last
//! corridor_width = 6.0    # optional, default 6.0 (m), the same for every direction
//! wall_thickness = 0.25   # optional, default 0.25 (m)
//! wall_height = 0.8       # optional, default 0.8 (m)
//! success_radius = 3.0    # optional, default corridor_width / 2 (m)
//! start = [0, 0]          # optional, default the first waypoint; must lie in the free space
//! ```
//!
//! Unknown keys are errors. A valid chain has at least two waypoints, turns by exactly 90° at
//! every interior waypoint, has every segment longer than the corridor width, and keeps
//! non-neighbouring corridors at least one wall thickness apart (measured as the larger of
//! the x and y gaps, so that no wall box reaches into another corridor).
//!
//! # Geometry
//!
//! With h = corridor_width / 2, waypoints p_0..p_n and segment i from p_i to p_{i+1} with
//! unit direction d_i ∈ {E, N, W, S}:
//!
//! - **Corridor i** (free space): the rectangle from p_i − h·d_i to p_{i+1} + h·d_i along
//!   d_i, ±h across. The free space is their union, bounded by a simple polygon, the
//!   [outline](Maze::outline).
//! - **Walls**: one box per outline edge, on the outside of the edge, extended by one
//!   thickness past each convex vertex so the outer corners are closed.
//! - **Region i** (the paper's region of specialization): the part of corridor i from
//!   p_i − h·d_i to p_{i+1} − h·d_i (the last one to p_n + h·d_{n−1}). Every turn square (side
//!   2h around an interior waypoint) belongs to the outgoing corridor; the regions tile the
//!   free space. Its label is the direction index E = 0, N = 1, W = 2, S = 3.
//! - **Path distance**: the geodesic distance inside the free space to the goal p_n;
//!   success when it is below the success radius.

mod corridor;
mod direction;
mod error;
mod generate;
mod geometry;
mod labels;
mod outline;
mod path_distance;
pub mod shipped;
mod spec;
mod walls;

use std::path::Path;

pub use corridor::{Corridor, Region};
pub use direction::Direction;
pub use error::MazeError;
pub use generate::{generate, GenerateParams};
pub use geometry::Rect;
pub use labels::MazeLabels;
pub use spec::{MazeSpec, DEFAULT_CORRIDOR_WIDTH, DEFAULT_WALL_HEIGHT, DEFAULT_WALL_THICKNESS};
pub use walls::WallBox;

use path_distance::PathDistance;

/// A validated maze with its derived geometry (corridors, regions, outline, walls, path
/// distances). All positions are [x, y] in metres in the world floor plane.
#[derive(Debug, Clone, PartialEq)]
pub struct Maze {
    name: String,
    waypoints: Vec<[f32; 2]>,
    corridor_width: f32,
    wall_thickness: f32,
    wall_height: f32,
    success_radius: f32,
    start: [f32; 2],
    corridors: Vec<Corridor>,
    regions: Vec<Region>,
    outline: Vec<[f32; 2]>,
    walls: Vec<WallBox>,
    bounds: Rect,
    path: PathDistance,
}

impl Maze {
    /// Validates `spec` and builds the maze; errors name the file as `<spec>`.
    pub fn new(spec: MazeSpec) -> Result<Maze, MazeError> {
        Maze::from_spec(spec, "<spec>")
    }

    /// The maze a reference names: a `.toml` path is read from disk, anything else must be a
    /// shipped maze's name (`l-maze`, `10-maze/01`, `corridors/e-1`, …; see [`shipped`]).
    /// Errors name the reference (or the shipped file).
    pub fn load(reference: &str) -> Result<Maze, MazeError> {
        if shipped::is_file(reference) {
            Maze::from_file(reference)
        } else {
            Maze::shipped(reference)
        }
    }

    /// The shipped maze called `name` (compiled in: no file is read).
    pub fn shipped(name: &str) -> Result<Maze, MazeError> {
        shipped::find(name)
            .ok_or_else(|| MazeError::Unknown {
                file: name.to_string(),
            })?
            .load()
    }

    /// Reads and validates the maze file at `path`; errors name that file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Maze, MazeError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|error| MazeError::Io {
            file: file.clone(),
            error,
        })?;
        Maze::from_toml_str(&text, &file)
    }

    /// Parses and validates the TOML maze `text`; errors name `source_name` as the file.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Maze, MazeError> {
        let spec: MazeSpec = toml::from_str(text).map_err(|e| MazeError::Parse {
            file: source_name.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        Maze::from_spec(spec, source_name)
    }

    /// Validates `spec` and builds the maze; errors name `file`.
    pub(crate) fn from_spec(spec: MazeSpec, file: &str) -> Result<Maze, MazeError> {
        spec.check_numbers(file)?;
        let directions = spec.segment_directions(file)?;
        let h = 0.5 * spec.corridor_width;
        let corridors = corridor::corridors(&spec.waypoints, &directions, h);
        spec::check_separation(&corridors, spec.wall_thickness, file)?;
        let regions = corridor::regions(&corridors, h);
        let outline = outline::outline(&spec.waypoints, &directions, h);
        let walls = walls::walls(&outline, spec.wall_thickness, spec.wall_height);
        let bounds = walls
            .iter()
            .map(WallBox::footprint)
            .reduce(|a, b| a.union(&b))
            .unwrap_or(corridors[0].rect);
        let goal = spec.waypoints[spec.waypoints.len() - 1];
        let path = PathDistance::new(&outline, &regions, goal);
        let maze = Maze {
            name: spec.name,
            start: spec.start.unwrap_or(spec.waypoints[0]),
            waypoints: spec.waypoints,
            corridor_width: spec.corridor_width,
            wall_thickness: spec.wall_thickness,
            wall_height: spec.wall_height,
            success_radius: spec.success_radius.unwrap_or(h),
            corridors,
            regions,
            outline,
            walls,
            bounds,
            path,
        };
        if !maze.contains(maze.start) {
            return Err(MazeError::StartOutside {
                file: file.to_string(),
                start: maze.start,
            });
        }
        Ok(maze)
    }

    /// The maze with every optional field filled in, as a [`MazeSpec`].
    pub fn spec(&self) -> MazeSpec {
        MazeSpec {
            name: self.name.clone(),
            waypoints: self.waypoints.clone(),
            corridor_width: self.corridor_width,
            wall_thickness: self.wall_thickness,
            wall_height: self.wall_height,
            success_radius: Some(self.success_radius),
            start: Some(self.start),
        }
    }

    /// The maze as a TOML maze file, every field written out; it loads back to an equal maze.
    pub fn to_toml(&self) -> String {
        // A MazeSpec of plain numbers, strings and arrays always serializes.
        toml::to_string(&self.spec()).unwrap_or_default()
    }

    /// Name of the maze.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Start position (m).
    pub fn start(&self) -> [f32; 2] {
        self.start
    }

    /// Goal position, the last waypoint (m).
    pub fn goal(&self) -> [f32; 2] {
        self.waypoints[self.waypoints.len() - 1]
    }

    /// The waypoint chain (m), start corridor first, goal last.
    pub fn waypoints(&self) -> &[[f32; 2]] {
        &self.waypoints
    }

    /// Width of every corridor (m).
    pub fn corridor_width(&self) -> f32 {
        self.corridor_width
    }

    /// Thickness of the walls (m).
    pub fn wall_thickness(&self) -> f32 {
        self.wall_thickness
    }

    /// Height of the walls (m).
    pub fn wall_height(&self) -> f32 {
        self.wall_height
    }

    /// Success when the path distance to the goal is below this radius (m).
    pub fn success_radius(&self) -> f32 {
        self.success_radius
    }

    /// The corridors, one per segment, in chain order.
    pub fn corridors(&self) -> &[Corridor] {
        &self.corridors
    }

    /// The regions of specialization, one per corridor, in chain order.
    pub fn regions(&self) -> &[Region] {
        &self.regions
    }

    /// The outline of the free space: the clockwise simple polygon L_0..L_n, R_n..R_0 (m).
    pub fn outline(&self) -> &[[f32; 2]] {
        &self.outline
    }

    /// The wall boxes, one per outline edge, in outline order.
    pub fn walls(&self) -> &[WallBox] {
        &self.walls
    }

    /// The axis-aligned box around all walls (m).
    pub fn bounds(&self) -> Rect {
        self.bounds
    }

    /// Whether `p` (m) lies in the free space (boundary included).
    pub fn contains(&self, p: [f32; 2]) -> bool {
        self.regions.iter().any(|r| r.rect.contains(p))
    }

    /// Index of the region containing `p` (m); on a shared boundary the first one, outside
    /// the free space the nearest one.
    pub fn region(&self, p: [f32; 2]) -> usize {
        let mut best = (0, f32::INFINITY);
        for (i, r) in self.regions.iter().enumerate() {
            let distance = r.rect.distance(p);
            if distance == 0.0 {
                return i;
            }
            if distance < best.1 {
                best = (i, distance);
            }
        }
        best.0
    }

    /// Index i (0 < i < n) of the interior waypoint whose turn square contains `p` (m), if
    /// any.
    pub fn turn_at(&self, p: [f32; 2]) -> Option<usize> {
        let h = 0.5 * self.corridor_width;
        let interior = 1..self.waypoints.len() - 1;
        interior
            .into_iter()
            .find(|&i| corridor::turn_square(self.waypoints[i], h).contains(p))
    }

    /// Geodesic distance (m) inside the free space from `p` (m) to the goal; a point
    /// outside the free space is first moved to the nearest point of its nearest region.
    pub fn path_distance(&self, p: [f32; 2]) -> f32 {
        let inside = self.regions[self.region(p)].rect.clamp(p);
        self.path.eval(inside, &self.outline, &self.regions)
    }
}
