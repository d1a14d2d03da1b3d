//! TensorBoard event files: the same numbers as metrics.csv, each step once across resumes.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

use mphrl::tensorboard::{event_files, metric_tag, read_events, task_tag, Payload};

fn train(dir: &Path, max_steps: u64, extra: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_mphrl"))
        .args(["train", "point-l-maze-mphrl", "--quiet", "--out"])
        .arg(dir)
        .args(["--max-steps", &max_steps.to_string()])
        .args(extra)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the mphrl binary runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("mphrl-tb-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Every scalar of the run's event files by (tag, step); a (tag, step) written twice fails.
fn scalars(dir: &Path) -> BTreeMap<(String, i64), f32> {
    let mut found = BTreeMap::new();
    for file in event_files(dir).unwrap() {
        for event in read_events(&file).unwrap() {
            if let Payload::Scalars(values) = event.payload {
                for (tag, value) in values {
                    let key = (tag, event.step);
                    assert!(!found.contains_key(&key), "{key:?} written twice");
                    found.insert(key, value);
                }
            }
        }
    }
    found
}

/// The scalars metrics.csv says the event files hold: one per finite field, at the row's
/// timesteps, and each row's task moving success under the task's own tag.
fn expected(dir: &Path) -> BTreeMap<(String, i64), f32> {
    let text = std::fs::read_to_string(dir.join("metrics.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let mut want = BTreeMap::new();
    for line in lines {
        let fields: Vec<&str> = line.split(',').collect();
        let step: i64 = fields[2].parse().unwrap();
        for (column, field) in header.iter().zip(&fields) {
            if let Some(x) = field.parse::<f64>().ok().filter(|x| x.is_finite()) {
                want.insert((metric_tag(column), step), x as f32);
            }
        }
        let task: usize = fields[0].parse().unwrap();
        let moving: f32 = fields[5].parse().unwrap();
        assert_eq!(task, 0, "one task: the L-Maze");
        want.insert(
            (format!("{}/moving_success", task_tag(0, "L-Maze")), step),
            moving,
        );
    }
    want
}

fn without_speed(mut m: BTreeMap<(String, i64), f32>) -> BTreeMap<(String, i64), f32> {
    m.retain(|(tag, _), _| tag != "charts/SPS");
    m
}

#[test]
fn events_hold_the_metrics_and_a_resume_writes_no_step_twice() {
    let dir = scratch("resumed");
    train(&dir, 12288, &[]);
    let first = scalars(&dir);
    assert_eq!(first, expected(&dir));
    // A kill after iteration 4's metrics and events but before its checkpoint, with a
    // torn record at the end of the file: the resume cuts both back to iteration 3.
    let checkpoint = std::fs::read(dir.join("checkpoint.bin")).unwrap();
    train(&dir, 16384, &["--resume"]);
    std::fs::write(dir.join("checkpoint.bin"), checkpoint).unwrap();
    let files = event_files(&dir).unwrap();
    assert_eq!(files.len(), 2, "{files:?}");
    let mut torn = std::fs::read(&files[1]).unwrap();
    torn.extend_from_slice(&[7, 0, 0, 0]);
    std::fs::write(&files[1], torn).unwrap();
    train(&dir, 20480, &["--resume"]);
    let resumed = scalars(&dir);
    assert_eq!(resumed, expected(&dir));
    assert_eq!(resumed.keys().filter(|(t, _)| t == "charts/SPS").count(), 5);
    // The new session's file (its own name) opens with a session start one step after the
    // checkpoint, which makes a watching TensorBoard drop what it read after it.
    let files = event_files(&dir).unwrap();
    assert_eq!(files.len(), 3, "{files:?}");
    let opening = read_events(&files[2]).unwrap();
    assert_eq!(
        (opening[1].step, &opening[1].payload),
        (12289, &Payload::SessionStart)
    );
    for tag in [
        "charts/episodic_return",
        "charts/SPS",
        "losses/approx_kl",
        "losses/clipfrac",
        "losses/explained_variance",
        "mphrl/gating_accuracy",
        "mphrl/moving_success",
    ] {
        assert!(resumed.keys().any(|(t, _)| t == tag), "{tag} missing");
    }

    // The same numbers as a run that never stopped, but for the wall-clock speed.
    let straight = scratch("straight");
    train(&straight, 20480, &[]);
    assert_eq!(without_speed(scalars(&straight)), without_speed(resumed));

    // Each session's configuration as a text summary at the step it started from.
    let texts: Vec<(i64, String)> = event_files(&dir)
        .unwrap()
        .iter()
        .flat_map(|f| read_events(f).unwrap())
        .filter_map(|e| match e.payload {
            Payload::Text { tag, text } if tag == "config" => Some((e.step, text)),
            _ => None,
        })
        .collect();
    assert_eq!(texts.iter().map(|t| t.0).collect::<Vec<_>>(), [0, 12288]);
    let toml: String = texts[1]
        .1
        .lines()
        .map(|l| l.strip_prefix("    ").unwrap_or(l).to_string() + "\n")
        .collect();
    assert_eq!(
        toml,
        std::fs::read_to_string(dir.join("config.toml")).unwrap()
    );

    // A snapshot copies the events as of its checkpoint.
    let copy = scratch("snapshot");
    mphrl::experiment::lifelong::snapshot(&dir, &copy).unwrap();
    assert_eq!(scalars(&copy), scalars(&dir));

    // --no-tensorboard writes none.
    let quiet = scratch("no-events");
    train(&quiet, 4096, &["--no-tensorboard"]);
    assert!(event_files(&quiet).unwrap().is_empty());
    assert!(quiet.join("checkpoint.bin").exists());
    for d in [dir, straight, copy, quiet] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn a_corrupt_event_file_is_named_in_the_error() {
    let dir = scratch("corrupt");
    train(&dir, 4096, &[]);
    let file = event_files(&dir).unwrap().remove(0);
    let mut bytes = std::fs::read(&file).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0x55;
    std::fs::write(&file, bytes).unwrap();
    let e = read_events(&file).unwrap_err().to_string();
    assert!(
        e.starts_with(&file.display().to_string()) && e.contains("checksum"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(dir);
}
