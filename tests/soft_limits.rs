//! MuJoCo's soft joint limits in the patched Rapier (`IntegrationParameters::
//! multibody_limits_mujoco`, `SimConfig::mujoco_limits`): the impedance of `solimp`, the
//! steady hold of a limit under a constant load that MuJoCo's law predicts, and the ant's
//! ankles thrown from 0 into their range as MuJoCo's are.

use mphrl::env::ant_motion::{ankle_swing, ankles_down};
use mphrl::sim::{SimConfig, World};
use rapier3d::prelude::*;

#[test]
fn impedance_follows_solimp() {
    let mj = MujocoSoftLimits::default();
    assert_eq!(mj.impedance(0.0), 0.9);
    assert_eq!(mj.impedance(0.001), 0.95);
    assert_eq!(mj.impedance(1.0), 0.95);
    assert!((mj.impedance(0.0005) - 0.925).abs() < 1e-6);
    // The sigmoid of power 2: a quarter of the way, 1/8 of the rise.
    assert!((mj.impedance(0.00025) - (0.9 + 0.125 * 0.05)).abs() < 1e-6);
    let (k, b) = mj.stiffness_damping();
    assert!((k - 1.0 / (0.95f32 * 0.95 * 0.02 * 0.02)).abs() < 1e-2);
    assert!((b - 2.0 / (0.95 * 0.02)).abs() < 1e-4);
}

/// A 1 kg·m² wheel on a vertical hinge limited to [−1, 1] rad, pushed by `torque` N·m for
/// 2 s from rest at 0.9 rad; returns its angle (rad) and rate (rad/s).
fn pushed_wheel(sim: &SimConfig, torque: f32) -> (f32, f32) {
    let mut world = World::new(sim);
    let p = &mut world.physics;
    let base = p.bodies.insert(RigidBodyBuilder::fixed());
    let wheel = p.bodies.insert(
        RigidBodyBuilder::dynamic()
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                1.0,
                Vector::new(1.0, 1.0, 1.0),
            ))
            .gravity_scale(0.0),
    );
    let joint = RevoluteJointBuilder::new(Vector::Z).limits([-1.0, 1.0]);
    let handle = p
        .multibody_joints
        .insert(base, wheel, joint, true)
        .expect("a multibody");
    {
        let (mb, _) = p.multibody_joints.get_mut(handle).unwrap();
        mb.damping_mut().fill(0.0);
        // The wheel's DoF is the multibody's last (the root is the fixed base).
        let mut displacement = vec![0.0; mb.ndofs()];
        displacement[mb.ndofs() - 1] = 0.9;
        mb.apply_displacements(&displacement);
        mb.forward_kinematics(&p.bodies, true);
        mb.update_rigid_bodies(&mut p.bodies, true);
    }
    for _ in 0..(2.0 / sim.dt) as usize {
        world.step_with(|bodies| bodies[wheel].add_torque(Vector::new(0.0, 0.0, torque), true));
    }
    let (mb, link) = world.physics.multibody_joints.get(handle).unwrap();
    let q = mb.link(link).unwrap().joint().coords()[3];
    let qd = mb.generalized_velocity()[mb.ndofs() - 1];
    (q, qd)
}

#[test]
fn a_loaded_limit_holds_where_mujocos_law_puts_it() {
    let sim = SimConfig {
        mujoco_limits: true,
        ..SimConfig::default()
    };
    // MuJoCo's steady state under a load a₀ = τ/I: a = (1 − d)·a₀ + d·a_ref = 0 with
    // a_ref = −k·d·r, so the violation is r = (1 − d)·a₀ / (d²·k), d = dmax beyond solimp's
    // width (both loads violate by at least 1 mm).
    for torque in [60.0f32, 150.0] {
        let (q, qd) = pushed_wheel(&sim, torque);
        let mj = MujocoSoftLimits::default();
        let (k, _) = mj.stiffness_damping();
        let d = mj.dmax;
        let expected = (1.0 - d) * torque / (d * d * k);
        let r = q - 1.0;
        assert!(qd.abs() < 1e-3, "{torque} N·m: still moving at {qd} rad/s");
        assert!(
            (r - expected).abs() < 0.05 * expected,
            "{torque} N·m: violation {r} rad, MuJoCo's law {expected} rad"
        );
    }
    // Rapier's stiff limit holds it at the limit itself.
    let (q, _) = pushed_wheel(&SimConfig::default(), 150.0);
    assert!((q - 1.0).abs() < 1e-3, "stiff limit at {q} rad");
}

#[test]
fn the_ants_ankles_swing_from_zero_into_their_range_as_mujocos() {
    let sim = SimConfig {
        mujoco_limits: true,
        ..SimConfig::mass_matrix_per_step()
    };
    // MuJoCo 4.0.1, ant.xml, RK4 (benches/reference/fidelity.py): from qpos0 the ankles
    // swing to 73.34° at 0.16 s and the torso hops to 0.774 m at 0.07 s; 0.566 m at 1 s.
    let swing = ankle_swing(&sim);
    for (peak, t) in swing.peak.iter().zip(swing.peak_time) {
        assert!(
            (peak.to_degrees() - 73.34).abs() < 1.5,
            "ankle peak {} deg",
            peak.to_degrees()
        );
        assert!((t - 0.16).abs() < 0.025, "ankle peak at {t} s");
    }
    let [peak, _, at_1s] = ankles_down(&sim);
    assert!((peak - 0.774).abs() < 0.01, "hop to {peak} m");
    assert!((at_1s - 0.566).abs() < 0.03, "{at_1s} m at 1 s");
    // With Rapier's stiff limits the ankles start inside them, at 30°, and stay there.
    let stiff = ankle_swing(&SimConfig::mass_matrix_per_step());
    assert!(stiff
        .peak
        .iter()
        .all(|a| (a.to_degrees() - 30.0).abs() < 0.5));
}
