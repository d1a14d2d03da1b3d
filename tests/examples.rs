//! Runs the example programs (`cargo test` builds them next to the test binaries) and
//! checks what they print. They are outside crates of mphrl, as an embedding program is, and
//! run from an empty directory: the shipped mazes they load by name travel in the library.

use std::path::PathBuf;
use std::process::Command;

/// Runs `examples/<name>.rs`'s binary from an empty directory; returns its standard output.
fn run_example(name: &str) -> String {
    // Test binaries live in target/<profile>/deps, examples in target/<profile>/examples.
    let exe = std::env::current_exe().expect("the test binary's path");
    let profile_dir = exe
        .parent()
        .and_then(|deps| deps.parent())
        .expect("target/<profile>/deps");
    let bin: PathBuf = profile_dir
        .join("examples")
        .join(format!("{name}{}", std::env::consts::EXE_SUFFIX));
    assert!(
        bin.is_file(),
        "{} is missing: `cargo test` builds the examples (or run `cargo build --release --examples`)",
        bin.display()
    );
    let empty = std::env::temp_dir().join(format!("mphrl-example-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&empty);
    std::fs::create_dir_all(&empty).unwrap();
    let out = Command::new(&bin)
        .current_dir(&empty)
        .output()
        .expect("the example runs");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{name} failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

#[test]
fn insert_robot_prints_the_actuator_map_and_drives_the_hip_to_its_limit() {
    let out = run_example("insert_robot");
    for (k, joint) in mphrl::robot::ant::ACTION_JOINTS.iter().enumerate() {
        assert!(
            out.contains(&format!("{k}: {joint:<8} gear   150")),
            "{out}"
        );
    }
    // 75 N·m on hip_1 for 0.2 s drives it to its 30-degree (0.5236 rad) limit.
    let last = out.lines().last().unwrap();
    assert!(last.contains("hip_1 = +0.52"), "{last}");
}

#[test]
fn maze_walls_reads_the_corridor_geometry() {
    let out = run_example("maze_walls");
    // L-Maze, width 6: from the start the E corridor runs 15 m to its end wall, 3 m to the
    // side walls; at the first turn the N corridor opens 15 m up and back to the start.
    assert!(
        out.contains("at (  0.0,   0.0): [15.00, 3.00, 3.00, 3.00]"),
        "{out}"
    );
    assert!(
        out.contains("at ( 12.0,   0.0): [3.00, 15.00, 15.00, 3.00]"),
        "{out}"
    );
}

#[test]
fn drive_ant_maze_walks_the_ant_up_the_first_corridor() {
    let out = run_example("drive_ant_maze");
    assert!(out.contains("observation: 87 entries"), "{out}");
    assert!(out.contains("corridor E"), "{out}");
    let ret: f32 = out
        .lines()
        .last()
        .and_then(|l| l.strip_prefix("return "))
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no return line:\n{out}"));
    // Progress along the E corridor outweighs the control cost of the open-loop trot.
    assert!(ret > 20.0, "return {ret}");
}

/// The embedder crate (`examples/embedder`, on crates.io Rapier, outside the workspace)
/// checks its build against `reference.txt`; this build (the patched Rapier) must give the
/// same lines: the patch changes nothing on the settings both builds have.
#[test]
fn the_reference_rollouts_are_the_embedder_crates_reference() {
    let lines: Vec<String> = mphrl::replay::reference_rollouts()
        .iter()
        .map(ToString::to_string)
        .collect();
    let reference = include_str!("../examples/embedder/reference.txt");
    assert_eq!(
        lines,
        reference.lines().collect::<Vec<_>>(),
        "this build's lines (examples/embedder/reference.txt):\n{}",
        lines.join("\n")
    );
    // The patched Rapier's settings are this build's to use.
    for name in ["mass-matrix-per-step", "mujoco-motion"] {
        assert!(mphrl::sim::SimConfig::setting(name).is_ok(), "{name}");
    }
}
