//! The `mphrl` command line: exit codes, messages and files.

use std::path::PathBuf;
use std::process::Command;

fn mphrl(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_mphrl"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the mphrl binary runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mphrl-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn maze_validate_accepts_the_shipped_mazes_and_names_a_bad_file() {
    let ok = mphrl(&[
        "maze",
        "validate",
        "mazes/l-maze.toml",
        "mazes/d-maze.toml",
        "mazes/10-maze/01.toml",
    ]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let bad = scratch("bad.toml");
    std::fs::write(&bad, "name = \"x\"\nwaypoints = [[0, 0], [3, 4]]\n").unwrap();
    let out = mphrl(&["maze", "validate", bad.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.toml") && err.contains("waypoints"),
        "{err}"
    );
}

#[test]
fn maze_generate_then_validate_and_show() {
    let file = scratch("gen.toml");
    let out = mphrl(&[
        "maze",
        "generate",
        "--seed",
        "5",
        "--corridors",
        "4",
        "--out",
        file.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(mphrl(&["maze", "validate", file.to_str().unwrap()])
        .status
        .success());
    let pic = scratch("gen.svg");
    let out = mphrl(&[
        "maze",
        "show",
        file.to_str().unwrap(),
        "--out",
        pic.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(std::fs::metadata(&pic).unwrap().len() > 1000);
}

#[test]
fn robot_show_prints_the_ant_and_rejects_a_missing_file() {
    let out = mphrl(&["robot", "show", "robots/ant.urdf"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("hip_1") && text.contains("0.9108"), "{text}");
    let out = mphrl(&["robot", "show", "robots/missing.urdf"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.urdf"));
}

#[test]
fn replay_writes_one_state_row_per_action_row() {
    let actions = scratch("actions.csv");
    let mut text = String::from("hip_4,ankle_4,hip_1,ankle_1,hip_2,ankle_2,hip_3,ankle_3\n");
    for t in 0..30 {
        let a = (t as f32 * 0.3).sin();
        text += &format!("{a},0,{a},0,{a},0,{a},0\n");
    }
    std::fs::write(&actions, text).unwrap();
    let states = scratch("states.csv");
    for maze in ["mazes/l-maze.toml", "none"] {
        let out = mphrl(&[
            "replay",
            "--maze",
            maze,
            "--actions",
            actions.to_str().unwrap(),
            "--out",
            states.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let csv = std::fs::read_to_string(&states).unwrap();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 31, "header + 30 rows");
        assert!(lines[0].starts_with("time,x,y,z,qw,qx,qy,qz,hip_1"));
        assert_eq!(lines[1].split(',').count(), 18);
    }
    std::fs::write(&actions, "1,2,3\n").unwrap();
    let out = mphrl(&[
        "replay",
        "--maze",
        "none",
        "--actions",
        actions.to_str().unwrap(),
        "--out",
        states.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("expected 8 actions"));
}

#[test]
fn train_writes_a_run_directory_and_resumes_it() {
    let dir = scratch("run");
    let _ = std::fs::remove_dir_all(&dir);
    let d = dir.to_str().unwrap();
    let out = mphrl(&[
        "train",
        "point-l-maze-mphrl",
        "--out",
        d,
        "--max-steps",
        "8192",
        "--quiet",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("--resume") && stdout.contains(d),
        "{stdout}"
    );
    for f in ["config.toml", "metrics.csv", "tasks.csv", "checkpoint.bin"] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    // Starting again over an existing run is refused; --resume continues it.
    let again = mphrl(&[
        "train",
        "point-l-maze-mphrl",
        "--out",
        d,
        "--max-steps",
        "8192",
        "--quiet",
    ]);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("holds a run already"));
    let out = mphrl(&[
        "train",
        "point-l-maze-mphrl",
        "--out",
        d,
        "--max-steps",
        "16384",
        "--quiet",
        "--resume",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = std::fs::read_to_string(dir.join("metrics.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows, 1 + 4, "header and 4 iterations of 4096 steps");
    // The resolved configuration reruns as a file; an unknown key is named.
    let cfg = std::fs::read_to_string(dir.join("config.toml")).unwrap();
    let bad = scratch("bad-config.toml");
    std::fs::write(&bad, cfg.replace("[lifelong]", "[lifelong]\nbudget = 5")).unwrap();
    let out = mphrl(&[
        "train",
        bad.to_str().unwrap(),
        "--out",
        scratch("never").to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad-config.toml") && err.contains("budget"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn presets_lists_every_preset_with_a_line() {
    let out = mphrl(&["presets"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for name in [
        "quickstart",
        "point-10-maze-mphrl",
        "ant-10-maze-ppo",
        "ant-l-maze-mphrl",
    ] {
        assert!(
            text.lines().any(|l| l.starts_with(name)),
            "{name} missing from {text}"
        );
    }
}

#[test]
fn expert_solves_a_task_and_its_actions_replay_to_the_same_states() {
    let (states, actions, gif) = (
        scratch("expert.csv"),
        scratch("expert-actions.csv"),
        scratch("expert.gif"),
    );
    let out = mphrl(&[
        "expert",
        "--task",
        "2",
        "--seed",
        "1",
        "--out",
        states.to_str().unwrap(),
        "--actions",
        actions.to_str().unwrap(),
        "--gif",
        gif.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.starts_with("task-2 seed 1: solved in "), "{stdout}");
    let gif_bytes = std::fs::read(&gif).unwrap();
    assert_eq!(&gif_bytes[..3], b"GIF");

    let replayed = scratch("replayed.csv");
    let out = mphrl(&[
        "replay",
        "--pick-place",
        "task-2",
        "--seed",
        "1",
        "--actions",
        actions.to_str().unwrap(),
        "--out",
        replayed.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("(solved)"), "{stdout}");
    let a = std::fs::read_to_string(&states).unwrap();
    let b = std::fs::read_to_string(&replayed).unwrap();
    assert_eq!(a, b, "the replay reproduces the expert's states exactly");
    assert!(a.starts_with("time,arm_root,"));
    // The last row: both boxes done (stage −1), done = 1.
    let last: Vec<&str> = a.lines().last().unwrap().split(',').collect();
    assert_eq!(&last[15..17], &["-1", "-1"]);
    assert_eq!(last[18], "1");
}

#[test]
fn pick_place_bad_input_gets_clear_errors() {
    let out = mphrl(&["expert", "--task", "task-8"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--task task-8") && err.contains("task-0 .. task-7"),
        "{err}"
    );

    let short = scratch("short.csv");
    std::fs::write(&short, "0,0,0,0,0\n0,0,0,0\n").unwrap();
    let states = scratch("never.csv");
    let out = mphrl(&[
        "replay",
        "--pick-place",
        "0",
        "--actions",
        short.to_str().unwrap(),
        "--out",
        states.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("short.csv: line 2: expected 5 actions"),
        "{err}"
    );
    assert!(!states.exists(), "nothing is written on bad input");

    let nan = scratch("nan.csv");
    std::fs::write(&nan, "0,0,NaN,0,0\n").unwrap();
    let out = mphrl(&[
        "replay",
        "--pick-place",
        "0",
        "--actions",
        nan.to_str().unwrap(),
        "--out",
        states.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("finite"), "{err}");
}
