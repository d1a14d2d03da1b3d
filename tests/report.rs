//! Reports on constructed run directories: means and stds computed by hand, N/A and
//! partial cells, runs in progress, the ratio, the curves, and errors that name the file.

use std::path::{Path, PathBuf};

use crate::common;

use mphrl::experiment::lifelong::METRICS_HEADER;
use mphrl::experiment::presets;
use mphrl::experiment::report::{resample, tasks_solved, Bound, Group, Level, RatioOf, Report};
use mphrl::experiment::results::{RunResults, RunStatus};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir()
        .join(format!("mphrl-report-{}", std::process::id()))
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A run directory of `preset` (3 tasks of the 10-Maze, so runs end early) with the given
/// finished tasks (timesteps, solved) and, if in progress, the steps of the current task.
/// The curve has one iteration per 1000 steps, each with an episode; the moving success
/// rate is the task's fraction of its steps, the return the iteration's total timesteps /
/// 1000.
fn run_dir(dir: &Path, preset: &str, seed: u64, tasks: &[(u64, bool)], running: Option<u64>) {
    let mut config = presets::preset(preset).unwrap();
    config.seed = seed;
    // These runs go on after a task that ran out of budget (the authors' schedule).
    config.lifelong.stop_at_unsolved = false;
    if let mphrl::env::EnvConfig::PointMaze { tasks, .. } = &mut config.env {
        tasks.truncate(3);
    }
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("config.toml"), config.to_toml()).unwrap();
    let mut tasks_csv = String::from("task,name,timesteps,solved\n");
    let mut metrics = METRICS_HEADER.join(",") + "\n";
    let mut total = 0;
    let mut iteration = 0;
    let phases = tasks
        .iter()
        .map(|&(t, _)| t)
        .chain(running)
        .enumerate()
        .collect::<Vec<_>>();
    for (k, steps) in phases {
        if let Some(&(t, solved)) = tasks.get(k) {
            tasks_csv += &format!("{k},10-Maze {:02},{t},{solved}\n", k + 1);
        }
        for s in (1000..=steps).step_by(1000) {
            total += 1000;
            iteration += 1;
            let mut row = vec!["0".to_string(); METRICS_HEADER.len()];
            // No evaluation, as in a run without `[evaluation]` (the columns stay empty).
            for (field, name) in row.iter_mut().zip(METRICS_HEADER) {
                if name.starts_with("eval_") {
                    field.clear();
                }
            }
            row[0] = k.to_string();
            row[1] = iteration.to_string();
            row[2] = total.to_string();
            row[3] = s.to_string();
            row[5] = (s as f64 / steps as f64).to_string();
            row[8] = "1".into(); // an episode ended: the iteration counts in the window
            row[6] = if iteration == 1 {
                "NaN".into()
            } else {
                (total as f64 / 1000.0).to_string()
            };
            metrics += &(row.join(",") + "\n");
        }
    }
    std::fs::write(dir.join("tasks.csv"), tasks_csv).unwrap();
    std::fs::write(dir.join("metrics.csv"), metrics).unwrap();
}

/// Rewrites `dir`'s metrics.csv, `edit` taking each line's index (0: the header) and fields.
fn edit_metrics(dir: &Path, edit: impl Fn(usize, &mut Vec<String>)) {
    let metrics = dir.join("metrics.csv");
    let text = std::fs::read_to_string(&metrics).unwrap();
    let edited: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            let mut f: Vec<String> = l.split(',').map(str::to_string).collect();
            edit(i, &mut f);
            f.join(",")
        })
        .collect();
    std::fs::write(&metrics, edited.join("\n") + "\n").unwrap();
}

fn load(dirs: &[PathBuf]) -> Report {
    Report::load(dirs).unwrap()
}

#[test]
fn means_stds_totals_and_the_ratio_by_hand() {
    let root = scratch("complete");
    let m: Vec<PathBuf> = (0..3).map(|s| root.join(format!("m{s}"))).collect();
    let p: Vec<PathBuf> = (0..2).map(|s| root.join(format!("p{s}"))).collect();
    // MPHRL: task 1 takes 1000, 2000, 3000 steps; task 2 4000 in all; task 3 solved once.
    run_dir(
        &m[0],
        "point-10-maze-mphrl",
        0,
        &[(1000, true), (4000, true), (2000, true)],
        None,
    );
    run_dir(
        &m[1],
        "point-10-maze-mphrl",
        1,
        &[(2000, true), (4000, true), (9000, false)],
        None,
    );
    run_dir(
        &m[2],
        "point-10-maze-mphrl",
        2,
        &[(3000, true), (4000, true), (9000, false)],
        None,
    );
    // PPO: every task solved by both seeds.
    run_dir(
        &p[0],
        "point-10-maze-ppo",
        0,
        &[(5000, true), (6000, true), (7000, true)],
        None,
    );
    run_dir(
        &p[1],
        "point-10-maze-ppo",
        1,
        &[(7000, true), (8000, true), (9000, true)],
        None,
    );
    // PPO listed first: the report still puts MPHRL in the first column.
    let report = load(&[p.clone(), m.clone()].concat());
    assert_eq!(report.groups[0].name, "point-10-maze-mphrl");
    assert_eq!(report.groups[1].name, "point-10-maze-ppo");
    let (mg, pg) = (&report.groups[0], &report.groups[1]);
    assert!(!mg.in_progress() && !pg.in_progress());

    let c = mg.task_cell(0);
    assert_eq!(c.mean(), Some(2000.0));
    // sqrt(((1000)^2 + 0 + (1000)^2) / 3)
    assert!((c.std().unwrap() - (2.0e6f64 / 3.0).sqrt()).abs() < 1e-9);
    assert_eq!(mg.task_cell(1).std(), Some(0.0));
    let c = mg.task_cell(2);
    assert_eq!(
        (c.solved.clone(), c.unsolved.len(), c.seeds()),
        (vec![2000], 2, 3)
    );
    assert_eq!(c.text(1e3), "2.0 ± 0.0 (1/3 seeds)");
    // Only seed 0 solved every task: 1000 + 4000 + 2000.
    let t = mg.total_cell();
    // Seeds 1 and 2 ran out of budget after 4000 + 9000 steps on top of task 1's.
    assert_eq!(
        (t.mean(), t.unsolved.clone()),
        (Some(7000.0), vec![15000, 16000])
    );
    assert_eq!(t.text(1e3), "7.0 ± 0.0 (1/3 seeds)");
    // PPO totals 18000 and 24000: mean 21000, std 3000.
    let t = pg.total_cell();
    assert_eq!((t.mean(), t.std()), (Some(21000.0), Some(3000.0)));
    // The total, then task 1: means 7000 / 21000 and 2000 / 6000; the spread is over the
    // pairs of seeds that solved (totals: one MPHRL seed against 18000 and 24000).
    assert_eq!(report.ratios.len(), 2);
    let (total, first) = (&report.ratios[0], &report.ratios[1]);
    assert_eq!((total.of, first.of), (RatioOf::Total, RatioOf::FirstTask));
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    assert!(close(total.value.unwrap(), 7000.0 / 21000.0));
    let (lo, hi) = total.pairs.unwrap();
    assert!(close(lo, 7000.0 / 24000.0) && close(hi, 7000.0 / 18000.0));
    assert!(close(first.value.unwrap(), 2000.0 / 6000.0));
    let (lo, hi) = first.pairs.unwrap();
    assert!(close(lo, 1000.0 / 7000.0) && close(hi, 3000.0 / 5000.0));
    assert_eq!((total.bound, first.bound), (None, None));
    assert_eq!(report.scale(), 1e3);

    let md = report.markdown();
    assert!(
        md.contains(
            "| Task | point-10-maze-mphrl (MPHRL, 3 seeds) | point-10-maze-ppo (PPO, 2 seeds) |"
        ),
        "{md}"
    );
    assert!(
        md.contains("| 1 (10-Maze 01) | 2.0 ± 0.8 | 6.0 ± 1.0 |"),
        "{md}"
    );
    assert!(
        md.contains("| 3 (10-Maze 03) | 2.0 ± 0.0 (1/3 seeds) | 8.0 ± 1.0 |"),
        "{md}"
    );
    assert!(
        md.contains("| Total | 7.0 ± 0.0 (1/3 seeds) | 21.0 ± 3.0 |"),
        "{md}"
    );
    assert!(
        md.contains("point-10-maze-mphrl / point-10-maze-ppo: 0.333"),
        "{md}"
    );
    let csv = report.csv();
    assert!(csv.starts_with("group,method,task,mean,std,seeds_solved,seeds,seeds_in_progress\n"));
    assert!(
        csv.contains("point-10-maze-mphrl,MPHRL,3,2000.0,0.0,1,3,0\n"),
        "{csv}"
    );
    assert!(
        csv.contains("point-10-maze-ppo,PPO,Total,21000.0,3000.0,2,2,0\n"),
        "{csv}"
    );
    assert_eq!(csv.lines().count(), 1 + 2 * 4);

    // Task ends: mean cumulative timesteps of the seeds that ended the task.
    let ends = mg.task_ends();
    assert_eq!(ends[..2], [2000.0, 6000.0]);
    assert!((ends[2] - 38000.0 / 3.0).abs() < 1e-9, "{ends:?}");
    let out = root.join("out");
    report.write(&out).unwrap();
    // The per-task bars hold each group's mean and std.
    let bars = report.task_bars();
    assert_eq!(bars.tasks, ["1", "2", "3"]);
    let (mean, std) = bars.series[0].tasks[0].unwrap();
    assert_eq!(mean, 2000.0);
    assert!((std - (2.0f64 / 3.0).sqrt() * 1000.0).abs() < 1e-9, "{std}");
    for f in [
        "table.md",
        "table.csv",
        "levels.csv",
        "curves.svg",
        "curves.png",
        "tasks.svg",
        "tasks.png",
    ] {
        assert!(std::fs::metadata(out.join(f)).unwrap().len() > 100, "{f}");
    }
    let svg = std::fs::read_to_string(out.join("curves.svg")).unwrap();
    assert!(svg.contains("point-10-maze-ppo (PPO, 2 seeds)") && svg.contains("no extrapolation"));
}

#[test]
fn unsolved_everywhere_is_na_and_a_run_in_progress_says_so() {
    let root = scratch("partial");
    let a = root.join("a");
    let b = root.join("b");
    // Seed 0 ran out of budget on task 1 and is in task 2 (3000 steps so far); seed 1 is
    // still in task 1 after 5000 steps.
    run_dir(&a, "point-10-maze-mphrl", 0, &[(9000, false)], Some(3000));
    run_dir(&b, "point-10-maze-mphrl", 1, &[], Some(5000));
    let ra = RunResults::load(&a).unwrap();
    assert_eq!(
        ra.status(),
        RunStatus::InProgress {
            task: 1,
            task_timesteps: 3000
        }
    );
    assert_eq!(ra.total_timesteps(), 12000);
    let report = load(&[a.clone(), b.clone()]);
    let g = &report.groups[0];
    assert!(g.in_progress());
    assert_eq!(
        g.task_cell(0).text(1e3),
        "N/A (1/2 seeds), in progress (5000 steps)"
    );
    assert_eq!(g.task_cell(1).text(1e3), "in progress (3000 steps)");
    assert_eq!(g.task_cell(2).text(1e3), "not reached");
    assert_eq!(
        g.total_cell().text(1e3),
        "in progress (2 seeds, up to 12000 steps)"
    );
    let md = report.markdown();
    assert!(md.contains("(MPHRL, 2 seeds, in progress)"), "{md}");

    // Against PPO seeds that solved task 1 in 2000 and 4000 steps, MPHRL's seeds bound task
    // 1's ratio from below: the one still on it and the one out of budget (9000 steps)
    // would each have needed more than they spent.
    let p = root.join("p");
    run_dir(&p, "point-10-maze-ppo", 0, &[(2000, true)], Some(1000));
    let q = root.join("q");
    run_dir(&q, "point-10-maze-ppo", 1, &[(4000, true)], Some(1000));
    let report = load(&[a.clone(), b.clone(), p.clone(), q.clone()]);
    let first = &report.ratios[1];
    assert_eq!(first.value, None);
    assert_eq!(first.bound, Some(Bound::AtLeast(7000.0 / 3000.0)));
    let report = load(&[b.clone(), p.clone(), q.clone()]);
    let (total, first) = (&report.ratios[0], &report.ratios[1]);
    assert_eq!(first.bound, Some(Bound::AtLeast(5000.0 / 3000.0)));
    assert_eq!((total.value, total.bound), (None, None));
    assert!(
        report.markdown().contains(
            "Ratio of task 1 timesteps point-10-maze-mphrl / point-10-maze-ppo: above 1.667"
        ),
        "{}",
        report.markdown()
    );
    // A single run in progress alone; every seed unsolved is a plain N/A.
    run_dir(
        &a,
        "point-10-maze-mphrl",
        0,
        &[(9000, false), (9000, false), (9000, false)],
        None,
    );
    let report = load(&[a]);
    let g = &report.groups[0];
    assert_eq!(g.task_cell(0).text(1e3), "N/A");
    assert_eq!(g.total_cell().text(1e3), "N/A");
    assert!(report.ratios.is_empty());
}

#[test]
fn curves_hold_a_seed_out_after_its_run_ends() {
    let root = scratch("curves");
    let a = root.join("a");
    let b = root.join("b");
    run_dir(&a, "point-10-maze-mphrl", 0, &[(2000, true)], Some(2000)); // ends at 4000
    run_dir(&b, "point-10-maze-mphrl", 1, &[(4000, true)], Some(4000)); // ends at 8000
    let runs = vec![RunResults::load(&a).unwrap(), RunResults::load(&b).unwrap()];
    let band = resample(&runs, &[500.0, 1000.0, 2000.0, 4000.0, 6000.0], |p| {
        p.moving_success_rate
    });
    // 500: before every first iteration; 1000: seed a at 0.5, b at 0.25; 2000: a 1.0, b
    // 0.5; 4000: a (task 2, 2000/2000) 1.0, b 1.0; 6000: a has ended, b alone at 0.5.
    assert!(band.mean[0].is_nan());
    assert_eq!(band.mean[1..], [0.375, 0.75, 1.0, 0.5]);
    assert_eq!(band.lo[1..], [0.25, 0.5, 1.0, 0.5]);
    assert_eq!(band.hi[1..], [0.5, 1.0, 1.0, 0.5]);
    // The return is NaN in each run's first iteration: it is skipped, not averaged in.
    let ret = resample(&runs, &[1000.0, 2000.0], |p| p.mean_return);
    assert!(ret.mean[0].is_nan());
    assert_eq!(ret.mean[1], 2.0);
}

#[test]
fn evaluation_curves_hold_each_seeds_last_evaluation() {
    let root = scratch("evaluation");
    let (a, b) = (root.join("a"), root.join("b"));
    run_dir(&a, "point-10-maze-mphrl", 0, &[(4000, true)], None);
    run_dir(&b, "point-10-maze-mphrl", 1, &[(4000, true)], None);
    let none = Report::new(vec![RunResults::load(&a).unwrap()]).unwrap();
    assert!(none.curves().series[0].evaluation.is_none());
    // Seed a evaluates after iterations 2 and 4 (returns 10 and 30); seed b's file predates
    // the release and evaluation columns.
    let col = METRICS_HEADER
        .iter()
        .position(|&c| c == "eval_mean_return")
        .unwrap();
    edit_metrics(&a, |i, f| match i {
        2 => f[col] = "10".into(),
        4 => f[col] = "30".into(),
        _ => {}
    });
    let releases = METRICS_HEADER
        .iter()
        .position(|&c| c == "releases")
        .unwrap();
    edit_metrics(&b, |_, f| f.truncate(releases));
    let runs = vec![RunResults::load(&a).unwrap(), RunResults::load(&b).unwrap()];
    assert!(runs[1].curve.iter().all(|p| p.eval_mean_return.is_nan()
        && p.releases == 0
        && p.release_success_rate.is_nan()));
    let band = resample(&runs, &[1000.0, 2000.0, 3000.0, 4000.0], |p| {
        p.eval_mean_return
    });
    // Before the first evaluation nothing; then a's last evaluation, b having none.
    assert!(band.mean[0].is_nan());
    assert_eq!(band.mean[1..], [10.0, 10.0, 30.0]);
    let curves = Report::new(runs).unwrap().curves();
    let evaluation = curves.series[0].evaluation.as_ref().expect("a evaluates");
    assert_eq!(evaluation.mean.last(), Some(&30.0));
    assert!(curves.caption.iter().any(|l| l.starts_with("Evaluation")));
}

#[test]
fn release_success_curves_weight_the_window_by_releases_and_only_runs_that_release_have_one() {
    let root = scratch("releases");
    let dir = root.join("a");
    run_dir(&dir, "point-10-maze-mphrl", 0, &[(4000, true)], None);
    let none = Report::new(vec![RunResults::load(&dir).unwrap()]).unwrap();
    assert!(none.curves().series[0].release_success.is_none());
    // Iterations 1-4 release 10 boxes at 20 %, none, 30 at 50 %, none: 17 of 40 by the end.
    let col = |name: &str| METRICS_HEADER.iter().position(|&c| c == name).unwrap();
    let (n, rate) = (col("releases"), col("release_success_rate"));
    edit_metrics(&dir, |i, f| match i {
        1 => (f[n], f[rate]) = ("10".into(), "0.2".into()),
        2 | 4 => (f[n], f[rate]) = ("0".into(), "NaN".into()),
        3 => (f[n], f[rate]) = ("30".into(), "0.5".into()),
        _ => {}
    });
    let curves = Report::new(vec![RunResults::load(&dir).unwrap()])
        .unwrap()
        .curves();
    let band = curves.series[0]
        .release_success
        .as_ref()
        .expect("the run releases");
    let last = *band.mean.last().unwrap();
    assert!((last - 17.0 / 40.0).abs() < 1e-12, "{last}");
    assert!(band
        .mean
        .iter()
        .all(|&m| (0.0..=1.0).contains(&m) || m.is_nan()));
    assert!(curves
        .caption
        .iter()
        .any(|l| l.starts_with("Release success")));
}

#[test]
fn tasks_solved_counts_thresholds_reached_and_holds_finished_seeds() {
    let root = scratch("solved");
    let (a, b) = (root.join("a"), root.join("b"));
    // a: three tasks (solved, budget spent, solved) ending at 2000, 4000, 5000: finished.
    run_dir(
        &a,
        "point-10-maze-mphrl",
        0,
        &[(2000, true), (2000, false), (1000, true)],
        None,
    );
    // b: task 1 solved at 4000, task 2 running up to 8000.
    run_dir(&b, "point-10-maze-mphrl", 1, &[(4000, true)], Some(4000));
    let runs = vec![RunResults::load(&a).unwrap(), RunResults::load(&b).unwrap()];
    let band = tasks_solved(&runs, &[1000.0, 2000.0, 5000.0, 6000.0, 9000.0]);
    // 9000: b has stopped at 8000 in progress and leaves; a keeps its final 2.
    assert_eq!(band.mean, [0.0, 0.5, 1.5, 1.5, 2.0]);
    assert_eq!(band.lo, [0.0, 0.0, 1.0, 1.0, 2.0]);
    assert_eq!(band.hi, [0.0, 1.0, 2.0, 2.0, 2.0]);
    let report = Report::new(runs).unwrap();
    let curves = report.curves();
    assert!(curves.series[0].tasks_solved.is_some(), "a taskset of 3");
}

#[test]
fn bad_inputs_are_named() {
    let root = scratch("bad");
    let err = Report::load(&[root.join("nothing")])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("nothing") && err.contains("not a run directory"),
        "{err}"
    );
    assert!(Report::load(&[]).is_err());

    let a = root.join("a");
    run_dir(&a, "point-10-maze-mphrl", 0, &[(1000, true)], None);
    let metrics = a.join("metrics.csv");
    let text = std::fs::read_to_string(&metrics).unwrap();
    std::fs::write(&metrics, text.replacen(",1000,1000,", ",1000,lots,", 1)).unwrap();
    let err = Report::load(std::slice::from_ref(&a))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("metrics.csv") && err.contains("line 2") && err.contains("task_timesteps"),
        "{err}"
    );
    std::fs::write(&metrics, "task,timesteps\n0,1\n").unwrap();
    let err = Report::load(std::slice::from_ref(&a))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("metrics.csv: line 1") && err.contains("task_timesteps"),
        "{err}"
    );

    // Another taskset (the L-Maze) cannot share the table; nor can one seed twice.
    run_dir(&a, "point-10-maze-mphrl", 0, &[(1000, true)], None);
    let l = root.join("l");
    let mut config = presets::preset("point-l-maze-ppo").unwrap();
    config.seed = 0;
    std::fs::create_dir_all(&l).unwrap();
    std::fs::write(l.join("config.toml"), config.to_toml()).unwrap();
    let err = Report::load(&[a.clone(), l.clone()])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("different tasksets") && err.contains("[\"l-maze\"]"),
        "{err}"
    );
    let twin = root.join("twin");
    run_dir(&twin, "point-10-maze-mphrl", 0, &[(1000, true)], None);
    let err = Report::load(&[a, twin]).unwrap_err().to_string();
    assert!(err.contains("seed 0") && err.contains("twin"), "{err}");
}

#[test]
fn a_run_that_stopped_at_an_unsolved_task_is_finished() {
    let root = scratch("stopped");
    let a = root.join("a");
    run_dir(
        &a,
        "point-10-maze-ppo",
        0,
        &[(1000, true), (9000, false)],
        None,
    );
    let path = a.join("config.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(
        &path,
        text.replace("stop_at_unsolved = false", "stop_at_unsolved = true"),
    )
    .unwrap();
    let r = RunResults::load(&a).unwrap();
    assert_eq!(r.status(), RunStatus::Finished);
    let report = Report::new(vec![r]).unwrap();
    let bars = report.task_bars();
    assert_eq!(
        bars.series[0].tasks,
        [Some((1000.0, 0.0)), None, None],
        "no bar where none solved"
    );
    let md = report.markdown();
    assert!(md.contains("| 2 (10-Maze 02) | N/A |"), "{md}");
    assert!(md.contains("| 3 (10-Maze 03) | not reached |"), "{md}");
    assert!(!md.contains("| in progress"), "{md}");
    let _ = std::fs::remove_dir_all(&root);
}

/// Copies the directory tree `from` to `to`.
fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_tree(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).unwrap();
        }
    }
}

/// The experiment directories of `results` (those holding a table.md), sorted.
fn tables(results: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(results)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("table.md").is_file())
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn every_committed_run_configuration_loads_and_the_learned_ones_still_learn_first() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let files = common::files_under(&root.join("results"), &|p| p.ends_with("config.toml"));
    assert!(files.len() > 100, "{} configurations", files.len());
    let mut learned = 0;
    for file in &files {
        let config =
            mphrl::experiment::TrainConfig::from_file(file).unwrap_or_else(|e| panic!("{e}"));
        // Those written with `[agent.primitives.learn]` (the form before `learn_primitives`)
        // learn their primitives first with the settings they were written with.
        let text = std::fs::read_to_string(file).unwrap();
        if text.contains("[agent.primitives.learn]") {
            learned += 1;
            let learn = config.primitives_to_learn().expect("learns its primitives");
            let steps = text
                .split("[agent.primitives.learn]\nsteps = ")
                .nth(1)
                .unwrap();
            assert_eq!(steps.lines().next(), Some(learn.steps.to_string().as_str()));
        }
    }
    assert!(learned >= 10, "{learned} learned-primitives configurations");
}

#[test]
fn levels_below_the_threshold_and_evaluations_by_hand() {
    use Level::{Evaluation, MovingSuccess};
    let root = scratch("levels");
    let m: Vec<PathBuf> = (0..2).map(|s| root.join(format!("m{s}"))).collect();
    let p = root.join("p");
    // MPHRL: task 1 in 20 iterations (moving success i/20), task 2 5 iterations in.
    for (seed, dir) in m.iter().enumerate() {
        run_dir(
            dir,
            "point-10-maze-mphrl",
            seed as u64,
            &[(20000, true)],
            Some(5000),
        );
    }
    // PPO: task 1 in 12 iterations (i/12), task 2 3 iterations in.
    run_dir(&p, "point-10-maze-ppo", 0, &[(12000, true)], Some(3000));
    let eval = METRICS_HEADER
        .iter()
        .position(|c| *c == "eval_success_rate")
        .unwrap();
    // MPHRL seed 0 evaluates at iterations 5 (50 %) and 15 (87.5 %), seed 1 at 15 only
    // (50 %); PPO only in task 2 (iteration 14).
    let evaluations = |at: Vec<(usize, &'static str)>| {
        move |i: usize, f: &mut Vec<String>| {
            if let Some(&(_, v)) = at.iter().find(|(line, _)| *line == i) {
                f[eval] = v.into();
            }
        }
    };
    edit_metrics(&m[0], evaluations(vec![(5, "0.5"), (15, "0.875")]));
    edit_metrics(&m[1], evaluations(vec![(15, "0.5")]));
    edit_metrics(&p, evaluations(vec![(14, "1")]));
    let report = load(&[m.clone(), vec![p.clone()]].concat());
    let (mg, pg) = (&report.groups[0], &report.groups[1]);
    let levels = [0.5, 0.6, 0.7, 0.8].map(MovingSuccess);
    assert_eq!(mg.levels(), [&levels[..], &[Evaluation(0.8)]].concat());
    let at = |g: &Group, task: usize, level: Level| g.level_cell(task, level);
    // i/20 reaches 50 % at iteration 10, 60 % at 12, 80 % at 16.
    assert_eq!(at(mg, 0, levels[0]).solved, [10000, 10000]);
    assert_eq!(at(mg, 0, levels[1]).solved, [12000, 12000]);
    assert_eq!(at(mg, 0, levels[3]).solved, [16000, 16000]);
    // Seed 0's evaluation reached 80 % at iteration 15; seed 1's task ended without.
    let e = at(mg, 0, Evaluation(0.8));
    assert_eq!((e.solved, e.unsolved), (vec![15000], vec![20000]));
    // i/12 passes 80 % at 10, but no level counts before a full window of 10 iterations.
    for l in levels {
        assert_eq!(at(pg, 0, l).solved, [10000], "{l}");
    }
    // PPO did not evaluate in task 1: unmeasured there, not out of budget.
    let e = at(pg, 0, Evaluation(0.8));
    assert_eq!((e.unmeasured, e.solved.len(), e.unsolved.len()), (1, 0, 0));
    assert_eq!(e.text(1e3), "not measured");
    // Task 2 is in progress for every level, task 3 not reached.
    assert_eq!(at(mg, 1, levels[0]).running, [5000, 5000]);
    assert_eq!(at(pg, 2, levels[0]).text(1e3), "not reached");

    // Task 1's ratios at the levels both report, but the threshold (the table's ratio).
    let ratios: Vec<(RatioOf, Option<f64>)> = report
        .level_ratios
        .iter()
        .map(|r| (r.of, r.value))
        .collect();
    assert_eq!(
        ratios,
        [
            (RatioOf::FirstTaskAt(levels[0]), Some(1.0)),
            (RatioOf::FirstTaskAt(levels[1]), Some(1.2)),
            (RatioOf::FirstTaskAt(levels[2]), Some(1.4)),
            (RatioOf::FirstTaskAt(Evaluation(0.8)), None),
        ]
    );
    let md = report.markdown();
    assert!(
        md.contains("| 1 (10-Maze 01) | 10.0 ± 0.0 | 12.0 ± 0.0 | 14.0 ± 0.0 | 16.0 ± 0.0 | 15.0 ± 0.0 (1/2 seeds) |"),
        "{md}"
    );
    assert!(
        md.contains(
            "| 1 (10-Maze 01) | 10.0 ± 0.0 | 10.0 ± 0.0 | 10.0 ± 0.0 | 10.0 ± 0.0 | not measured |"
        ),
        "{md}"
    );
    assert!(md.contains("Ratio of task 1 timesteps to moving 60% point-10-maze-mphrl / point-10-maze-ppo: 1.200 (seed pairs 1.200-1.200)"), "{md}");
    let csv = report.levels_csv();
    assert!(
        csv.contains("point-10-maze-mphrl,MPHRL,1,evaluation 80%,15000.0,0.0,1,2,0\n"),
        "{csv}"
    );
    assert_eq!(csv.lines().count(), 1 + 3 * (5 + 5));
}

/// The moving success level at a run's own threshold is where its lifelong loop ended each
/// task: in every reported run (results/runs, results/checkpoints), finished or training.
/// (Some runs kept elsewhere predate `min_window` and solved on a partly filled window.)
#[test]
fn the_threshold_level_is_where_every_committed_run_solved_its_tasks() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("results");
    let tasks_csv = |p: &Path| p.ends_with("tasks.csv");
    let runs = [
        common::files_under(&root.join("runs"), &tasks_csv),
        common::files_under(&root.join("checkpoints"), &tasks_csv),
    ]
    .concat();
    let mut tasks = 0;
    for file in &runs {
        let run = RunResults::load(file.parent().unwrap()).unwrap();
        let level = Level::MovingSuccess(run.config.lifelong.success_threshold);
        for (k, t) in run.tasks.iter().enumerate() {
            let expected = t.solved.then_some(t.timesteps);
            assert_eq!(
                level.reached(&run, k),
                expected,
                "{}: task {}",
                file.display(),
                k + 1
            );
            tasks += 1;
        }
    }
    assert!(tasks > 500, "{tasks} tasks");
}

#[test]
fn make_sh_regenerates_the_committed_tables_byte_for_byte() {
    // In a copy of results/ (the script writes where it runs), with this build's binary;
    // mazes/ too, where unfinished runs' later tasks take their names from.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let work = scratch("make-sh");
    copy_tree(&root.join("results"), &work.join("results"));
    copy_tree(&root.join("mazes"), &work.join("mazes"));
    let out = std::process::Command::new("sh")
        .args(["results/make.sh", "results/runs"])
        .current_dir(&work)
        .env("MPHRL", env!("CARGO_BIN_EXE_mphrl"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let committed = tables(&root.join("results"));
    assert!(committed.len() >= 20, "{committed:?}");
    assert_eq!(tables(&work.join("results")), committed);
    for name in &committed {
        for file in ["table.md", "table.csv", "levels.csv"] {
            let read =
                |dir: &Path| std::fs::read(dir.join("results").join(name).join(file)).unwrap();
            assert!(
                read(root) == read(&work),
                "results/{name}/{file} differs from what results/make.sh makes of results/runs"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&work);
}
