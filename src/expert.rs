//! A scripted expert for 8-Pickup&Place: inverse kinematics on the planar arm plus a small
//! state machine over the stages. It proves that the simulation can grasp, carry, stack and
//! release, and gives a demonstration policy (`mphrl expert`).
//!
//! The arm is commanded in joint space: [`arm_ik`] turns a grasp-site position and a hand
//! angle into the four arm angles, and [`JointPd`] turns target angles into actions
//! (torque / gear, clipped to ±1). Each phase of [`Expert`] sets a grasp-site target and a
//! gripper command; it moves on when the target is reached (or the gripper has had time to
//! close or open).

use std::f32::consts::PI;

use crate::env::stacker::Stacker;
use crate::robot::stacker::{GRASP_SITE, LINK_LENGTHS, ROOT_POSITION};

/// The hand angle (rad, about −y from +z) that points the hand straight down.
pub const HAND_DOWN: f32 = PI;

/// Unit vector `[x, z]` of a link at angle `phi` (rad, about −y from +z).
fn direction(phi: f32) -> [f32; 2] {
    [-phi.sin(), phi.cos()]
}

/// `a` wrapped into (−π, π].
pub fn wrap_angle(a: f32) -> f32 {
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    if w <= -PI {
        w + 2.0 * PI
    } else {
        w
    }
}

/// The grasp-site position `[x, z]` (m) and hand angle (rad) of the arm angles `q`
/// (root, shoulder, elbow, wrist; rad).
pub fn arm_fk(q: &[f32; 4]) -> ([f32; 2], f32) {
    let [mut x, mut z] = [ROOT_POSITION[0], ROOT_POSITION[2]];
    let mut phi = 0.0;
    for (k, &qk) in q.iter().enumerate() {
        phi += qk;
        let length = if k < 3 { LINK_LENGTHS[k] } else { GRASP_SITE };
        let [dx, dz] = direction(phi);
        x += length * dx;
        z += length * dz;
    }
    ([x, z], phi)
}

/// Arm angles (root, shoulder, elbow, wrist; rad, each wrapped into (−π, π]) that put the
/// grasp site at `grasp` (`[x, z]`, m) with the hand at angle `hand` (rad). The lower arm is
/// kept parallel to the hand when it can be, and tilted by up to 0.9 rad when the target is
/// too far for that; the shoulder always bends toward +x (one elbow branch).
/// `None` if the target is out of reach or needs a joint beyond its limit.
pub fn arm_ik(grasp: [f32; 2], hand: f32) -> Option<[f32; 4]> {
    let [l1, l2, l3] = LINK_LENGTHS;
    let d4 = direction(hand);
    let wrist = [grasp[0] - GRASP_SITE * d4[0], grasp[1] - GRASP_SITE * d4[1]];
    let root = [ROOT_POSITION[0], ROOT_POSITION[2]];
    let tilts = [
        0.0, 0.15, -0.15, 0.3, -0.3, 0.45, -0.45, 0.6, -0.6, 0.9, -0.9,
    ];
    for tilt in tilts {
        let phi3 = hand + tilt;
        let d3 = direction(phi3);
        let elbow = [wrist[0] - l3 * d3[0], wrist[1] - l3 * d3[1]];
        let (dx, dz) = (elbow[0] - root[0], elbow[1] - root[1]);
        let d = (dx * dx + dz * dz).sqrt();
        if d > 0.98 * (l1 + l2) || d < (l1 - l2).abs() + 1e-3 {
            continue;
        }
        let psi = (-dx).atan2(dz);
        let alpha = ((l1 * l1 + d * d - l2 * l2) / (2.0 * l1 * d))
            .clamp(-1.0, 1.0)
            .acos();
        // One elbow branch everywhere (the shoulder bends toward +x), so that a continuous
        // path of targets gives continuous angles.
        let phi1 = psi + alpha;
        let d1 = direction(phi1);
        let s = [root[0] + l1 * d1[0], root[1] + l1 * d1[1]];
        let phi2 = (-(elbow[0] - s[0])).atan2(elbow[1] - s[1]);
        let q = [
            wrap_angle(phi1),
            wrap_angle(phi2 - phi1),
            wrap_angle(phi3 - phi2),
            wrap_angle(hand - phi3),
        ];
        if within_limits(&q) {
            return Some(q);
        }
    }
    None
}

/// Whether shoulder, elbow and wrist are inside their limits with a 0.05 rad margin.
fn within_limits(q: &[f32; 4]) -> bool {
    let m = 0.05;
    q[1].abs() < 2.792527 - m && q[2].abs() < 2.792527 - m && q[3].abs() < 2.443461 - m
}

/// A joint-space PD controller with an integral term for the four arm joints: action
/// `clip((kp·e + ki·∫e − kd·q̇) / gear, −1, 1)` with `e` the wrapped angle error.
#[derive(Clone, Debug, PartialEq)]
pub struct JointPd {
    /// Proportional gains (N·m/rad).
    pub kp: [f32; 4],
    /// Derivative gains (N·m·s/rad), on top of the joints' own damping.
    pub kd: [f32; 4],
    /// Integral gains (N·m/(rad·s)).
    pub ki: [f32; 4],
    /// Actuator gears (N·m per unit action).
    pub gear: [f32; 4],
    integral: [f32; 4],
}

impl Default for JointPd {
    fn default() -> Self {
        Self {
            kp: [60.0, 40.0, 20.0, 6.0],
            kd: [1.0, 0.6, 0.3, 0.05],
            ki: [40.0, 30.0, 15.0, 4.0],
            gear: [12.0, 8.0, 4.0, 2.0],
            integral: [0.0; 4],
        }
    }
}

impl JointPd {
    /// The four arm actions toward `target` from angles `q` and rates `qd` (rad, rad/s),
    /// with `feedforward` torques (N·m, e.g. [`gravity_torques`]) added, advancing the
    /// integral by `dt` (s).
    pub fn act(
        &mut self,
        target: &[f32; 4],
        q: &[f32],
        qd: &[f32],
        feedforward: &[f32; 4],
        dt: f32,
    ) -> [f32; 4] {
        let mut u = [0.0; 4];
        for k in 0..4 {
            // Only the root is unlimited: the others must not be driven the long way round.
            let e = if k == 0 {
                wrap_angle(target[k] - q[k])
            } else {
                target[k] - q[k]
            };
            self.integral[k] = (self.integral[k] + e * dt).clamp(-0.05, 0.05);
            let torque = feedforward[k] + self.kp[k] * e + self.ki[k] * self.integral[k]
                - self.kd[k] * qd[k];
            u[k] = (torque / self.gear[k]).clamp(-1.0, 1.0);
        }
        u
    }

    /// Clears the integral.
    pub fn reset(&mut self) {
        self.integral = [0.0; 4];
    }
}

/// Joint torques (N·m) that hold the four arm joints against gravity: for joint k, the
/// weight of every body beyond it times its horizontal lever arm, plus a `payload` (kg) at
/// the grasp site (a held box).
pub fn gravity_torques(stacker: &Stacker, payload: f32) -> [f32; 4] {
    let p = &stacker.world().physics;
    let g = -p.gravity.z;
    let bodies = &stacker.robot().bodies;
    let grasp = stacker.grasp_site();
    let mut tau = [0.0; 4];
    for (k, t) in tau.iter_mut().enumerate() {
        // bodies[0] is the fixed base; joint k moves bodies[k + 1] and everything after.
        let joint_x = p.bodies[bodies[k + 1].handle].translation().x;
        let mut sum = payload * g * (grasp[0] - joint_x);
        for b in &bodies[k + 1..] {
            let rb = &p.bodies[b.handle];
            sum += rb.mass() * g * (rb.center_of_mass().x - joint_x);
        }
        *t = sum;
    }
    tau
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ik_then_fk_returns_the_target() {
        for &(x, z) in &[
            (0.11, 0.022),
            (-0.23, 0.066),
            (0.23, 0.2),
            (-0.11, 0.15),
            (0.0, 0.1),
        ] {
            let q = arm_ik([x, z], HAND_DOWN).expect("reachable");
            let ([gx, gz], phi) = arm_fk(&q);
            assert!(
                (gx - x).abs() < 1e-4 && (gz - z).abs() < 1e-4,
                "{x} {z}: {gx} {gz}"
            );
            assert!(wrap_angle(phi - HAND_DOWN).abs() < 1e-4);
        }
        assert!(arm_ik([0.6, 0.0], HAND_DOWN).is_none(), "beyond 0.515 m");
    }

    #[test]
    fn wrap_angle_stays_in_the_half_open_interval() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-5);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-5);
        assert!((wrap_angle(0.5) - 0.5).abs() < 1e-6);
        assert!((wrap_angle(-7.0) - (-7.0 + 2.0 * PI)).abs() < 1e-5);
    }
}
