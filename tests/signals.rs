//! Signals: `mphrl train` and `mphrl sweep` stop after the iteration in progress, exit 75
//! (resumable), and a resumed run ends byte-identical to one that never stopped.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use crate::common;

const EXIT_STOPPED: i32 = mphrl::interrupt::EXIT_STOPPED;
/// Ten iterations of the point L-Maze preset (4096 steps each): a few seconds.
const STEPS: &str = "40960";

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mphrl-sig-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn mphrl() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_mphrl"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn train_args(dir: &Path) -> Vec<String> {
    [
        "train",
        "point-l-maze-mphrl",
        "--quiet",
        "--max-steps",
        STEPS,
        "--out",
    ]
    .map(String::from)
    .into_iter()
    .chain([dir.display().to_string()])
    .collect()
}

fn train(dir: &Path, extra: &[&str]) {
    let out = mphrl().args(train_args(dir)).args(extra).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Iterations in the run's metrics.csv so far.
fn rows(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("metrics.csv")).map_or(0, |t| t.lines().count().max(1) - 1)
}

/// Waits until the run in `dir` has logged an iteration (it is then in the middle of the
/// next), then sends `signal` to `child`.
fn signal_after_first_iteration(child: &Child, dir: &Path, signal: &str) {
    while rows(dir) == 0 {
        std::thread::sleep(Duration::from_millis(5));
    }
    kill(child, signal);
}

fn kill(child: &Child, signal: &str) {
    let sent = Command::new("kill")
        .args([format!("-{signal}"), child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
}

fn same_run(a: &Path, b: &Path) {
    for file in ["checkpoint.bin", "tasks.csv", "config.toml"] {
        let (x, y) = (
            std::fs::read(a.join(file)).unwrap(),
            std::fs::read(b.join(file)).unwrap(),
        );
        assert!(x == y, "{file} differs between {a:?} and {b:?}");
    }
    assert_eq!(common::metric_rows(a), common::metric_rows(b));
}

#[test]
fn a_signalled_run_stops_resumably_and_resumes_bit_identically() {
    let straight = scratch("straight");
    train(&straight, &[]);
    assert_eq!(rows(&straight), 10);
    // SIGTERM, and SIGINT in a process that inherited "ignore SIGINT" (a background job of
    // a script, nohup).
    for (name, signal, wrapper) in [
        ("term", "TERM", None),
        (
            "int-ignored",
            "INT",
            Some("trap '' INT; exec \"$0\" \"$@\""),
        ),
    ] {
        let dir = scratch(name);
        let mut command = match wrapper {
            None => mphrl(),
            Some(script) => {
                let mut c = Command::new("sh");
                c.args(["-c", script, env!("CARGO_BIN_EXE_mphrl")])
                    .current_dir(env!("CARGO_MANIFEST_DIR"));
                c
            }
        };
        let child = command
            .args(train_args(&dir))
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        signal_after_first_iteration(&child, &dir, signal);
        let out = child.wait_with_output().unwrap();
        let printed = String::from_utf8_lossy(&out.stdout);
        assert_eq!(
            out.status.code(),
            Some(EXIT_STOPPED),
            "{name}: {printed}\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        // The iteration in progress finished and was checkpointed: metrics.csv and the
        // checkpoint agree, and the message says where it stopped.
        let done = rows(&dir);
        assert!((1..10).contains(&done), "{name}: {done} iterations");
        let line = format!("stopped at {} steps (SIG{signal})", done * 4096);
        assert!(printed.contains(&line), "{name}: {line} not in {printed}");
        let resume = mphrl()
            .args(train_args(&dir))
            .arg("--resume")
            .output()
            .unwrap();
        assert!(resume.status.success());
        same_run(&dir, &straight);
        let _ = std::fs::remove_dir_all(&dir);
    }
    let _ = std::fs::remove_dir_all(&straight);
}

#[test]
fn a_second_signal_stops_at_once() {
    // Iterations of 80 × 4096 steps (seconds each), so the second signal comes mid-iteration.
    let config = scratch("long-iterations.toml");
    let preset = mphrl()
        .args(["presets", "--show", "point-l-maze-mphrl"])
        .output()
        .unwrap();
    let text = String::from_utf8(preset.stdout).unwrap();
    assert!(text.contains("steps_per_actor = 256\n"));
    std::fs::write(
        &config,
        text.replace("steps_per_actor = 256\n", "steps_per_actor = 20480\n"),
    )
    .unwrap();
    let dir = scratch("second");
    let mut child = mphrl()
        .args(["train", config.to_str().unwrap(), "--quiet", "--out"])
        .arg(&dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // "training ..." is printed when the run has opened and starts its first iteration.
    let mut first = String::new();
    BufReader::new(child.stdout.as_mut().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert!(first.starts_with("training"), "{first}");
    kill(&child, "TERM");
    // Past the window in which signals count as one request.
    std::thread::sleep(Duration::from_millis(1500));
    kill(&child, "TERM");
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(128 + 15), "{status}");
    // Stopped inside its first iteration: nothing was checkpointed, nothing is torn.
    assert_eq!(rows(&dir), 0);
    assert!(!dir.join("checkpoint.bin").exists());
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_file(&config);
}

#[test]
fn a_signalled_sweep_stops_its_runs_and_a_rerun_finishes_them() {
    let root = scratch("sweep");
    let sweep = || {
        let mut c = mphrl();
        c.args([
            "sweep",
            "point-l-maze-mphrl",
            "--seeds",
            "0..2",
            "--jobs",
            "1",
        ])
        .args(["--max-steps", STEPS, "--out"])
        .arg(&root);
        c
    };
    let child = sweep()
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let first = root.join("point-l-maze-mphrl/seed-0");
    signal_after_first_iteration(&child, &first, "TERM");
    let out = child.wait_with_output().unwrap();
    let printed = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(EXIT_STOPPED), "{printed}");
    for line in [
        "ended    point-l-maze-mphrl seed 0: stopped by a signal at ",
        "ended    point-l-maze-mphrl seed 1: not started (the sweep was stopped)",
        "sweep: stopped by a signal",
    ] {
        assert!(printed.contains(line), "{line} not in {printed}");
    }
    assert!((1..10).contains(&rows(&first)), "{printed}");
    let rerun = sweep().output().unwrap();
    assert!(rerun.status.success());
    // Each run as `mphrl train` alone gives it, on the sweep's --threads (which changes no
    // number, but is in config.toml and the checkpoint).
    for seed in ["0", "1"] {
        let dir = root.join(format!("point-l-maze-mphrl/seed-{seed}"));
        let alone = scratch(&format!("alone-{seed}"));
        let threads = mphrl::experiment::sweep::threads_per_job(1).to_string();
        train(&alone, &["--seed", seed, "--threads", &threads]);
        same_run(&dir, &alone);
        let _ = std::fs::remove_dir_all(&alone);
    }
    let _ = std::fs::remove_dir_all(&root);
}
