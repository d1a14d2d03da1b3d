//! The mazes shipped with mphrl (the TOML files under `mazes/` in this repository), compiled
//! into the library as the robots are, so that the presets, the command line and a crate
//! that depends on mphrl find them by name from any working directory.
//!
//! A **maze reference**, what a configuration's `tasks` and the command line's maze
//! arguments take, is one of:
//!
//! - a path ending in `.toml`: the user's own maze file, read from disk (relative paths
//!   against the working directory);
//! - the name of a shipped maze: its path under `mazes/` without `.toml`, e.g. `l-maze`,
//!   `d-maze`, `10-maze/01` … `10-maze/10`, `10-maze-v2/01` … and the corridor environments
//!   `corridors/e-1` … `corridors/s-3`.
//!
//! Nothing else is accepted, so a reference never depends on the working directory's
//! contents: a name always means the compiled-in copy, a `.toml` path always a file.

pub use super::error::EXPECTED;
use super::{Maze, MazeError};

/// One maze compiled into the library.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShippedMaze {
    /// Its name: the path under `mazes/` without `.toml` (`10-maze/01`).
    pub name: &'static str,
    /// The file's TOML text.
    pub toml: &'static str,
}

impl ShippedMaze {
    /// The name its errors give as the file: `mazes/NAME.toml`, the repository's path.
    pub fn file_name(&self) -> String {
        format!("mazes/{}.toml", self.name)
    }

    /// The validated maze (the shipped files are valid; a test loads every one).
    pub fn load(&self) -> Result<Maze, MazeError> {
        Maze::from_toml_str(self.toml, &self.file_name())
    }
}

macro_rules! shipped {
    ($($name:literal),* $(,)?) => {
        &[$(ShippedMaze {
            name: $name,
            toml: include_str!(concat!("../../mazes/", $name, ".toml")),
        }),*]
    };
}

/// Every shipped maze, by name. A test checks this list against the files under `mazes/`.
pub const SHIPPED: &[ShippedMaze] = shipped![
    "l-maze",
    "d-maze",
    "10-maze/01",
    "10-maze/02",
    "10-maze/03",
    "10-maze/04",
    "10-maze/05",
    "10-maze/06",
    "10-maze/07",
    "10-maze/08",
    "10-maze/09",
    "10-maze/10",
    "10-maze-v2/01",
    "10-maze-v2/02",
    "10-maze-v2/03",
    "10-maze-v2/04",
    "10-maze-v2/05",
    "10-maze-v2/06",
    "10-maze-v2/07",
    "10-maze-v2/08",
    "10-maze-v2/09",
    "10-maze-v2/10",
    "corridors/e-1",
    "corridors/e-2",
    "corridors/e-3",
    "corridors/n-1",
    "corridors/n-2",
    "corridors/n-3",
    "corridors/w-1",
    "corridors/w-2",
    "corridors/w-3",
    "corridors/s-1",
    "corridors/s-2",
    "corridors/s-3",
];

/// The shipped maze called `name`, if there is one.
pub fn find(name: &str) -> Option<&'static ShippedMaze> {
    SHIPPED.iter().find(|m| m.name == name)
}

/// The names of a shipped taskset's tasks in order (`10-maze` gives `10-maze/01` …
/// `10-maze/10`; `corridors` the twelve corridor environments); empty for an unknown set.
pub fn taskset(set: &str) -> Vec<&'static str> {
    SHIPPED
        .iter()
        .filter_map(|m| m.name.strip_prefix(set)?.strip_prefix('/').map(|_| m.name))
        .collect()
}

/// Whether `reference` names a maze file (a path ending in `.toml`) rather than a shipped maze.
pub fn is_file(reference: &str) -> bool {
    reference.ends_with(".toml")
}

/// Whether `reference` is a valid maze reference: a `.toml` path or a shipped maze's name
/// (the file itself is only read by [`Maze::load`]).
pub fn is_reference(reference: &str) -> bool {
    is_file(reference) || find(reference).is_some()
}
