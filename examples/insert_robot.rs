//! Inserts the ant from `robots/ant.urdf` into this program's own Rapier sets (with its
//! own floor and pipeline, nothing of mphrl's world), prints the handles and the actuator
//! map, then drives one hip with a constant torque and prints its angle as the ant drops
//! onto the plate.
//!
//! Run: `cargo run --release --example insert_robot`

use std::path::Path;

use mphrl::robot::{self, InsertOptions, RobotModel};
use rapier3d::prelude::*;

fn main() -> Result<(), mphrl::robot::RobotError> {
    // The URDF and its sidecar robots/ant.toml (armature, actuator order).
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/ant.urdf");
    let model = RobotModel::from_urdf_file(&urdf)?;

    // Our own world: Z up, a ground plate, the default Rapier parameters.
    let mut bodies = RigidBodySet::new();
    let mut colliders = ColliderSet::new();
    let mut multibody_joints = MultibodyJointSet::new();
    let mut impulse_joints = ImpulseJointSet::new();
    let ground = bodies.insert(RigidBodyBuilder::fixed());
    colliders.insert_with_parent(
        ColliderBuilder::cuboid(5.0, 5.0, 0.1).translation(Vector::new(0.0, 0.0, -0.1)),
        ground,
        &mut bodies,
    );

    // The torso 0.75 m above the plate (MuJoCo's initial pose); one multibody.
    let options = InsertOptions {
        root_pose: Pose::from_translation(Vector::new(0.0, 0.0, 0.75)),
        ..InsertOptions::default()
    };
    let ant = robot::insert(
        &model,
        &mut bodies,
        &mut colliders,
        &mut multibody_joints,
        &options,
    )?;

    // Every joint starts at coordinate 0, but 0 is outside the ankles' limits: start each
    // joint at its nearest limit instead (a limit violation would snap the legs).
    let mut q0 = vec![0.0; ant.joints.len()];
    ant.clamp_to_limits(&mut q0);
    ant.set_state(
        &mut bodies,
        &mut multibody_joints,
        options.root_pose,
        Vector::ZERO,
        Vector::ZERO,
        &q0,
        &vec![0.0; q0.len()],
    );

    println!("root body {:?}", ant.root);
    for b in &ant.bodies {
        println!(
            "  body {:<8} {:?}, {} collider(s), {:.4} kg",
            b.link,
            b.handle,
            b.colliders.len(),
            bodies[b.handle].mass()
        );
    }
    println!("actuator map (action index -> joint, gear):");
    for (k, a) in ant.actuators.iter().enumerate() {
        let j = &ant.joints[a.joint];
        println!(
            "  {k}: {:<8} gear {:>5} N·m  limits {:?} rad  {:?}",
            j.name, a.gear, j.limits, j.handle
        );
    }

    // Hold hip_1 at +0.5 (75 N·m) for 0.2 s; the other actuators get 0.
    let mut action = [0.0f32; 8];
    let hip_1 = ant
        .actuators
        .iter()
        .position(|a| ant.joints[a.joint].name == "hip_1")
        .expect("the ant has hip_1");
    action[hip_1] = 0.5;
    let joint = ant.joint_index("hip_1").expect("the ant has hip_1");

    let mut pipeline = PhysicsPipeline::new();
    let mut islands = IslandManager::new();
    let mut broad_phase = BroadPhaseBvh::new();
    let mut narrow_phase = NarrowPhase::new();
    let mut soft_bodies = SoftBodySet::new();
    let mut ccd = CCDSolver::new();
    let params = IntegrationParameters {
        dt: 0.01,
        ..IntegrationParameters::default()
    };
    let mut q = [0.0f32; 8];
    for step in 1..=20 {
        // Torques are user forces: add them before each step, clear them after.
        ant.apply_joint_torques(&mut bodies, &action);
        pipeline.step(
            Vector::new(0.0, 0.0, -9.81),
            &params,
            &mut islands,
            &mut broad_phase,
            &mut narrow_phase,
            &mut bodies,
            &mut colliders,
            &mut impulse_joints,
            &mut multibody_joints,
            &mut soft_bodies,
            &mut ccd,
            &(),
            &(),
        );
        for b in &ant.bodies {
            bodies[b.handle].reset_forces(false);
            bodies[b.handle].reset_torques(false);
        }
        if step % 4 == 0 {
            ant.joint_positions(&multibody_joints, &mut q);
            println!(
                "t = {:.2} s: hip_1 = {:+.4} rad, torso z = {:.3} m",
                step as f32 * params.dt,
                q[joint],
                bodies[ant.root].translation().z
            );
        }
    }
    Ok(())
}
