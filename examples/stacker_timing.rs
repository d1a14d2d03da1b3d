//! The evidence behind the pick-and-place physics timing (issue item 6): for several
//! physics steps, substep counts and contact softnesses, whether the scripted expert
//! solves every task (grasps hold an 85 g box with the 2 g fingertips, boxes are carried,
//! stacked and released), how far a box resting on the table and one stacked on another
//! drift, how deep a box dropped from 0.4 m onto the other sinks into it (tunnelling), and
//! the env steps per second of one core (expert actions).
//!
//! `cargo run --release --example stacker_timing` (about a minute).

use std::time::Instant;

use mphrl::env::stacker::{target_position, BoxState, Stacker, BOX_HALF};
use mphrl::env::{PickPlaceConfig, PickPlaceTask};
use mphrl::expert::{gravity_torques, run_expert, JointPd};
use mphrl::sim::SimConfig;

/// Steps the world holding the arm upright; returns the boxes afterwards.
fn settle(world: &mut Stacker, steps: usize, dt: f32, mut each: impl FnMut(&Stacker)) {
    let mut pd = JointPd::default();
    for _ in 0..steps {
        let s = world.state();
        let ff = gravity_torques(world, 0.0);
        let u = pd.act(&[0.0; 4], &s.q, &s.qd, &ff, dt);
        world.step(&[u[0], u[1], u[2], u[3], -1.0]);
        each(world);
    }
}

fn main() {
    let base = PickPlaceConfig::default().sim;
    let settings = [
        ("1 ms x 10 (dm_control)", 0.001, 10, 4, 100.0),
        ("2 ms x 5", 0.002, 5, 4, 100.0),
        ("5 ms x 2 (chosen)", 0.005, 2, 4, 100.0),
        ("5 ms x 2, 30 Hz contacts", 0.005, 2, 4, 30.0),
        ("10 ms x 1, 10 iterations", 0.01, 1, 10, 100.0),
        ("10 ms x 1, 4 iterations", 0.01, 1, 4, 100.0),
    ];
    println!(
        "{:<28} {:>9} {:>12} {:>12} {:>12} {:>12}",
        "setting", "solved", "rest (mm)", "stack (mm)", "sink (mm)", "steps/s"
    );
    for (name, dt, substeps, iterations, frequency) in settings {
        let sim = SimConfig {
            dt,
            substeps,
            solver_iterations: iterations,
            contact_frequency: frequency,
            ..base.clone()
        };
        let config = PickPlaceConfig {
            sim: sim.clone(),
            ..PickPlaceConfig::default()
        };
        let (mut solved, mut runs, mut steps) = (0, 0, 0);
        let t = Instant::now();
        for task in PickPlaceTask::all() {
            for seed in 0..2 {
                let run = run_expert(task, &config, seed, |_, _, _| {});
                solved += run.success as usize;
                runs += 1;
                steps += run.steps;
            }
        }
        let rate = steps as f64 / t.elapsed().as_secs_f64();

        // Box 1 stacked on box 0 at slot 0, 2 s: the largest drift of either from rest.
        let mut world = Stacker::new(&sim);
        let mut s = world.start_state().clone();
        let x = target_position(0, 0)[0];
        s.boxes[0].position = [x, BOX_HALF];
        s.boxes[1] = BoxState {
            position: [x, 3.0 * BOX_HALF],
            ..BoxState::default()
        };
        world.set_state(&s);
        let (mut rest, mut stack) = (0.0f32, 0.0f32);
        settle(&mut world, 200, sim.env_dt(), |w| {
            let b = w.state().boxes;
            rest = rest.max(
                (b[0].position[1] - BOX_HALF)
                    .abs()
                    .max((b[0].position[0] - x).abs()),
            );
            stack = stack.max(
                (b[1].position[1] - 3.0 * BOX_HALF)
                    .abs()
                    .max((b[1].position[0] - x).abs()),
            );
        });

        // Box 1 dropped from 0.4 m onto box 0: how far below resting on it it gets.
        let mut world = Stacker::new(&sim);
        s.boxes[1].position = [x, 0.4];
        world.set_state(&s);
        let mut lowest = f32::INFINITY;
        settle(&mut world, 150, sim.env_dt(), |w| {
            lowest = lowest.min(w.box_position(1)[1]);
        });
        let sink = (3.0 * BOX_HALF - lowest).max(0.0);
        println!(
            "{name:<28} {:>9} {:>12.2} {:>12.2} {:>12.2} {rate:>12.0}",
            format!("{solved}/{runs}"),
            rest * 1e3,
            stack * 1e3,
            sink * 1e3
        );
    }
}
