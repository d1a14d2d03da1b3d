//! The ant in motion, measured the way `benches/reference/fidelity.py` measures MuJoCo's
//! `ant.xml`, so the two can be compared side by side (`mphrl bench --fidelity`): uniform
//! random actions from the noise-free start (how long until the paper's episode end, how
//! often by a jump, how much the torso bounces, how often each foot touches the floor), a
//! drop of the passive ant, the ankles' swing at the start, the rest height after 60 s, an
//! ankles-down push and a hip twist.
//!
//! Both sides draw their actions from one [`SplitMix64`] stream per seed, so "the same
//! action scripts" are the same numbers in both engines. Times are in env steps of
//! 0.05 s unless a field says otherwise; heights in m, world frame, Z up.

use serde::{Deserialize, Serialize};

use super::ant::AntState;
use super::ant_fidelity::flat;
use crate::sim::SimConfig;

/// SplitMix64 (Steele, Lea and Flood 2014): the action stream both engines implement bit
/// for bit.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// The stream of `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// An action: 8 values uniform in [−1, 1), in actuator order, each `2u − 1` with
    /// `u = (bits >> 11) · 2⁻⁵³`.
    pub fn action(&mut self) -> [f32; 8] {
        std::array::from_fn(|_| {
            let u = (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
            (2.0 * u - 1.0) as f32
        })
    }
}

/// The paper's episode end (the authors' code): torso height outside [0.2, 1.0] m, or the
/// quaternion's y component below −0.5.
pub fn episode_ended(s: &AntState) -> bool {
    !(0.2..=1.0).contains(&s.position.z) || s.rotation.y < -0.5
}

/// Torso yaw (deg) about world Z.
pub fn yaw_deg(s: &AntState) -> f32 {
    let q = s.rotation;
    (2.0 * (q.w * q.z + q.x * q.y))
        .atan2(1.0 - 2.0 * (q.y * q.y + q.z * q.z))
        .to_degrees()
}

/// Indices of the four feet (the shin bodies, children of the ankles) in
/// [`AntBody::contact_forces`].
const FEET: [usize; 4] = [2, 4, 6, 8];
/// A body touches the floor when its contact force's vertical part exceeds this (N).
const TOUCH: f32 = 1e-3;

/// One episode of random actions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RandomEpisode {
    /// Env steps until the episode ended, or the step cap.
    pub steps: usize,
    /// Whether it ended with the torso above 1.0 m.
    pub jumped: bool,
    /// Population sd of the torso height over the first 100 env steps (or all, if fewer) (m).
    pub z_sd: f32,
    /// Fraction of env steps at which each foot (legs 1-4) touched the floor.
    pub foot_contact: [f32; 4],
    /// Fraction of env steps at which no body touched the floor.
    pub airborne: f32,
    /// Worst excursion of a hinge beyond its limits (deg).
    pub worst_excursion: f32,
    /// The same from env step 21 on (after 1 s, without the start's transient) (deg).
    pub worst_excursion_after_1s: f32,
}

/// Runs seed `seed`'s action script from the noise-free start for up to `max_steps` env
/// steps, ending at [`episode_ended`].
pub fn random_episode(sim: &SimConfig, seed: u64, max_steps: usize) -> RandomEpisode {
    let mut ant = flat(sim);
    let limits: Vec<[f32; 2]> = ant.robot().joints.iter().filter_map(|j| j.limits).collect();
    let mut rng = SplitMix64::new(seed);
    let (mut heights, mut touches, mut airborne) = (Vec::new(), [0usize; 4], 0usize);
    let (mut worst, mut worst_late) = (0.0f32, 0.0f32);
    let mut steps = 0;
    let mut jumped = false;
    while steps < max_steps {
        ant.step(&rng.action());
        steps += 1;
        let s = ant.state();
        if heights.len() < 100 {
            heights.push(s.position.z);
        }
        let f = ant.contact_forces();
        for (t, &k) in touches.iter_mut().zip(&FEET) {
            *t += usize::from(f[k][5].abs() > TOUCH);
        }
        airborne += usize::from(f.iter().all(|w| w[5].abs() <= TOUCH));
        for (q, [lo, hi]) in s.q.iter().zip(&limits) {
            let excursion = (lo - q).max(q - hi);
            worst = worst.max(excursion);
            if steps > 20 {
                worst_late = worst_late.max(excursion);
            }
        }
        if episode_ended(&s) {
            jumped = s.position.z > 1.0;
            break;
        }
    }
    let n = heights.len() as f32;
    let mean = heights.iter().sum::<f32>() / n;
    let var = heights.iter().map(|z| (z - mean).powi(2)).sum::<f32>() / n;
    RandomEpisode {
        steps,
        jumped,
        z_sd: var.sqrt(),
        foot_contact: touches.map(|t| t as f32 / steps as f32),
        airborne: airborne as f32 / steps as f32,
        worst_excursion: worst.to_degrees(),
        worst_excursion_after_1s: worst_late.to_degrees(),
    }
}

/// The passive ant dropped from 1.0 m (hinges at their nearest limits, at rest).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Drop {
    /// The first local minimum of the torso height (m) and its time (s).
    pub first_min: [f32; 2],
    /// The largest torso height after that minimum (m).
    pub rebound_height: f32,
    /// The largest upward torso velocity (m/s).
    pub rebound_speed: f32,
    /// Torso height after 2 s (m).
    pub final_height: f32,
}

/// Drops the ant: torso at 1.0 m, level, at rest, hips at 0 and ankles at their nearest
/// limits (±30°), zero torques; 2 s sampled at every physics step.
pub fn drop(sim: &SimConfig) -> Drop {
    let mut ant = flat(sim);
    let mut s = ant.start_state().clone();
    s.position.z = 1.0;
    ant.robot().clamp_to_limits(&mut s.q);
    ant.set_state(&s);
    let steps = (2.0 / sim.dt).round() as usize;
    let (mut z, mut vz) = (Vec::with_capacity(steps), Vec::with_capacity(steps));
    for _ in 0..steps {
        ant.world_mut().step_with(|_| {});
        let s = ant.state();
        z.push(s.position.z);
        vz.push(s.linvel.z);
    }
    let k = (1..z.len() - 1)
        .find(|&k| z[k] <= z[k - 1] && z[k] < z[k + 1])
        .unwrap_or(z.len() - 1);
    Drop {
        first_min: [z[k], (k + 1) as f32 * sim.dt],
        rebound_height: z[k..].iter().copied().fold(f32::MIN, f32::max),
        rebound_speed: vz.iter().copied().fold(f32::MIN, f32::max),
        final_height: z[z.len() - 1],
    }
}

/// The states after each of the first `seconds` of physics steps from the noise-free start
/// under zero torques.
fn passive_from_start(sim: &SimConfig, seconds: f32) -> Vec<AntState> {
    let mut ant = flat(sim);
    ant.reset(0, 0.0);
    (0..(seconds / sim.dt).round() as usize)
        .map(|_| {
            ant.world_mut().step_with(|_| {});
            ant.state()
        })
        .collect()
}

/// The ankles' swing in the first 0.5 s from the noise-free start under zero torques.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AnkleSwing {
    /// The largest |ankle angle| of ankles 1-4 (rad).
    pub peak: [f32; 4],
    /// When each peak came (s).
    pub peak_time: [f32; 4],
    /// |ankle angle| at 0.5 s (rad).
    pub at_end: [f32; 4],
    /// Torso height at 0.5 s and its largest value in the window (m).
    pub torso: [f32; 2],
}

/// Measures [`AnkleSwing`], sampled at every physics step.
pub fn ankle_swing(sim: &SimConfig) -> AnkleSwing {
    let trace = passive_from_start(sim, 0.5);
    let (mut peak, mut peak_time) = ([0.0f32; 4], [0.0f32; 4]);
    for (k, s) in trace.iter().enumerate() {
        for leg in 0..4 {
            let a = s.q[2 * leg + 1].abs();
            if a > peak[leg] {
                peak[leg] = a;
                peak_time[leg] = (k + 1) as f32 * sim.dt;
            }
        }
    }
    let last = &trace[trace.len() - 1];
    AnkleSwing {
        peak,
        peak_time,
        at_end: std::array::from_fn(|leg| last.q[2 * leg + 1].abs()),
        torso: [
            last.position.z,
            trace.iter().map(|s| s.position.z).fold(f32::MIN, f32::max),
        ],
    }
}

/// The ankles-down hop: the noise-free start under zero torques for 1 s, where the limits
/// throw the ankles (which start at 0, outside them) down and the torso hops. Returns the
/// peak torso height (m), its time (s) and the height at 1 s (m). With stiff limits the
/// ankles start inside them and there is no hop.
pub fn ankles_down(sim: &SimConfig) -> [f32; 3] {
    let trace = passive_from_start(sim, 1.0);
    let (k, peak) =
        trace
            .iter()
            .map(|s| s.position.z)
            .enumerate()
            .fold(
                (0, f32::MIN),
                |best, (k, z)| if z > best.1 { (k, z) } else { best },
            );
    [
        peak,
        (k + 1) as f32 * sim.dt,
        trace[trace.len() - 1].position.z,
    ]
}

/// The hip twist: the noise-free start settled for 2 s under zero torques, then +0.5 on the
/// four hip actuators (ankles 0) for 1 s. Returns the torso yaw at the end (deg).
pub fn hip_twist(sim: &SimConfig) -> f32 {
    let mut ant = flat(sim);
    ant.reset(0, 0.0);
    let per_second = (1.0 / sim.env_dt()).round() as usize;
    for _ in 0..2 * per_second {
        ant.step(&[0.0; 8]);
    }
    // Actuator order: hip_4, ankle_4, hip_1, ankle_1, hip_2, ankle_2, hip_3, ankle_3.
    let hips = [0.5, 0.0, 0.5, 0.0, 0.5, 0.0, 0.5, 0.0];
    for _ in 0..per_second {
        ant.step(&hips);
    }
    yaw_deg(&ant.state())
}

/// Torso heights (m) after 5 s and 60 s of zero torques from the noise-free start.
pub fn rest(sim: &SimConfig) -> [f32; 2] {
    let mut ant = flat(sim);
    ant.reset(0, 0.0);
    let per_second = (1.0 / sim.env_dt()).round() as usize;
    let mut at5 = 0.0;
    for second in 1..=60 {
        for _ in 0..per_second {
            ant.step(&[0.0; 8]);
        }
        if second == 5 {
            at5 = ant.state().position.z;
        }
    }
    [at5, ant.state().position.z]
}

/// Every motion figure at one physics setting.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Motion {
    /// One [`random_episode`] per seed `0..seeds`.
    pub random: Vec<RandomEpisode>,
    /// [`drop`].
    pub drop: Drop,
    /// [`ankle_swing`].
    pub ankle_swing: AnkleSwing,
    /// [`rest`] (m): after 5 s and 60 s.
    pub rest: [f32; 2],
    /// [`ankles_down`]: peak (m), its time (s), height at 1 s (m).
    pub ankles_down: [f32; 3],
    /// [`hip_twist`] (deg).
    pub hip_twist: f32,
}

impl Motion {
    /// Measures every figure: `seeds` random-action episodes of up to `steps` env steps.
    pub fn measure(sim: &SimConfig, seeds: u64, steps: usize) -> Self {
        Self {
            random: (0..seeds).map(|s| random_episode(sim, s, steps)).collect(),
            drop: drop(sim),
            ankle_swing: ankle_swing(sim),
            rest: rest(sim),
            ankles_down: ankles_down(sim),
            hip_twist: hip_twist(sim),
        }
    }

    /// Median env steps to the episode's end.
    pub fn median_steps(&self) -> f32 {
        let mut s: Vec<usize> = self.random.iter().map(|e| e.steps).collect();
        s.sort_unstable();
        let n = s.len();
        if n % 2 == 1 {
            s[n / 2] as f32
        } else {
            (s[n / 2 - 1] + s[n / 2]) as f32 / 2.0
        }
    }

    /// Episodes that ended by a jump.
    pub fn jumps(&self) -> usize {
        self.random.iter().filter(|e| e.jumped).count()
    }

    fn mean(&self, f: impl Fn(&RandomEpisode) -> f32) -> f32 {
        self.random.iter().map(f).sum::<f32>() / self.random.len() as f32
    }

    /// Mean over the episodes of the torso height's sd over their first 100 env steps (m).
    pub fn z_sd(&self) -> f32 {
        self.mean(|e| e.z_sd)
    }

    /// Mean fraction of env steps a foot touches the floor (over feet and episodes).
    pub fn foot_contact(&self) -> f32 {
        self.mean(|e| e.foot_contact.iter().sum::<f32>() / 4.0)
    }

    /// Mean fraction of env steps with no body on the floor.
    pub fn airborne(&self) -> f32 {
        self.mean(|e| e.airborne)
    }

    /// Worst hinge excursion past a limit over all episodes (deg).
    pub fn worst_excursion(&self) -> f32 {
        self.random
            .iter()
            .map(|e| e.worst_excursion)
            .fold(0.0, f32::max)
    }

    /// The same from env step 21 on (deg).
    pub fn worst_excursion_after_1s(&self) -> f32 {
        self.random
            .iter()
            .map(|e| e.worst_excursion_after_1s)
            .fold(0.0, f32::max)
    }
}

impl std::fmt::Display for Motion {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let d = &self.drop;
        let a = &self.ankle_swing;
        writeln!(
            f,
            "random actions ({} seeds): median {} env steps to the end, {} by a jump, torso-z sd {:.3} m, feet on the floor {:.3}, airborne {:.3}, worst limit excursion {:.1} deg ({:.1} after 1 s)",
            self.random.len(),
            self.median_steps(),
            self.jumps(),
            self.z_sd(),
            self.foot_contact(),
            self.airborne(),
            self.worst_excursion(),
            self.worst_excursion_after_1s()
        )?;
        writeln!(
            f,
            "drop from 1 m: first minimum {:.3} m at {:.2} s, rebound to {:.3} m, {:.2} m/s up, {:.3} m after 2 s",
            d.first_min[0], d.first_min[1], d.rebound_height, d.rebound_speed, d.final_height
        )?;
        writeln!(
            f,
            "ankle swing: peaks {:.2} {:.2} {:.2} {:.2} rad at {:.2} s, {:.2} rad at 0.5 s, torso {:.3} m (max {:.3})",
            a.peak[0], a.peak[1], a.peak[2], a.peak[3], a.peak_time[0], a.at_end[0], a.torso[0], a.torso[1]
        )?;
        writeln!(
            f,
            "ankles-down hop: peak {:.3} m at {:.2} s, {:.3} m at 1 s; hip twist {:.2} deg",
            self.ankles_down[0], self.ankles_down[1], self.ankles_down[2], self.hip_twist
        )?;
        write!(
            f,
            "rest: {:.4} m after 5 s, {:.4} m after 60 s",
            self.rest[0], self.rest[1]
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_action_stream_is_fidelity_pys() {
        // benches/reference/fidelity.py's `first_u64_seed0` and `first_actions_seed0`.
        let mut s = SplitMix64::new(0);
        assert_eq!(s.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(s.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        let first = SplitMix64::new(0).action();
        let python = [
            0.766_621_616_427_285_2,
            -0.136_944_005_902_980_06,
            -0.947_132_456_814_804_5,
            0.941_763_956_307_657,
            -0.787_306_616_865_575_1,
            -0.345_348_471_563_748_5,
            -0.652_264_268_080_634_3,
            0.543_093_112_663_134,
        ];
        for (a, p) in first.iter().zip(python) {
            assert_eq!(*a, p as f32);
        }
    }
}
