//! Environments: lidar against hand-computed distances, the point maze's dynamics and
//! rewards, the ant maze's observation and labels, and the VecEnv's determinism.

use crate::common;
use mphrl::env::{AntMaze, AntMazeConfig, Env, LabelScheme, PointMaze, PointMazeConfig, VecEnv};
use mphrl::maze::Maze;
use mphrl::sim::{Lidar, LidarConfig, RayFrame, SimConfig, World};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn l_maze() -> Maze {
    Maze::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/mazes/l-maze.toml")).unwrap()
}

fn wall_world(maze: &Maze) -> World {
    let mut w = World::new(&SimConfig::default());
    w.add_walls(maze.walls(), 1.0);
    w.refresh_collisions();
    w
}

#[test]
fn lidar_reads_hand_computed_distances_in_the_l_maze() {
    // Corridor width 6: the E corridor spans x in [-3, 15], y in [-3, 3]; the N corridor
    // x in [9, 15], y in [-3, 15]. Rays: E, N, W, S.
    let maze = l_maze();
    let world = wall_world(&maze);
    let lidar = Lidar::new(&LidarConfig::default());
    let mut d = [0.0; 4];
    let close = |d: [f32; 4], e: [f32; 4]| d.iter().zip(e).all(|(a, b)| (a - b).abs() < 1e-3);
    lidar.scan(&world, [0.0, 0.0], 0.0, &mut d);
    assert!(close(d, [15.0, 3.0, 3.0, 3.0]), "{d:?}");
    lidar.scan(&world, [12.0, 0.0], 0.0, &mut d);
    assert!(close(d, [3.0, 15.0, 15.0, 3.0]), "{d:?}");
    lidar.scan(&world, [1.0, -1.0], 1.0, &mut d); // world frame ignores the yaw
    assert!(close(d, [14.0, 4.0, 4.0, 2.0]), "{d:?}");

    let turning = Lidar::new(&LidarConfig {
        frame: RayFrame::Yaw,
        ..LidarConfig::default()
    });
    turning.scan(&world, [0.0, 0.0], std::f32::consts::FRAC_PI_2, &mut d);
    assert!(close(d, [3.0, 3.0, 3.0, 15.0]), "{d:?}");

    let short = Lidar::new(&LidarConfig {
        max_range: 5.0,
        rays: 8,
        ..LidarConfig::default()
    });
    let mut d8 = [0.0; 8];
    short.scan(&world, [0.0, 0.0], 0.0, &mut d8);
    assert_eq!(d8[0], 5.0, "beyond the range reads max_range");
    assert!(
        (d8[1] - 3.0 * 2f32.sqrt()).abs() < 1e-3,
        "diagonal ray {d8:?}"
    );
}

#[test]
fn point_mass_stays_in_the_maze_and_reward_terms_add_up() {
    let mut env = PointMaze::new(l_maze(), PointMazeConfig::default());
    let mut obs = vec![0.0; env.observation_dim()];
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    env.reset(1, &mut obs);
    for _ in 0..400 {
        let a = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
        let s = env.step(&a, &mut obs);
        assert!(
            env.maze().contains(env.position()),
            "left the free space at {:?}",
            env.position()
        );
        let sum: f32 = s.info.reward_terms.iter().sum();
        assert!((sum - s.reward).abs() < 1e-4);
        if s.terminated || s.truncated {
            env.reset(2, &mut obs);
        }
    }
}

#[test]
fn the_point_maze_observation_is_its_module_doc_table() {
    let doc = include_str!("../src/env/point_maze.rs");
    for observe_position in [true, false] {
        let config = PointMazeConfig {
            observe_position,
            ..PointMazeConfig::default()
        };
        let mut env = PointMaze::new(l_maze(), config);
        let names: Vec<(&str, usize, usize)> = env
            .observation_layout()
            .iter()
            .map(|r| (r.name, r.start, r.len))
            .collect();
        let mut expected = vec![("lidar", 0, 4), ("goal_direction", 4, 2)];
        if observe_position {
            expected.push(("position", 6, 2));
        }
        let velocity_start = if observe_position { 8 } else { 6 };
        expected.push(("velocity", velocity_start, 2));
        assert_eq!(names, expected);
        assert_eq!(env.observation_dim(), if observe_position { 10 } else { 8 });
        // The values are what the table says: position from the start, velocity last.
        let mut obs = vec![0.0; env.observation_dim()];
        env.reset(0, &mut obs);
        for _ in 0..30 {
            env.step(&[1.0, 0.3], &mut obs);
        }
        let d = env.observation_dim();
        let v = &obs[d - 2..];
        assert!(v[0] > 0.5 && v[1] > 0.0, "velocity {v:?}");
        if observe_position {
            let p = env.position();
            let s = env.maze().start();
            assert!((obs[6] - (p[0] - s[0])).abs() < 1e-6 && (obs[7] - (p[1] - s[1])).abs() < 1e-6);
        }
    }
    for row in [
        "| 0..R | lidar",
        "| R, R+1 | unit vector from the mass to the goal",
        "| R+2, R+3 | position x, y relative to the start (only with `observe_position`)",
        "| R+4, R+5 (R+2, R+3 without position) | velocity x, y",
    ] {
        assert!(doc.contains(row), "the module doc lost the row {row}");
    }
}

#[test]
fn point_mass_driven_along_the_corridors_reaches_the_goal() {
    let maze = l_maze();
    let mut env = PointMaze::new(maze.clone(), PointMazeConfig::default());
    let mut obs = vec![0.0; env.observation_dim()];
    env.reset(0, &mut obs);
    let mut total = 0.0;
    let start_distance = maze.path_distance(env.position());
    for t in 0..env.horizon() {
        let p = env.position();
        let target = if p[0] < 11.5 {
            [12.0, 0.0]
        } else {
            [12.0, 12.0]
        };
        let a = [
            (target[0] - p[0]).clamp(-1.0, 1.0),
            (target[1] - p[1]).clamp(-1.0, 1.0),
        ];
        let s = env.step(&a, &mut obs);
        total += s.info.reward_terms[0];
        if s.terminated {
            assert!(s.info.success, "terminated without success at step {t}");
            // The progress terms telescope: 50 × (start distance − final distance).
            let expect = 50.0 * (start_distance - s.info.path_distance);
            assert!((total - expect).abs() < 0.5, "{total} vs {expect}");
            assert_eq!(s.info.labels.hard(LabelScheme::Corridor), Some(1));
            return;
        }
    }
    panic!("the scripted point mass never reached the goal");
}

#[test]
fn vec_env_results_do_not_depend_on_the_thread_count() {
    let run = |threads: usize| {
        let envs = (0..4)
            .map(|_| PointMaze::new(l_maze(), PointMazeConfig::default()))
            .collect();
        let mut v = VecEnv::new(envs, 7).with_threads(threads);
        common::random_action_trace(&mut v, 600, 1)
    };
    assert_eq!(run(1), run(2));

    let ant_run = |threads: usize| {
        let envs = (0..2)
            .map(|_| AntMaze::new(l_maze(), AntMazeConfig::default()))
            .collect();
        let mut v = VecEnv::new(envs, 3).with_threads(threads);
        common::random_action_trace(&mut v, 40, 2)
    };
    assert_eq!(ant_run(1), ant_run(2));
}

#[test]
fn a_reseeded_vec_env_runs_as_a_new_one_of_that_seed() {
    let make = |seed| {
        let envs = (0..3)
            .map(|_| PointMaze::new(l_maze(), PointMazeConfig::default()))
            .collect();
        VecEnv::new(envs, seed)
    };
    let fresh = common::random_action_trace(&mut make(9), 300, 1);
    let mut used = make(2);
    common::random_action_trace(&mut used, 120, 4);
    used.reseed(9);
    assert_eq!(common::random_action_trace(&mut used, 300, 1), fresh);
}

#[test]
fn ant_maze_observation_layout_and_labels() {
    let mut env = AntMaze::new(l_maze(), AntMazeConfig::default());
    let dim = env.observation_dim();
    let layout = env.observation_layout().to_vec();
    assert_eq!(layout.iter().map(|r| r.len).sum::<usize>(), dim);
    assert_eq!(dim, 4 + 2 + 1 + 4 + 8 + 3 + 3 + 8 + 54);
    let mut obs = vec![0.0; dim];
    env.reset(0, &mut obs);
    let z = layout.iter().find(|r| r.name == "torso_height").unwrap();
    assert!((obs[z.start] - 0.75).abs() < 0.15);
    let s = env.step(&[0.0; 8], &mut obs);
    assert_eq!(
        s.info.labels.hard(LabelScheme::Corridor),
        Some(0),
        "the start corridor goes E"
    );
    assert_eq!(s.info.labels.hard(LabelScheme::HorizontalVertical), Some(0));
    assert!(!s.terminated && !s.truncated);
    assert!(obs.iter().all(|x| x.is_finite()));
    let sum: f32 = s.info.reward_terms.iter().sum();
    assert!((sum - s.reward).abs() < 1e-4);
}

#[test]
fn resets_are_a_function_of_the_seed() {
    fn check<E: Env>(mut env: E, mut fresh: E) {
        let reset = |env: &mut E, seed: u64| {
            let mut obs = vec![0.0; env.observation_dim()];
            env.reset(seed, &mut obs);
            obs
        };
        let first = reset(&mut env, 42);
        // Whatever happened since, the same seed gives the same initial state, in this
        // environment and in a fresh one; another seed gives another.
        let mut obs = first.clone();
        for _ in 0..5 {
            env.step(&vec![0.3; env.action_dim()], &mut obs);
        }
        assert_eq!(reset(&mut env, 42), first);
        assert_eq!(reset(&mut fresh, 42), first);
        let other = reset(&mut env, 43);
        assert_ne!(other, first, "the reset noise ignores the seed");
        assert_eq!(reset(&mut fresh, 43), other);
    }
    check(
        AntMaze::new(l_maze(), AntMazeConfig::default()),
        AntMaze::new(l_maze(), AntMazeConfig::default()),
    );
    check(
        PointMaze::new(l_maze(), PointMazeConfig::default()),
        PointMaze::new(l_maze(), PointMazeConfig::default()),
    );
    let task = mphrl::env::PickPlaceTask::new(3).unwrap();
    let pick_place = || mphrl::env::PickPlace::new(task, Default::default());
    check(pick_place(), pick_place());
}

#[test]
fn saved_environment_states_continue_bit_identically() {
    fn check<E: Env>(mut env: E) {
        let mut obs = vec![0.0; env.observation_dim()];
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut act = vec![0.0; env.action_dim()];
        env.reset(5, &mut obs);
        for _ in 0..20 {
            act.iter_mut()
                .for_each(|a| *a = rng.random_range(-1.0..1.0));
            env.step(&act, &mut obs);
        }
        common::assert_saved_state_continues(&mut env, &act);
    }
    check(PointMaze::new(l_maze(), PointMazeConfig::default()));
    check(AntMaze::new(l_maze(), AntMazeConfig::default()));
}

#[test]
fn a_fall_or_a_flip_ends_the_episode_with_the_penalty_and_the_contact_cost_is_clipped() {
    use rapier3d::prelude::{Rotation, Vector};
    let mut env = AntMaze::new(l_maze(), AntMazeConfig::default());
    let mut obs = vec![0.0; env.observation_dim()];
    let penalty = -env.config().termination_penalty;
    assert_eq!(penalty, -200.0);
    let zero = [0.0; 8];

    // Upright at the start: no penalty.
    env.reset(0, &mut obs);
    let step = env.step(&zero, &mut obs);
    assert!(!step.terminated && step.info.reward_terms[3] == 0.0);

    // Upside down at the start height: a flip.
    env.reset(0, &mut obs);
    let mut s = env.ant().state();
    s.rotation = Rotation::from_axis_angle(Vector::X, std::f32::consts::PI);
    env.ant_mut().set_state(&s);
    let step = env.step(&zero, &mut obs);
    assert!(step.terminated && !step.truncated && !step.info.success);
    assert_eq!(step.info.reward_terms[3], penalty);

    // The torso below the healthy height, its legs pressed into the floor: a fall, with
    // contact forces far above 1 whose cost counts each entry clipped to [-1, 1].
    env.reset(0, &mut obs);
    let mut s = env.ant().state();
    s.position.z = 0.15;
    env.ant_mut().set_state(&s);
    let step = env.step(&zero, &mut obs);
    assert!(step.terminated && !step.info.success);
    assert_eq!(step.info.reward_terms[3], penalty);
    let forces = env.ant().contact_forces();
    let largest = forces.iter().flatten().fold(0.0f32, |m, x| m.max(x.abs()));
    assert!(largest > 2.0, "largest contact wrench entry {largest}");
    let clipped: f32 = forces
        .iter()
        .flatten()
        .map(|x| x.clamp(-1.0, 1.0).powi(2))
        .sum();
    let weight = env.config().contact_weight;
    assert!((step.info.reward_terms[2] + weight * clipped).abs() < 1e-7);
    assert!(step.info.reward_terms[2] >= -weight * (9 * 6) as f32);
    let sum: f32 = step.info.reward_terms.iter().sum();
    assert!((sum - step.reward).abs() < 1e-4);
}
