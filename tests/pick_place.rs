//! The stacker arm and 8-Pickup&Place: the arm's model, boxes at rest and stacked, no
//! tunnelling, the gripper coupling, stages and rewards in constructed poses, the scripted
//! expert on every task, the VecEnv, saved states and bad input.

use crate::common;
use mphrl::env::pick_place::{check_action, TASKS};
use mphrl::env::stacker::{target_position, BoxState, Stacker, StackerState, BOX_HALF};
use mphrl::env::stage::{potential, Stage};
use mphrl::env::{
    ActionError, Env, Failure, LabelScheme, PickPlace, PickPlaceConfig, PickPlaceError,
    PickPlaceTask, StartDrop, VecEnv,
};
use mphrl::expert::{gravity_torques, run_expert, JointPd};
use mphrl::robot::{self, stacker};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn config() -> PickPlaceConfig {
    PickPlaceConfig::default()
}

/// Steps `world` for `steps` control steps holding the arm upright (PD + gravity).
fn hold_upright(world: &mut Stacker, steps: usize) {
    let mut pd = JointPd::default();
    let dt = config().sim.env_dt();
    for _ in 0..steps {
        let s = world.state();
        let ff = gravity_torques(world, 0.0);
        let u = pd.act(&[0.0; 4], &s.q, &s.qd, &ff, dt);
        world.step(&[u[0], u[1], u[2], u[3], -1.0]);
    }
}

#[test]
fn arm_model_has_dm_controls_masses_limits_and_extras() {
    let model = stacker::model().unwrap();
    assert!(
        (model.total_mass() - 0.281990).abs() < 2e-6,
        "{}",
        model.total_mass()
    );
    let names: Vec<&str> = model.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, stacker::JOINTS);
    let limits = |name: &str| model.joints[model.joint_index(name).unwrap()].limits;
    assert_eq!(limits("arm_root"), None);
    for (name, hi) in [("arm_shoulder", 2.7925268032), ("arm_elbow", 2.7925268032)] {
        let [lo, up] = limits(name).unwrap();
        assert!((lo + hi).abs() < 1e-9 && (up - hi).abs() < 1e-9);
    }
    // [−10°, 60°] and [−40°, 20°].
    let [lo, hi] = limits("thumb").unwrap();
    assert!((lo + 10f64.to_radians()).abs() < 1e-9 && (hi - 60f64.to_radians()).abs() < 1e-9);
    let [lo, hi] = limits("fingertip").unwrap();
    assert!((lo + 40f64.to_radians()).abs() < 1e-9 && (hi - 20f64.to_radians()).abs() < 1e-9);
    let gears: Vec<f64> = model.actuators.iter().map(|a| a.gear).collect();
    assert_eq!(gears, [12.0, 8.0, 4.0, 2.0, 2.0]);
    let tip = &model.joints[model.joint_index("thumbtip").unwrap()];
    assert_eq!(tip.spring.map(|s| (s.stiffness, s.rest)), Some((0.01, 0.0)));
    assert!((tip.damping - 0.01).abs() < 1e-12);
    assert_eq!(model.couplings.len(), 1);
    let c = model.couplings[0];
    assert_eq!(
        (
            model.joints[c.leader].name.as_str(),
            model.joints[c.follower].name.as_str(),
            c.ratio
        ),
        ("thumb", "finger", 1.0)
    );

    // Inserted: the same mass in Rapier; upright, the grasp site is 0.915 m high.
    let world = Stacker::new(&config().sim);
    let rapier_mass = world.robot().total_mass(&world.world().physics.bodies);
    assert!((rapier_mass - 0.281990).abs() < 1e-5, "{rapier_mass}");
    let [x, z] = world.grasp_site();
    assert!(x.abs() < 1e-5 && (z - 0.915).abs() < 1e-5, "{x} {z}");
    // Open tips at x = ±0.04 of the hand axis, 0.095 m along it.
    let tips = world.tip_positions();
    assert!((tips[0][0] - 0.04).abs() < 1e-5 && (tips[1][0] + 0.04).abs() < 1e-5);
    assert!((tips[0][1] - (0.85 + 0.095)).abs() < 1e-5);
}

#[test]
fn thumb_closes_toward_the_centre_and_the_finger_follows_it() {
    // At thumb = finger = 0.5 rad the tips are at x = ±0.0148 (MuJoCo).
    let mut world = Stacker::new(&config().sim);
    let mut s = world.start_state().clone();
    s.q[4] = 0.5;
    world.set_state(&s);
    let tips = world.tip_positions();
    assert!((tips[0][0] - 0.0148).abs() < 2e-4 && (tips[1][0] + 0.0148).abs() < 2e-4);
    // Closing in free air: the coupling keeps finger = thumb.
    world.set_state(&StackerState {
        q: [0.0; 8],
        ..world.start_state().clone()
    });
    let mut pd = JointPd::default();
    for _ in 0..40 {
        let st = world.state();
        let ff = gravity_torques(&world, 0.0);
        let u = pd.act(&[0.0; 4], &st.q, &st.qd, &ff, 0.01);
        world.step(&[u[0], u[1], u[2], u[3], 1.0]);
        let q = world.state().q;
        assert!((q[4] - q[6]).abs() < 2e-3, "thumb {} finger {}", q[4], q[6]);
    }
    assert!(world.state().q[4] > 0.5, "the grasp closes the thumb");
}

#[test]
fn boxes_rest_on_the_table_and_on_each_other() {
    let mut world = Stacker::new(&config().sim);
    let mut s = world.start_state().clone();
    s.boxes[1] = BoxState {
        position: [s.boxes[0].position[0], 3.0 * BOX_HALF + 0.001],
        ..BoxState::default()
    };
    world.set_state(&s);
    hold_upright(&mut world, 300);
    let b = world.state().boxes;
    let x0 = s.boxes[0].position[0];
    assert!((b[0].position[1] - BOX_HALF).abs() < 5e-4, "{:?}", b[0]);
    assert!(
        (b[1].position[1] - 3.0 * BOX_HALF).abs() < 1e-3,
        "{:?}",
        b[1]
    );
    for bx in &b {
        assert!(
            (bx.position[0] - x0).abs() < 1e-3 && bx.angle.abs() < 1e-2,
            "{bx:?}"
        );
    }
}

#[test]
fn a_dropped_box_lands_on_the_other_without_tunnelling() {
    let mut world = Stacker::new(&config().sim);
    let mut s = world.start_state().clone();
    let x = target_position(0, 0)[0];
    s.boxes[0].position = [x, BOX_HALF];
    s.boxes[1].position = [x, 0.4];
    world.set_state(&s);
    let mut lowest = f32::INFINITY;
    for _ in 0..150 {
        hold_upright(&mut world, 1);
        lowest = lowest.min(world.box_position(1)[1]);
    }
    // It never sinks into the box below (centre 2 half-sizes above it) by more than 2 mm.
    assert!(lowest > 3.0 * BOX_HALF - 0.002, "lowest {lowest}");
    assert!(world.box_position(0)[1] > BOX_HALF - 5e-4);
}

#[test]
fn drops_complete_and_the_reward_is_the_potential_decrease() {
    let mut env = PickPlace::new(PickPlaceTask::new(0).unwrap(), config());
    let mut obs = vec![0.0; env.observation_dim()];
    env.reset(0, &mut obs);
    // Start: drop 0 (box 0 → slot 0 on the table), hand up: reach above.
    assert_eq!(env.current_drop(), Some(TASKS[0][0]));
    assert_eq!(env.stage(), Some(Stage::ReachAbove));
    let geometry = env.geometry(TASKS[0][0]);
    let expected = 10.0 * {
        let b = geometry.box_position;
        let g = geometry.grasp;
        (b[0] - g[0]).hypot(b[1] + 4.0 * BOX_HALF - g[1])
    } + 60.0
        + 70.0;
    assert!(
        (env.potential() - expected).abs() < 1e-4,
        "{} vs {expected}",
        env.potential()
    );
    assert!((potential(&geometry, Stage::ReachAbove, 1) - expected).abs() < 1e-4);

    // Teleport box 0 onto its target (hand far away): that drop is done, the next is box 1
    // onto slot 0 on top, in reach-above with 10 × |above(box 1, 4) − grasp| + 60.
    let mut s = env.stacker().state();
    s.boxes[0].position = target_position(0, 0);
    env.stacker_mut().set_state(&s);
    let before = env.potential();
    env.update_progress();
    assert_eq!(env.drops_done(), 1);
    assert_eq!(env.current_drop(), Some(TASKS[0][1]));
    let g = env.geometry(TASKS[0][1]);
    let b = g.box_position;
    let expected = 10.0 * (b[0] - g.grasp[0]).hypot(b[1] + 4.0 * BOX_HALF - g.grasp[1]) + 60.0;
    assert!((env.potential() - expected).abs() < 1e-4);
    assert!(
        before - env.potential() > 69.0,
        "a drop is worth 70 minus the cost change"
    );

    // One step: the reward is exactly the potential's decrease.
    let before = env.potential();
    let step = env.step(&[0.1, -0.1, 0.0, 0.0, 0.0], &mut obs);
    assert!((step.reward - (before - env.potential())).abs() < 1e-5);
    assert_eq!(step.info.path_distance, env.potential());
    assert_eq!(step.info.reward_terms[0], step.reward);

    // Box 1 on top of box 0 too, hand away: the task is done.
    let mut s = env.stacker().state();
    s.boxes[1].position = target_position(0, 1);
    env.stacker_mut().set_state(&s);
    env.update_progress();
    assert_eq!(env.current_drop(), None);
    assert_eq!(env.potential(), 0.0);
}

#[test]
fn observation_layout_and_labels() {
    let mut env = PickPlace::new(PickPlaceTask::new(1).unwrap(), config());
    let mut obs = vec![0.0; env.observation_dim()];
    env.reset(3, &mut obs);
    let layout = env.observation_layout();
    assert_eq!(
        layout.last().map(|r| r.start + r.len),
        Some(env.observation_dim())
    );
    assert_eq!(env.observation_dim(), 81);
    let range = |name: &str| layout.iter().find(|r| r.name == name).unwrap().range();
    // sin² + cos² = 1 for every joint.
    let sc = &obs[range("arm_angles_sin_cos")];
    for p in sc.chunks(2) {
        assert!((p[0] * p[0] + p[1] * p[1] - 1.0).abs() < 1e-5);
    }
    // Task 1 starts with box 1 → slot 1 on the table: its target, stage and flags.
    let targets = &obs[range("box_targets")];
    assert_eq!(&targets[2..4], &target_position(1, 0));
    assert_eq!(&targets[0..2], &target_position(0, 0), "box 0's next drop");
    let stages = &obs[range("box_stages")];
    assert_eq!(
        stages,
        &[0., 0., 0., 0., 0., 0., 1., 1., 0., 0., 0., 0., 0., 0.]
    );
    assert_eq!(&obs[range("current_box")], &[0.0, 1.0]);
    let rel = &obs[range("relative_vectors")];
    let s = env.stacker().state();
    let g = env.stacker().grasp_site();
    assert!((rel[6] - (g[0] - s.boxes[1].position[0])).abs() < 1e-6);
    let labels = env.labels();
    assert_eq!(labels.hard(LabelScheme::BoxStage), Some(6));
    assert_eq!(labels.hard(LabelScheme::Box), Some(1));
    assert_eq!(labels.hard(LabelScheme::Stage), Some(0));
    assert_eq!(labels.hard(LabelScheme::Corridor), None);
}

#[test]
fn the_expert_solves_every_task_passing_every_stage_in_order() {
    // Seeds 0 and 1 here; `mphrl expert --task N --seed S` for more (80 of 80 succeeded
    // for seeds 0..10 when this was written).
    for task in PickPlaceTask::all() {
        for seed in 0..2 {
            let mut max_box_z = [0.0f32; 2];
            let run = run_expert(task, &config(), seed, |env, _, step| {
                assert!(step.info.failure.is_none());
                for (m, b) in max_box_z.iter_mut().zip(env.stacker().state().boxes) {
                    *m = m.max(b.position[1]);
                }
            });
            assert!(run.success, "{} seed {seed}: {run:?}", task.name());
            assert!(run.steps <= 1536);
            // The rewards are the potential's decreases and it ends at 0 on success: the
            // return is the start potential (60 per stage set plus 70 per later drop).
            let drops = task.drops().len();
            let mut env = PickPlace::new(task, config());
            env.reset(seed, &mut vec![0.0; env.observation_dim()]);
            let start = env.potential();
            assert!(start > 60.0 + 70.0 * (drops - 1) as f32, "{start}");
            assert!(
                (run.episode_return - start).abs() < 1e-4 * start,
                "{} return {} from a start potential of {start}",
                task.name(),
                run.episode_return
            );
            // The first drop goes through the six stages in order. A later drop may start
            // mid-way (its box is the one just released, under the hand), and its carry
            // can go unseen when the box hangs more than 2 box sizes below the grasp site;
            // each still grasps and drops.
            for d in 1..drops {
                for stage in [Stage::Grasp, Stage::Drop] {
                    assert!(
                        run.stages.contains(&(d, stage)),
                        "{} drop {d} {stage:?}",
                        task.name()
                    );
                }
            }
            let first: Vec<Stage> = run
                .stages
                .iter()
                .filter(|s| s.0 == 0)
                .map(|s| s.1)
                .collect();
            assert_eq!(first, Stage::ALL, "{}", task.name());
            // Boxes were lifted, so grasps held.
            assert!(max_box_z.iter().any(|&z| z > 0.08), "{max_box_z:?}");
        }
    }
}

#[test]
fn pick_place_runs_in_the_vec_env_independently_of_threads() {
    let run = |threads: usize| {
        let envs = (0..2)
            .map(|k| PickPlace::new(PickPlaceTask::new(k).unwrap(), config()))
            .collect();
        let mut v = VecEnv::new(envs, 11).with_threads(threads);
        common::random_action_trace(&mut v, 50, 2)
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn saved_states_continue_bit_identically() {
    let mut env = PickPlace::new(PickPlaceTask::new(3).unwrap(), config());
    let mut obs = vec![0.0; env.observation_dim()];
    env.reset(5, &mut obs);
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let act: Vec<f32> = (0..5).map(|_| rng.random_range(-1.0..1.0)).collect();
    for _ in 0..30 {
        env.step(&act, &mut obs);
    }
    common::assert_saved_state_continues(&mut env, &act);
}

#[test]
fn bad_task_names_and_actions_are_errors() {
    for name in ["task-8", "task-01", "task0", "stack_2", ""] {
        let e = PickPlaceTask::from_name(name).unwrap_err();
        assert!(matches!(&e, PickPlaceError::UnknownTask(n) if n == name));
        assert!(e.to_string().contains("task-0 .. task-7"), "{e}");
    }
    assert_eq!(PickPlaceTask::from_name("task-7").unwrap().index(), 7);
    assert!(PickPlaceTask::new(8).is_err());

    let mut env = PickPlace::new(PickPlaceTask::new(0).unwrap(), config());
    let mut obs = vec![0.0; env.observation_dim()];
    env.reset(0, &mut obs);
    let saved = env.save_state();
    let e = env.try_step(&[0.0; 4], &mut obs).unwrap_err();
    assert!(
        matches!(
            e,
            PickPlaceError::Action(ActionError::Length {
                found: 4,
                expected: 5
            })
        ),
        "{e}"
    );
    let e = env
        .try_step(&[0.0, f32::NAN, 0.0, 0.0, 0.0], &mut obs)
        .unwrap_err();
    assert!(
        matches!(
            e,
            PickPlaceError::Action(ActionError::NonFinite { index: 1, .. })
        ),
        "{e}"
    );
    assert!(check_action(&[0.0, 0.0, f32::INFINITY, 0.0, 0.0]).is_err());
    assert_eq!(
        env.save_state(),
        saved,
        "a refused action leaves the state untouched"
    );

    // Through the Env trait, a bad action ends the episode with a failure flag.
    let step = env.step(&[f32::NAN; 5], &mut obs);
    assert!(step.terminated && step.info.failure == Some(Failure::NonFinite));
    assert!(obs.iter().all(|x| *x == 0.0));
}

#[test]
fn a_nan_in_the_simulation_ends_the_episode_with_a_flag() {
    let mut env = PickPlace::new(PickPlaceTask::new(0).unwrap(), config());
    let mut obs = vec![0.0; env.observation_dim()];
    env.reset(0, &mut obs);
    let h = env.stacker().box_bodies()[0];
    env.stacker_mut().world_mut().physics.bodies[h]
        .set_translation(rapier3d::prelude::Vector::new(f32::NAN, 0.0, 0.0), true);
    let step = env.step(&[0.0; 5], &mut obs);
    assert!(step.terminated && !step.truncated);
    assert_eq!(step.info.failure, Some(Failure::NonFinite));
    assert_eq!(step.reward, 0.0);
    assert!(obs.iter().all(|x| x.is_finite()));
}

#[test]
fn the_robot_table_lists_the_coupling_and_springs() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/stacker.urdf");
    let table = robot::describe(std::path::Path::new(path)).unwrap();
    assert!(table.contains("coupling: finger = 1 × thumb"), "{table}");
    assert!(
        table.contains("spring: thumbtip stiffness 0.01 toward 0"),
        "{table}"
    );
    assert!(table.contains("total mass: 0.281991 kg"), "{table}");
    let model = robot::RobotModel::from_urdf_file(std::path::Path::new(path)).unwrap();
    assert_eq!(
        model,
        stacker::model()
            .map(|m| robot::RobotModel {
                source: path.to_owned(),
                ..m
            })
            .unwrap()
    );
}

#[test]
fn pick_place_configs_and_presets_train() {
    use mphrl::experiment::config::TrainConfig;
    use mphrl::experiment::lifelong::{IterationRecord, Observer, Run, RunInfo, TaskRecord};
    use mphrl::experiment::presets::preset;

    let toml = "name = \"pp\"\n[env]\nkind = \"pick-place\"\ntasks = [\"task-0\", \"task-9\"]\n";
    let e = TrainConfig::from_toml_str(toml, "pp.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("pp.toml: env.tasks: expected task names task-0 .. task-7, found task-9"),
        "{e}"
    );

    let mphrl = preset("8-pick-place-mphrl").unwrap();
    assert_eq!(mphrl.agent.num_subpolicies(), 12);
    assert_eq!(mphrl.env.num_tasks(), 8);
    assert_eq!(mphrl.lifelong.success_threshold, 0.75);
    assert_eq!(
        preset("8-pick-place-ppo").unwrap().agent.num_subpolicies(),
        1
    );

    // Two tiny iterations of MPHRL on two pick-and-place tasks: the run trains, labels
    // come from the box × stage scheme, the tasks are named.
    struct Count(usize, Vec<String>);
    impl Observer for Count {
        fn iteration(&mut self, run: &RunInfo<'_>, r: &IterationRecord) {
            assert_eq!(run.tasks[r.task].name(), "task-0");
            self.0 += 1;
        }
        fn task_end(&mut self, _: &RunInfo<'_>, t: &TaskRecord) {
            self.1.push(t.name.clone());
        }
    }
    let mut config = mphrl.clone();
    config.env = mphrl::env::EnvConfig::PickPlace {
        tasks: vec!["task-0".into(), "task-1".into()],
        config: PickPlaceConfig {
            start_drop: StartDrop::Uniform,
            ..config_with_short_horizon()
        },
    };
    config.evaluation = mphrl::evaluation::EvaluationConfig {
        every: 2,
        episodes: 1,
        ..Default::default()
    };
    config.threads = Some(2);
    config.agent.ppo.actors = 2;
    config.agent.ppo.steps_per_actor = 64;
    config.agent.ppo.minibatch_per_actor = 32;
    let dir = std::env::temp_dir().join(format!("mphrl-pp-train-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut run = Run::create(config, &dir).unwrap();
    let mut count = Count(0, Vec::new());
    let finished = run.train(Some(256), &mut count).unwrap();
    assert!(!finished && count.0 == 2, "{} iterations", count.0);
    assert_eq!(run.tasks().len(), 2);
    // metrics.csv: the evaluation from the first drop every 2nd iteration, at the end.
    let text = std::fs::read_to_string(dir.join("metrics.csv")).unwrap();
    let rows: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
    let header = mphrl::experiment::lifelong::metrics_header(&mphrl::env::pick_place::REWARD_TERMS);
    assert_eq!(rows[0].join(","), header);
    let col = |name: &str| rows[0].iter().position(|c| *c == name).unwrap();
    // The reward's one term, per step of each iteration's rollout.
    let potential = col("reward_potential");
    assert!(rows[1..]
        .iter()
        .all(|r| r[potential].parse::<f32>().unwrap().is_finite()));
    let (success, ret) = (col("eval_success_rate"), col("eval_mean_return"));
    assert_eq!(rows.len(), 3);
    assert!(rows[1][success].is_empty() && rows[1][ret].is_empty());
    assert_eq!(rows[2][success], "0", "100 steps do not finish a task");
    assert!(rows[2][ret].parse::<f32>().unwrap().is_finite());
    let _ = std::fs::remove_dir_all(&dir);
}

fn config_with_short_horizon() -> PickPlaceConfig {
    PickPlaceConfig {
        horizon: 100,
        ..config()
    }
}

/// A configuration whose episodes all start at drop `k`, with the presets' level-1
/// targets (over the other box).
fn start_at(k: usize) -> PickPlaceConfig {
    let mut w = vec![0.0; 3];
    w[k] = 1.0;
    PickPlaceConfig {
        start_drop: StartDrop::Weights(w),
        level1_over_box: true,
        ..config()
    }
}

#[test]
fn level1_targets_follow_the_other_box_within_the_drop_tolerance() {
    let task = PickPlaceTask::new(0).unwrap();
    let on_top = task.drops()[1];
    let slot = target_position(on_top.slot, 1);
    for (over_box, dx, expected) in [
        (false, 0.01, slot[0]),
        (true, 0.01, slot[0] + 0.01),
        (true, -0.02, slot[0] - 0.02),
        (true, 0.05, slot[0] + 1.5 * BOX_HALF),
    ] {
        let mut env = PickPlace::new(
            task,
            PickPlaceConfig {
                level1_over_box: over_box,
                ..start_at(1)
            },
        );
        let mut obs = vec![0.0; env.observation_dim()];
        env.reset(0, &mut obs);
        let mut s = env.stacker().state();
        s.boxes[0].position[0] += dx;
        env.stacker_mut().set_state(&s);
        let t = env.target(on_top);
        assert!(
            (t[0] - expected).abs() < 1e-3 && t[1] == slot[1],
            "{over_box} {dx}: {t:?}"
        );
        assert_eq!(env.geometry(on_top).target, t);
    }
}

#[test]
fn a_mid_sequence_start_rests_the_earlier_boxes_at_their_targets() {
    for task in PickPlaceTask::all() {
        let drops = task.drops();
        for k in 1..drops.len() {
            let mut env = PickPlace::new(task, start_at(k));
            let mut obs = vec![0.0; env.observation_dim()];
            env.reset(3, &mut obs);
            let name = format!("{} from drop {k}", task.name());
            assert_eq!(env.drops_done(), k, "{name}");
            assert_eq!(env.current_drop(), Some(drops[k]), "{name}");
            assert_eq!(env.stage(), Some(Stage::ReachAbove), "{name}");
            // Each box moved before drop k rests at its last drop's target.
            let placed: Vec<(usize, [f32; 2])> = (0..2)
                .filter_map(|b| {
                    let d = drops[..k].iter().rev().find(|d| d.box_index == b)?;
                    Some((b, target_position(d.slot, d.level)))
                })
                .collect();
            let at_start: Vec<[f32; 2]> = placed
                .iter()
                .map(|&(b, _)| env.stacker().box_position(b))
                .collect();
            for (&(b, t), p) in placed.iter().zip(&at_start) {
                assert!(
                    (p[0] - t[0]).abs() < 1e-3 && (p[1] - t[1]).abs() < 1e-3,
                    "{name}: box {b} at {p:?}, target {t:?}"
                );
            }
            // ... and stays there for 1 s with the arm held upright.
            hold_upright(env.stacker_mut(), 100);
            for (&(b, _), p) in placed.iter().zip(&at_start) {
                let q = env.stacker().box_position(b);
                let drift = (q[0] - p[0]).hypot(q[1] - p[1]);
                assert!(drift < 5e-4, "{name}: box {b} drifted {drift} m");
            }
            env.update_progress();
            assert_eq!(env.drops_done(), k, "{name}");
        }
    }
}

#[test]
fn start_drops_are_drawn_from_their_own_stream() {
    let task = PickPlaceTask::new(1).unwrap();
    let uniform = PickPlaceConfig {
        start_drop: StartDrop::Uniform,
        ..config()
    };
    let mut first = PickPlace::new(task, config());
    let mut env = PickPlace::new(task, uniform);
    let mut obs = vec![0.0; env.observation_dim()];
    let mut seen = [0usize; 3];
    for seed in 0..60 {
        first.reset(seed, &mut obs);
        env.reset(seed, &mut obs);
        assert_eq!(first.drops_done(), 0);
        seen[env.drops_done()] += 1;
        // The arm's reset noise does not depend on the start (the mid-sequence start puts
        // the arm back after settling, up to rounding).
        let (a, b) = (first.stacker().state().q, env.stacker().state().q);
        assert!(
            a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-5),
            "{a:?} {b:?}"
        );
    }
    assert!(seen.iter().all(|&n| n >= 10), "{seen:?}");
}

#[test]
fn the_expert_solves_every_task_from_every_start_drop() {
    for task in PickPlaceTask::all() {
        for k in 1..task.drops().len() {
            for seed in 0..2 {
                let mut releases = Vec::new();
                let run = run_expert(task, &start_at(k), seed, |_, _, step| {
                    releases.extend(step.info.release);
                });
                let name = format!("{} from drop {k} seed {seed}", task.name());
                assert!(run.success, "{name}: {run:?}");
                assert_eq!(run.stages[0], (k, Stage::ReachAbove), "{name}");
                // One successful release per remaining drop, none failed.
                assert_eq!(releases, vec![true; task.drops().len() - k], "{name}");
            }
        }
    }
}

#[test]
fn bad_start_drops_are_errors_naming_the_file_and_key() {
    use mphrl::experiment::config::TrainConfig;
    let toml = |tasks: &str, start: &str| {
        format!(
            "name = \"pp\"\n[env]\nkind = \"pick-place\"\ntasks = [{tasks}]\n[env.config]\nstart_drop = {start}\n[agent]\nlabels = \"box-stage\"\n"
        )
    };
    let all = "\"task-0\", \"task-1\"";
    let err = |tasks: &str, start: &str| {
        TrainConfig::from_toml_str(&toml(tasks, start), "pp.toml")
            .unwrap_err()
            .to_string()
    };
    for (tasks, start, says) in [
        (all, "\"middle\"", "unknown value `middle`"),
        (all, "3", "\"first\", \"uniform\" or a list of weights"),
        (
            all,
            "[1.0, 1.0]",
            "env.config.start_drop: expected 3 weights (one per drop of the longest task), found 2",
        ),
        (all, "[1.0, -1.0, 1.0]", "weight 1 is -1"),
        (all, "[0.0, 0.0, 0.0]", "not all zero on the first 2 drops"),
        (
            all,
            "[0.0, 0.0, 1.0]",
            "not all zero on the first 2 drops (of task-0)",
        ),
        ("\"task-0\"", "[1.0, 1.0, 1.0]", "expected 2 weights"),
    ] {
        let e = err(tasks, start);
        assert!(e.starts_with("pp.toml: "), "{e}");
        assert!(e.contains("start_drop"), "{e}");
        assert!(e.contains(says), "{start}: {e}");
    }
    for ok in ["\"first\"", "\"uniform\"", "[1.0, 0.0, 2.0]"] {
        let c = TrainConfig::from_toml_str(&toml(all, ok), "pp.toml").unwrap();
        // It round-trips through the run directory's config.toml.
        assert_eq!(TrainConfig::from_toml_str(&c.to_toml(), "c").unwrap(), c);
    }
}

/// The longest run of control steps in which the stage did not advance, over the expert's
/// episode of `task` from `seed` with `config`, and whether it succeeded.
fn expert_longest_stall(task: PickPlaceTask, config: &PickPlaceConfig, seed: u64) -> (usize, bool) {
    let (mut last, mut at, mut longest, mut t) = ((0, 0), 0, 0, 0);
    let run = run_expert(task, config, seed, |env, _, _| {
        t += 1;
        let now = (
            env.drops_done(),
            env.stage().map_or(usize::MAX, Stage::index),
        );
        if now > last {
            (last, at) = (now, t);
        }
        longest = longest.max(t - at);
    });
    (longest, run.success)
}

#[test]
fn the_stall_rule_truncates_only_episodes_whose_stage_stops_advancing() {
    // The scripted expert waits at most 379 steps between stage advances (measured over
    // these 32 episodes): under a 500-step stall rule it succeeds from every start drop
    // of every task, under a 100-step one it is cut off.
    let mut worst = 0;
    for start in [StartDrop::First, StartDrop::Uniform] {
        for task in PickPlaceTask::all() {
            for seed in 0..2 {
                let with = |stall_steps| PickPlaceConfig {
                    start_drop: start.clone(),
                    stall_steps,
                    ..config()
                };
                let (longest, ok) = expert_longest_stall(task, &with(0), seed);
                assert!(ok, "{} seed {seed}", task.name());
                worst = worst.max(longest);
                let (_, ok) = expert_longest_stall(task, &with(500), seed);
                assert!(ok, "{} seed {seed}: stalled {longest} steps", task.name());
            }
        }
    }
    assert!(
        (300..500).contains(&worst),
        "the expert's longest stall {worst}"
    );
    let short = PickPlaceConfig {
        stall_steps: 100,
        ..config()
    };
    let task = PickPlaceTask::new(0).unwrap();
    let run = run_expert(task, &short, 0, |_, _, _| {});
    assert!(
        !run.success && run.steps < config().horizon,
        "{} steps",
        run.steps
    );

    // An arm that holds still never advances: truncated at exactly the stall, not before;
    // a state saved half-way resumes to the same step.
    let cfg = PickPlaceConfig {
        stall_steps: 60,
        ..config()
    };
    let mut env = PickPlace::new(task, cfg.clone());
    let mut obs = vec![0.0; env.observation_dim()];
    env.reset(3, &mut obs);
    let hold = [0.0, 0.0, 0.0, 0.0, -1.0];
    let mut saved = None;
    let mut ended = None;
    for t in 1..=200 {
        let s = env.step(&hold, &mut obs);
        assert_eq!(env.stage(), Some(Stage::ReachAbove), "step {t}");
        if t == 30 {
            saved = Some(env.save_state());
        }
        if s.terminated || s.truncated {
            assert!(s.truncated && !s.terminated);
            ended = Some(t);
            break;
        }
    }
    assert_eq!(ended, Some(60));
    let mut again = PickPlace::new(task, cfg);
    again.load_state(&saved.unwrap()).unwrap();
    let steps = (31..=200)
        .find(|_| again.step(&hold, &mut obs).truncated)
        .unwrap();
    assert_eq!(steps, 60);
}

#[test]
fn releases_are_measured_per_drop_type_where_the_hand_lets_go() {
    use mphrl::env::releases::{record_releases, ReleaseTable};
    use mphrl::expert::{EarlyRelease, Expert};
    let task = PickPlaceTask::new(0).unwrap();
    let mut env = PickPlace::new(task, config());
    // The expert solves task-0 (box 0 to slot 0, then box 1 on top of it) with one
    // completed release per drop, each from a few millimetres above the target.
    let mut hand = Expert::new(&env);
    let expert = record_releases(&mut env, &mut hand, 4, 7);
    assert_eq!((expert.episodes, expert.solved), (4, 4));
    assert_eq!(expert.counts(0, 0, 0), (4, 4));
    assert_eq!(expert.counts(1, 0, 1), (4, 4));
    let text = expert.markdown();
    // Every episode reached the drop stage of each drop, its hand within millimetres of the
    // drop point, and completed it at its one release.
    let row = text
        .lines()
        .find(|l| l.starts_with("| box 1 → slot 0, on a box | drop 4 | "));
    assert!(
        row.is_some_and(|r| r.contains(" | 4 | 4 (100 %) | ")),
        "{text}"
    );
    // Let go at the start of the drop stage, the boxes fall from several centimetres.
    let mut hand = EarlyRelease(Expert::new(&env));
    let early = record_releases(&mut env, &mut hand, 4, 7);
    let (attempts, _) = early.counts(0, 0, 0);
    assert!(attempts >= 4, "{}", early.markdown());
    let heights = |t: &ReleaseTable| t.mean_release_height(0, 0, 0).unwrap();
    assert!(heights(&expert) < 0.01, "{}", expert.markdown());
    assert!(heights(&early) > 0.02, "{}", early.markdown());
}
