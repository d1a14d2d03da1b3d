//! mphrl embedded in a program of its own on crates.io Rapier: a ball of this program's
//! own (its `rapier3d` types are mphrl's) dropped beside mphrl's ant, mphrl's reference
//! rollouts (the same digests as the repository's build, `reference.txt`), and the patched
//! Rapier's settings refused.
//!
//! Run: `cargo run` (here); test: `cargo test`.

use mphrl::env::ant::AntBody;
use mphrl::experiment::presets::World;
use mphrl::replay::reference_rollouts;
use mphrl::sim::SimConfig;
use rapier3d::prelude::*;

/// The repository build's rollouts, one per line: `digest (hex) steps name`.
const REFERENCE: &str = include_str!("../reference.txt");

/// Each rollout as a line of `reference.txt`, this build's and the repository's.
fn rollouts() -> (Vec<String>, Vec<String>) {
    let ours = reference_rollouts()
        .iter()
        .map(ToString::to_string)
        .collect();
    (ours, REFERENCE.lines().map(str::to_string).collect())
}

/// Heights (m) of the ant's torso and of a 0.1 m ball added to its world, after `seconds`
/// (the ball starts 1 m up, 1 m beside the ant).
fn drop_ball_beside_the_ant(seconds: f32) -> (f32, f32) {
    let sim = SimConfig::faithful();
    let mut ant = AntBody::new(&sim, &[], [0.0, 0.0]);
    let physics = &mut ant.world_mut().physics;
    let ball =
        physics.insert_body(RigidBodyBuilder::dynamic().translation(Vector::new(1.0, 0.0, 1.0)));
    physics.insert_collider(ColliderBuilder::ball(0.1), Some(ball));
    for _ in 0..(seconds / sim.dt) as usize {
        ant.world_mut().step_with(|_| {});
    }
    let bodies = &ant.world().physics.bodies;
    (ant.state().position.z, bodies[ball].translation().z)
}

fn main() {
    let (torso, ball) = drop_ball_beside_the_ant(2.0);
    println!("after 2 s: the ant's torso {torso:.3} m up, this program's ball {ball:.3} m");
    let (ours, theirs) = rollouts();
    for (line, reference) in ours.iter().zip(&theirs) {
        let same = if line == reference {
            "as"
        } else {
            "DIFFERENT from"
        };
        println!("{line}: {same} the repository's build");
    }
    match SimConfig::mujoco_motion().validate() {
        Err(e) => println!("mujoco-motion refused: {e}"),
        Ok(()) => println!("mujoco-motion accepted (built with the patched Rapier)"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reference_rollouts_are_the_repository_builds() {
        let (ours, theirs) = rollouts();
        assert_eq!(ours, theirs);
    }

    #[test]
    fn the_patched_rapiers_settings_are_refused_by_name() {
        for name in ["mass-matrix-per-step", "mujoco-limits", "mujoco-motion"] {
            let err = SimConfig::setting(name).unwrap_err().to_string();
            assert!(
                err.starts_with(name) && err.contains("rapier-patch"),
                "{err}"
            );
        }
        assert_eq!(
            SimConfig::mujoco_motion().validate().unwrap_err().key,
            "mass_matrix_per_step"
        );
        for name in ["faithful", "fast", "rapier-contacts"] {
            assert!(SimConfig::setting(name).is_ok(), "{name}");
        }
        // The ant presets' environment (where `learn-primitives --world ant` learns) too.
        match World::Ant.env() {
            Ok(_) => panic!("the ant presets' mujoco-motion was taken without the patch"),
            Err(e) => assert_eq!(e.key, "sim.mass_matrix_per_step"),
        }
        assert!(World::Point.env().is_ok());
    }

    #[test]
    fn the_ant_and_this_programs_ball_come_to_rest_on_mphrls_floor() {
        let (torso, ball) = drop_ball_beside_the_ant(3.0);
        // MuJoCo's ant rests at 0.3825 m; the ball on its radius plus the contact skins.
        assert!((torso - 0.3825).abs() < 0.03, "torso at {torso} m");
        assert!((0.09..0.12).contains(&ball), "ball at {ball} m");
    }
}
