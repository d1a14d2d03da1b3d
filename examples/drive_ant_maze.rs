//! Drives an `AntMaze` built from the shipped L-Maze with the open-loop trot (no
//! learning), printing the reward terms, the region labels and the path distance, and
//! reaches into the environment's Rapier world to count the ant's contacts.
//!
//! Run: `cargo run --release --example drive_ant_maze`

use mphrl::env::{AntMaze, AntMazeConfig, Env, LabelScheme, Trot};
use mphrl::maze::{Direction, Maze};

fn main() -> Result<(), mphrl::maze::MazeError> {
    let maze = Maze::shipped("l-maze")?;
    let mut env = AntMaze::new(maze, AntMazeConfig::default());
    let mut obs = vec![0.0; env.observation_dim()];
    env.reset(0, &mut obs);
    println!(
        "observation: {} entries ({}); action: {}",
        obs.len(),
        env.observation_layout()
            .iter()
            .map(|r| format!("{} {}", r.name, r.len))
            .collect::<Vec<_>>()
            .join(", "),
        env.action_dim()
    );

    let trot = Trot::default();
    let dt = env.config().sim.env_dt();
    let mut total = 0.0;
    for k in 0..300 {
        let step = env.step(&trot.action(k as f32 * dt), &mut obs);
        total += step.reward;
        if k % 25 == 24 || step.terminated || step.truncated {
            let i = &step.info;
            let terms: Vec<String> = env
                .reward_terms()
                .iter()
                .zip(&i.reward_terms)
                .map(|(name, v)| format!("{name} {v:+.3}"))
                .collect();
            // The Rapier world is public: count the contact pairs touching right now.
            let physics = &env.ant().world().physics;
            let touching = physics
                .narrow_phase
                .contact_pairs()
                .filter(|p| p.has_any_active_contact())
                .count();
            println!(
                "t {:5.2} s  torso ({:5.2}, {:5.2}, {:4.2})  corridor {}  path {:5.2} m  \
                 contacts {touching}  {}",
                (k + 1) as f32 * dt,
                i.position[0],
                i.position[1],
                i.position[2],
                i.labels
                    .hard(LabelScheme::Corridor)
                    .and_then(Direction::from_index)
                    .map_or("-".into(), |d| format!("{d:?}")),
                i.path_distance,
                terms.join(", ")
            );
        }
        if step.terminated || step.truncated {
            println!("episode ended: success {}", step.info.success);
            break;
        }
    }
    println!("return {total:.2}");
    Ok(())
}
