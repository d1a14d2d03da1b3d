//! An open-loop trot for the ant: hip and ankle torques as phase-shifted sinusoids, the
//! diagonal leg pairs (1, 3) and (2, 4) in antiphase. It walks towards +x with no
//! feedback at all, so it shows whether a physics setting still lets the ant walk
//! (`tests/ant_fidelity.rs`), and it gives examples a plausible action stream.

use std::f32::consts::{PI, TAU};

/// Leg (0-based, legs 1..4) of each hip/ankle pair in action order: hip_4, ankle_4, hip_1,
/// ankle_1, hip_2, ankle_2, hip_3, ankle_3 (`crate::robot::ant::ACTION_JOINTS`).
const ACTION_LEGS: [usize; 4] = [3, 0, 1, 2];
/// Phase of each leg: the diagonal pairs (1, 3) and (2, 4) in antiphase.
const LEG_PHASE: [f32; 4] = [0.0, PI, 0.0, PI];
/// Sign of a hip torque that sweeps the foot towards −x (legs 1, 2 are on the +y side).
const HIP_BACKWARD: [f32; 4] = [1.0, 1.0, -1.0, -1.0];
/// Sign of an ankle torque that presses the foot down (the ankle limits are mirrored).
const ANKLE_DOWN: [f32; 4] = [1.0, -1.0, -1.0, 1.0];

/// Open-loop trot. At time `t` (s) leg i (0-based) gets the actions
///
/// - hip: `hip_amplitude · HIP_BACKWARD[i] · sin(2π·frequency·t + φ_i)`,
/// - ankle: `ankle_amplitude · ANKLE_DOWN[i] · sin(2π·frequency·t + φ_i + ankle_phase)`,
///
/// with φ = (0, π, 0, π): while a diagonal pair sweeps its feet back (stance, pushing the
/// torso towards +x) it presses them down, and the other pair lifts its feet and swings
/// them forward. Actions are in [−1, 1] (× gear 150 N·m).
///
/// The default was found by a grid search over frequency, ankle phase and amplitudes for
/// the gait that walks furthest in the worst of 6 reset seeds at both the faithful and the
/// fast physics setting: about 6.5 m along +x in 10 s from the noise-free start, and at
/// least 5.5 m (faithful) and 3.5 m (fast) from each of 20 starts with Gymnasium's reset
/// noise, never falling.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trot {
    /// Stride frequency (Hz).
    pub frequency: f32,
    /// Hip action amplitude, in [0, 1].
    pub hip_amplitude: f32,
    /// Ankle action amplitude, in [0, 1].
    pub ankle_amplitude: f32,
    /// Lead of each ankle over its hip (rad).
    pub ankle_phase: f32,
}

impl Default for Trot {
    fn default() -> Self {
        Self {
            frequency: 0.6,
            hip_amplitude: 1.0,
            ankle_amplitude: 0.3,
            ankle_phase: PI / 4.0,
        }
    }
}

impl Trot {
    /// The action at time `t` (s) since the gait started, in Gymnasium's Ant order.
    pub fn action(&self, t: f32) -> [f32; 8] {
        let wt = TAU * self.frequency * t;
        let mut a = [0.0; 8];
        for (pair, &leg) in a.chunks_exact_mut(2).zip(&ACTION_LEGS) {
            let phase = wt + LEG_PHASE[leg];
            pair[0] = self.hip_amplitude * HIP_BACKWARD[leg] * phase.sin();
            pair[1] = self.ankle_amplitude * ANKLE_DOWN[leg] * (phase + self.ankle_phase).sin();
        }
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::ant::ACTION_JOINTS;

    #[test]
    fn action_legs_follow_the_ant_action_order() {
        for (k, &leg) in ACTION_LEGS.iter().enumerate() {
            assert_eq!(ACTION_JOINTS[2 * k], format!("hip_{}", leg + 1));
            assert_eq!(ACTION_JOINTS[2 * k + 1], format!("ankle_{}", leg + 1));
        }
    }

    #[test]
    fn diagonal_legs_push_together_and_the_other_pair_swings() {
        let trot = Trot::default();
        // A quarter period in: sin(ωt) = 1 for legs 1 and 3, −1 for legs 2 and 4.
        let a = trot.action(0.25 / trot.frequency);
        let (hip_4, hip_1, hip_2, hip_3) = (a[0], a[2], a[4], a[6]);
        // Legs 1, 3 sweep back (hip_1 > 0 turns the +y-side foot to −x, hip_3 < 0 the
        // −y-side one); legs 2, 4 swing forward.
        assert!(
            (hip_1 - 1.0).abs() < 1e-6 && (hip_3 + 1.0).abs() < 1e-6,
            "{a:?}"
        );
        assert!(
            (hip_2 + 1.0).abs() < 1e-6 && (hip_4 - 1.0).abs() < 1e-6,
            "{a:?}"
        );
        // Ankles of the stance pair press down: ankle_1 > 0, ankle_3 < 0 (mirrored limits),
        // at 0.3 · sin(π/2 + π/4).
        let press = 0.3 * (0.75 * PI).sin();
        assert!(
            (a[3] - press).abs() < 1e-6 && (a[7] + press).abs() < 1e-6,
            "{a:?}"
        );
        assert!(a.iter().all(|x| x.abs() <= 1.0));
    }
}
