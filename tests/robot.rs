//! The robot loader against MuJoCo's compiled ant.xml (its masses, inertias and joint-space
//! mass matrix at qpos0, as MuJoCo 4.0.1 reports them),
//! the state and torque API against hand-computed dynamics, and the errors.

use std::f32::consts::{FRAC_1_SQRT_2, FRAC_PI_6};
use std::path::Path;

use mphrl::robot::{
    ant, describe, insert, InsertOptions, JointKind, RobotError, RobotExtras, RobotHandles,
    RobotModel,
};
use rapier3d::glamx::Mat3;
use rapier3d::prelude::*;

/// A world without gravity or ground holding one robot.
fn world_with(model: &RobotModel, options: &InsertOptions) -> (PhysicsWorld, RobotHandles) {
    let mut world = PhysicsWorld {
        gravity: Vector::ZERO,
        ..PhysicsWorld::default()
    };
    world.integration_parameters.dt = 0.01;
    let robot = insert(
        model,
        &mut world.bodies,
        &mut world.colliders,
        &mut world.multibody_joints,
        options,
    )
    .expect("insert");
    (world, robot)
}

fn ant_world() -> (PhysicsWorld, RobotHandles) {
    world_with(&ant::model().expect("ant model"), &ant::insert_options())
}

fn multibody<'a>(world: &'a PhysicsWorld, robot: &RobotHandles) -> &'a Multibody {
    world
        .multibody_joints
        .get(robot.joints[0].handle)
        .expect("multibody")
        .0
}

/// Puts the robot at rest where it stands with hinge angles `q`.
fn hold_at(world: &mut PhysicsWorld, robot: &RobotHandles, q: &[f32]) {
    let pose = *world.bodies[robot.root].position();
    robot.set_state(
        &mut world.bodies,
        &mut world.multibody_joints,
        pose,
        Vector::ZERO,
        Vector::ZERO,
        q,
        &vec![0.0; q.len()],
    );
}

fn close(actual: f32, expected: f32, relative: f32) -> bool {
    (actual - expected).abs() <= relative * expected.abs().max(1e-12)
}

/// Asserts `actual ≈ expected` entry-wise to 1e-5 of the largest expected entry.
/// Entries that are zero by symmetry get 3e-4: Rapier re-diagonalizes the
/// tensor in f32 when it sums the (massless) collider contributions, and for
/// the capsules' equal transverse inertias f32 eigenvectors are only good to ~√ε.
fn assert_mat_close(actual: Mat3, expected: Mat3, what: &str) {
    let scale = expected
        .to_cols_array()
        .iter()
        .fold(0.0f32, |m, x| m.max(x.abs()));
    for (a, e) in actual.to_cols_array().iter().zip(expected.to_cols_array()) {
        let tolerance = if e == 0.0 { 3e-4 } else { 1e-5 };
        assert!(
            (a - e).abs() <= tolerance * scale,
            "{what}: {actual} != {expected}"
        );
    }
}

fn assert_vec_close(actual: Vector, expected: Vector, tolerance: f32, what: &str) {
    assert!(
        (actual - expected).length() <= tolerance,
        "{what}: {actual} != {expected}"
    );
}

/// The world-frame inertia tensor about the COM, as Rapier holds it.
fn world_inertia(body: &RigidBody) -> Mat3 {
    let r = Mat3::from_quat(*body.rotation());
    r * body
        .mass_properties()
        .local_mprops
        .reconstruct_inertia_matrix()
        * r.transpose()
}

/// Inertia tensor with the ant's leg symmetry: (ixx = iyy, izz, ixy).
fn leg_tensor(ixx: f32, izz: f32, ixy: f32) -> Mat3 {
    Mat3::from_cols(
        Vector::new(ixx, ixy, 0.0),
        Vector::new(ixy, ixx, 0.0),
        Vector::new(0.0, 0.0, izz),
    )
}

/// Leg i (1-based) direction signs.
const LEG_SIGNS: [(f32, f32); 4] = [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)];

#[test]
fn ant_masses_and_inertias_match_mujoco() {
    let (world, robot) = ant_world();
    assert_eq!(robot.bodies.len(), 9);
    assert!(close(robot.total_mass(&world.bodies), 0.91088, 1e-5));

    let torso = &world.bodies[robot.root];
    assert!(close(torso.mass(), 0.483880, 1e-5));
    assert_vec_close(
        torso.center_of_mass(),
        Vector::new(0.0, 0.0, 0.75),
        1e-6,
        "torso COM",
    );
    assert_mat_close(
        world_inertia(torso),
        Mat3::from_diagonal(Vector::new(1.112036e-2, 1.112036e-2, 1.358572e-2)),
        "torso inertia",
    );

    let origin = Vector::new(0.0, 0.0, 0.75);
    for (i, &(sx, sy)) in LEG_SIGNS.iter().enumerate() {
        let sign = sx * sy; // ixy is − for legs 1 and 3, + for 2 and 4
        let thigh = &world.bodies[robot.body(ant::THIGHS[i]).unwrap().handle];
        assert!(close(thigh.mass(), 0.039158, 1e-5), "thigh {i} mass");
        assert_vec_close(
            thigh.center_of_mass(),
            origin + Vector::new(0.3 * sx, 0.3 * sy, 0.0),
            1e-6,
            "thigh COM",
        );
        assert_mat_close(
            world_inertia(thigh),
            leg_tensor(3.43204e-4, 5.679661e-4, -2.247621e-4 * sign),
            "thigh inertia",
        );

        let shin = &world.bodies[robot.body(ant::SHINS[i]).unwrap().handle];
        assert!(close(shin.mass(), 0.067592, 1e-5), "shin {i} mass");
        assert_vec_close(
            shin.center_of_mass(),
            origin + Vector::new(0.6 * sx, 0.6 * sy, 0.0),
            1e-6,
            "shin COM",
        );
        assert_mat_close(
            world_inertia(shin),
            leg_tensor(1.442111e-3, 2.674791e-3, -1.232679e-3 * sign),
            "shin inertia",
        );
    }
}

#[test]
fn ant_joints_orders_limits_damping_and_armature() {
    let (world, robot) = ant_world();
    let names: Vec<&str> = robot.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ant::QPOS_JOINTS);
    let actions: Vec<&str> = robot
        .actuators
        .iter()
        .map(|a| robot.joints[a.joint].name.as_str())
        .collect();
    assert_eq!(actions, ant::ACTION_JOINTS);
    assert!(robot.actuators.iter().all(|a| a.gear == 150.0));

    let mb = multibody(&world, &robot);
    assert_eq!(mb.ndofs(), 14, "6 root DoFs + 8 hinges");
    let mut dofs: Vec<usize> = robot.joints.iter().map(|j| j.dof).collect();
    dofs.sort();
    assert_eq!(dofs, (6..14).collect::<Vec<_>>());

    let (d30, d70) = (30f32.to_radians(), 70f32.to_radians());
    let expected = [
        [-d30, d30],
        [d30, d70],
        [-d30, d30],
        [-d70, -d30],
        [-d30, d30],
        [-d70, -d30],
        [-d30, d30],
        [d30, d70],
    ];
    for (joint, limits) in robot.joints.iter().zip(expected) {
        assert_eq!(joint.kind, JointKind::Revolute);
        let [lo, hi] = joint.limits.expect("limited");
        assert!(
            close(lo, limits[0], 1e-6) && close(hi, limits[1], 1e-6),
            "{}",
            joint.name
        );
        assert_eq!((joint.damping, joint.armature), (1.0, 1.0));
    }
    // Rapier's own per-DoF vectors: the root free, every hinge 1 (not the 0.1 default).
    let expected: Vec<f32> = (0..14).map(|i| if i < 6 { 0.0 } else { 1.0 }).collect();
    assert_eq!(mb.damping().as_slice(), expected.as_slice());
    assert_eq!(mb.armature().as_slice(), expected.as_slice());
    assert!(!mb.self_contacts_enabled());
    for joint in &robot.joints {
        let (mb, id) = world.multibody_joints.get(joint.handle).unwrap();
        assert!(!mb.link(id).unwrap().joint.data.contacts_enabled());
    }
}

/// World-frame centres of the two caps of each capsule on a link's body, from
/// the body pose (colliders themselves only follow a teleport at the next step).
fn capsule_ends(world: &PhysicsWorld, robot: &RobotHandles, link: &str) -> Vec<[Vector; 2]> {
    let body = robot.body(link).unwrap();
    let body_pose = *world.bodies[body.handle].position();
    body.colliders
        .iter()
        .filter_map(|&h| {
            let collider = &world.colliders[h];
            let capsule = collider.shape().as_capsule()?;
            assert!(close(capsule.radius, 0.08, 1e-6));
            let pose = body_pose * *collider.position_wrt_parent().unwrap();
            Some([pose * capsule.segment.a, pose * capsule.segment.b])
        })
        .collect()
}

/// The cap centre of a shin farther from the torso centre: the foot.
fn foot(world: &PhysicsWorld, robot: &RobotHandles, leg: usize) -> Vector {
    let torso = world.bodies[robot.root].translation();
    let [a, b] = capsule_ends(world, robot, ant::SHINS[leg])[0];
    (if (a - torso).length() > (b - torso).length() {
        a
    } else {
        b
    }) - torso
}

#[test]
fn ant_geometry_at_rest_is_mujocos() {
    let (world, robot) = ant_world();
    let torso = robot.body(ant::TORSO).unwrap();
    assert_eq!(
        torso.colliders.len(),
        5,
        "sphere + four welded aux capsules"
    );
    let ball = world.colliders[torso.colliders[0]]
        .shape()
        .as_ball()
        .unwrap();
    assert_eq!(ball.radius, 0.25);
    let centre = Vector::new(0.0, 0.0, 0.75);
    for (i, &(sx, sy)) in LEG_SIGNS.iter().enumerate() {
        // aux capsule (0,0,0) → (0.2 sx, 0.2 sy, 0) on the torso.
        let [a, b] = capsule_ends(&world, &robot, ant::TORSO)[i];
        let (near, far) = if a.length_squared() < b.length_squared() {
            (a, b)
        } else {
            (b, a)
        };
        assert_vec_close(near, centre, 1e-6, "aux start");
        assert_vec_close(
            far,
            centre + Vector::new(0.2 * sx, 0.2 * sy, 0.0),
            1e-6,
            "aux end",
        );
        assert_vec_close(
            foot(&world, &robot, i),
            Vector::new(0.8 * sx, 0.8 * sy, 0.0),
            1e-6,
            "foot",
        );
    }
}

#[test]
fn positive_ankle_1_bends_shin_1_down() {
    let (mut world, robot) = ant_world();
    let mut q = [0.0; 8];
    q[1] = FRAC_PI_6; // ankle_1 = +30°
    hold_at(&mut world, &robot, &q);
    // Shin 1 (0.565685 long) turns 30° about (−1, 1, 0)/√2 from the ankle at (0.4, 0.4, 0).
    let run = 0.4 * 2f32.sqrt() * FRAC_PI_6.cos() * FRAC_1_SQRT_2;
    let drop = 0.4 * 2f32.sqrt() * FRAC_PI_6.sin();
    let expected = Vector::new(0.4 + run, 0.4 + run, -drop);
    assert_vec_close(foot(&world, &robot, 0), expected, 1e-5, "foot 1");
    assert!(expected.z < -0.28);
    // The other feet have not moved.
    assert_vec_close(
        foot(&world, &robot, 1),
        Vector::new(-0.8, 0.8, 0.0),
        1e-5,
        "foot 2",
    );
    let mut read = [0.0; 8];
    robot.joint_positions(&world.multibody_joints, &mut read);
    assert!(close(read[1], FRAC_PI_6, 1e-6));
}

#[test]
fn set_state_round_trips_and_the_next_step_starts_from_it() {
    let (mut world, robot) = ant_world();
    let q = [0.2, 0.9, -0.3, -1.0, 0.1, -0.8, -0.4, 0.7];
    let qd = [0.5, -1.0, 0.25, 0.75, -0.5, 1.0, 0.3, -0.2];
    let root_pose = Pose::from_parts(
        Vector::new(1.0, -2.0, 0.6),
        Rotation::from_axis_angle(Vector::new(0.3, -0.2, 1.0).normalize(), 0.7),
    );
    let (linvel, angvel) = (Vector::new(0.4, 0.1, -0.2), Vector::new(0.2, -0.3, 0.5));
    robot.set_state(
        &mut world.bodies,
        &mut world.multibody_joints,
        root_pose,
        linvel,
        angvel,
        &q,
        &qd,
    );

    let (mut q_read, mut qd_read) = ([0.0; 8], [0.0; 8]);
    robot.joint_positions(&world.multibody_joints, &mut q_read);
    robot.joint_velocities(&world.multibody_joints, &mut qd_read);
    for k in 0..8 {
        assert!((q_read[k] - q[k]).abs() < 1e-6, "q[{k}]");
        assert!((qd_read[k] - qd[k]).abs() < 1e-6, "qd[{k}]");
    }
    let torso = &world.bodies[robot.root];
    assert_vec_close(
        torso.translation(),
        root_pose.translation,
        1e-6,
        "root position",
    );
    assert!(torso.rotation().angle_between(root_pose.rotation) < 1e-5);
    assert_vec_close(torso.linvel(), linvel, 1e-6, "root linvel");
    assert_vec_close(torso.angvel(), angvel, 1e-6, "root angvel");

    // Shin 1 spins with the torso plus the hip and ankle rates about their world axes.
    let hip = &robot.joints[0];
    let ankle = &robot.joints[1];
    let hip_axis = *world.bodies[hip.parent_body].rotation() * hip.axis_parent;
    let ankle_axis = *world.bodies[ankle.parent_body].rotation() * ankle.axis_parent;
    let shin = &world.bodies[ankle.child_body];
    assert_vec_close(
        shin.angvel(),
        angvel + hip_axis * qd[0] + ankle_axis * qd[1],
        1e-5,
        "shin angvel",
    );

    // A short step moves every coordinate by its rate.
    let dt = 1e-3;
    world.integration_parameters.dt = dt;
    world.step();
    robot.joint_positions(&world.multibody_joints, &mut q_read);
    for k in 0..8 {
        assert!(
            (q_read[k] - (q[k] + qd[k] * dt)).abs() < 2e-5,
            "q[{k}] after a step"
        );
    }
    assert_vec_close(
        world.bodies[robot.root].translation(),
        root_pose.translation + linvel * dt,
        2e-5,
        "root after a step",
    );
}

#[test]
fn hip_torque_gives_the_joint_space_acceleration() {
    let (mut world, robot) = ant_world();
    // Ankles mid-range, so that no limit acts.
    let mut q = [0.0; 8];
    for (k, joint) in robot.joints.iter().enumerate() {
        if let (JointKind::Revolute, Some([lo, hi])) = (joint.kind, joint.limits) {
            if joint.name.starts_with("ankle") {
                q[k] = 0.5 * (lo + hi);
            }
        }
    }
    hold_at(&mut world, &robot, &q);
    let mut u = [0.0; 8];
    u[2] = 1.0; // action 2 is hip_1
    robot.apply_joint_torques(&mut world.bodies, &u);
    world.step();

    let hip = &robot.joints[0];
    let mut qd = [0.0; 8];
    robot.joint_velocities(&world.multibody_joints, &mut qd);
    let measured = qd[0] / world.integration_parameters.dt;

    // Against Rapier's own augmented mass (with damping·dt): (M⁻¹τ) at the hip.
    let mb = multibody(&world, &robot);
    let mut tau = nalgebra::DVector::<f32>::zeros(mb.ndofs());
    tau[hip.dof] = 150.0;
    let expected = mb.inv_augmented_mass().solve(&tau).expect("invertible")[hip.dof];
    assert!(
        close(measured, expected, 0.01),
        "measured {measured}, M⁻¹τ {expected}"
    );
    // The reaction spins the torso the other way about z.
    assert!(world.bodies[robot.root].angvel().z < 0.0);
}

#[test]
fn joint_space_mass_matrix_diagonal_matches_mujoco_at_qpos0() {
    // MuJoCo's compiled ant at qpos0: the torso at rest, every hinge at 0.
    // The ankles' 0 is outside their limits; without the limits nothing moves them during
    // the step that assembles the mass matrix (no gravity, no velocity).
    let mut model = ant::model().expect("ant model");
    model.joints.iter_mut().for_each(|j| j.limits = None);
    let (mut world, robot) = world_with(&model, &ant::insert_options());
    hold_at(&mut world, &robot, &[0.0; 8]);
    // The step assembles the augmented mass M + dt·damping at the pose it starts from.
    world.step();
    let mb = multibody(&world, &robot);
    let inverse = mb.inv_augmented_mass().try_inverse().expect("invertible");
    let mass = inverse.try_inverse().expect("invertible");
    // Damping enters at the solver's substep (dt / solver iterations).
    let ip = &world.integration_parameters;
    let dt = ip.dt / ip.num_solver_iterations as f32;
    let diag = |dof: usize| mass[(dof, dof)] - mb.damping()[dof] * dt;
    for (dof, expected) in [0.91088, 0.91088, 0.91088, 0.12969, 0.12969, 0.24942]
        .into_iter()
        .enumerate()
    {
        assert!(
            close(diag(dof), expected, 1e-3),
            "root DoF {dof}: {}",
            diag(dof)
        );
    }
    for joint in &robot.joints {
        let expected = if joint.name.starts_with("hip") {
            1.02566
        } else {
            1.00808
        };
        let d = diag(joint.dof);
        assert!(close(d, expected, 1e-4), "{}: {d}", joint.name);
    }
}

/// A fixed base with a prismatic slider (x) carrying a continuous arm (y).
const SLIDER_ARM: &str = r#"<robot name="slider_arm">
  <link name="base"/>
  <link name="slider">
    <inertial><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
    <collision><geometry><box size="0.2 0.2 0.2"/></geometry></collision>
  </link>
  <link name="arm">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
    <collision><origin xyz="0.5 0 0" rpy="0 1.5707963268 0"/><geometry><cylinder radius="0.05" length="1"/></geometry></collision>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="base"/><child link="slider"/>
    <axis xyz="2 0 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <joint name="swing" type="continuous">
    <origin xyz="0 0 0.1"/>
    <parent link="slider"/><child link="arm"/>
    <axis xyz="0 1 0"/>
    <limit effort="2" velocity="1"/>
  </joint>
</robot>"#;

#[test]
fn fixed_base_prismatic_and_continuous_joints() {
    let model = RobotModel::from_urdf_str(SLIDER_ARM, "slider_arm.urdf", None).unwrap();
    let options = InsertOptions {
        fixed_base: true,
        self_contacts: true,
        ..InsertOptions::default()
    };
    let (mut world, robot) = world_with(&model, &options);
    let mb = multibody(&world, &robot);
    assert_eq!(mb.ndofs(), 2, "a fixed base has no root DoFs");
    assert!(mb.self_contacts_enabled());
    assert_eq!(
        robot
            .joints
            .iter()
            .map(|j| (j.kind, j.dof))
            .collect::<Vec<_>>(),
        [(JointKind::Prismatic, 0), (JointKind::Continuous, 1)]
    );
    assert_eq!(robot.joints[0].axis_parent, Vector::X, "axis normalized");
    assert_eq!(robot.joints[0].limits, Some([-1.0, 1.0]));
    assert_eq!(robot.joints[1].limits, None);
    // No sidecar: zero armature, every movable joint actuated in file order.
    assert_eq!(mb.armature().as_slice(), [0.0, 0.0]);
    assert_eq!(
        robot
            .actuators
            .iter()
            .map(|a| (a.joint, a.gear))
            .collect::<Vec<_>>(),
        [(0, 10.0), (1, 2.0)]
    );
    // The cylinder (along URDF z) turned onto x by its origin: the arm tip is at x = 1.
    let arm = robot.body("arm").unwrap();
    let aabb = world.colliders[arm.colliders[0]].compute_aabb();
    assert!(close(aabb.maxs.x, 1.0, 1e-5) && close(aabb.maxs.z, 0.15, 1e-5));

    robot.set_state(
        &mut world.bodies,
        &mut world.multibody_joints,
        Pose::IDENTITY,
        Vector::ZERO,
        Vector::ZERO,
        &[0.25, 0.5],
        &[0.0, 0.0],
    );
    let mut q = [0.0; 2];
    robot.joint_positions(&world.multibody_joints, &mut q);
    assert_eq!(q, [0.25, 0.5]);
    assert_vec_close(
        world.bodies[robot.body("slider").unwrap().handle].translation(),
        Vector::new(0.25, 0.0, 0.0),
        1e-6,
        "slider moved along +x",
    );
    robot.set_state(
        &mut world.bodies,
        &mut world.multibody_joints,
        Pose::IDENTITY,
        Vector::ZERO,
        Vector::ZERO,
        &[0.0, 0.0],
        &[0.0, 0.0],
    );

    // u = 1 on the slide: 10 N on slider + arm (2.5 kg; the arm's swing does not
    // couple at q = 0) gives 4 m/s².
    robot.apply_joint_torques(&mut world.bodies, &[1.0, 0.0]);
    world.step();
    let mut qd = [0.0; 2];
    robot.joint_velocities(&world.multibody_joints, &mut qd);
    let dt = world.integration_parameters.dt;
    assert!(
        close(qd[0] / dt, 4.0, 0.03),
        "slide acceleration {}",
        qd[0] / dt
    );
    assert!(qd[1].abs() < 1e-3);
    for body in &robot.bodies {
        world.bodies[body.handle].reset_forces(false);
        world.bodies[body.handle].reset_torques(false);
    }

    // u = 1 on the swing: 2 N·m about the hinge, inertia 0.01 + 0.5 · 0.5² = 0.135.
    robot.set_state(
        &mut world.bodies,
        &mut world.multibody_joints,
        Pose::IDENTITY,
        Vector::ZERO,
        Vector::ZERO,
        &[0.0, 0.0],
        &[0.0, 0.0],
    );
    robot.apply_joint_torques(&mut world.bodies, &[0.0, 1.0]);
    world.step();
    robot.joint_velocities(&world.multibody_joints, &mut qd);
    assert!(
        close(qd[1] / dt, 2.0 / 0.135, 0.03),
        "swing acceleration {}",
        qd[1] / dt
    );
}

#[test]
fn ant_file_sidecar_and_describe() {
    let path = Path::new("robots/ant.urdf");
    let from_file = RobotModel::from_urdf_file(path).unwrap();
    assert_eq!(
        from_file,
        ant::model().unwrap(),
        "the file with its sidecar is the compiled-in ant"
    );
    assert!(from_file.joints.iter().all(|j| j.armature == 1.0));
    assert!((from_file.total_mass() - 0.91088).abs() < 1e-5);

    // Without the sidecar: no armature, actuators in file order.
    let bare = RobotModel::from_urdf_str(ant::URDF, "ant.urdf", None).unwrap();
    assert!(bare.joints.iter().all(|j| j.armature == 0.0));
    assert_eq!(
        bare.actuators.iter().map(|a| a.joint).collect::<Vec<_>>(),
        (0..8).collect::<Vec<_>>()
    );
    let torso = &bare.links[0];
    assert_eq!(
        torso.merged,
        [
            "front_left_leg",
            "front_right_leg",
            "back_leg",
            "right_back_leg"
        ]
    );

    let text = describe(path).unwrap();
    for needle in [
        "robot `ant`",
        "torso",
        "0.483880",
        "merged: front_left_leg",
        "hip_1",
        "revolute",
        "actuators (action order): hip_4, ankle_4, hip_1",
        "DoFs: 14 (6 root + 8 joints)",
        "total mass: 0.910880 kg",
    ] {
        assert!(text.contains(needle), "missing `{needle}` in\n{text}");
    }
}

/// A two-link robot with one joint whose type and links can be varied.
fn two_links(joint_type: &str, parent: &str, collision: &str) -> String {
    format!(
        r#"<robot name="t">
  <link name="base">{collision}</link>
  <link name="tip">
    <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  </link>
  <joint name="j" type="{joint_type}">
    <parent link="{parent}"/><child link="tip"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>"#
    )
}

fn load(text: &str) -> RobotError {
    RobotModel::from_urdf_str(text, "bad.urdf", None).expect_err("should be rejected")
}

#[test]
fn bad_urdf_errors_name_the_file_and_the_culprit() {
    let mesh = r#"<collision><geometry><mesh filename="base.stl"/></geometry></collision>"#;
    let err = load(&two_links("revolute", "base", mesh));
    assert!(
        matches!(&err, RobotError::MeshGeometry { link, .. } if link == "base"),
        "{err}"
    );

    for kind in ["floating", "planar"] {
        let err = load(&two_links(kind, "base", ""));
        assert!(
            matches!(&err, RobotError::UnsupportedJointType { joint, kind: k, .. } if joint == "j" && k == kind),
            "{err}"
        );
        assert!(err.to_string().contains(kind));
    }

    let err = load(&two_links("revolute", "nowhere", ""));
    assert!(
        matches!(&err, RobotError::MissingLink { joint, link, .. } if joint == "j" && link == "nowhere"),
        "{err}"
    );

    let err = load(r#"<robot name="t"><link name="a"></robot>"#);
    assert!(matches!(err, RobotError::Urdf { .. }), "{err}");

    let err = load(&two_links("revolute", "base", "").replace("0 0 1", "0 0 0"));
    assert!(
        matches!(&err, RobotError::InvalidValue { name, field: "axis", .. } if name == "j"),
        "{err}"
    );

    let err = load(r#"<robot name="t"><link name="a"/><link name="b"/></robot>"#);
    assert!(
        matches!(err, RobotError::Topology { .. }),
        "two roots: {err}"
    );

    let cycle = r#"<robot name="t"><link name="r"/><link name="a"/><link name="b"/>
      <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
      <joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint></robot>"#;
    let err = load(cycle);
    assert!(matches!(err, RobotError::Topology { .. }), "cycle: {err}");

    let two_parents = r#"<robot name="t"><link name="a"/><link name="b"/><link name="c"/>
      <joint name="ac" type="fixed"><parent link="a"/><child link="c"/></joint>
      <joint name="bc" type="fixed"><parent link="b"/><child link="c"/></joint></robot>"#;
    let err = load(two_parents);
    assert!(
        matches!(err, RobotError::Topology { .. }),
        "two parents: {err}"
    );
    assert!(err.to_string().contains("`ac` and `bc`"), "{err}");

    let err = load(r#"<robot name="t"><link name="a"/><link name="a"/></robot>"#);
    assert!(
        matches!(&err, RobotError::DuplicateName { element: "link", name, .. } if name == "a"),
        "{err}"
    );

    // A moving link needs a mass.
    let err = load(
        &two_links("revolute", "base", "").replace(r#"<mass value="1"/>"#, r#"<mass value="0"/>"#),
    );
    assert!(
        matches!(&err, RobotError::InvalidValue { name, field: "inertial mass", .. } if name == "tip"),
        "{err}"
    );

    let err = RobotModel::from_urdf_file(Path::new("robots/no_such_robot.urdf")).unwrap_err();
    assert!(matches!(err, RobotError::Io { .. }), "{err}");
    assert!(err.to_string().starts_with("robots/no_such_robot.urdf: "));

    // Every message starts with the file name.
    for text in [two_links("floating", "base", ""), "<robot".to_owned()] {
        assert!(load(&text).to_string().starts_with("bad.urdf: "));
    }
}

#[test]
fn bad_sidecars_are_rejected_with_file_and_key() {
    let err = RobotExtras::from_toml_str("gear = 3\n\n[armature]\nhip_1 = 1.0\n", "ant.toml")
        .unwrap_err();
    assert!(matches!(err, RobotError::Sidecar { .. }), "{err}");
    let message = err.to_string();
    assert!(
        message.starts_with("ant.toml: ") && message.contains("gear"),
        "{message}"
    );

    let extras =
        RobotExtras::from_toml_str("actuators = [\"hip_1\", \"knee\"]", "ant.toml").unwrap();
    let err = RobotModel::from_urdf_str(ant::URDF, "ant.urdf", Some(extras)).unwrap_err();
    assert!(
        matches!(&err, RobotError::UnknownJoint { file, joint, .. } if file == "ant.toml" && joint == "knee"),
        "{err}"
    );
    let extras = RobotExtras::from_toml_str("[armature]\nhip_1 = -1.0", "ant.toml").unwrap();
    let err = RobotModel::from_urdf_str(ant::URDF, "ant.urdf", Some(extras)).unwrap_err();
    assert!(
        matches!(&err, RobotError::InvalidValue { element: "armature", name, .. } if name == "hip_1"),
        "{err}"
    );
    // A fixed joint is no actuator either.
    let extras =
        RobotExtras::from_toml_str("[armature]\ntorso_back_leg = 1.0", "ant.toml").unwrap();
    let err = RobotModel::from_urdf_str(ant::URDF, "ant.urdf", Some(extras)).unwrap_err();
    assert!(matches!(err, RobotError::UnknownJoint { .. }), "{err}");

    // The file loader reads `<stem>.toml` next to the URDF and names it in errors.
    let dir = std::env::temp_dir().join(format!("mphrl-robot-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = dir.join("t.urdf");
    std::fs::write(&urdf, two_links("revolute", "base", "")).unwrap();
    std::fs::write(dir.join("t.toml"), "armature = { j = 0.5 }\nextra = 1\n").unwrap();
    let err = RobotModel::from_urdf_file(&urdf).unwrap_err();
    let sidecar = dir.join("t.toml").display().to_string();
    assert!(err.to_string().starts_with(&sidecar), "{err}");
    std::fs::write(dir.join("t.toml"), "armature = { j = 0.5 }\n").unwrap();
    let model = RobotModel::from_urdf_file(&urdf).unwrap();
    assert_eq!(model.joints[0].armature, 0.5);
    std::fs::remove_dir_all(&dir).unwrap();
}
