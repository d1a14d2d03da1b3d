//! How often a release on top of the other box succeeds when that box sits off its slot
//! (issue 12): drop 1 accepts a box up to 1.5 box sizes (3.3 cm) from its target, but a box
//! rests flat on another only within about one box size. For `task-0` started at its
//! second drop (box 1 onto box 0), box 0 is moved by δ from slot 0 and the scripted expert
//! carries box 1 to the level-1 target and lets go; each release's outcome
//! ([`mphrl::env::Info::release`]) is counted, with the authors' target (over the slot)
//! and with `level1_over_box` (over box 0's actual x).
//!
//! `cargo run --release --example release_geometry` (under a minute).

use mphrl::env::{Env, PickPlace, PickPlaceConfig, PickPlaceTask, StartDrop};
use mphrl::expert::Expert;

fn main() {
    let task = PickPlaceTask::new(0).expect("task-0");
    let offsets_cm: Vec<f32> = (-6..=6).map(|k| k as f32 * 0.5).collect();
    let seeds = 0..4u64;
    for over_box in [false, true] {
        let config = PickPlaceConfig {
            start_drop: StartDrop::Weights(vec![0.0, 1.0]),
            level1_over_box: over_box,
            ..PickPlaceConfig::default()
        };
        println!("level1_over_box = {over_box}");
        println!("| δ (cm) | successful releases | failed releases | solved | solved without a successful release | largest final tilt of box 1 (°) |");
        println!("| --- | --- | --- | --- | --- | --- |");
        let mut all = [0usize; 2];
        for &dx in &offsets_cm {
            let mut n = [0usize; 2];
            let (mut solved, mut unreleased, mut tilt) = (0, 0, 0.0f32);
            for seed in seeds.clone() {
                let mut env = PickPlace::new(task, config.clone());
                let mut obs = vec![0.0; env.observation_dim()];
                env.reset(seed, &mut obs);
                let mut s = env.stacker().state();
                s.boxes[0].position[0] += dx / 100.0;
                env.stacker_mut().set_state(&s);
                env.update_progress();
                let mut expert = Expert::new(&env);
                let mut released = false;
                for _ in 0..env.horizon() {
                    let action = expert.act(&env);
                    let step = env.step(&action, &mut obs);
                    if let Some(ok) = step.info.release {
                        n[usize::from(ok)] += 1;
                        released |= ok;
                    }
                    if step.terminated || step.truncated {
                        solved += usize::from(step.info.success);
                        unreleased += usize::from(step.info.success && !released);
                        let angle = env.stacker().state().boxes[1].angle;
                        tilt = tilt.max(angle.to_degrees().abs());
                        break;
                    }
                }
            }
            all[0] += n[0];
            all[1] += n[1];
            println!(
                "| {dx:+.1} | {} | {} | {solved}/{} | {unreleased} | {tilt:.1} |",
                n[1],
                n[0],
                seeds.end - seeds.start
            );
        }
        let rate = all[1] as f32 / (all[0] + all[1]).max(1) as f32;
        println!(
            "release success over δ in ±3 cm: {} of {} ({:.0} %)\n",
            all[1],
            all[0] + all[1],
            100.0 * rate
        );
    }
}
