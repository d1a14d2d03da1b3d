//! The learning side: gradients against finite differences, GAE, per-sample labels, and
//! small point-maze runs that must measurably learn, decompose and transfer.

use crate::common;

use mphrl::env::{EnvConfig, LabelScheme, PointMazeConfig};
use mphrl::evaluation::EvaluationConfig;
use mphrl::experiment::lifelong::{IterationRecord, Observer, Run, RunInfo, TaskRecord};
use mphrl::experiment::results::RunStatus;
use mphrl::experiment::status::RunHealth;
use mphrl::experiment::{LifelongConfig, TrainConfig};
use mphrl::mphrl::model_primitive::Transitions;
use mphrl::mphrl::policy::{mixture, PolicyGrad};
use mphrl::mphrl::ppo::{gae, gather_columns, Rollout};
use mphrl::mphrl::{AgentConfig, HandDesigned, Method, MixturePolicy, ModelPrimitives, PpoConfig};

use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;

fn random_matrix(rows: usize, cols: usize, rng: &mut ChaCha8Rng) -> DMatrix<f32> {
    DMatrix::from_fn(rows, cols, |_, _| rng.random_range(-1.0..1.0))
}

/// Σ_i w_i log π(a_i|s_i) of the mixture with fixed gating weights, in f64.
fn objective(
    p: &MixturePolicy,
    x: &DMatrix<f32>,
    a: &DMatrix<f32>,
    log_g: &DMatrix<f32>,
    w: &[f32],
) -> f64 {
    let (mut caches, mut log_n, mut log_pi, mut resp) = (
        Vec::new(),
        DMatrix::zeros(0, 0),
        Vec::new(),
        DMatrix::zeros(0, 0),
    );
    p.log_densities(x, a, &mut caches, &mut log_n);
    mixture(log_g, &log_n, &mut log_pi, &mut resp);
    log_pi
        .iter()
        .zip(w)
        .map(|(l, w)| (*l as f64) * (*w as f64))
        .sum()
}

#[test]
fn mixture_policy_gradient_matches_finite_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let (d, ad, k, n) = (5, 3, 3, 7);
    let mut p = MixturePolicy::new(k, d, ad, &[6, 6], &mut rng).unwrap();
    for l in &mut p.log_std {
        l.iter_mut().for_each(|v| *v = rng.random_range(-0.5..0.3));
    }
    let x = random_matrix(d, n, &mut rng);
    let a = random_matrix(ad, n, &mut rng);
    let logits = random_matrix(k, n, &mut rng);
    let mut log_g = DMatrix::zeros(k, n);
    mphrl::mphrl::gating::log_softmax_columns(&logits, &mut log_g);
    let w: Vec<f32> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();

    let (mut caches, mut log_n, mut log_pi, mut resp) = (
        Vec::new(),
        DMatrix::zeros(0, 0),
        Vec::new(),
        DMatrix::zeros(0, 0),
    );
    p.log_densities(&x, &a, &mut caches, &mut log_n);
    mixture(&log_g, &log_n, &mut log_pi, &mut resp);
    let mut grad = PolicyGrad::new(&p);
    p.backward(&mut caches, &a, &resp, &w, &mut grad);

    let h = 1e-2f32;
    let mut worst = 0.0f64;
    let mut check = |analytic: f32, plus: f64, minus: f64| {
        let numeric = (plus - minus) / (2.0 * h as f64);
        let err = (numeric - analytic as f64).abs();
        let rel = err / numeric.abs().max(1e-2);
        worst = worst.max(rel.min(err * 1e2));
        assert!(
            err < 2e-3 || rel < 2e-2,
            "analytic {analytic} numeric {numeric}"
        );
    };
    for s in 0..k {
        for j in (0..p.subpolicies[s].num_params()).step_by(3) {
            let mut q = p.clone();
            q.subpolicies[s].params_mut()[j] += h;
            let plus = objective(&q, &x, &a, &log_g, &w);
            q.subpolicies[s].params_mut()[j] -= 2.0 * h;
            let minus = objective(&q, &x, &a, &log_g, &w);
            check(grad.nets[s][j], plus, minus);
        }
        for j in 0..ad {
            let mut q = p.clone();
            q.log_std[s][j] += h;
            let plus = objective(&q, &x, &a, &log_g, &w);
            q.log_std[s][j] -= 2.0 * h;
            let minus = objective(&q, &x, &a, &log_g, &w);
            check(grad.log_std[s][j], plus, minus);
        }
    }
    println!("worst scaled error {worst:.2e}");
}

#[test]
fn gae_bootstraps_at_truncation_and_the_rollout_end_but_not_at_terminals() {
    // One actor, 5 steps: terminal at t=1, truncation at t=3, rollout cut after t=4.
    let r = Rollout {
        actors: 1,
        steps: 5,
        rewards: vec![1.0, 2.0, 0.5, 1.5, -1.0],
        terminated: vec![false, true, false, false, false],
        truncated: vec![false, false, false, true, false],
        ..Rollout::default()
    };
    let v = [0.3, 0.1, 0.7, 0.2, 0.4];
    let next_v = [9.0, 9.0, 9.0, 0.6, 0.8]; // only used where the episode is cut
    let (g, l) = (0.9f32, 0.8f32);
    let (adv, ret) = gae(&r, &v, &next_v, g, l);
    let d4 = -1.0 + g * 0.8 - 0.4;
    let d3 = 1.5 + g * 0.6 - 0.2;
    let d2 = 0.5 + g * 0.2 - 0.7;
    let d1 = 2.0 - 0.1;
    let d0 = 1.0 + g * 0.1 - 0.3;
    let expect = [d0 + g * l * d1, d1, d2 + g * l * d3, d3, d4];
    for (a, e) in adv.iter().zip(expect) {
        assert!((a - e).abs() < 1e-6, "{adv:?} vs {expect:?}");
    }
    for i in 0..5 {
        assert!((ret[i] - (adv[i] + v[i])).abs() < 1e-6);
    }
}

#[test]
fn labels_stay_with_their_samples_through_a_shuffle() {
    // The hand-designed primitive that is noise-free in a sample's region must win the
    // likelihood for that sample, also after the batch is shuffled (the authors' bug).
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let (d, k, n) = (20, 4, 64);
    let obs = random_matrix(d, n, &mut rng);
    let next = random_matrix(d, n, &mut rng);
    let actions = random_matrix(2, n, &mut rng);
    let truth: Vec<usize> = (0..n).map(|_| rng.random_range(0..k)).collect();
    let labels = DMatrix::from_fn(k, n, |r, c| (truth[c] == r) as u8 as f32);
    let mut order: Vec<usize> = (0..n).collect();
    rand::seq::SliceRandom::shuffle(order.as_mut_slice(), &mut rng);
    let (mut so, mut sn, mut sa, mut sl) = (
        DMatrix::zeros(0, 0),
        DMatrix::zeros(0, 0),
        DMatrix::zeros(0, 0),
        DMatrix::zeros(0, 0),
    );
    gather_columns(&obs, &order, &mut so);
    gather_columns(&next, &order, &mut sn);
    gather_columns(&actions, &order, &mut sa);
    gather_columns(&labels, &order, &mut sl);
    let mp = HandDesigned {
        k,
        sigma_inside: 0.0,
        sigma_outside: 0.5,
    };
    let mut ll = DMatrix::zeros(0, 0);
    let std = vec![0.7; d];
    mp.log_likelihoods(
        &Transitions {
            obs: &so,
            actions: &sa,
            next_obs: &sn,
            labels: &sl,
        },
        &std,
        &mut rng,
        &mut ll,
    );
    for (j, &i) in order.iter().enumerate() {
        let best = (0..k)
            .max_by(|&a, &b| ll[(a, j)].total_cmp(&ll[(b, j)]))
            .unwrap();
        assert_eq!(best, truth[i], "sample {i} after the shuffle");
    }
}

/// Collects every iteration record and task record.
#[derive(Default)]
struct Recorder {
    iterations: Vec<IterationRecord>,
    tasks: Vec<TaskRecord>,
}

impl Observer for Recorder {
    fn iteration(&mut self, _: &RunInfo<'_>, r: &IterationRecord) {
        self.iterations.push(r.clone());
    }
    fn task_end(&mut self, _: &RunInfo<'_>, t: &TaskRecord) {
        self.tasks.push(t.clone());
    }
}

/// The maze file `mazes/NAME` by its absolute path (a maze reference to a user's file).
fn maze(name: &str) -> String {
    format!("{}/mazes/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn point_config(
    name: &str,
    tasks: Vec<String>,
    method: Method,
    labels: LabelScheme,
    budget: u64,
) -> TrainConfig {
    TrainConfig {
        name: name.into(),
        seed: 0,
        threads: Some(2),
        env: EnvConfig::PointMaze {
            tasks,
            config: PointMazeConfig::default(),
        },
        agent: AgentConfig {
            method,
            labels,
            policy_hidden: if method == Method::Ppo {
                vec![64, 64]
            } else {
                vec![16, 16]
            },
            ppo: PpoConfig {
                actors: 8,
                steps_per_actor: 256,
                minibatch_per_actor: 64,
                ..PpoConfig::default()
            },
            ..AgentConfig::default()
        },
        lifelong: LifelongConfig {
            task_budget: budget,
            ..LifelongConfig::default()
        },
        evaluation: Default::default(),
        learn_primitives: None,
    }
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mphrl-learning-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn train(config: TrainConfig, dir: &std::path::Path) -> (Run, Recorder) {
    let mut run = Run::create(config, dir).unwrap();
    let mut rec = Recorder::default();
    assert!(run.train(None, &mut rec).unwrap());
    (run, rec)
}

#[test]
fn ppo_learns_to_reach_the_goal_of_a_short_maze() {
    let dir = scratch("ppo");
    let config = point_config(
        "ppo-l",
        vec![maze("l-maze.toml")],
        Method::Ppo,
        LabelScheme::Corridor,
        600_000,
    );
    let (_, rec) = train(config, &dir);
    let first = rec.iterations.first().unwrap();
    let t = &rec.tasks[0];
    assert!(
        t.solved,
        "PPO did not reach an 80% success rate within {} steps",
        t.timesteps
    );
    assert!(
        first.stats.success_rate < 0.5,
        "the untrained policy already succeeds"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn mphrl_learns_and_its_gating_controller_agrees_with_the_corridor_labels() {
    let dir = scratch("mphrl");
    let config = point_config(
        "mphrl-d",
        vec![maze("d-maze.toml")],
        Method::Mphrl,
        LabelScheme::Corridor,
        1_500_000,
    );
    let (_, rec) = train(config, &dir);
    let t = &rec.tasks[0];
    assert!(
        t.solved,
        "MPHRL did not solve the D-Maze within {} steps",
        t.timesteps
    );
    let last = rec.iterations.last().unwrap();
    assert!(
        last.stats.gating_accuracy >= 0.9,
        "gating accuracy {} after training",
        last.stats.gating_accuracy
    );
    assert!(
        rec.iterations[0].stats.gating_accuracy < 0.6,
        "an untrained gating controller is not that good"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn in_a_three_task_lifelong_run_later_tasks_take_fewer_steps_than_the_first() {
    let dir = scratch("lifelong");
    let tasks = vec![
        maze("d-maze.toml"),
        maze("10-maze/01.toml"),
        maze("10-maze/02.toml"),
    ];
    let config = point_config(
        "lifelong-3",
        tasks,
        Method::Mphrl,
        LabelScheme::Corridor,
        1_500_000,
    );
    // This shows the lifelong loop, not transfer: the from-scratch control (tasks 2 and 3
    // alone, same seed and settings) took 67 584 and 59 392 steps where this run took
    // 98 304 and 49 152 (measured 2026-12-16, before `min_window`). The point mass learns a maze in
    // a few iterations, so what the kept subpolicies save is about what RESET (a new
    // gating controller, value baseline and normalizer) costs; the results' point 10-Maze
    // table agrees (MPHRL / PPO total 0.97). Transfer is to be shown on the ant.
    let (_, rec) = train(config, &dir);
    let steps: Vec<u64> = rec.tasks.iter().map(|t| t.timesteps).collect();
    assert!(rec.tasks.iter().all(|t| t.solved), "{:?}", rec.tasks);
    assert!(
        steps[1] < steps[0] && steps[2] < steps[0],
        "timesteps per task {steps:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn read(path: std::path::PathBuf) -> String {
    std::fs::read_to_string(path).unwrap()
}

/// Two point-maze tasks that do not stop at an unsolved one, and the same run trained
/// without a stop (its directory and the steps its first task took).
fn two_task_run(name: &str) -> (TrainConfig, PathBuf, u64) {
    let tasks = vec![maze("l-maze.toml"), maze("10-maze/01.toml")];
    let mut config = point_config(name, tasks, Method::Mphrl, LabelScheme::Corridor, 60_000);
    config.lifelong.stop_at_unsolved = false;
    let whole = scratch(&format!("{name}-whole"));
    let (run, _) = train(config.clone(), &whole);
    let first = run.state().tasks[0].timesteps;
    (config, whole, first)
}

#[test]
fn a_resumed_run_continues_exactly_as_one_that_never_stopped() {
    let (config, whole, first) = two_task_run("resume");
    let iteration = (config.agent.ppo.actors * config.agent.ppo.steps_per_actor) as u64;
    assert!(first >= 2 * iteration, "task 1 took {first} steps");

    // Stops mid-task, exactly at the first task's end (its checkpoint holds no actors),
    // and one iteration into the second task; the last part on another thread count.
    let parts = scratch("parts");
    let stops = [first / iteration / 2 * iteration, first, first + iteration];
    let mut run = Run::create(config.clone(), &parts).unwrap();
    for stop in stops {
        assert!(!run.train(Some(stop), &mut Recorder::default()).unwrap());
        assert_eq!(run.state().total_timesteps, stop);
        drop(run);
        if stop == first {
            // At the task's end the run stands at the next task, before its first
            // iteration: nothing of the finished task is shown as the new one's.
            let health = RunHealth::of(&parts).unwrap();
            assert_eq!(
                health.results.status(),
                RunStatus::InProgress {
                    task: 1,
                    task_timesteps: 0
                }
            );
            assert_eq!((health.moving_success, health.last_return), (None, None));
            let shown = health.to_string();
            assert!(
                shown.contains("task 2/2") && shown.contains("moving success –"),
                "{shown}"
            );
        }
        run = Run::resume(config.clone(), &parts).unwrap();
    }
    drop(run);
    let mut fewer_threads = config.clone();
    fewer_threads.threads = Some(1);
    let mut run = Run::resume(fewer_threads, &parts).unwrap();
    assert!(run.train(None, &mut Recorder::default()).unwrap());
    drop(run);
    assert!(common::metric_rows(&whole).len() > 10);
    assert_eq!(common::metric_rows(&whole), common::metric_rows(&parts));
    assert_eq!(read(whole.join("tasks.csv")), read(parts.join("tasks.csv")));

    // Another configuration, a torn or foreign checkpoint: clear errors, and the run's
    // files are left as they were.
    let ck = Run::checkpoint_path(&parts);
    let good = std::fs::read(&ck).unwrap();
    let metrics = read(parts.join("metrics.csv"));
    let mut other = config.clone();
    other.agent.policy_hidden = vec![32, 32];
    let err = Run::resume(other, &parts).err().unwrap().to_string();
    assert!(
        err.contains("checkpoint.bin") && err.contains("another configuration"),
        "{err}"
    );
    for (torn, expected) in [
        (good[..good.len() / 2].to_vec(), "corrupt"),
        (b"not a checkpoint".to_vec(), "not an mphrl checkpoint"),
        (Vec::new(), "not an mphrl checkpoint"),
    ] {
        std::fs::write(&ck, &torn).unwrap();
        let err = Run::resume(config.clone(), &parts)
            .err()
            .unwrap()
            .to_string();
        assert!(
            err.contains("checkpoint.bin") && err.contains(expected),
            "{err}"
        );
        assert_eq!(
            std::fs::read(&ck).unwrap(),
            torn,
            "the checkpoint was rewritten"
        );
        assert_eq!(read(parts.join("metrics.csv")), metrics);
    }
    let err = Run::create(config, &parts).err().unwrap().to_string();
    assert!(err.contains("holds a run already"), "{err}");
    let _ = std::fs::remove_dir_all(&whole);
    let _ = std::fs::remove_dir_all(&parts);
}

#[test]
fn a_finished_run_given_more_tasks_goes_on_as_the_longer_run() {
    let (config, whole, _) = two_task_run("extend");
    // The first task alone, named otherwise, its maze by its shipped name, to its end.
    let mut first = config.clone();
    first.name = "extend-task1".into();
    if let EnvConfig::PointMaze { tasks, .. } = &mut first.env {
        *tasks = vec!["l-maze".into()];
    }
    let parts = scratch("extend-parts");
    let mut run = Run::create(first.clone(), &parts).unwrap();
    assert!(run.train(None, &mut Recorder::default()).unwrap());
    drop(run);
    // Given the second task, it goes on exactly as the run that had both from the start.
    let mut run = Run::resume(config.clone(), &parts).unwrap();
    assert_eq!(run.state().tasks.len(), 1);
    assert!(run.train(None, &mut Recorder::default()).unwrap());
    drop(run);
    assert_eq!(common::metric_rows(&whole), common::metric_rows(&parts));
    assert_eq!(read(whole.join("tasks.csv")), read(parts.join("tasks.csv")));
    assert!(read(parts.join("config.toml")).contains("name = \"extend\""));
    // Other tasks in front, or another key, are another experiment; the evaluation is not.
    let mut evaluated = config.clone();
    evaluated.evaluation.every = 3;
    assert!(evaluated.continues(&first));
    let mut reordered = config.clone();
    if let EnvConfig::PointMaze { tasks, .. } = &mut reordered.env {
        tasks.reverse();
    }
    let mut other = config.clone();
    other.agent.ppo.epochs += 1;
    for c in [reordered, other] {
        assert!(!c.continues(&first));
        let err = Run::resume(c, &parts).err().unwrap().to_string();
        assert!(err.contains("another configuration"), "{err}");
    }
    let _ = std::fs::remove_dir_all(&whole);
    let _ = std::fs::remove_dir_all(&parts);
}

#[test]
fn the_evaluation_observes_and_changes_no_training_and_a_run_may_start_it_on_resume() {
    let (config, whole, first) = two_task_run("observed");
    let iteration = (config.agent.ppo.actors * config.agent.ppo.steps_per_actor) as u64;
    // The same run, evaluated every 2 iterations with sampled and mean actions from its
    // second iteration on (started on a resume).
    let mut evaluated = config.clone();
    evaluated.evaluation = EvaluationConfig {
        every: 2,
        episodes: 3,
        mean_action: true,
    };
    let dir = scratch("observed-parts");
    let mut run = Run::create(config.clone(), &dir).unwrap();
    assert!(!run
        .train(Some(iteration), &mut Recorder::default())
        .unwrap());
    drop(run);
    let mut run = Run::resume(evaluated, &dir).unwrap();
    assert!(run.train(None, &mut Recorder::default()).unwrap());
    drop(run);
    assert!(first > iteration);
    let text = read(dir.join("metrics.csv"));
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|&c| c == name).unwrap();
    let (sampled, mean) = (col("eval_success_rate"), col("eval_mean_action_return"));
    let rows: Vec<Vec<&str>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    // No evaluation in the first iteration; then every second one, both kinds.
    assert_eq!((rows[0][sampled], rows[0][mean]), ("", ""));
    assert!(rows[1][sampled].parse::<f32>().is_ok() && rows[1][mean].parse::<f32>().is_ok());
    assert_eq!(rows[2][mean], "");
    // The training columns are those of the run that never evaluated.
    let strip = |dir: &std::path::Path| -> Vec<String> {
        read(dir.join("metrics.csv"))
            .lines()
            .map(|l| {
                l.split(',')
                    .zip(&header)
                    .filter(|(_, c)| !c.starts_with("eval_") && **c != "steps_per_second")
                    .map(|(f, _)| f)
                    .collect::<Vec<_>>()
                    .join(",")
            })
            .collect()
    };
    assert_eq!(strip(&whole), strip(&dir));
    assert_eq!(read(whole.join("tasks.csv")), read(dir.join("tasks.csv")));
    let _ = std::fs::remove_dir_all(&whole);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn runs_stopped_before_their_first_checkpoint_or_copied_while_training_resume_exactly() {
    let (config, whole, first) = two_task_run("unstarted");

    // Stopped before its first checkpoint: config.toml and headers, no checkpoint.bin.
    let dir = scratch("unstarted");
    drop(Run::create(config.clone(), &dir).unwrap());
    assert!(!Run::checkpoint_path(&dir).exists());
    let mut other = config.clone();
    other.seed = 9;
    let err = Run::open(other, &dir, true).err().unwrap().to_string();
    assert!(
        err.contains("config.toml") && err.contains("another configuration"),
        "{err}"
    );
    // Killed in its first iteration, after its row but before its checkpoint.
    let header = read(dir.join("metrics.csv"));
    let row = vec!["0"; mphrl::experiment::lifelong::METRICS_HEADER.len()].join(",");
    std::fs::write(dir.join("metrics.csv"), format!("{header}{row}\n")).unwrap();
    let mut run = Run::open(config.clone(), &dir, true).unwrap();
    assert!(!run
        .train(Some(first + 2048), &mut Recorder::default())
        .unwrap());

    // A copy taken while the run had appended a row its checkpoint does not hold yet.
    let live = read(dir.join("metrics.csv"));
    let extra = live.lines().last().unwrap().to_string();
    std::fs::write(dir.join("metrics.csv"), format!("{live}{extra}\n")).unwrap();
    let copy = scratch("copy");
    let s = mphrl::experiment::lifelong::snapshot(&dir, &copy).unwrap();
    assert_eq!(s.total_timesteps, first + 2048);
    assert_eq!(read(copy.join("metrics.csv")), live);
    assert!(copy.join("policy-after-task-1.json").exists());
    let mtime = |d: &std::path::Path| {
        std::fs::metadata(Run::checkpoint_path(d))
            .unwrap()
            .modified()
            .unwrap()
    };
    assert_eq!(
        mtime(&copy),
        mtime(&dir),
        "the copy keeps the checkpoint's time"
    );
    drop(run);
    // The copy as a run started before metrics.csv had its reward-term and mean-action
    // columns: resumed, its old rows get empty fields for them and the new rows all columns.
    let terms = config.env.reward_terms().len();
    assert_eq!(terms, 2, "the point maze's progress and control");
    let later = terms + mphrl::experiment::lifelong::MEAN_ACTION_COLUMNS.len();
    let drop_terms = |l: &str| {
        let f: Vec<&str> = l.split(',').collect();
        f[..f.len() - later].join(",")
    };
    let old: Vec<String> = read(copy.join("metrics.csv"))
        .lines()
        .map(drop_terms)
        .collect();
    assert_eq!(
        old[0],
        mphrl::experiment::lifelong::METRICS_HEADER.join(",")
    );
    std::fs::write(copy.join("metrics.csv"), old.join("\n") + "\n").unwrap();
    let mut run = Run::open(config.clone(), &copy, true).unwrap();
    assert!(run.train(None, &mut Recorder::default()).unwrap());
    drop(run);
    let mut expected = common::metric_rows(&whole);
    for row in &mut expected[1..old.len()] {
        *row = drop_terms(row) + &",".repeat(later);
    }
    assert_eq!(common::metric_rows(&copy), expected);
    let header = read(whole.join("metrics.csv"));
    let header = header.lines().next().unwrap();
    assert!(
        header.ends_with(
            ",reward_progress,reward_control,eval_mean_action_success_rate,eval_mean_action_return"
        ),
        "{header}"
    );
    assert_eq!(read(whole.join("tasks.csv")), read(copy.join("tasks.csv")));

    // A checkpoint lost after more iterations: refused, the metrics kept.
    let lost = scratch("lost");
    mphrl::experiment::lifelong::snapshot(&copy, &lost).unwrap();
    std::fs::remove_file(Run::checkpoint_path(&lost)).unwrap();
    let before = read(lost.join("metrics.csv"));
    let err = Run::open(config.clone(), &lost, true)
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("metrics.csv") && err.contains("no checkpoint.bin"),
        "{err}"
    );
    assert_eq!(read(lost.join("metrics.csv")), before);
    let _ = std::fs::remove_dir_all(&lost);

    // Rows lost behind the checkpoint's back are an error, not a silent hole.
    let metrics = read(copy.join("metrics.csv"));
    let short: Vec<&str> = metrics.lines().take(3).collect();
    std::fs::write(copy.join("metrics.csv"), short.join("\n") + "\n").unwrap();
    let err = mphrl::experiment::lifelong::snapshot(&copy, &scratch("copy2"))
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("metrics.csv") && err.contains("rows are missing"),
        "{err}"
    );

    // A header of other columns (another mphrl version): resume refused, the file kept.
    let other = metrics.replacen("steps_per_second,", "", 1);
    std::fs::write(copy.join("metrics.csv"), &other).unwrap();
    let err = Run::open(config.clone(), &copy, true)
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("metrics.csv") && err.contains("another version"),
        "{err}"
    );
    assert_eq!(read(copy.join("metrics.csv")), other);
    for d in [whole, dir, copy] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn a_second_process_on_a_run_directory_is_refused_until_the_first_ends() {
    let config = point_config(
        "lock",
        vec![maze("l-maze.toml")],
        Method::Ppo,
        LabelScheme::Corridor,
        4096,
    );
    let dir = scratch("lock");
    let lock = Run::lock_path(&dir);
    let run = Run::create(config.clone(), &dir).unwrap();
    let pid = std::process::id().to_string();
    assert_eq!(mphrl::io::FileLock::holder(&lock), Some(pid.clone()));
    for second in [
        Run::open(config.clone(), &dir, true),
        Run::create(config.clone(), &dir),
    ] {
        let err = second.err().unwrap().to_string();
        assert!(
            err.contains("run.lock") && err.contains(&format!("pid {pid}")),
            "{err}"
        );
    }
    drop(run);
    // The file stays behind with a pid, but nobody holds it: a stale lock is taken over.
    assert!(lock.exists());
    assert_eq!(mphrl::io::FileLock::holder(&lock), None);
    let mut run = Run::open(config, &dir, true).unwrap();
    assert!(run.train(None, &mut Recorder::default()).unwrap());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_task_counts_as_solved_only_on_a_full_window_unless_told_otherwise() {
    use mphrl::experiment::lifelong::moving_success;
    let paper = LifelongConfig::default();
    assert_eq!((paper.success_window, paper.min_window), (10, 10));
    let authors = LifelongConfig {
        min_window: 1,
        ..LifelongConfig::default()
    };
    // One lucky iteration: the authors' rule passes it, the paper's waits for ten.
    assert_eq!(moving_success(&[1.0], &authors), (1.0, true));
    assert_eq!(moving_success(&[1.0], &paper), (1.0, false));
    assert_eq!(moving_success(&[], &paper), (0.0, false));
    let nine = [0.9f32; 9];
    assert!(!moving_success(&nine, &paper).1);
    let mut ten = nine.to_vec();
    ten.push(0.5);
    let (m, solved) = moving_success(&ten, &paper);
    assert!((m - 0.86).abs() < 1e-6 && solved, "{m}");
    ten[8] = 0.0;
    ten[9] = 0.0;
    assert!(
        !moving_success(&ten, &paper).1,
        "a mean of 0.72 is below 0.8"
    );
}

#[test]
fn configuration_files_reject_unknown_keys_and_name_the_file() {
    let preset = mphrl::experiment::presets::preset("point-l-maze-mphrl").unwrap();
    let text = preset.to_toml();
    let back = TrainConfig::from_toml_str(&text, "x.toml").unwrap();
    assert_eq!(back, preset);
    let bad = text.replace("[agent.ppo]", "[agent.ppo]\nlearning_rate = 0.1");
    let err = TrainConfig::from_toml_str(&bad, "bad.toml")
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("bad.toml") && err.contains("learning_rate"),
        "{err}"
    );
}

#[test]
fn the_old_form_of_the_learn_first_settings_loads_with_the_same_meaning() {
    use mphrl::experiment::presets::{preset, World};
    use mphrl::experiment::primitives::LearnPrimitivesConfig;
    use mphrl::mphrl::PrimitivesConfig;
    let learned = preset("point-10-maze-v2-learned").unwrap();
    let new = learned.to_toml();
    assert!(
        new.contains("\n[learn_primitives]\nsteps = 1000000\n"),
        "{new}"
    );
    assert!(!new.contains("[agent.primitives.learn"), "{new}");
    // A hand-designed configuration writes no such section (its TOML is as it was).
    let hand = preset("point-10-maze-v2-mphrl").unwrap().to_toml();
    assert!(!hand.contains("learn_primitives"), "{hand}");
    // The form written before: the settings inside `[agent.primitives]`.
    let old = new.replace("[learn_primitives", "[agent.primitives.learn");
    let back = TrainConfig::from_toml_str(&old, "old.toml").unwrap();
    assert_eq!(back, learned);
    assert_eq!(back.to_toml(), new);
    assert_eq!(
        back.primitives_to_learn(),
        Some(World::Point.learn_primitives())
    );
    // Beside a file they were never used: dropped.
    let learned_kind = "[agent.primitives]\nkind = \"learned\"\n";
    let with_file = old.replace(
        learned_kind,
        &format!("{learned_kind}file = \"primitives.json\"\n"),
    );
    let c = TrainConfig::from_toml_str(&with_file, "file.toml").unwrap();
    let file = Some(PathBuf::from("primitives.json"));
    assert_eq!(c.agent.primitives, PrimitivesConfig::Learned { file });
    assert_eq!(
        (&c.learn_primitives, c.primitives_to_learn()),
        (&None, None)
    );
    // `kind = "learned"` alone learns them with the defaults, as it always did.
    let bare =
        format!("name = \"x\"\n[env]\nkind = \"point-maze\"\ntasks = [\"l-maze\"]\n{learned_kind}");
    let c = TrainConfig::from_toml_str(&bare, "bare.toml").unwrap();
    assert_eq!(
        c.primitives_to_learn(),
        Some(LearnPrimitivesConfig::default())
    );
    // ... which is the same experiment as those defaults written out.
    let explicit = TrainConfig {
        learn_primitives: Some(LearnPrimitivesConfig::default()),
        ..c.clone()
    };
    assert!(c.same_experiment(&explicit) && explicit.same_experiment(&c));
    let other = TrainConfig {
        learn_primitives: Some(World::Point.learn_primitives()),
        ..c.clone()
    };
    assert!(!c.same_experiment(&other));
    // Both forms at once: the old one is a key unknown today.
    let both = new.replace(
        learned_kind,
        &format!("{learned_kind}\n[agent.primitives.learn]\nsteps = 5\n"),
    );
    let err = TrainConfig::from_toml_str(&both, "both.toml")
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("both.toml: ") && err.contains("unknown field `learn`"),
        "{err}"
    );
}

/// `edit` applied to the preset `name`, written as TOML and read back as `bad.toml`: the
/// error message (none if the file is accepted).
fn edited_preset_error(name: &str, edit: impl FnOnce(&mut TrainConfig)) -> Option<String> {
    let mut config = mphrl::experiment::presets::preset(name).unwrap();
    edit(&mut config);
    TrainConfig::from_toml_str(&config.to_toml(), "bad.toml")
        .err()
        .map(|e| e.to_string())
}

#[test]
fn out_of_range_values_and_misfit_label_schemes_are_errors_naming_file_key_and_range() {
    use mphrl::mphrl::PrimitivesConfig;
    let point = "point-l-maze-mphrl";
    let ant = "ant-l-maze-mphrl";
    let arm = "8-pick-place-mphrl";
    let set_ant = |c: &mut TrainConfig, f: &dyn Fn(&mut mphrl::env::AntMazeConfig)| {
        let EnvConfig::AntMaze { config, .. } = &mut c.env else {
            panic!("an ant preset")
        };
        f(config)
    };
    type Edit = Box<dyn Fn(&mut TrainConfig)>;
    let cases: Vec<(&str, Edit, &str, &str)> = vec![
        (ant, Box::new(move |c| set_ant(c, &|a| a.sim.dt = 0.0)), "env.config.sim.dt", "(0, 0.1]"),
        (ant, Box::new(move |c| set_ant(c, &|a| a.sim.dt = f32::NAN)), "env.config.sim.dt", "found NaN"),
        (ant, Box::new(move |c| set_ant(c, &|a| a.sim.substeps = 0)), "env.config.sim.substeps", "[1, 100]"),
        (ant, Box::new(move |c| set_ant(c, &|a| a.sim.solver_iterations = 100_000)), "env.config.sim.solver_iterations", "[1, 100]"),
        (ant, Box::new(move |c| set_ant(c, &|a| a.horizon = 0)), "env.config.horizon", "[1, 1000000]"),
        (ant, Box::new(move |c| set_ant(c, &|a| a.healthy_z = [0.5, 0.2])), "env.config.healthy_z[1]", "above healthy_z[0]"),
        (ant, Box::new(move |c| set_ant(c, &|a| a.contact_weight = -1.0)), "env.config.contact_weight", "[0, 1000000]"),
        (ant, Box::new(move |c| set_ant(c, &|a| a.lidar.rays = 0)), "env.config.lidar.rays", "[1, 360]"),
        (ant, Box::new(|c| {
            let EnvConfig::AntMaze { tasks, .. } = &mut c.env else { panic!() };
            tasks[0] = "10-maze/11".into();
        }), "env.tasks", "a shipped maze (l-maze, d-maze, 10-maze/01 .. 10-maze/10"),
        (point, Box::new(|c| {
            let EnvConfig::PointMaze { config, .. } = &mut c.env else { panic!() };
            config.mass = f32::INFINITY;
        }), "env.config.mass", "(0, 10000]"),
        (point, Box::new(|c| c.agent.ppo.lr = -3e-4), "agent.ppo.lr", "[0, 1]"),
        (point, Box::new(|c| c.agent.ppo.actors = 0), "agent.ppo.actors", "[1, 1024]"),
        (point, Box::new(|c| c.agent.ppo.gamma = 1.5), "agent.ppo.gamma", "[0, 1]"),
        (point, Box::new(|c| c.agent.gating.hidden = vec![64, 0]), "agent.gating.hidden[1]", "[1, 4096]"),
        (point, Box::new(|c| c.agent.primitives = PrimitivesConfig::HandDesigned {
            sigma_inside: -0.1,
            sigma_outside: 0.5,
        }), "agent.primitives.sigma_inside", "[0, 100]"),
        (point, Box::new(|c| c.agent.normalizer.std_floor = 0.0), "agent.normalizer.std_floor", "> 0"),
        (point, Box::new(|c| c.lifelong.task_budget = 0), "lifelong.task_budget", "[1, "),
        (point, Box::new(|c| c.threads = Some(0)), "threads", "[1, 1024]"),
        (point, Box::new(|c| c.agent.labels = LabelScheme::BoxStage), "agent.labels",
            "a label scheme of the point-maze environment (corridor, horizontal-vertical, velocity, extra, corner-confusion), found box-stage"),
        (arm, Box::new(|c| c.agent.labels = LabelScheme::Corridor), "agent.labels",
            "a label scheme of the pick-place environment (box-stage, box, stage), found corridor"),
        (arm, Box::new(|c| {
            let EnvConfig::PickPlace { config, .. } = &mut c.env else { panic!() };
            config.sim.contact_frequency = 0.0;
        }), "env.config.sim.contact_frequency", "(0, 10000]"),
        (arm, Box::new(|c| c.agent.primitives = PrimitivesConfig::Learned { file: None }),
            "agent.primitives.file", "corridor mazes only"),
        (point, Box::new(|c| c.learn_primitives = Some(Default::default())), "learn_primitives",
            "no such section unless agent.primitives is kind = \"learned\" without a file"),
        ("point-10-maze-v2-learned", Box::new(|c| {
            c.learn_primitives.as_mut().unwrap().agent.ppo.actors = 0;
        }), "learn_primitives.agent.ppo.actors", "[1, 1024]"),
    ];
    for (preset, edit, key, range) in cases {
        let err = edited_preset_error(preset, edit)
            .unwrap_or_else(|| panic!("{preset} with a bad {key} was accepted"));
        assert!(
            err.starts_with(&format!("bad.toml: {key}: expected ")) && err.contains(range),
            "{key}: {err}"
        );
    }
    // A pick-and-place file that leaves `labels` to its (maze) default is refused.
    let text = "name = \"pp\"\n[env]\nkind = \"pick-place\"\ntasks = [\"task-0\"]\n";
    let err = TrainConfig::from_toml_str(text, "pp.toml")
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("pp.toml: agent.labels: expected a label scheme of the pick-place"),
        "{err}"
    );
    let ok = format!("{text}[agent]\nlabels = \"box-stage\"\n");
    TrainConfig::from_toml_str(&ok, "pp.toml").unwrap();
}

/// Point-mass actors spread over the three corridor environments of `dir`.
fn corridor_envs(dir: &str, actors: usize, seed: u64) -> mphrl::env::VecEnv<mphrl::env::PointMaze> {
    let mazes: Vec<mphrl::maze::Maze> = (1..=3)
        .map(|i| mphrl::maze::Maze::from_file(maze(&format!("corridors/{dir}-{i}.toml"))).unwrap())
        .collect();
    let envs = (0..actors)
        .map(|i| mphrl::env::PointMaze::new(mazes[i % 3].clone(), PointMazeConfig::default()))
        .collect();
    mphrl::env::VecEnv::new(envs, seed).with_threads(2)
}

#[test]
fn learned_primitives_each_predict_their_own_corridors_best() {
    use mphrl::experiment::primitives::{learn_primitive, LearnPrimitivesConfig};
    use mphrl::mphrl::model_primitive::Learned;
    let mut config = LearnPrimitivesConfig {
        steps: 60_000,
        ..LearnPrimitivesConfig::default()
    };
    config.agent.ppo = PpoConfig {
        actors: 8,
        steps_per_actor: 256,
        minibatch_per_actor: 64,
        ..PpoConfig::default()
    };
    let dirs = ["e", "n", "w", "s"];
    let nets: Vec<_> = dirs
        .iter()
        .map(|d| {
            learn_primitive(&mut corridor_envs(d, 8, 1), &config, 1, |_, _, _| {})
                .unwrap()
                .0
        })
        .collect();
    let learned = Learned { nets };
    let path = std::env::temp_dir().join(format!("mphrl-primitives-{}.json", std::process::id()));
    learned.save(&path).unwrap();
    let loaded = Learned::load(&path, 10, 2).unwrap();
    assert_eq!(loaded, learned);
    let err = Learned::load(&path, 84, 8).err().unwrap().to_string();
    assert!(
        err.contains("mphrl-primitives") && err.contains("needs"),
        "{err}"
    );
    let _ = std::fs::remove_file(&path);

    // Fresh experience from each direction's corridors (an untrained explorer): the
    // primitive of that direction has the highest mean likelihood.
    let mut explorer_config = config.agent.clone();
    explorer_config.ppo.steps_per_actor = 128;
    for (k, d) in dirs.iter().enumerate() {
        let mut envs = corridor_envs(d, 8, 7);
        let mut explorer = mphrl::mphrl::Agent::new(explorer_config.clone(), 10, 2, 9).unwrap();
        let (r, _) = explorer.collect(&mut envs);
        let labels = DMatrix::zeros(4, r.len());
        let t = Transitions {
            obs: &r.obs,
            actions: &r.actions,
            next_obs: &r.next_obs,
            labels: &labels,
        };
        let mut ll = DMatrix::zeros(0, 0);
        loaded.log_likelihoods(&t, &[1.0; 10], &mut ChaCha8Rng::seed_from_u64(0), &mut ll);
        let mean: Vec<f32> = (0..4).map(|j| ll.row(j).mean()).collect();
        let best = (0..4).max_by(|&a, &b| mean[a].total_cmp(&mean[b])).unwrap();
        assert_eq!(best, k, "direction {d}: mean log-likelihoods {mean:?}");
    }
}

/// Hand-designed primitives whose regions are drawn at random per sample: right by chance.
struct Shuffled(HandDesigned, u64);

impl ModelPrimitives for Shuffled {
    fn len(&self) -> usize {
        self.0.k
    }
    fn log_likelihoods(
        &self,
        t: &Transitions<'_>,
        next_std: &[f32],
        rng: &mut ChaCha8Rng,
        out: &mut DMatrix<f32>,
    ) {
        let mut draw = ChaCha8Rng::seed_from_u64(self.1);
        let n = t.labels.ncols();
        let mut labels = DMatrix::zeros(self.0.k, n);
        for i in 0..n {
            labels[(draw.random_range(0..self.0.k), i)] = 1.0;
        }
        let shuffled = Transitions {
            labels: &labels,
            ..*t
        };
        self.0.log_likelihoods(&shuffled, next_std, rng, out);
    }
}

#[test]
fn the_held_out_primitive_score_is_perfect_for_exact_primitives_and_chance_for_shuffled_ones() {
    use mphrl::experiment::primitives::corridor_experience;
    let build = |m| Box::new(mphrl::env::PointMaze::new(m, PointMazeConfig::default())) as _;
    let (x, next_std) = corridor_experience(&build, 600, 3).unwrap();
    assert_eq!(x.obs.len(), 4 * 600 * 10);
    let exact = HandDesigned {
        k: 4,
        sigma_inside: 0.0,
        sigma_outside: 0.5,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let score = x.score(&exact, &next_std, &mut rng);
    assert_eq!(score.accuracy, 1.0, "{score:?}");
    // Each other primitive's expected deficit is ½σ²·10 = 1.25 nats on 10 values; the best
    // of the three others does better than that by chance.
    assert!((0.5..1.25).contains(&score.margin), "{score:?}");
    // Every direction's corridors hold states of their own label.
    assert!(
        score
            .per_label
            .iter()
            .all(|&(n, acc, _)| n > 100 && acc == 1.0),
        "{score:?}"
    );
    let chance = x.score(&Shuffled(exact, 5), &next_std, &mut rng);
    assert!((0.18..0.32).contains(&chance.accuracy), "{chance:?}");
    assert!(chance.margin < 0.0, "{chance:?}");

    // The goal direction (values 4 and 5) made uninformative: drawn from other samples'
    // s, the same in s and s'; every other value and the labels untouched.
    let y = x.with_uninformative(&[4, 5], &mut rng);
    let goals: std::collections::HashSet<[u32; 2]> = x
        .obs
        .chunks_exact(10)
        .map(|s| [s[4].to_bits(), s[5].to_bits()])
        .collect();
    let mut moved = 0;
    for (i, (s, next)) in y
        .obs
        .chunks_exact(10)
        .zip(y.next_obs.chunks_exact(10))
        .enumerate()
    {
        assert!(goals.contains(&[s[4].to_bits(), s[5].to_bits()]));
        assert_eq!((s[4], s[5]), (next[4], next[5]));
        let (s0, next0) = (&x.obs[i * 10..][..10], &x.next_obs[i * 10..][..10]);
        assert_eq!((&s[..4], &s[6..]), (&s0[..4], &s0[6..]));
        assert_eq!((&next[..4], &next[6..]), (&next0[..4], &next0[6..]));
        moved += usize::from(s[4] != s0[4]);
    }
    assert!(
        moved > y.obs.len() / 10 / 2,
        "most samples get another goal direction"
    );
    assert_eq!(y.labels, x.labels);
    // Primitives that use the labels, not the inputs, do not notice.
    assert_eq!(y.score(&exact, &next_std, &mut rng).accuracy, 1.0);

    // The same measure on a maze task's states: random actions from the L-Maze's start,
    // labelled by its corridors (E first, then N).
    use mphrl::experiment::primitives::maze_experience;
    let (m, next_std) = maze_experience(&build, &[maze("l-maze.toml")], 3000, 1).unwrap();
    assert_eq!(m.obs.len(), 3000 * 10);
    let score = m.score(&exact, &next_std, &mut rng);
    assert_eq!(score.accuracy, 1.0, "{score:?}");
    let [e, n, w, s] = [0, 1, 2, 3].map(|k| score.per_label[k].0);
    assert!(
        e > 1000 && w + s == 0 && e + n == 3000,
        "{:?}",
        score.per_label
    );
    let err = maze_experience(&build, &["no/such/maze.toml"], 10, 1)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("no/such/maze.toml"), "{err}");
}

#[test]
fn relearned_tasks_start_from_the_subpolicies_saved_after_task_n() {
    // With a zero learning rate the subpolicies change only where the schedule replaces
    // them: re-initialized for every task, except that tasks after the second are loaded
    // from policy-after-task-2.json.
    let dir = scratch("relearn");
    let d = maze("d-maze.toml");
    let mut config = point_config(
        "relearn",
        vec![d.clone(), d.clone(), d],
        Method::Mphrl,
        LabelScheme::Corridor,
        2048,
    );
    config.agent.ppo.lr = 0.0;
    config.lifelong.reinit_subpolicies = true;
    config.lifelong.relearn_from = Some(2);
    config.lifelong.stop_at_unsolved = false;
    train(config.clone(), &dir);
    let policy = |n: usize| {
        std::fs::read_to_string(dir.join(format!("policy-after-task-{n}.json"))).unwrap()
    };
    assert_ne!(
        policy(1),
        policy(2),
        "task 2 starts from re-initialized subpolicies"
    );
    assert_eq!(
        policy(3),
        policy(2),
        "task 3 starts from the subpolicies after task 2"
    );

    // Without the switch the third task keeps its own re-initialized subpolicies.
    let dir2 = scratch("no-relearn");
    config.lifelong.relearn_from = None;
    train(config.clone(), &dir2);
    let plain = std::fs::read_to_string(dir2.join("policy-after-task-3.json")).unwrap();
    assert_ne!(plain, policy(2));

    config.lifelong.relearn_from = Some(3);
    let err = config.validate("x.toml").unwrap_err().to_string();
    assert!(
        err.contains("x.toml") && err.contains("relearn_from"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&dir2);
}

#[test]
fn a_run_with_learned_primitives_and_no_file_learns_them_first() {
    use mphrl::experiment::primitives::LearnPrimitivesConfig;
    use mphrl::mphrl::model_primitive::Learned;
    use mphrl::mphrl::PrimitivesConfig;
    let dir = scratch("learn-first");
    let mut config = point_config(
        "learn-first",
        vec![maze("l-maze.toml")],
        Method::Mphrl,
        LabelScheme::Corridor,
        2048,
    );
    let mut learn = LearnPrimitivesConfig {
        steps: 2048,
        ..LearnPrimitivesConfig::default()
    };
    learn.agent.ppo = config.agent.ppo.clone();
    config.agent.primitives = PrimitivesConfig::Learned { file: None };
    config.learn_primitives = Some(learn);
    // An agent alone cannot learn them: a clear error, not a panic.
    let err = mphrl::mphrl::Agent::new(config.agent.clone(), 10, 2, 0)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("without a file"), "{err}");

    let (run, _) = train(config.clone(), &dir);
    assert_eq!(run.state().tasks.len(), 1);
    let learned = Learned::load(&dir.join("primitives.json"), 10, 2).unwrap();
    assert_eq!(learned.nets.len(), 4);
    assert_eq!(run.agent().learned_primitives(), Some(&learned));
    drop(run);
    // The stored configuration is the one given; resuming the finished run works.
    let resumed = Run::resume(config, &dir).unwrap();
    assert_eq!(resumed.agent().learned_primitives(), Some(&learned));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_stops_at_the_first_unsolved_task_unless_told_to_go_on() {
    let l = maze("l-maze.toml");
    let mut config = point_config(
        "stop",
        vec![l.clone(), l],
        Method::Ppo,
        LabelScheme::Corridor,
        2048,
    );
    let dir = scratch("stop");
    let (run, _) = train(config.clone(), &dir);
    assert_eq!(
        run.state().tasks.len(),
        1,
        "one 2048-step task cannot be solved"
    );
    assert!(!run.state().tasks[0].solved);
    config.lifelong.stop_at_unsolved = false;
    let dir2 = scratch("go-on");
    let (run, _) = train(config, &dir2);
    assert_eq!(run.state().tasks.len(), 2);
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&dir2);
}

/// An MPHRL agent over the corridor labels with `edit` applied, its point-mass D-Maze
/// actors (4 × 64 steps), and one rollout of them.
fn agent_and_rollout(
    edit: impl FnOnce(&mut AgentConfig),
) -> (
    mphrl::mphrl::Agent,
    Rollout,
    Vec<mphrl::env::EpisodeSummary>,
) {
    let mut config = AgentConfig {
        ppo: PpoConfig {
            actors: 4,
            steps_per_actor: 64,
            minibatch_per_actor: 16,
            epochs: 2,
            ..PpoConfig::default()
        },
        policy_hidden: vec![16, 16],
        ..AgentConfig::default()
    };
    edit(&mut config);
    let m = mphrl::maze::Maze::from_file(maze("d-maze.toml")).unwrap();
    let envs = (0..4)
        .map(|_| mphrl::env::PointMaze::new(m.clone(), PointMazeConfig::default()))
        .collect();
    let mut envs = mphrl::env::VecEnv::new(envs, 3).with_threads(2);
    let mut agent =
        mphrl::mphrl::Agent::new(config, envs.observation_dim(), envs.action_dim(), 5).unwrap();
    let (rollout, episodes) = agent.collect(&mut envs);
    (agent, rollout, episodes)
}

/// The progress of an iteration at the start of the source task, or of a later one.
fn progress(source_task: bool) -> mphrl::mphrl::TaskProgress {
    mphrl::mphrl::TaskProgress {
        source_task,
        timesteps: 0,
        budget: 100_000,
    }
}

fn gating_params(agent: &mphrl::mphrl::Agent) -> Vec<f32> {
    agent.gating.as_ref().unwrap().net.params().to_vec()
}

fn policy_params(agent: &mphrl::mphrl::Agent) -> Vec<f32> {
    let p = &agent.policy;
    p.subpolicies
        .iter()
        .flat_map(|s| s.params().iter().copied())
        .chain(p.log_std.iter().flatten().copied())
        .collect()
}

#[test]
fn the_coupled_posterior_is_eq_1_and_trains_another_gating_controller() {
    use mphrl::mphrl::gating::posterior;
    use mphrl::mphrl::Posterior;
    // Eq. 1 on one sample, K = 3: P(M_k|s') ∝ P(M_k|s) · π_k(a|s) · T̂_k(s'|s, a).
    let prior = [0.5f32, 0.3, 0.2];
    let pi = [0.1f32, 0.6, 0.3];
    let lik = [0.2f32, 0.2, 0.6];
    let col = |v: [f32; 3]| DMatrix::from_column_slice(3, 1, &v.map(f32::ln));
    let mut post = DMatrix::zeros(0, 0);
    posterior(&col(prior), &col(lik), Some(&col(pi)), &mut post);
    let joint: Vec<f32> = (0..3).map(|k| prior[k] * pi[k] * lik[k]).collect();
    let total: f32 = joint.iter().sum();
    for k in 0..3 {
        assert!((post[k] - joint[k] / total).abs() < 1e-6, "{post}");
    }
    // Eq. 8 (decoupled) leaves π out.
    posterior(&col(prior), &col(lik), None, &mut post);
    assert!((post[2] - 0.12 / (0.1 + 0.06 + 0.12)).abs() < 1e-6);

    // The agent's switch: the same rollout trains the gating controller differently.
    let trained = |p: Posterior| {
        let (mut agent, rollout, episodes) = agent_and_rollout(|c| c.gating.posterior = p);
        let before = gating_params(&agent);
        agent.update(&rollout, &episodes, progress(true));
        assert_ne!(
            gating_params(&agent),
            before,
            "{p:?}: the gating controller trains"
        );
        gating_params(&agent)
    };
    assert_ne!(trained(Posterior::Coupled), trained(Posterior::Decoupled));
}

#[test]
fn hard_gating_acts_with_one_subpolicy_the_controllers_most_probable() {
    use mphrl::mphrl::GatingMode;
    let (soft, rollout, _) = agent_and_rollout(|_| {});
    let (hard, _, _) = agent_and_rollout(|c| c.gating.mode = GatingMode::Hard);
    let (soft, hard) = (soft.acting(), hard.acting());
    let (mut s_soft, mut s_hard) = (soft.scratch(), hard.scratch());
    let mut action = vec![0.0; 2];
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut mixed = 0;
    for obs in rollout.obs.column_iter().take(100) {
        let obs = obs.as_slice();
        soft.act(
            obs,
            mphrl::env::Labels::default,
            &mut s_soft,
            &mut rng,
            &mut action,
        );
        let acted = hard.act(
            obs,
            mphrl::env::Labels::default,
            &mut s_hard,
            &mut rng,
            &mut action,
        );
        let best = (0..4)
            .max_by(|&a, &b| s_soft.probs[a].total_cmp(&s_soft.probs[b]))
            .unwrap();
        let mut one_hot = vec![0.0; 4];
        one_hot[best] = 1.0;
        assert_eq!(s_hard.probs, one_hot);
        assert_eq!(acted, best);
        mixed += (s_soft.probs[best] < 0.99) as usize;
    }
    assert!(
        mixed > 50,
        "the soft weights were mixtures in {mixed} of 100 states"
    );
}

#[test]
fn the_mean_action_is_the_most_probable_subpolicys_mean() {
    let (agent, rollout, _) = agent_and_rollout(|_| {});
    let acting = agent.acting();
    let mut s = acting.scratch();
    let mut ws = mphrl::nn::MlpWorkspace::new(&acting.policy.subpolicies[0]);
    let (mut x, mut expect) = (vec![0.0; acting.normalizer.dim()], vec![0.0; 2]);
    let (mut action, mut again, mut sampled) = (vec![0.0; 2], vec![0.0; 2], vec![0.0; 2]);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    for obs in rollout.obs.column_iter().take(50) {
        let obs = obs.as_slice();
        let k = acting.act_mean(obs, mphrl::env::Labels::default, &mut s, &mut action);
        let best = (0..4)
            .max_by(|&a, &b| s.probs[a].total_cmp(&s.probs[b]).then(b.cmp(&a)))
            .unwrap();
        assert_eq!(k, best, "the weights {:?}", s.probs);
        acting.normalizer.normalize(obs, &mut x);
        acting.policy.mean_action(k, &x, &mut ws, &mut expect);
        assert_eq!(action, expect);
        acting.act_mean(obs, mphrl::env::Labels::default, &mut s, &mut again);
        assert_eq!(action, again, "the mean action is deterministic");
        acting.act(
            obs,
            mphrl::env::Labels::default,
            &mut s,
            &mut rng,
            &mut sampled,
        );
        assert_ne!(sampled, action, "a sampled action has noise");
    }
}

#[test]
fn the_safety_filter_leaves_out_of_later_tasks_updates_the_samples_it_flags() {
    // A limit no sample's gating cross-entropy is below: on a later task no sample
    // updates the subpolicies; on the source task the filter is off.
    let filtered = |limit: Option<f32>, source_task: bool| {
        let (mut agent, rollout, episodes) = agent_and_rollout(|c| c.gating.safety_filter = limit);
        let before = policy_params(&agent);
        agent.update(&rollout, &episodes, progress(source_task));
        policy_params(&agent) == before
    };
    assert!(filtered(Some(1e-9), false), "every sample was flagged");
    assert!(
        !filtered(Some(1e-9), true),
        "the source task is not filtered"
    );
    assert!(!filtered(None, false));
    assert!(!filtered(Some(1e9), false), "no sample was flagged");
}

#[test]
fn gating_transfer_keeps_the_controller_of_the_previous_task() {
    // With a zero gating learning rate on later tasks the controller at the end of the
    // run is the one task 2 started with: task 1's own (transfer) or a fresh one.
    let d = maze("d-maze.toml");
    let config = |tasks: Vec<String>, transfer: bool| {
        let mut c = point_config(
            "transfer",
            tasks,
            Method::Mphrl,
            LabelScheme::Corridor,
            2048,
        );
        c.agent.gating.lr_target = 0.0;
        c.lifelong.transfer_gating = transfer;
        c.lifelong.stop_at_unsolved = false;
        c
    };
    let end_gating = |c: TrainConfig, name: &str| {
        let dir = scratch(name);
        let (run, _) = train(c, &dir);
        let g = gating_params(run.agent());
        let _ = std::fs::remove_dir_all(&dir);
        g
    };
    let after_task_1 = end_gating(config(vec![d.clone()], false), "transfer-1");
    let transferred = end_gating(config(vec![d.clone(), d.clone()], true), "transfer-2");
    let reset = end_gating(config(vec![d.clone(), d], false), "transfer-reset");
    assert_eq!(transferred, after_task_1);
    assert_ne!(reset, after_task_1);
}

#[test]
fn the_rollout_reports_each_reward_term_per_step_and_they_sum_to_the_reward() {
    let (mut agent, rollout, episodes) = agent_and_rollout(|_| {});
    let m = rollout.len() as f32;
    let reward = rollout.rewards.iter().sum::<f32>() / m;
    let [progress_term, control, rest @ ..] = rollout.reward_terms;
    assert!(
        (progress_term + control - reward).abs() < 1e-5,
        "{progress_term} + {control} vs {reward}"
    );
    assert!(control < 0.0, "the control cost is a cost: {control}");
    assert_eq!(rest, [0.0, 0.0], "the point maze has two terms");
    let stats = agent.update(&rollout, &episodes, progress(true));
    assert_eq!(stats.reward_terms, rollout.reward_terms);
}

#[test]
fn the_log_std_floor_holds_every_subpolicys_log_std_and_is_off_by_default() {
    let floor = -0.002;
    let log_stds = |set_floor: bool| {
        let (mut agent, rollout, episodes) = agent_and_rollout(|c| {
            c.ppo.lr = 0.05;
            c.ppo.log_std_min = set_floor.then_some(floor);
        });
        agent.update(&rollout, &episodes, progress(true));
        agent.policy.log_std.concat()
    };
    let free = log_stds(false);
    assert!(
        free.iter().any(|&l| l < floor),
        "without the floor some log-std falls below it: {free:?}"
    );
    let held = log_stds(true);
    assert!(held.iter().all(|&l| l >= floor), "{held:?}");
    assert!(held.contains(&floor), "{held:?}");
    assert_eq!(mphrl::mphrl::PpoConfig::default().log_std_min, None);
}
