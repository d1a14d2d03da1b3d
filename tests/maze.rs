//! Mazes: the shipped files, hand-computed geometry, labels and path distances, validation
//! errors, TOML round trips, the generator and the picture.

use crate::common;

use std::path::{Path, PathBuf};

use mphrl::maze::{generate, Direction, GenerateParams, Maze, MazeError, MazeSpec, Rect};
use mphrl::render::draw_maze;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const EPS: f32 = 1e-4;

fn mazes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("mazes")
}

fn load(relative: &str) -> Maze {
    Maze::from_file(mazes_dir().join(relative)).unwrap_or_else(|e| panic!("{e}"))
}

/// Every `.toml` file under `mazes/`, sorted.
fn shipped_files() -> Vec<PathBuf> {
    common::files_under(&mazes_dir(), &|p| {
        p.extension().is_some_and(|e| e == "toml")
    })
}

fn directions(maze: &Maze) -> Vec<Direction> {
    maze.corridors().iter().map(|c| c.direction).collect()
}

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() < EPS
}

fn rect(min: [f32; 2], max: [f32; 2]) -> Rect {
    Rect { min, max }
}

fn error_of(text: &str) -> MazeError {
    match Maze::from_toml_str(text, "bad.toml") {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => {
            assert!(e.to_string().starts_with("bad.toml: "), "{e}");
            assert_eq!(e.file(), "bad.toml");
            e
        }
    }
}

// ---------------------------------------------------------------------------------------
// Shipped files

#[test]
fn every_shipped_file_validates_and_round_trips() {
    let files = shipped_files();
    assert_eq!(files.len(), 2 + 10 + 10 + 12, "{files:?}");
    for file in &files {
        let maze = Maze::from_file(file).unwrap_or_else(|e| panic!("{e}"));
        let again = Maze::from_toml_str(&maze.to_toml(), "<string>").unwrap();
        assert_eq!(again, maze, "{}", file.display());
        // The path distance lies between the straight line and the waypoint polyline.
        let d = maze.path_distance(maze.start());
        let straight = dist(maze.start(), maze.goal());
        let polyline: f32 = maze.waypoints().windows(2).map(|w| dist(w[0], w[1])).sum();
        assert!(
            straight - EPS <= d && d <= polyline + EPS,
            "{}: {d}",
            file.display()
        );
        assert!(maze.contains(maze.start()));
    }
}

#[test]
fn the_shipped_mazes_are_the_files_compiled_in_and_load_by_name() {
    use mphrl::maze::shipped::{self, SHIPPED};
    // One compiled-in maze per file under mazes/, with the file's text: a file added
    // there without a line in SHIPPED fails here.
    let mut names: Vec<String> = shipped_files()
        .iter()
        .map(|f| {
            let relative = f.strip_prefix(mazes_dir()).unwrap().with_extension("");
            relative.to_str().unwrap().replace('\\', "/")
        })
        .collect();
    let mut listed: Vec<String> = SHIPPED.iter().map(|m| m.name.to_string()).collect();
    names.sort();
    listed.sort();
    assert_eq!(listed, names);
    for m in SHIPPED {
        let file = mazes_dir().join(format!("{}.toml", m.name));
        assert_eq!(
            m.toml,
            std::fs::read_to_string(&file).unwrap(),
            "{}",
            m.name
        );
        assert_eq!(
            Maze::shipped(m.name).unwrap(),
            Maze::from_file(&file).unwrap()
        );
        // A reference is a name or a .toml path, and both give the same maze.
        assert_eq!(
            Maze::load(m.name).unwrap(),
            Maze::load(file.to_str().unwrap()).unwrap()
        );
    }
    assert_eq!(
        Maze::shipped("10-maze/03").unwrap().name(),
        load("10-maze/03.toml").name()
    );
    let tasks = shipped::taskset("10-maze");
    assert_eq!(tasks.len(), 10);
    assert_eq!((tasks[0], tasks[9]), ("10-maze/01", "10-maze/10"));
    assert_eq!(shipped::taskset("corridors").len(), 12);
    assert!(shipped::taskset("10-maz").is_empty());
    // Errors name what was given: an unknown name lists the shipped ones, a missing
    // file says it cannot be read.
    for unknown in ["10-maze/11", "mazes/l-maze", "L-Maze"] {
        let e = Maze::load(unknown).unwrap_err();
        assert!(matches!(e, MazeError::Unknown { .. }), "{e}");
        assert_eq!(e.file(), unknown);
        assert!(e.to_string().contains("10-maze/01 .. 10-maze/10"), "{e}");
    }
    let e = Maze::load("no/such/maze.toml").unwrap_err();
    assert!(matches!(e, MazeError::Io { .. }), "{e}");
    assert!(e.to_string().starts_with("no/such/maze.toml: "), "{e}");
}

fn dist(a: [f32; 2], b: [f32; 2]) -> f32 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

#[test]
fn ten_maze_is_the_authors_taskset() {
    use Direction::*;
    let expected = [
        [E, S, E, N, E],
        [N, E, S, E, S],
        [W, N, E, N, E],
        [S, W, S, W, N],
        [E, S, E, S, E],
        [N, W, N, W, N],
        [E, N, W, N, W],
        [N, E, N, W, N],
        [E, S, W, S, E],
        [S, W, S, W, S],
    ];
    for (i, dirs) in expected.iter().enumerate() {
        let maze = load(&format!("10-maze/{:02}.toml", i + 1));
        assert_eq!(directions(&maze), dirs.to_vec(), "task {}", i + 1);
        assert_eq!(maze.start(), [0.0, 0.0]);
        assert_eq!(maze.corridor_width(), 6.0);
        assert_eq!(maze.success_radius(), 3.0);
        for c in maze.corridors() {
            assert_eq!(dist(c.from, c.to), 8.0);
        }
    }
    assert_eq!(load("10-maze/01.toml").goal(), [24.0, 0.0]);
    assert_eq!(load("10-maze/10.toml").goal(), [-16.0, -24.0]);
}

#[test]
fn ten_maze_v2_source_task_lacks_two_directions() {
    let used = |maze: &Maze| {
        let mut seen = [false; 4];
        for d in directions(maze) {
            seen[d.index()] = true;
        }
        seen
    };
    let first = load("10-maze-v2/01.toml");
    assert_eq!(used(&first), [true, true, false, false]);
    let mut later = [false; 4];
    let mut reusing_pair = 0;
    for i in 2..=10 {
        let maze = load(&format!("10-maze-v2/{i:02}.toml"));
        assert_eq!(maze.corridors().len(), 5);
        assert!(maze.corridors().iter().all(|c| dist(c.from, c.to) == 8.0));
        let seen = used(&maze);
        if seen[0] && seen[1] {
            reusing_pair += 1;
        }
        for k in 0..4 {
            later[k] |= seen[k];
        }
    }
    assert_eq!(later, [true; 4]);
    assert!(reusing_pair >= 2, "{reusing_pair}");
}

#[test]
fn corridor_environments_start_at_the_junction() {
    for d in Direction::ALL {
        for k in 1..=3 {
            let name = format!("corridors/{}-{k}.toml", d.to_string().to_lowercase());
            let maze = load(&name);
            assert_eq!(maze.start(), [0.0, 0.0], "{name}");
            let [ux, uy] = d.unit();
            assert_eq!(maze.goal(), [8.0 * ux, 8.0 * uy], "{name}");
            // The start lies in the region of the primitive being learned.
            assert_eq!(
                maze.labels(maze.start(), [0.0, 0.0]).corridor as usize,
                d.index()
            );
            assert!(close(maze.path_distance(maze.start()), 8.0), "{name}");
            assert_eq!(maze.corridors().len(), if k == 3 { 1 } else { 2 });
        }
    }
}

// ---------------------------------------------------------------------------------------
// Geometry of the L-Maze and D-Maze

#[test]
fn l_maze_walls_are_the_six_expected_boxes() {
    let maze = load("l-maze.toml");
    assert_eq!(
        maze.outline(),
        [
            [-3.0, 3.0],
            [9.0, 3.0],
            [9.0, 15.0],
            [15.0, 15.0],
            [15.0, -3.0],
            [-3.0, -3.0]
        ]
    );
    // (centre x, centre y, half x, half y); every wall is 0.8 tall standing on z = 0.
    let expected = [
        (2.875, 3.125, 6.125, 0.125), // north side of E corridor, to the inner corner
        (8.875, 9.125, 0.125, 6.125), // west side of N corridor, from the inner corner
        (12.0, 15.125, 3.25, 0.125),  // cap beyond the goal
        (15.125, 6.0, 0.125, 9.25),   // east side of N corridor and outer turn
        (6.0, -3.125, 9.25, 0.125),   // south side of E corridor and outer turn
        (-3.125, 0.0, 0.125, 3.25),   // cap behind the start
    ];
    assert_eq!(maze.walls().len(), 6);
    for (wall, (cx, cy, hx, hy)) in maze.walls().iter().zip(expected) {
        assert_eq!(wall.center, [cx, cy, 0.4], "{wall:?}");
        assert_eq!(wall.half_extents, [hx, hy, 0.4], "{wall:?}");
    }
    assert_eq!(maze.bounds(), rect([-3.25, -3.25], [15.25, 15.25]));
}

#[test]
fn walls_close_every_shipped_maze_and_stay_out_of_the_free_space() {
    for file in shipped_files() {
        let maze = Maze::from_file(&file).unwrap();
        let t = maze.wall_thickness();
        let in_wall = |p: [f32; 2]| maze.walls().iter().any(|w| w.footprint().contains(p));
        let outline = maze.outline();
        let m = outline.len();
        assert_eq!(maze.walls().len(), m);
        assert_eq!(m, 2 * maze.waypoints().len());
        for k in 0..m {
            let (a, b) = (outline[k], outline[(k + 1) % m]);
            let u = Direction::of_vector([b[0] - a[0], b[1] - a[1]])
                .unwrap()
                .unit();
            let out = [-u[1], u[0]];
            let len = dist(a, b);
            // Just outside the edge, along its whole length and around its corners.
            for s in 0..=100 {
                let along = -0.9 * t + (len + 1.8 * t) * s as f32 / 100.0;
                let p = [
                    a[0] + along * u[0] + 0.5 * t * out[0],
                    a[1] + along * u[1] + 0.5 * t * out[1],
                ];
                // Near a reflex vertex the point may be inside the free space of the other corridor.
                assert!(
                    in_wall(p) || maze.contains(p),
                    "{}: {p:?} is a gap",
                    file.display()
                );
                if (0.0..=len).contains(&along) {
                    assert!(in_wall(p), "{}: {p:?} not walled", file.display());
                }
            }
        }
        // No wall covers free space of positive area.
        for wall in maze.walls() {
            let f = wall.footprint();
            for region in maze.regions() {
                let r = region.rect;
                let overlap = (f.max[0].min(r.max[0]) - f.min[0].max(r.min[0])).max(0.0)
                    * (f.max[1].min(r.max[1]) - f.min[1].max(r.min[1])).max(0.0);
                assert_eq!(overlap, 0.0, "{}: {wall:?} in {region:?}", file.display());
            }
            assert_eq!(maze.bounds().union(&f), maze.bounds());
        }
    }
}

#[test]
fn l_maze_regions_and_labels() {
    let maze = load("l-maze.toml");
    assert_eq!(maze.regions()[0].rect, rect([-3.0, -3.0], [9.0, 3.0]));
    assert_eq!(maze.regions()[1].rect, rect([9.0, -3.0], [15.0, 15.0]));
    assert_eq!(maze.corridors()[0].rect, rect([-3.0, -3.0], [15.0, 3.0]));
    assert_eq!(maze.corridors()[1].rect, rect([9.0, -3.0], [15.0, 15.0]));
    assert_eq!(maze.region([0.0, 0.0]), 0);
    assert_eq!(
        maze.region([9.0, 0.0]),
        0,
        "shared boundary goes to the first region"
    );
    assert_eq!(
        maze.region([10.0, 0.0]),
        1,
        "turn square goes to the outgoing corridor"
    );
    assert_eq!(
        maze.region([-5.0, 0.0]),
        0,
        "behind the start: nearest region"
    );
    assert_eq!(maze.region([20.0, 10.0]), 1);
    // Inside the wall block: 6 m from region 1, 7 m from region 0.
    assert_eq!(maze.region([3.0, 10.0]), 1);
    assert!(!maze.contains([3.0, 10.0]) && maze.contains([15.0, 15.0]));
    assert_eq!(maze.turn_at([10.0, 0.0]), Some(1));
    assert_eq!(maze.turn_at([12.0, 10.0]), None);

    // In the turn square, moving E: corner confusion between E and N.
    let l = maze.labels([10.0, 0.0], [1.0, 0.5]);
    assert_eq!((l.corridor, l.hv, l.velocity), (1, 1, 0));
    assert_eq!(l.extra, [0.0, 1.0, 0.0, 0.0, 0.0]);
    assert_eq!(l.corner, [0.5, 0.5, 0.0, 0.0]);
    // In the first corridor, moving mostly S.
    let l = maze.labels([0.0, 0.0], [0.2, -1.0]);
    assert_eq!((l.corridor, l.hv, l.velocity), (0, 0, 1));
    assert_eq!(l.extra, [1.0, 0.0, 0.0, 0.0, 1.0]);
    assert_eq!(l.corner, [1.0, 0.0, 0.0, 0.0]);
    // In the N corridor past the turn square; |vx| = |vy| counts as horizontal.
    let l = maze.labels([12.0, 10.0], [-0.5, 0.5]);
    assert_eq!((l.corridor, l.hv, l.velocity), (1, 1, 0));
    assert_eq!(l.extra, [0.0, 1.0, 0.0, 0.0, 0.0]);
    assert_eq!(l.corner, [0.0, 1.0, 0.0, 0.0]);
}

#[test]
fn d_maze_regions_and_labels() {
    let maze = load("d-maze.toml");
    assert_eq!(
        directions(&maze),
        [Direction::E, Direction::N, Direction::W, Direction::S]
    );
    let rects: Vec<Rect> = maze.regions().iter().map(|r| r.rect).collect();
    assert_eq!(
        rects,
        [
            rect([-3.0, -3.0], [9.0, 3.0]),
            rect([9.0, -3.0], [15.0, 9.0]),
            rect([-3.5, 9.0], [15.0, 15.0]),
            rect([-9.5, -3.0], [-3.5, 15.0]),
        ]
    );
    let l = maze.labels([-6.5, 5.0], [0.0, -1.0]);
    assert_eq!((l.corridor, l.hv, l.velocity), (3, 1, 1));
    assert_eq!(l.extra, [0.0, 0.0, 0.0, 1.0, 1.0]);
    assert_eq!(l.corner, [0.0, 0.0, 0.0, 1.0]);
    let l = maze.labels([0.0, 12.0], [-1.0, 0.0]);
    assert_eq!((l.corridor, l.hv, l.velocity), (2, 0, 0));
    // Turn squares: N→W at (12, 12), W→S at (−6.5, 12).
    let l = maze.labels([13.0, 13.0], [0.0, 1.0]);
    assert_eq!(l.corridor, 2);
    assert_eq!(l.corner, [0.0, 0.5, 0.5, 0.0]);
    let l = maze.labels([-5.0, 13.0], [-1.0, 0.0]);
    assert_eq!(l.corridor, 3);
    assert_eq!(l.corner, [0.0, 0.0, 0.5, 0.5]);
    assert_eq!(l.extra, [0.0, 0.0, 0.0, 1.0, 0.0]);
}

// ---------------------------------------------------------------------------------------
// Path distance

#[test]
fn l_maze_path_distances_by_hand() {
    let maze = load("l-maze.toml");
    let root90 = 90f32.sqrt();
    // Start → inner corner (9, 3) → goal (12, 12): 2·√90.
    assert!(close(maze.path_distance([0.0, 0.0]), 2.0 * root90));
    assert!(close(2.0 * root90, 18.973_665));
    assert!(close(maze.path_distance([8.0, 2.0]), 2f32.sqrt() + root90));
    // In the goal corridor (and its turn square) it is the straight line.
    assert!(close(maze.path_distance([10.0, 5.0]), 53f32.sqrt()));
    assert!(close(maze.path_distance([11.0, -2.0]), 197f32.sqrt()));
    assert_eq!(maze.path_distance(maze.goal()), 0.0);
    // Behind the start cap: clamped to (−3, 0) first.
    assert!(close(
        maze.path_distance([-10.0, 0.0]),
        153f32.sqrt() + root90
    ));
}

#[test]
fn d_maze_path_distances_by_hand() {
    let maze = load("d-maze.toml");
    let root90 = 90f32.sqrt();
    // Start → (9, 3) → (9, 9) → (−3.5, 9) → goal (−6.5, 0).
    assert!(close(
        maze.path_distance([0.0, 0.0]),
        root90 + 6.0 + 12.5 + root90
    ));
    assert!(close(
        maze.path_distance([5.0, 12.0]),
        81.25f32.sqrt() + root90
    ));
    assert!(close(maze.path_distance([-6.5, 6.0]), 6.0));
    // From the N corridor straight to the second inner corner (9, 9).
    assert!(close(
        maze.path_distance([12.0, 6.0]),
        18f32.sqrt() + 12.5 + root90
    ));
}

#[test]
fn path_distance_is_continuous_along_random_walks() {
    let mut mazes = vec![
        load("l-maze.toml"),
        load("d-maze.toml"),
        load("10-maze/07.toml"),
    ];
    mazes.extend((0..5).map(|seed| generate(&GenerateParams::default(), seed).unwrap()));
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for maze in &mazes {
        for _ in 0..200 {
            // A walk from a uniform point of a random region.
            let r = maze.regions()[rng.random_range(0..maze.regions().len())].rect;
            let mut p = [
                rng.random_range(r.min[0]..r.max[0]),
                rng.random_range(r.min[1]..r.max[1]),
            ];
            let mut d = maze.path_distance(p);
            for _ in 0..50 {
                let angle = rng.random_range(0.0..std::f32::consts::TAU);
                let q = [p[0] + 0.1 * angle.cos(), p[1] + 0.1 * angle.sin()];
                if !maze.contains(q) {
                    continue;
                }
                let e = maze.path_distance(q);
                assert!(
                    (e - d).abs() <= 0.1 + 1e-3,
                    "{}: {p:?} {d} → {q:?} {e}",
                    maze.name()
                );
                assert!(e >= dist(q, maze.goal()) - EPS);
                (p, d) = (q, e);
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Validation errors

fn with_waypoints(waypoints: &str) -> String {
    format!("name = \"bad\"\nwaypoints = {waypoints}\n")
}

#[test]
fn chain_errors_name_the_segment() {
    let e = error_of(&with_waypoints("[[0, 0]]"));
    assert!(
        matches!(e, MazeError::TooFewWaypoints { count: 1, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("`waypoints`"));

    let e = error_of(&with_waypoints("[[0, 0], [12, 0], [14, 12]]"));
    assert!(
        matches!(e, MazeError::DiagonalSegment { segment: 1, .. }),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains("segment 1 from (12, 0) to (14, 12) is diagonal"),
        "{e}"
    );

    let e = error_of(&with_waypoints("[[0, 0], [0, 0], [12, 0]]"));
    assert!(
        matches!(e, MazeError::ZeroLengthSegment { segment: 0, .. }),
        "{e}"
    );

    let e = error_of(&with_waypoints("[[0, 0], [12, 0], [4, 0]]"));
    assert!(matches!(e, MazeError::Reversal { segment: 1, .. }), "{e}");
    assert!(e.to_string().contains("from (12, 0) to (4, 0)"), "{e}");

    let e = error_of(&with_waypoints("[[0, 0], [12, 0], [20, 0]]"));
    assert!(
        matches!(e, MazeError::StraightContinuation { index: 1, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("remove it"), "{e}");

    let e = error_of(&with_waypoints("[[0, 0], [6, 0], [6, 12]]"));
    assert!(
        matches!(e, MazeError::SegmentTooShort { segment: 0, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("corridor_width = 6"), "{e}");

    // The S corridor runs back through the start corridor.
    let e = error_of(&with_waypoints(
        "[[0, 0], [12, 0], [12, 12], [0, 12], [0, -12]]",
    ));
    assert!(
        matches!(
            e,
            MazeError::CorridorsOverlap {
                first: 0,
                second: 3,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("corridors 0 and 3 overlap"), "{e}");

    // The authors' D-Maze waypoints with one 6 m width: the S corridor touches the start.
    let e = error_of(&with_waypoints(
        "[[0, 0], [12, 0], [12, 12], [-6, 12], [-6, 0]]",
    ));
    assert!(
        matches!(e, MazeError::CorridorsTooClose { first: 0, second: 3, gap, .. } if gap == 0.0),
        "{e}"
    );
    // 0.2 m apart is still closer than one 0.25 m wall.
    let e = error_of(&with_waypoints(
        "[[0, 0], [12, 0], [12, 12], [-6.2, 12], [-6.2, 0]]",
    ));
    assert!(
        matches!(
            e,
            MazeError::CorridorsTooClose {
                first: 0,
                second: 3,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("wall_thickness = 0.25"), "{e}");
}

#[test]
fn size_errors_name_the_field() {
    let l = "name = \"bad\"\nwaypoints = [[0, 0], [12, 0], [12, 12]]\n";
    for (line, field) in [
        ("corridor_width = 0.0", "corridor_width"),
        ("wall_thickness = -0.25", "wall_thickness"),
        ("wall_height = nan", "wall_height"),
        ("success_radius = 0.0", "success_radius"),
        ("corridor_width = inf", "corridor_width"),
    ] {
        let e = error_of(&format!("{l}{line}\n"));
        match &e {
            MazeError::InvalidValue { field: f, .. } => assert_eq!(f, field, "{e}"),
            other => panic!("{line}: {other}"),
        }
        assert!(e.to_string().contains(&format!("field `{field}`")), "{e}");
    }
    let e = error_of("name = \"bad\"\nwaypoints = [[0, 0], [nan, 0]]\n");
    assert!(
        e.to_string().contains("field `waypoints[1]` is [NaN, 0.0]"),
        "{e}"
    );
    let e = error_of(&format!("{l}start = [0, -inf]\n"));
    assert!(e.to_string().contains("field `start`"), "{e}");
    let e = error_of(&format!("{l}start = [5, 10]\n"));
    assert!(matches!(e, MazeError::StartOutside { .. }), "{e}");
    assert!(e.to_string().contains("field `start` (5, 10)"), "{e}");
    // A start in the free space away from the first waypoint is fine.
    let maze = Maze::from_toml_str(&format!("{l}start = [12, 12]\n"), "ok.toml").unwrap();
    assert_eq!(maze.start(), [12.0, 12.0]);
}

#[test]
fn parse_errors_name_the_key() {
    let e = error_of("name = \"bad\"\nwaypoints = [[0, 0], [12, 0]]\ncolour = \"red\"\n");
    assert!(matches!(e, MazeError::Parse { .. }), "{e}");
    let text = e.to_string();
    assert!(text.contains("colour") && text.contains("line 3"), "{text}");
    let e = error_of("waypoints = [[0, 0], [12, 0]]\n");
    assert!(e.to_string().contains("name"), "{e}");
    let e = error_of("name = \"bad\"\nwaypoints = [[0, 0, 1], [12, 0]]\n");
    assert!(matches!(e, MazeError::Parse { .. }), "{e}");
    assert!(e.to_string().contains("expected a point [x, y]"), "{e}");
    let e = error_of("name = \"bad\"\nwaypoints = [[0, 0], [12, 0]]\nstart = [1]\n");
    assert!(
        e.to_string()
            .contains("invalid length 1, expected a point [x, y]"),
        "{e}"
    );
}

#[test]
fn file_errors_name_the_file() {
    let missing = mazes_dir().join("no-such-maze.toml");
    let e = Maze::from_file(&missing).unwrap_err();
    assert!(matches!(e, MazeError::Io { .. }));
    assert!(
        e.to_string().starts_with(&missing.display().to_string()),
        "{e}"
    );

    let dir = scratch_dir("file-errors");
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, with_waypoints("[[0, 0], [12, 0], [14, 12]]")).unwrap();
    let e = Maze::from_file(&bad).unwrap_err();
    assert!(
        e.to_string()
            .starts_with(&format!("{}: field `waypoints`", bad.display())),
        "{e}"
    );

    let e = Maze::new(MazeSpec::new("bad", vec![[0.0, 0.0]])).unwrap_err();
    assert!(e.to_string().starts_with("<spec>: "), "{e}");
}

#[test]
fn spec_defaults_and_round_trip() {
    let maze = Maze::new(MazeSpec::new(
        "L",
        vec![[0.0, 0.0], [12.0, 0.0], [12.0, 12.0]],
    ))
    .unwrap();
    assert_eq!(maze, load("l-maze.toml").clone_with_name("L"));
    assert_eq!(
        (
            maze.corridor_width(),
            maze.wall_thickness(),
            maze.wall_height(),
            maze.success_radius()
        ),
        (6.0, 0.25, 0.8, 3.0)
    );
    let custom = "name = \"narrow\"\nwaypoints = [[0, 0], [0, -10.5], [7.5, -10.5]]\n\
                  corridor_width = 4.0\nwall_thickness = 0.5\nwall_height = 1.5\n\
                  success_radius = 1.25\nstart = [0, -3]\n";
    let maze = Maze::from_toml_str(custom, "<string>").unwrap();
    assert_eq!(maze.success_radius(), 1.25);
    assert_eq!(maze.walls()[0].half_extents[2], 0.75);
    let text = maze.to_toml();
    assert_eq!(Maze::from_toml_str(&text, "<string>").unwrap(), maze);
    assert_eq!(toml::from_str::<MazeSpec>(&text).unwrap(), maze.spec());
}

trait CloneWithName {
    fn clone_with_name(&self, name: &str) -> Maze;
}

impl CloneWithName for Maze {
    fn clone_with_name(&self, name: &str) -> Maze {
        Maze::new(MazeSpec {
            name: name.to_string(),
            ..self.spec()
        })
        .unwrap()
    }
}

// ---------------------------------------------------------------------------------------
// Generator

#[test]
fn generator_is_deterministic_and_valid() {
    let params = GenerateParams::default();
    assert_eq!(
        generate(&params, 42).unwrap(),
        generate(&params, 42).unwrap()
    );
    let mut distinct = std::collections::HashSet::new();
    for seed in 0..300 {
        let maze = generate(&params, seed).unwrap();
        assert_eq!(maze.waypoints()[0], [0.0, 0.0]);
        assert_eq!(maze.corridors().len(), 5);
        for c in maze.corridors() {
            let length = dist(c.from, c.to);
            assert!(
                (8.0..=12.0).contains(&length) && (2.0 * length).fract() == 0.0,
                "{length}"
            );
        }
        assert_eq!(
            Maze::from_toml_str(&maze.to_toml(), "<string>").unwrap(),
            maze
        );
        distinct.insert(maze.to_toml());
    }
    assert!(distinct.len() > 290, "{}", distinct.len());
    let long = GenerateParams {
        corridors: 12,
        length_min: 6.5,
        length_max: 20.0,
        corridor_width: 4.0,
        name: "long".into(),
        ..params.clone()
    };
    for seed in 0..20 {
        let maze = generate(&long, seed).unwrap();
        assert_eq!((maze.corridors().len(), maze.corridor_width()), (12, 4.0));
    }
}

#[test]
fn generator_rejects_bad_parameters() {
    let base = GenerateParams::default();
    let field_of = |params: GenerateParams| match generate(&params, 0).unwrap_err() {
        MazeError::InvalidValue { file, field, .. } => {
            assert_eq!(file, "<generated>");
            field
        }
        other => panic!("{other}"),
    };
    assert_eq!(
        field_of(GenerateParams {
            corridors: 0,
            ..base.clone()
        }),
        "corridors"
    );
    assert_eq!(
        field_of(GenerateParams {
            length_min: 6.0,
            ..base.clone()
        }),
        "length_min"
    );
    assert_eq!(
        field_of(GenerateParams {
            length_min: 8.1,
            length_max: 8.4,
            ..base.clone()
        }),
        "length_max"
    );
    assert_eq!(
        field_of(GenerateParams {
            wall_height: 0.0,
            ..base.clone()
        }),
        "wall_height"
    );
    // A chain this long always runs into itself.
    let e = generate(
        &GenerateParams {
            corridors: 300,
            ..base
        },
        0,
    )
    .unwrap_err();
    assert!(
        matches!(e, MazeError::GenerationFailed { tries: 1000, .. }),
        "{e}"
    );
    assert!(e.to_string().starts_with("<generated>: "));
}

// ---------------------------------------------------------------------------------------
// Picture

fn scratch_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn maze_pictures_are_written() {
    let dir = scratch_dir("maze-pictures");
    for (file, stem) in [("l-maze.toml", "l-maze"), ("10-maze/03.toml", "10-maze-03")] {
        let maze = load(file);
        let png = dir.join(format!("{stem}.png"));
        let svg = dir.join(format!("{stem}.svg"));
        draw_maze(&maze, &png).unwrap();
        draw_maze(&maze, &svg).unwrap();
        let bytes = std::fs::read(&png).unwrap();
        assert!(
            bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.len() > 10_000,
            "{}",
            bytes.len()
        );
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(
            text.starts_with("<svg") && text.contains(maze.name()),
            "{}",
            &text[..100]
        );
        // A rectangle per region and per wall at least.
        let rects = text.matches("<rect").count();
        assert!(rects > maze.regions().len() + maze.walls().len(), "{rects}");
        // No partial files are left behind.
        assert!(!dir.join(format!(".{stem}.partial.png")).exists());
    }
    let e = draw_maze(&load("l-maze.toml"), &dir.join("l-maze.jpg")).unwrap_err();
    assert!(
        e.to_string()
            .starts_with(&dir.join("l-maze.jpg").display().to_string()),
        "{e}"
    );
    assert!(e.to_string().contains(".png or .svg"), "{e}");
    let e = draw_maze(&load("l-maze.toml"), &dir.join("missing-dir/l.png")).unwrap_err();
    assert!(e.to_string().contains("missing-dir"), "{e}");
}
