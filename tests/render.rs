//! Pictures of what was learned: the recorded episode follows the agent's choices, and
//! the decomposition picture and the animated GIF are written as valid files.

use std::path::PathBuf;

use mphrl::env::{
    Env, LabelScheme, PickPlace, PickPlaceConfig, PickPlaceTask, PointMaze, PointMazeConfig,
};
use mphrl::maze::Maze;
use mphrl::mphrl::{Agent, AgentConfig, GatingConfig, GatingMode};
use mphrl::render::{
    draw_decomposition, maze_frame, pick_place_frame, record_episode, write_episode_gif,
};

fn d_maze() -> Maze {
    Maze::from_file(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("mazes/d-maze.toml")).unwrap()
}

fn oracle_agent() -> Agent {
    let config = AgentConfig {
        gating: GatingConfig {
            mode: GatingMode::Oracle,
            ..GatingConfig::default()
        },
        ..AgentConfig::default()
    };
    Agent::new(config, 10, 2, 3).unwrap()
}

fn scratch(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("mphrl-render-{}-{name}", std::process::id()))
}

#[test]
fn with_the_oracle_each_step_is_taken_by_the_subpolicy_of_its_corridor() {
    let maze = d_maze();
    let agent = oracle_agent();
    let mut env = PointMaze::new(maze.clone(), PointMazeConfig::default());
    let frames = 50;
    let trace = record_episode(&agent, &mut env, 11, Some(frames), |_, _| {});
    assert!(!trace.steps.is_empty());
    assert_eq!(trace.subpolicies, LabelScheme::Corridor.num_labels());
    let mut before = trace.start;
    for (t, s) in trace.steps.iter().enumerate() {
        let label = maze.labels([before[0], before[1]], [0.0, 0.0]).corridor as usize;
        assert_eq!(s.subpolicy, label, "step {t} at {before:?}");
        before = s.position;
        let last = t + 1 == trace.steps.len();
        assert_eq!(s.shapes.is_some(), t % frames == 0 || last, "step {t}");
    }
    let shares = trace.shares();
    assert!(
        (shares.iter().sum::<f32>() - 1.0).abs() < 1e-5,
        "{shares:?}"
    );
    let ret: f32 = trace.steps.iter().map(|s| s.reward).sum();
    assert_eq!(trace.episode_return(), ret);
}

#[test]
fn the_decomposition_picture_and_the_gif_are_valid_files() {
    let maze = d_maze();
    let agent = oracle_agent();
    let mut env = PointMaze::new(maze.clone(), PointMazeConfig::default());
    let trace = record_episode(&agent, &mut env, 5, Some(100), |_, _| {});
    let png = scratch("dec.png");
    draw_decomposition(&maze, &trace, &png).unwrap();
    assert_eq!(&std::fs::read(&png).unwrap()[..8], b"\x89PNG\r\n\x1a\n");
    let svg = scratch("dec.svg");
    draw_decomposition(&maze, &trace, &svg).unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.contains("<svg") && text.contains("subpolicy 1"),
        "legend in the SVG"
    );

    let gif = scratch("ep.gif");
    write_episode_gif(&maze, &trace, &gif, 100).unwrap();
    let bytes = std::fs::read(&gif).unwrap();
    assert_eq!(&bytes[..6], b"GIF89a");
    // One graphic control block per frame: the recorded frames, then 10 holding the last.
    let recorded = trace.steps.iter().filter(|s| s.shapes.is_some()).count();
    let blocks = bytes.windows(3).filter(|w| w == b"\x21\xF9\x04").count();
    assert_eq!(blocks, recorded + 10);

    // A trace without frames cannot be animated: an error naming the file, no file left.
    let stills = record_episode(&agent, &mut env, 5, None, |_, _| {});
    let none = scratch("none.gif");
    let err = write_episode_gif(&maze, &stills, &none, 100)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("none.gif") && err.contains("no frames"),
        "{err}"
    );
    assert!(!none.exists());
    for f in [png, svg, gif] {
        let _ = std::fs::remove_file(f);
    }
}

#[test]
fn frames_in_memory_show_the_bodies_where_they_are() {
    let maze = d_maze();
    let mut env = PointMaze::new(maze.clone(), PointMazeConfig::default());
    let mut obs = vec![0.0; env.observation_dim()];
    env.reset(0, &mut obs);
    let a = maze_frame(&maze, &env, "start").unwrap();
    assert_eq!(a.pixels.len(), (a.width * a.height * 3) as usize);
    for _ in 0..40 {
        env.step(&[1.0, 0.0], &mut obs);
    }
    let b = maze_frame(&maze, &env, "start").unwrap();
    assert_eq!((a.width, a.height), (b.width, b.height));
    // Only the moving point mass changed: a small part of the picture, not none of it.
    let changed = a
        .pixels
        .chunks(3)
        .zip(b.pixels.chunks(3))
        .filter(|(p, q)| p != q)
        .count();
    let total = (a.width * a.height) as usize;
    assert!(changed > 20 && changed < total / 20, "{changed} of {total}");

    let arm = PickPlace::new(PickPlaceTask::new(3).unwrap(), PickPlaceConfig::default());
    let f = pick_place_frame(&arm, "task-3").unwrap();
    assert_eq!((f.width, f.height), (360, 360));
    // The boxes are drawn orange.
    assert!(f.pixels.chunks(3).any(|p| p == [200, 120, 40]));
}
