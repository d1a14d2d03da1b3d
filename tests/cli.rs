//! The `mphrl` command line: exit codes, messages and files.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn mphrl(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_mphrl"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the mphrl binary runs")
}

/// Runs the binary in `dir` (an empty directory: none of the repository's files there).
fn mphrl_in(dir: &Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_mphrl"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the mphrl binary runs")
}

/// A new empty directory `name` under the scratch directory.
fn empty_dir(name: &str) -> PathBuf {
    let dir = scratch(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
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
    stdout(&ok);
    let bad = scratch("bad.toml");
    std::fs::write(&bad, "name = \"x\"\nwaypoints = [[0, 0], [3, 4]]\n").unwrap();
    let out = mphrl(&["maze", "validate", bad.to_str().unwrap()]);
    let err = stderr(&out);
    assert!(
        err.contains("bad.toml") && err.contains("waypoints"),
        "{err}"
    );
    // A missing file: its name and the OS's reason, said once.
    let out = mphrl(&["maze", "validate", "mazes/missing.toml"]);
    let err = stderr(&out);
    assert!(err.contains("mazes/missing.toml"), "{err}");
    assert_eq!(err.matches("os error").count(), 1, "{err}");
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
    stdout(&out);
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
    stdout(&out);
    assert!(std::fs::metadata(&pic).unwrap().len() > 1000);
}

#[test]
fn robot_show_prints_the_ant_and_rejects_a_missing_file() {
    let out = mphrl(&["robot", "show", "robots/ant.urdf"]);
    let text = stdout(&out);
    assert!(text.contains("hip_1") && text.contains("0.9108"), "{text}");
    let out = mphrl(&["robot", "show", "robots/missing.urdf"]);
    let err = stderr(&out);
    assert!(err.contains("missing.urdf"), "{err}");
    assert_eq!(err.matches("os error").count(), 1, "{err}");
}

/// The actions of the replay test: all four hips on one sine, ankles at rest.
fn replay_action(t: usize) -> [f32; 8] {
    let a = (t as f32 * 0.3).sin();
    [a, 0.0, a, 0.0, a, 0.0, a, 0.0]
}

/// Torso position, quaternion (w, x, y, z), the 8 hinge angles and the reward after each
/// of `steps` steps of [`replay_action`], by stepping the ant directly: in `maze` (an
/// `AntMaze` without reset noise) or on the empty floor (`none`), at the physics setting
/// `sim`, as text.
fn ant_states(maze: &str, steps: usize, sim: mphrl::sim::SimConfig) -> Vec<Vec<String>> {
    use mphrl::env::{ant::AntBody, AntMaze, AntMazeConfig, Env};
    let config = AntMazeConfig {
        reset_noise: 0.0,
        sim,
        ..AntMazeConfig::default()
    };
    let fields = |ant: &AntBody, reward: f32| {
        let s = ant.state();
        let r = s.rotation;
        let mut f: Vec<String> = [s.position.x, s.position.y, s.position.z, r.w, r.x, r.y, r.z]
            .iter()
            .chain(&s.q)
            .map(|x| x.to_string())
            .collect();
        f.push(reward.to_string());
        f
    };
    if maze == "none" {
        let mut ant = AntBody::new(&config.sim, &[], [0.0, 0.0]);
        ant.reset(0, 0.0);
        (0..steps)
            .map(|t| {
                ant.step(&replay_action(t));
                fields(&ant, 0.0)
            })
            .collect()
    } else {
        let maze =
            mphrl::maze::Maze::from_file(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(maze));
        let mut env = AntMaze::new(maze.unwrap(), config);
        let mut obs = vec![0.0; env.observation_dim()];
        env.reset(0, &mut obs);
        (0..steps)
            .map(|t| {
                let step = env.step(&replay_action(t), &mut obs);
                fields(env.ant(), step.reward)
            })
            .collect()
    }
}

#[test]
fn replay_writes_one_state_row_per_action_row() {
    let actions = scratch("actions.csv");
    let mut text = String::from("hip_4,ankle_4,hip_1,ankle_1,hip_2,ankle_2,hip_3,ankle_3\n");
    for t in 0..30 {
        let row: Vec<String> = replay_action(t).iter().map(|a| a.to_string()).collect();
        text += &(row.join(",") + "\n");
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
        stdout(&out);
        let csv = std::fs::read_to_string(&states).unwrap();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 31, "header + 30 rows");
        assert!(lines[0].starts_with("time,x,y,z,qw,qx,qy,qz,hip_1"));
        // Each row is the state of the ant stepped here with the same actions from the
        // noise-free start (in the maze: its reward too), to the last digit.
        let expected = ant_states(maze, 30, mphrl::sim::SimConfig::faithful());
        for (t, (line, want)) in lines[1..].iter().zip(&expected).enumerate() {
            let fields: Vec<&str> = line.split(',').collect();
            assert_eq!(fields.len(), 18);
            assert_eq!(&fields[1..17], &want[..], "row {}", t + 1);
        }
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
    assert!(stderr(&out).contains("expected 8 actions"));
}

/// The replay's state columns (torso pose, hinge angles, reward) of each row of `csv`.
fn replay_states(csv: &str) -> Vec<Vec<String>> {
    csv.lines()
        .skip(1)
        .map(|l| l.split(',').skip(1).take(16).map(str::to_string).collect())
        .collect()
}

#[test]
fn replay_physics_is_a_named_setting_or_a_file_and_a_bad_file_writes_nothing() {
    use mphrl::sim::SimConfig;
    let actions = scratch("physics-actions.csv");
    let rows: Vec<String> = (0..40)
        .map(|t| {
            let row: Vec<String> = replay_action(t).iter().map(|a| a.to_string()).collect();
            row.join(",")
        })
        .collect();
    std::fs::write(&actions, rows.join("\n") + "\n").unwrap();
    let file = scratch("physics.toml");
    std::fs::write(&file, "dt = 0.0125\nsubsteps = 4\nsolver_iterations = 2\n").unwrap();
    let from_file = SimConfig {
        dt: 0.0125,
        substeps: 4,
        solver_iterations: 2,
        ..SimConfig::faithful()
    };
    let states = scratch("physics-states.csv");
    let replay = |physics: &str| {
        let _ = std::fs::remove_file(&states);
        mphrl(&[
            "replay",
            "--maze",
            "none",
            "--actions",
            actions.to_str().unwrap(),
            "--out",
            states.to_str().unwrap(),
            "--physics",
            physics,
        ])
    };
    let mut seen = Vec::new();
    for (physics, sim) in [
        ("fast", SimConfig::fast()),
        (file.to_str().unwrap(), from_file),
    ] {
        stdout(&replay(physics));
        let got = replay_states(&std::fs::read_to_string(&states).unwrap());
        assert_eq!(got, ant_states("none", 40, sim), "--physics {physics}");
        seen.push(got);
    }
    assert_ne!(
        seen[0], seen[1],
        "the two settings give different trajectories"
    );
    std::fs::write(&file, "dt = 0.0125\nsubstep = 4\n").unwrap();
    let err = stderr(&replay(file.to_str().unwrap()));
    assert!(
        err.contains("physics.toml") && err.contains("substep"),
        "{err}"
    );
    assert!(!states.exists(), "a bad setting writes no output");
    let err = stderr(&replay("fastest"));
    assert!(
        err.contains("fastest") && err.contains("not a physics setting"),
        "{err}"
    );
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
    let printed = stdout(&out);
    assert!(
        printed.contains("--resume") && printed.contains(d),
        "{printed}"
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
    assert!(stderr(&again).contains("holds a run already"));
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
    stdout(&out);
    let rows = std::fs::read_to_string(dir.join("metrics.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows, 1 + 4, "header and 4 iterations of 4096 steps");
    // Its health at a glance, a consistent copy, and the copy continues like the original.
    let status = stdout(&mphrl(&["status", d]));
    for part in [
        "task 1/1",
        "16384 steps in all",
        "not running",
        "checkpoint",
    ] {
        assert!(status.contains(part), "{part} missing from {status}");
    }
    // Where the reward comes from: the point maze's two terms of the last iteration, as
    // metrics.csv logged them.
    let metrics = std::fs::read_to_string(dir.join("metrics.csv")).unwrap();
    let header: Vec<&str> = metrics.lines().next().unwrap().split(',').collect();
    let last: Vec<&str> = metrics.lines().last().unwrap().split(',').collect();
    let column = |name: &str| -> f64 {
        let i = header.iter().position(|&c| c == name).unwrap();
        last[i].parse().unwrap()
    };
    let (progress, control) = (column("reward_progress"), column("reward_control"));
    let line = format!("reward per step: progress {progress:+.3}, control {control:+.3}");
    assert!(status.contains(&line), "{line} missing from {status}");
    assert!(
        !status.contains("releases"),
        "a maze has no releases: {status}"
    );
    // The two H-V subpolicies' action std, moved from its start at 1 by the updates.
    let std_line = status
        .lines()
        .find_map(|l| l.trim().strip_prefix("action std per subpolicy: "))
        .unwrap_or_else(|| panic!("no action std in {status}"));
    let std: Vec<f32> = std_line.split(", ").map(|v| v.parse().unwrap()).collect();
    assert_eq!(std.len(), 2, "{std_line}");
    assert!(
        std.iter().all(|&s| s > 0.5 && s < 1.5 && s != 1.0),
        "{std_line}"
    );
    let kept = scratch("kept");
    let printed = stdout(&mphrl(&["snapshot", d, "--into", kept.to_str().unwrap()]));
    let copy = kept.join("point-l-maze-mphrl").join("seed-0");
    assert!(printed.contains("iteration 4"), "{printed}");
    let copy_str = copy.to_str().unwrap();
    for out in [copy_str, d] {
        let resume = [
            "train",
            "point-l-maze-mphrl",
            "--out",
            out,
            "--max-steps",
            "20480",
            "--quiet",
            "--resume",
        ];
        stdout(&mphrl(&resume));
    }
    assert_eq!(common::metric_rows(&copy), common::metric_rows(&dir));
    assert_eq!(common::metric_rows(&dir).len(), 1 + 5);
    let err = stderr(&mphrl(&[
        "status",
        kept.join("nothing-here").to_str().unwrap(),
    ]));
    assert!(err.contains("nothing-here"), "{err}");
    let _ = std::fs::remove_dir_all(&kept);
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
    let err = stderr(&out);
    assert!(
        err.contains("bad-config.toml") && err.contains("budget"),
        "{err}"
    );
    // The run's agent, drawn in its maze: a decomposition PNG and an animated GIF.
    let maze = concat!(env!("CARGO_MANIFEST_DIR"), "/mazes/l-maze.toml");
    for (name, magic) in [("episode.png", &b"\x89PNG"[..]), ("episode.gif", b"GIF89a")] {
        let pic = dir.join(name);
        let out = mphrl(&["render", d, "--maze", maze, "--out", pic.to_str().unwrap()]);
        let printed = stdout(&out);
        assert!(printed.contains("subpolicy shares 1:"), "{printed}");
        assert!(std::fs::read(&pic).unwrap().starts_with(magic), "{name}");
    }
    // Something that is not a checkpoint is named in the error.
    let out = mphrl(&[
        "render",
        dir.join("metrics.csv").to_str().unwrap(),
        "--maze",
        maze,
        "--out",
        "x.png",
    ]);
    let err = stderr(&out);
    assert!(
        err.contains("metrics.csv") && err.contains("not an mphrl checkpoint"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_world_trains_and_renders_from_an_empty_directory() {
    let dir = empty_dir("anywhere");
    // The quickstart (`mphrl train` with no preset), where README's install line leaves a user.
    let out = mphrl_in(&dir, &["train", "--max-steps", "4096", "--quiet"]);
    stdout(&out);
    let config = std::fs::read_to_string(dir.join("runs/quickstart/seed-0/config.toml")).unwrap();
    // The run records the shipped mazes by name, so it resumes the same anywhere.
    assert!(config.contains("\"10-maze/01\""), "{config}");
    // An ant and an arm preset, each made one small iteration long.
    for preset in ["ant-10-maze-mphrl", "8-pick-place-ppo"] {
        let text = stdout(&mphrl_in(&dir, &["presets", "--show", preset]));
        let small = text
            .replace("actors = 16\n", "actors = 2\n")
            .replace("steps_per_actor = 2048\n", "steps_per_actor = 64\n")
            .replace("minibatch_per_actor = 256\n", "minibatch_per_actor = 32\n");
        assert_ne!(small, text, "{preset}: the PPO schedule's keys moved");
        let file = dir.join(format!("{preset}.toml"));
        std::fs::write(&file, small).unwrap();
        let out_dir = format!("runs/{preset}");
        let out = mphrl_in(
            &dir,
            &[
                "train",
                file.to_str().unwrap(),
                "--out",
                &out_dir,
                "--max-steps",
                "1",
                "--quiet",
            ],
        );
        stdout(&out);
        let rows = std::fs::read_to_string(dir.join(&out_dir).join("metrics.csv")).unwrap();
        assert_eq!(rows.lines().count(), 2, "{preset}: {rows}");
    }
    // A picture of the ant's episode in a shipped maze, given by name.
    let out = mphrl_in(
        &dir,
        &[
            "render",
            "runs/ant-10-maze-mphrl",
            "--maze",
            "10-maze/02",
            "--out",
            "ant.png",
        ],
    );
    stdout(&out);
    assert!(std::fs::metadata(dir.join("ant.png")).unwrap().len() > 1000);
    // The mazes by name, and a user's own file, which a name never shadows.
    let out = mphrl_in(
        &dir,
        &[
            "maze",
            "validate",
            "l-maze",
            "10-maze-v2/10",
            "corridors/s-3",
        ],
    );
    assert!(stdout(&out).contains("l-maze: ok (L-Maze, 2 corridors"));
    std::fs::write(
        dir.join("mine.toml"),
        "name = \"mine\"\nwaypoints = [[0, 0], [9, 0]]\n",
    )
    .unwrap();
    let out = mphrl_in(&dir, &["maze", "validate", "mine.toml"]);
    assert!(stdout(&out).contains("mine.toml: ok (mine, 1 corridors"));
    let out = mphrl_in(&dir, &["maze", "validate", "mazes/l-maze.toml"]);
    let err = stderr(&out);
    assert!(
        err.contains("mazes/l-maze.toml: cannot read the maze file"),
        "{err}"
    );
    let out = mphrl_in(&dir, &["maze", "show", "l-maz", "--out", "x.png"]);
    let err = stderr(&out);
    assert!(
        err.contains("l-maz: no such maze: expected a maze file"),
        "{err}"
    );
    assert!(!dir.join("x.png").exists());
}

#[test]
fn presets_lists_every_preset_with_a_line() {
    let out = mphrl(&["presets"]);
    let text = stdout(&out);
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
fn presets_show_prints_a_configuration_that_train_takes_back_unchanged() {
    use mphrl::experiment::{presets, TrainConfig};
    for name in ["ant-10-maze-mphrl", "8-pick-place-ppo", "quickstart"] {
        let text = stdout(&mphrl(&["presets", "--show", name]));
        let file = scratch(&format!("{name}.toml"));
        std::fs::write(&file, &text).unwrap();
        let back = TrainConfig::from_file(&file).unwrap();
        assert_eq!(back.to_toml(), presets::preset(name).unwrap().to_toml());
        assert_eq!(back.to_toml(), text, "{name}: not a fixed point");
    }
    let err = stderr(&mphrl(&["presets", "--show", "no-such-preset"]));
    assert!(
        err.contains("no-such-preset") && err.contains("not a preset"),
        "{err}"
    );
}

#[test]
fn bench_fidelity_checks_the_ant_in_motion_against_a_mujoco_file() {
    // A file in fidelity.py's format with MuJoCo's figures (RK4, 100 seeds, 2026-12-19).
    let file = scratch("fidelity.json");
    std::fs::write(
        &file,
        r#"{"rk4": {"random": {"seeds": 100, "summary": {"median_steps": 53.0, "jump_ends": 93,
        "mean_z_sd": 0.121, "mean_foot_contact_all": 0.082, "mean_airborne": 0.710,
        "worst_excursion_overall_deg": 8.60, "worst_excursion_after_1s_overall_deg": 8.51}},
        "rest": {"z_60s": 0.3825}, "ankles_down": {"peak_z": 0.774, "z_end": 0.566},
        "hip_twist": {"yaw_end_deg": -22.75}, "drop": {"max_up_vz": 0.328}}}"#,
    )
    .unwrap();
    let out = mphrl(&[
        "bench",
        "--fidelity",
        "--seeds",
        "3",
        "--physics",
        "mujoco-limits",
        "--mujoco",
        file.to_str().unwrap(),
    ]);
    let text = stdout(&out);
    // The presets' setting, then the one asked for, each with its table of checks.
    assert_eq!(
        text.matches("| median env steps to the end").count(),
        2,
        "{text}"
    );
    assert!(text.contains("MuJoCo limits solref 0.02 1"), "{text}");
    // MuJoCo's soft limits swing the ankles from 0 into their range and hop the torso.
    let table = text.split("mujoco-limits").nth(1).unwrap();
    let hop = table
        .lines()
        .find(|l| l.starts_with("| ankles-down hop, peak"))
        .unwrap();
    assert!(hop.ends_with("| pass |"), "{hop}");
    std::fs::write(&file, "{\"rk4\": {}}").unwrap();
    let err = stderr(&mphrl(&[
        "bench",
        "--fidelity",
        "--mujoco",
        file.to_str().unwrap(),
    ]));
    assert!(
        err.contains("fidelity.json") && err.contains("fidelity.py"),
        "{err}"
    );
}

/// The executable as the sweep names it (`std::env::current_exe`).
fn exe() -> String {
    std::fs::canonicalize(env!("CARGO_BIN_EXE_mphrl"))
        .unwrap()
        .display()
        .to_string()
}

/// The stdout of a command that must have succeeded.
fn stdout(out: &std::process::Output) -> String {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The stderr of a command that must have failed.
fn stderr(out: &std::process::Output) -> String {
    assert!(
        !out.status.success(),
        "expected a failure: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn sweep_lists_one_train_command_per_run_and_shards_partition_them() {
    let grid = |extra: &[&str]| {
        let base = [
            "sweep",
            "point-l-maze-mphrl",
            "point-l-maze-ppo",
            "--seeds",
            "0..2",
            "--out",
            "grid",
            "--max-steps",
            "5000",
            "--list",
        ];
        stdout(&mphrl(&[&base[..], extra].concat()))
    };
    let list = grid(&[]);
    let exe = exe();
    let expected: Vec<String> = [
        ("point-l-maze-mphrl", 0),
        ("point-l-maze-mphrl", 1),
        ("point-l-maze-ppo", 0),
        ("point-l-maze-ppo", 1),
    ]
    .iter()
    .map(|(p, s)| {
        format!(
            "{exe} train {p} --seed {s} --out grid/{p}/seed-{s} --resume --quiet --max-steps 5000"
        )
    })
    .collect();
    assert_eq!(list.lines().collect::<Vec<_>>(), expected);
    // --jobs gives each run its share of the cores.
    let with_jobs = stdout(&mphrl(&[
        "sweep",
        "quickstart",
        "--seeds",
        "3,7",
        "--jobs",
        "64",
        "--list",
    ]));
    assert!(
        with_jobs
            .lines()
            .all(|l| l.ends_with("--resume --quiet --threads 1")),
        "{with_jobs}"
    );
    // Every run in exactly one of 3 shards.
    let mut shards: Vec<String> = (0..3)
        .flat_map(|i| {
            let shard = format!("{i}/3");
            grid(&["--shard", &shard])
                .lines()
                .map(str::to_string)
                .collect::<Vec<_>>()
        })
        .collect();
    assert_eq!(shards[..2], [expected[0].clone(), expected[3].clone()]);
    shards.sort();
    let mut all = expected.clone();
    all.sort();
    assert_eq!(shards, all);
    for (args, message) in [
        (["--seeds", "3..3", "--shard", "0/1"], "--seeds 3..3"),
        (["--seeds", "0..2", "--shard", "2/2"], "--shard 2/2"),
    ] {
        let out = mphrl(&[&["sweep", "quickstart", "--list"][..], &args[..]].concat());
        assert!(stderr(&out).contains(message));
    }
    let out = mphrl(&["sweep", "no-such-preset", "--seeds", "0..2", "--list"]);
    assert!(stderr(&out).contains("no-such-preset"));
    // Entries with their own seeds: a queue in the order given, no --seeds needed.
    let queue = stdout(&mphrl(&[
        "sweep",
        "point-l-maze-mphrl@0",
        "point-l-maze-ppo@0",
        "point-l-maze-mphrl@1",
        "--out",
        "grid",
        "--max-steps",
        "5000",
        "--list",
    ]));
    assert_eq!(
        queue.lines().collect::<Vec<_>>(),
        [&expected[0], &expected[2], &expected[1]]
    );
    let out = mphrl(&["sweep", "point-l-maze-mphrl@0", "quickstart", "--list"]);
    assert!(
        stderr(&out).contains("quickstart: no seeds"),
        "{}",
        stderr(&out)
    );
    let out = mphrl(&["train", "no-such-preset"]);
    assert!(stderr(&out).contains("no-such-preset: neither a preset"));
}

#[test]
fn sweep_shards_from_a_job_arrays_environment_and_writes_a_slurm_array() {
    let list = |env: &[(&str, &str)]| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_mphrl"));
        c.args([
            "sweep",
            "point-l-maze-mphrl",
            "point-l-maze-ppo",
            "--seeds",
            "0..2",
        ])
        .args(["--out", "grid", "--list", "--shard"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX");
        c.envs(env.iter().copied());
        c.output().unwrap()
    };
    let all = stdout(&list(&[
        ("SLURM_ARRAY_TASK_ID", "0"),
        ("SLURM_ARRAY_TASK_COUNT", "1"),
    ]));
    let all: Vec<&str> = all.lines().collect();
    assert_eq!(all.len(), 4, "{all:?}");
    let slurm = stdout(&list(&[
        ("SLURM_ARRAY_TASK_ID", "3"),
        ("SLURM_ARRAY_TASK_COUNT", "4"),
    ]));
    assert_eq!(slurm.lines().collect::<Vec<_>>(), [all[3]]);
    let k8s = stdout(&list(&[
        ("JOB_COMPLETION_INDEX", "1"),
        ("MPHRL_SHARD_COUNT", "2"),
    ]));
    assert_eq!(k8s.lines().collect::<Vec<_>>(), [all[1], all[3]]);
    let err = stderr(&list(&[]));
    assert!(
        err.contains("--shard auto: neither SLURM_ARRAY_TASK_ID"),
        "{err}"
    );
    let err = stderr(&list(&[("JOB_COMPLETION_INDEX", "1")]));
    assert!(err.contains("MPHRL_SHARD_COUNT"), "{err}");

    let out = scratch("slurm-grid");
    let script = scratch("sweep.sbatch");
    let printed = stdout(&mphrl(&[
        "sweep",
        "point-l-maze-mphrl",
        "point-l-maze-ppo",
        "--seeds",
        "0..2",
        "--max-steps",
        "8192",
        "--out",
        out.to_str().unwrap(),
        "--slurm",
        script.to_str().unwrap(),
    ]));
    assert!(printed.contains("a job array of 4 task(s)"), "{printed}");
    assert!(
        out.is_dir(),
        "the output directory exists before the job starts"
    );
    let text = std::fs::read_to_string(&script).unwrap();
    let command = format!(
        "{} sweep point-l-maze-mphrl point-l-maze-ppo --seeds 0..2 --out {} --max-steps 8192 --shard auto &",
        exe(),
        out.display()
    );
    for line in ["#SBATCH --array=0-3", "#SBATCH --requeue", &command] {
        assert!(text.lines().any(|l| l == line), "{line} missing:\n{text}");
    }
}

#[test]
fn sweep_runs_resumes_skips_and_reports() {
    let root = scratch("sweep");
    let _ = std::fs::remove_dir_all(&root);
    let r = root.to_str().unwrap();
    let sweep = |max_steps: &str| {
        mphrl(&[
            "sweep",
            "point-l-maze-mphrl",
            "--seeds",
            "0..2",
            "--jobs",
            "2",
            "--out",
            r,
            "--max-steps",
            max_steps,
        ])
    };
    let text = stdout(&sweep("4096"));
    for s in 0..2 {
        let dir = root.join(format!("point-l-maze-mphrl/seed-{s}"));
        assert!(
            text.contains(&format!(
                "started  point-l-maze-mphrl seed {s} (log: {}/train.log)",
                dir.display()
            )),
            "{text}"
        );
        assert!(
            text.contains(&format!(
                "ended    point-l-maze-mphrl seed {s}: stopped at 4096 steps"
            )),
            "{text}"
        );
        let log = std::fs::read_to_string(dir.join("train.log")).unwrap();
        assert!(
            log.contains("--threads 1") && log.contains("stopped at 4096"),
            "{log}"
        );
    }
    // A rerun continues each run from its checkpoint.
    stdout(&sweep("8192"));
    let metrics = root.join("point-l-maze-mphrl/seed-1/metrics.csv");
    let rows = std::fs::read_to_string(&metrics).unwrap().lines().count();
    assert_eq!(rows, 1 + 2, "header and 2 iterations of 4096 steps");
    let config =
        std::fs::read_to_string(root.join("point-l-maze-mphrl/seed-1/config.toml")).unwrap();
    assert!(config.contains("seed = 1"), "{config}");

    // The report of the runs in progress.
    let report_dir = root.join("report");
    let out = stdout(&mphrl(&[
        "report",
        &format!("{r}/point-l-maze-mphrl/seed-0"),
        &format!("{r}/point-l-maze-mphrl/seed-1"),
        "--out",
        report_dir.to_str().unwrap(),
    ]));
    assert!(
        out.contains("(MPHRL, 2 seeds, in progress)")
            && out.contains("in progress (2 seeds, up to 8192 steps)"),
        "{out}"
    );
    for f in ["table.md", "table.csv", "curves.svg", "curves.png"] {
        assert!(report_dir.join(f).exists(), "{f}");
    }

    // A finished run is skipped; a run that fails is named and the exit status says so.
    let done = root.join("point-l-maze-mphrl/seed-0");
    std::fs::write(
        done.join("tasks.csv"),
        "task,name,timesteps,solved\n0,L-Maze,8192,true\n",
    )
    .unwrap();
    let log_before = std::fs::read_to_string(done.join("train.log")).unwrap();
    let broken = root.join("point-l-maze-mphrl/seed-1/checkpoint.bin");
    std::fs::remove_file(&broken).unwrap();
    let out = sweep("12288");
    assert!(!out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("ended    point-l-maze-mphrl seed 0: finished already, skipped"),
        "{text}"
    );
    assert!(
        text.contains("ended    point-l-maze-mphrl seed 1: FAILED"),
        "{text}"
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("1 run(s) failed: point-l-maze-mphrl seed 1"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(done.join("train.log")).unwrap(),
        log_before
    );

    // A finished run of another configuration is reported, not passed off as this one.
    let config_path = done.join("config.toml");
    let config = std::fs::read_to_string(&config_path).unwrap();
    let edited = config.replace("success_threshold = 0.8", "success_threshold = 0.9");
    assert_ne!(edited, config);
    std::fs::write(&config_path, &edited).unwrap();
    let out = sweep("12288");
    assert!(!out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("seed 0: FAILED") && text.contains("another configuration"),
        "{text}"
    );
    assert_eq!(std::fs::read_to_string(&config_path).unwrap(), edited);
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn report_names_a_malformed_file() {
    let dir = scratch("not-a-run");
    std::fs::create_dir_all(&dir).unwrap();
    let out = mphrl(&[
        "report",
        dir.to_str().unwrap(),
        "--out",
        scratch("r").to_str().unwrap(),
    ]);
    let err = stderr(&out);
    assert!(err.contains("not-a-run: not a run directory"), "{err}");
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
    let text = stdout(&out);
    assert!(text.starts_with("task-2 seed 1: solved in "), "{text}");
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
    let printed = String::from_utf8_lossy(&out.stdout);
    stdout(&out);
    assert!(printed.contains("(solved)"), "{printed}");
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
    let err = stderr(&out);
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
    let err = stderr(&out);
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
    let err = stderr(&out);
    assert!(err.contains("finite"), "{err}");
}

#[test]
fn a_pick_and_place_run_renders_as_a_side_view_gif_and_reports_its_releases() {
    let dir = scratch("pp-run");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("pp.toml");
    std::fs::write(
        &config,
        "name = \"pp\"\n[env]\nkind = \"pick-place\"\ntasks = [\"task-0\"]\n\
         [agent]\nlabels = \"box-stage\"\n[agent.ppo]\nactors = 2\nsteps_per_actor = 64\nminibatch_per_actor = 32\n",
    )
    .unwrap();
    let run = dir.join("run");
    let out = mphrl(&[
        "train",
        config.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
        "--max-steps",
        "128",
        "--quiet",
    ]);
    stdout(&out);
    let gif = dir.join("episode.gif");
    let r = run.to_str().unwrap();
    let out = mphrl(&[
        "render",
        r,
        "--task",
        "0",
        "--out",
        gif.to_str().unwrap(),
        "--frame-every",
        "100",
    ]);
    stdout(&out);
    assert!(String::from_utf8_lossy(&out.stdout).contains("subpolicy shares 1:"));
    assert!(std::fs::read(&gif).unwrap().starts_with(b"GIF89a"));
    // `releases`: the run's agent in its environment, then the scripted expert in it.
    let text = stdout(&mphrl(&[
        "releases",
        "--task",
        "0",
        "--run",
        r,
        "--episodes",
        "2",
    ]));
    assert!(
        text.starts_with(&format!(
            "task-0, the agent of {r}, from the run's start-drop distribution: 2 episodes, "
        )) && text.contains("\n| box 0 → slot 0, table |"),
        "{text}"
    );
    let text = stdout(&mphrl(&[
        "releases",
        "--task",
        "task-0",
        "--run",
        r,
        "--expert",
        "--start-drop",
        "1",
        "--episodes",
        "1",
    ]));
    assert!(
        text.starts_with(&format!(
            "task-0, the scripted expert in the environment of {r}, every episode from drop 1 of 2: 1 episodes, 1 solved"
        )),
        "{text}"
    );
    let err = stderr(&mphrl(&[
        "releases",
        "--task",
        "0",
        "--run",
        r,
        "--start-drop",
        "3",
    ]));
    assert!(
        err.contains("--start-drop 3: task-0 has drops 1 to 2"),
        "{err}"
    );
    // A maze instead of a task, or a still picture, is a clear error.
    for args in [
        vec!["render", r, "--maze", "mazes/l-maze.toml", "--out", "x.gif"],
        vec!["render", r, "--task", "0", "--out", "x.png"],
    ] {
        let out = mphrl(&args);
        let err = stderr(&out);
        assert!(
            err.contains("give --task") || err.contains("side-view GIF"),
            "{err}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn learn_primitives_writes_four_primitives_that_load_and_rejects_zero_steps() {
    let out_file = scratch("primitives.json");
    let _ = std::fs::remove_file(&out_file);
    // From an empty directory: the corridor environments are shipped in the binary.
    let anywhere = empty_dir("learn-primitives");
    let out = mphrl_in(
        &anywhere,
        &[
            "learn-primitives",
            "--world",
            "point",
            "--steps",
            "4096",
            "--out",
            out_file.to_str().unwrap(),
        ],
    );
    let text = stdout(&out);
    for dir in ["E", "N", "W", "S"] {
        assert!(
            text.contains(&format!("primitive {dir}: mean squared prediction error")),
            "{text}"
        );
    }
    // They fit the point maze's observations and actions.
    use mphrl::env::Env;
    let maze = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("mazes/l-maze.toml");
    let env = mphrl::env::PointMaze::new(
        mphrl::maze::Maze::from_file(maze).unwrap(),
        Default::default(),
    );
    let learned =
        mphrl::mphrl::Learned::load(&out_file, env.observation_dim(), env.action_dim()).unwrap();
    assert_eq!(learned.nets.len(), 4);
    // Scored again from the file, also on a maze task's states.
    let out = mphrl_in(
        &anywhere,
        &[
            "learn-primitives",
            "--eval",
            out_file.to_str().unwrap(),
            "--eval-steps",
            "500",
            "--eval-mazes",
            "l-maze",
        ],
    );
    let text = stdout(&out);
    assert!(
        text.contains("held-out score (500 random-action steps per direction)")
            && text.contains("in the 1 maze(s) given (500 random-action steps each"),
        "{text}"
    );
    let zero = scratch("no-primitives.json");
    let out = mphrl(&[
        "learn-primitives",
        "--steps",
        "0",
        "--out",
        zero.to_str().unwrap(),
    ]);
    assert!(stderr(&out).contains("steps: expected a value in [1, "));
    assert!(!zero.exists());
    let out = mphrl(&[
        "learn-primitives",
        "--loss",
        "l1",
        "--out",
        zero.to_str().unwrap(),
    ]);
    let err = stderr(&out);
    assert!(
        err.contains("invalid value 'l1' for '--loss <LOSS>'")
            && err.contains("[possible values: weighted, unweighted]"),
        "{err}"
    );
    assert!(!zero.exists());
}

#[test]
fn bench_measures_every_figure_in_a_short_window() {
    let physics = scratch("bench-physics.toml");
    std::fs::write(&physics, "dt = 0.0125\nsubsteps = 4\n").unwrap();
    // From an empty directory: the benchmark's maze is shipped in the binary.
    let out = mphrl_in(
        &empty_dir("bench"),
        &[
            "bench",
            "--seconds",
            "0.02",
            "--physics",
            physics.to_str().unwrap(),
        ],
    );
    let text = stdout(&out);
    // Each ant setting's speed is followed by its fidelity figures: the five built in
    // (faithful, Rapier's contacts, fast, mass matrix per step, mujoco-motion) and the file's.
    let lines: Vec<&str> = text.lines().collect();
    let fidelity: Vec<usize> = (1..lines.len())
        .filter(|&i| lines[i].trim_start().starts_with("rest height"))
        .collect();
    assert_eq!(fidelity.len(), 6, "{text}");
    for i in fidelity {
        assert!(lines[i - 1].starts_with("ant maze, "), "{text}");
        assert!(lines[i].contains("worst limit excursion") && lines[i].contains("trot"));
    }
    assert!(text.contains("dt 0.0125 s x 4"), "{text}");
    // Every measured line ends in a positive finite rate and its unit.
    let rates: Vec<f64> = text
        .lines()
        .filter_map(|l| {
            let words: Vec<&str> = l.split_whitespace().collect();
            let i = words.iter().position(|w| w.ends_with("/s"))?;
            words[..i].iter().rev().find_map(|w| w.parse().ok())
        })
        .collect();
    assert!(rates.len() >= 4, "{text}");
    assert!(rates.iter().all(|r| r.is_finite() && *r > 0.0), "{text}");
}
