//! Robots: URDF files loaded into Rapier as one reduced-coordinate multibody,
//! and the handles that read the joint state, teleport the robot and apply
//! joint torques.
//!
//! A URDF becomes a [`RobotModel`] ([`urdf`]): `fixed` joints are merged, so
//! each remaining link is one rigid body and each movable joint one multibody
//! joint. [`insert`] puts the model into Rapier's sets and returns
//! [`RobotHandles`]. Units are SI (m, kg, s, rad); Rapier's world frame is z up.

pub mod ant;
pub mod stacker;
pub mod urdf;

use std::fmt::Write as _;
use std::path::Path;

use nalgebra::{Isometry3, Rotation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;

pub use urdf::{
    ActuatorModel, Collision, CouplingModel, CouplingSpec, Geometry, Inertial, JointKind,
    JointModel, JointSpring, LinkModel, RobotExtras, RobotModel,
};

/// Everything that can go wrong loading or inserting a robot. Every message
/// starts with the file it concerns.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    /// The file could not be read.
    #[error("{file}: cannot read the file: {error}")]
    Io { file: String, error: std::io::Error },
    /// urdf-rs could not parse the XML or one of its values.
    #[error("{file}: malformed URDF: {message}")]
    Urdf { file: String, message: String },
    /// The sidecar TOML is malformed or has an unknown key.
    #[error("{file}: malformed sidecar: {message}")]
    Sidecar { file: String, message: String },
    /// A collision `<mesh>`: only primitive shapes are simulated.
    #[error(
        "{file}: link `{link}`: <mesh> collision geometry is not supported \
         (expected box, sphere, cylinder or capsule)"
    )]
    MeshGeometry { file: String, link: String },
    /// A joint type other than revolute, continuous, prismatic or fixed.
    #[error(
        "{file}: joint `{joint}`: type `{kind}` is not supported \
         (expected revolute, continuous, prismatic or fixed)"
    )]
    UnsupportedJointType {
        file: String,
        joint: String,
        kind: String,
    },
    /// A joint names a parent or child link that does not exist.
    #[error("{file}: joint `{joint}`: link `{link}` does not exist")]
    MissingLink {
        file: String,
        joint: String,
        link: String,
    },
    /// Two links, or two joints, share a name.
    #[error("{file}: two {element}s are named `{name}`")]
    DuplicateName {
        file: String,
        element: &'static str,
        name: String,
    },
    /// The links and joints do not form one tree.
    #[error("{file}: {problem}")]
    Topology { file: String, problem: String },
    /// A value out of its range.
    #[error("{file}: {element} `{name}`: {field}: expected {expected}")]
    InvalidValue {
        file: String,
        element: &'static str,
        name: String,
        field: &'static str,
        expected: String,
    },
    /// The sidecar names a joint that the URDF has not (or that is fixed).
    #[error("{file}: {field}: no movable joint named `{joint}` in {urdf}")]
    UnknownJoint {
        file: String,
        field: String,
        joint: String,
        urdf: String,
    },
}

/// How [`insert`] places a robot and sets up its contacts.
///
/// `Default` is the ant's setting (MuJoCo ant.xml): free root at the world
/// origin, friction 1 combined with `Max`, every collision group, no contact
/// skin, no contact between any two links of the robot.
#[derive(Debug, Clone, Copy)]
pub struct InsertOptions {
    /// World pose of the root link frame.
    pub root_pose: Pose,
    /// Weld the root link to the world (a fixed rigid body), as for arms.
    pub fixed_base: bool,
    /// Friction coefficient of every robot collider.
    pub friction: f32,
    /// How a robot collider's friction combines with the other collider's.
    pub friction_combine_rule: CoefficientCombineRule,
    /// Collision groups of every robot collider.
    pub collision_groups: InteractionGroups,
    /// Contact skin (m) of every robot collider (Rapier's analogue of MuJoCo's margin).
    pub contact_skin: f32,
    /// `false`: no contact between any two links of the robot (the ant, MuJoCo
    /// contype/conaffinity). `true`: contacts between all link pairs except a
    /// joint's parent and child (the stacker arm).
    pub self_contacts: bool,
}

impl Default for InsertOptions {
    fn default() -> Self {
        Self {
            root_pose: Pose::IDENTITY,
            fixed_base: false,
            friction: 1.0,
            friction_combine_rule: CoefficientCombineRule::Max,
            collision_groups: InteractionGroups::all(),
            contact_skin: 0.0,
            self_contacts: false,
        }
    }
}

/// The Rapier handles of an inserted robot.
#[derive(Debug, Clone)]
pub struct RobotHandles {
    /// The root link's rigid body.
    pub root: RigidBodyHandle,
    /// One rigid body per (merged) link, in [`RobotModel::links`] order (root first).
    pub bodies: Vec<RobotBody>,
    /// The movable joints, in URDF order (for the ant: MuJoCo's qpos order).
    pub joints: Vec<RobotJoint>,
    /// The actuators, in action-vector order.
    pub actuators: Vec<Actuator>,
}

/// One rigid body of a robot.
#[derive(Debug, Clone)]
pub struct RobotBody {
    /// The URDF link that owns the body frame.
    pub link: String,
    /// Its rigid body; the body frame is the URDF link frame.
    pub handle: RigidBodyHandle,
    /// Its colliders (its own and those of its merged links).
    pub colliders: Vec<ColliderHandle>,
}

/// One movable joint of a robot, as a multibody joint.
#[derive(Debug, Clone)]
pub struct RobotJoint {
    /// The URDF joint name.
    pub name: String,
    /// Its type.
    pub kind: JointKind,
    /// The multibody joint (whose link is the child body).
    pub handle: MultibodyJointHandle,
    /// The parent link's rigid body.
    pub parent_body: RigidBodyHandle,
    /// The child link's rigid body.
    pub child_body: RigidBodyHandle,
    /// Unit joint axis in the parent body's frame.
    pub axis_parent: Vector,
    /// Index of the joint's DoF in the multibody's generalized coordinates and
    /// velocities (after the root's 6 free DoFs, if any).
    pub dof: usize,
    /// Position limits `[lower, upper]` (rad or m); `None` if unlimited.
    pub limits: Option<[f32; 2]>,
    /// Viscous damping on the DoF [N·m·s/rad or N·s/m].
    pub damping: f32,
    /// Dry friction on the DoF [N·m or N].
    pub friction: f32,
    /// Armature on the DoF [kg·m² or kg].
    pub armature: f32,
}

/// One actuator: the joint `joints[joint]` driven by `gear × clip(u, −1, 1)`.
#[derive(Debug, Clone, Copy)]
pub struct Actuator {
    /// Index into [`RobotHandles::joints`].
    pub joint: usize,
    /// N·m (or N) per unit of action.
    pub gear: f32,
}

/// Inserts `model` into Rapier's sets as one multibody (or a lone rigid body if
/// it has no movable joint), with every joint at coordinate 0.
///
/// Bodies get their mass properties from the URDF inertials (colliders have
/// density 0); colliders get `options`' friction, combine rule, groups and
/// skin, and restitution 0. Joint damping, friction and armature are written
/// into the multibody's per-DoF vectors, replacing Rapier's default angular
/// damping of 0.1; the root's free DoFs get 0.
pub fn insert(
    model: &RobotModel,
    bodies: &mut RigidBodySet,
    colliders: &mut ColliderSet,
    multibody_joints: &mut MultibodyJointSet,
    options: &InsertOptions,
) -> Result<RobotHandles, RobotError> {
    let root_link = &model.links[0];
    if !options.fixed_base && root_link.inertial.mass <= 0.0 {
        return Err(RobotError::InvalidValue {
            file: model.source.clone(),
            element: "link",
            name: root_link.name.clone(),
            field: "inertial mass",
            expected: "a positive mass for a free-floating root (or insert with a fixed base)"
                .to_owned(),
        });
    }

    let mut poses: Vec<Pose> = Vec::with_capacity(model.links.len());
    let mut robot_bodies = Vec::with_capacity(model.links.len());
    for (i, link) in model.links.iter().enumerate() {
        // Links are in tree order, so the parent's pose is known.
        let pose = match link.parent_joint {
            None => options.root_pose,
            Some(j) => {
                let joint = &model.joints[j];
                poses[joint.parent] * to_pose(&joint.origin)
            }
        };
        poses.push(pose);
        let mut builder = if i == 0 && options.fixed_base {
            RigidBodyBuilder::fixed()
        } else {
            RigidBodyBuilder::dynamic()
        }
        .pose(pose);
        if link.inertial.mass > 0.0 {
            builder = builder.additional_mass_properties(mass_properties(&link.inertial));
        }
        let handle = bodies.insert(builder);
        let body_colliders = link
            .collisions
            .iter()
            .map(|collision| {
                let (shape, shape_pose) = collider_shape(&collision.geometry);
                let collider = shape
                    .position(to_pose(&collision.origin) * shape_pose)
                    .density(0.0)
                    .friction(options.friction)
                    .friction_combine_rule(options.friction_combine_rule)
                    .restitution(0.0)
                    .collision_groups(options.collision_groups)
                    .contact_skin(options.contact_skin);
                colliders.insert_with_parent(collider, handle, bodies)
            })
            .collect();
        // Mass properties are otherwise only refreshed at the next step.
        bodies[handle].recompute_mass_properties_from_colliders(colliders);
        robot_bodies.push(RobotBody {
            link: link.name.clone(),
            handle,
            colliders: body_colliders,
        });
    }

    let mut joints = Vec::with_capacity(model.joints.len());
    for joint in &model.joints {
        let parent_body = robot_bodies[joint.parent].handle;
        let child_body = robot_bodies[joint.child].handle;
        let origin = to_pose(&joint.origin);
        let axis_parent = (origin.rotation * to_vector(&joint.axis)).normalize();
        let limits = joint.limits.map(|[lo, hi]| [lo as f32, hi as f32]);
        let mut data: GenericJoint = match joint.kind {
            JointKind::Revolute | JointKind::Continuous => {
                let mut b = RevoluteJointBuilder::new(axis_parent)
                    .local_anchor1(origin.translation)
                    .contacts_enabled(false);
                if let Some(limits) = limits {
                    b = b.limits(limits);
                }
                b.build().into()
            }
            JointKind::Prismatic => {
                let mut b = PrismaticJointBuilder::new(axis_parent)
                    .local_anchor1(origin.translation)
                    .contacts_enabled(false);
                if let Some(limits) = limits {
                    b = b.limits(limits);
                }
                b.build().into()
            }
        };
        // The child's joint frame is chosen so that at coordinate 0 the child
        // body frame is the URDF link frame: frame1 · frame2⁻¹ = origin.
        data.local_frame2 = origin.inverse() * data.local_frame1;
        let handle = multibody_joints
            .insert(parent_body, child_body, data, true)
            .expect("a tree joint always fits a multibody");
        joints.push(RobotJoint {
            name: joint.name.clone(),
            kind: joint.kind,
            handle,
            parent_body,
            child_body,
            axis_parent,
            dof: 0,
            limits,
            damping: joint.damping as f32,
            friction: joint.friction as f32,
            armature: joint.armature as f32,
        });
    }

    if let Some(first) = joints.first() {
        let link_ids: Vec<usize> = joints
            .iter()
            .map(|j| multibody(multibody_joints, j.handle).1)
            .collect();
        let (mb, _) = multibody_joints
            .get_mut(first.handle)
            .expect("the joint was just inserted");
        // Resolves a fixed root (dropping its 6 DoFs) before DoF indices are read.
        mb.forward_kinematics(bodies, true);
        mb.update_rigid_bodies(bodies, true);
        mb.set_self_contacts_enabled(options.self_contacts);
        mb.damping_mut().fill(0.0);
        for (joint, &id) in joints.iter_mut().zip(&link_ids) {
            joint.dof = mb
                .link(id)
                .expect("link of an inserted joint")
                .assembly_id();
            mb.damping_mut()[joint.dof] = joint.damping;
            mb.armature_mut()[joint.dof] = joint.armature;
            mb.frictions_mut()[joint.dof] = joint.friction;
        }
        let axis = |k: usize| coordinate_index(model.joints[k].kind);
        for (k, &id) in link_ids.iter().enumerate() {
            if let Some(spring) = model.joints[k].spring {
                mb.link_mut(id)
                    .expect("link of an inserted joint")
                    .joint
                    .set_spring(axis(k), spring.stiffness as f32, spring.rest as f32);
            }
        }
        for c in &model.couplings {
            // Joint coordinates start at 0, where the coupling holds with no offset.
            mb.add_dof_coupling(MultibodyDofCoupling {
                link1: link_ids[c.leader],
                dof1: 0,
                axis1: axis(c.leader),
                link2: link_ids[c.follower],
                dof2: 0,
                axis2: axis(c.follower),
                coeff: c.ratio as f32,
                offset: 0.0,
            });
        }
    }

    Ok(RobotHandles {
        root: robot_bodies[0].handle,
        bodies: robot_bodies,
        actuators: model
            .actuators
            .iter()
            .map(|a| Actuator {
                joint: a.joint,
                gear: a.gear as f32,
            })
            .collect(),
        joints,
    })
}

impl RobotHandles {
    /// Index of the joint with this name in [`Self::joints`].
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// The body whose link frame is `link` (merged links have none of their own).
    pub fn body(&self, link: &str) -> Option<&RobotBody> {
        self.bodies.iter().find(|b| b.link == link)
    }
    /// Clamps joint coordinates `q` (one per joint, [`Self::joints`] order) into their
    /// limits; unlimited joints are left as they are.
    pub fn clamp_to_limits(&self, q: &mut [f32]) {
        for (qi, j) in q.iter_mut().zip(&self.joints) {
            if let Some([lo, hi]) = j.limits {
                *qi = qi.clamp(lo, hi);
            }
        }
    }

    /// Writes each joint's coordinate (rad or m) into `out` (one entry per
    /// joint, in [`Self::joints`] order). A revolute angle is the right-handed
    /// rotation of the child about `axis_parent` from the URDF pose.
    pub fn joint_positions(&self, multibody_joints: &MultibodyJointSet, out: &mut [f32]) {
        assert_eq!(out.len(), self.joints.len(), "one output per joint");
        for (joint, out) in self.joints.iter().zip(out) {
            let (mb, id) = multibody(multibody_joints, joint.handle);
            let link = mb.link(id).expect("link of an inserted joint");
            *out = link.joint().coords()[coordinate_index(joint.kind)];
        }
    }

    /// Writes each joint's rate [rad/s or m/s] into `out` (one entry per
    /// joint, in [`Self::joints`] order).
    pub fn joint_velocities(&self, multibody_joints: &MultibodyJointSet, out: &mut [f32]) {
        assert_eq!(out.len(), self.joints.len(), "one output per joint");
        for (joint, out) in self.joints.iter().zip(out) {
            let (mb, _) = multibody(multibody_joints, joint.handle);
            *out = mb.generalized_velocity()[joint.dof];
        }
    }

    /// Teleports the whole robot to a state: root link pose (world), root
    /// velocity (world-frame linear velocity of the root link frame's origin,
    /// world-frame angular velocity), joint coordinates `q` and rates `qd`
    /// (one entry per joint, [`Self::joints`] order). Every link body is moved
    /// by forward kinematics and given the velocity the state implies, so the
    /// next physics step starts exactly from this state. The root velocity is
    /// ignored for a fixed base. As with any Rapier teleport, colliders follow
    /// their bodies at the next step (or collision detection).
    #[allow(clippy::too_many_arguments)]
    pub fn set_state(
        &self,
        bodies: &mut RigidBodySet,
        multibody_joints: &mut MultibodyJointSet,
        root_pose: Pose,
        root_linvel: Vector,
        root_angvel: Vector,
        q: &[f32],
        qd: &[f32],
    ) {
        assert_eq!(q.len(), self.joints.len(), "one coordinate per joint");
        assert_eq!(qd.len(), self.joints.len(), "one rate per joint");
        let root = &mut bodies[self.root];
        root.set_position(root_pose, true);
        // Rapier's body velocity is that of the centre of mass.
        let com_linvel =
            root_linvel + root_angvel.cross(root.center_of_mass() - root_pose.translation);
        let root_dynamic = root.is_dynamic();
        let Some(first) = self.joints.first() else {
            root.set_linvel(com_linvel, true);
            root.set_angvel(root_angvel, true);
            return;
        };

        let mut current = vec![0.0; self.joints.len()];
        self.joint_positions(multibody_joints, &mut current);
        let (mb, _) = multibody_joints
            .get_mut(first.handle)
            .expect("robot handles from another MultibodyJointSet");
        let mut displacement = vec![0.0; mb.ndofs()];
        for ((joint, &target), &now) in self.joints.iter().zip(q).zip(&current) {
            displacement[joint.dof] = target - now;
        }
        mb.apply_displacements(&displacement);
        mb.forward_kinematics(bodies, true);
        mb.update_rigid_bodies(bodies, true);

        let mut velocity = mb.generalized_velocity_mut();
        velocity.fill(0.0);
        if root_dynamic {
            for k in 0..3 {
                velocity[k] = com_linvel[k];
                velocity[3 + k] = root_angvel[k];
            }
        }
        for (joint, &rate) in self.joints.iter().zip(qd) {
            velocity[joint.dof] = rate;
        }
        for link in mb.links() {
            let v = mb.body_jacobian(link.link_id()) * mb.generalized_velocity();
            let body = &mut bodies[link.rigid_body_handle()];
            body.set_linvel(Vector::new(v[0], v[1], v[2]), true);
            body.set_angvel(Vector::new(v[3], v[4], v[5]), true);
            body.wake_up(true);
        }
    }

    /// Adds each actuator's effort `gear × clip(u[k], −1, 1)` for `u` in action
    /// order: a revolute joint gets the torque pair +τ·axis on the child body
    /// and −τ·axis on the parent (axis = parent rotation × `axis_parent`), a
    /// prismatic joint the force pair +f·axis on the child's centre of mass and
    /// −f·axis on the parent at that same point. Both are pure generalized
    /// forces on the joint's DoF.
    ///
    /// Rapier keeps user forces and torques until `reset_forces` /
    /// `reset_torques`: the caller resets them on every robot body after each
    /// physics step, then applies the next torques.
    pub fn apply_joint_torques(&self, bodies: &mut RigidBodySet, u: &[f32]) {
        assert_eq!(u.len(), self.actuators.len(), "one action per actuator");
        for (actuator, &action) in self.actuators.iter().zip(u) {
            let joint = &self.joints[actuator.joint];
            let effort = actuator.gear * action.clamp(-1.0, 1.0);
            let axis = *bodies[joint.parent_body].rotation() * joint.axis_parent * effort;
            match joint.kind {
                JointKind::Revolute | JointKind::Continuous => {
                    bodies[joint.child_body].add_torque(axis, true);
                    bodies[joint.parent_body].add_torque(-axis, true);
                }
                JointKind::Prismatic => {
                    let at = bodies[joint.child_body].center_of_mass();
                    bodies[joint.child_body].add_force(axis, true);
                    bodies[joint.parent_body].add_force_at_point(-axis, at, true);
                }
            }
        }
    }

    /// Total mass of the robot's bodies (kg).
    pub fn total_mass(&self, bodies: &RigidBodySet) -> f32 {
        self.bodies.iter().map(|b| bodies[b.handle].mass()).sum()
    }
}

/// Loads a URDF file (and its sidecar), inserts it into empty sets and returns
/// a table of its links, joints, DoFs and total mass, with the values as Rapier
/// holds them. A root without mass is inserted as a fixed base.
pub fn describe(path: &Path) -> Result<String, RobotError> {
    let model = RobotModel::from_urdf_file(path)?;
    let mut bodies = RigidBodySet::new();
    let mut colliders = ColliderSet::new();
    let mut multibody_joints = MultibodyJointSet::new();
    let options = InsertOptions {
        fixed_base: model.links[0].inertial.mass <= 0.0,
        ..InsertOptions::default()
    };
    let robot = insert(
        &model,
        &mut bodies,
        &mut colliders,
        &mut multibody_joints,
        &options,
    )?;

    let mut s = String::new();
    let base = if options.fixed_base {
        "fixed base"
    } else {
        "free-floating root"
    };
    let _ = writeln!(s, "robot `{}` ({}), {base}", model.name, model.source);
    let _ = writeln!(
        s,
        "\nlinks: mass [kg], COM [m] and principal inertia [kg·m²] in the link frame"
    );
    let w = robot.bodies.iter().map(|b| b.link.len()).max().unwrap_or(0);
    for (body, link) in robot.bodies.iter().zip(&model.links) {
        let props = &bodies[body.handle].mass_properties().local_mprops;
        let (c, i) = (props.local_com, props.principal_inertia());
        let _ = write!(
            s,
            "  {:w$}  {:9.6}  com ({:8.5}, {:8.5}, {:8.5})  inertia ({:.6e}, {:.6e}, {:.6e})",
            body.link,
            props.mass(),
            c.x,
            c.y,
            c.z,
            i.x,
            i.y,
            i.z
        );
        if !link.merged.is_empty() {
            let _ = write!(s, "  merged: {}", link.merged.join(", "));
        }
        s.push('\n');
    }

    let _ = writeln!(
        s,
        "\njoints: axis in the parent frame, limits [rad or m], damping, armature, gear"
    );
    let w = robot.joints.iter().map(|j| j.name.len()).max().unwrap_or(0);
    for (k, joint) in robot.joints.iter().enumerate() {
        let parent = &robot.bodies[model.joints[k].parent].link;
        let child = &robot.bodies[model.joints[k].child].link;
        let a = joint.axis_parent;
        let limits = joint
            .limits
            .map_or("none".to_owned(), |[lo, hi]| format!("[{lo:.6}, {hi:.6}]"));
        let gear = robot
            .actuators
            .iter()
            .find(|act| act.joint == k)
            .map_or("-".to_owned(), |act| format!("{}", act.gear));
        let _ = writeln!(
            s,
            "  {:w$}  {:10}  {parent} -> {child}  axis ({:.4}, {:.4}, {:.4})  limits {limits}  \
             damping {}  armature {}  gear {gear}",
            joint.name,
            joint.kind.as_str(),
            a.x,
            a.y,
            a.z,
            joint.damping,
            joint.armature
        );
    }
    let order: Vec<&str> = robot
        .actuators
        .iter()
        .map(|a| robot.joints[a.joint].name.as_str())
        .collect();
    let _ = writeln!(s, "\nactuators (action order): {}", order.join(", "));
    for c in &model.couplings {
        let name = |k: usize| model.joints[k].name.as_str();
        let _ = writeln!(
            s,
            "coupling: {} = {} × {}",
            name(c.follower),
            c.ratio,
            name(c.leader)
        );
    }
    for joint in &model.joints {
        if let Some(spring) = joint.spring {
            let _ = writeln!(
                s,
                "spring: {} stiffness {} toward {}",
                joint.name, spring.stiffness, spring.rest
            );
        }
    }
    let root_dofs = if options.fixed_base { 0 } else { 6 };
    let ndofs = robot.joints.first().map_or(root_dofs, |j| {
        multibody(&multibody_joints, j.handle).0.ndofs()
    });
    let _ = writeln!(
        s,
        "DoFs: {ndofs} ({root_dofs} root + {} joints)",
        robot.joints.len()
    );
    let _ = writeln!(s, "total mass: {:.6} kg", robot.total_mass(&bodies));
    Ok(s)
}

/// The multibody holding a joint, and the joint's link id in it.
fn multibody(
    multibody_joints: &MultibodyJointSet,
    handle: MultibodyJointHandle,
) -> (&Multibody, usize) {
    multibody_joints
        .get(handle)
        .expect("robot handles from another MultibodyJointSet")
}

/// Where a joint's free DoF sits in Rapier's 6-entry joint coordinates
/// (linear x, y, z, then angular x, y, z of the joint frame).
fn coordinate_index(kind: JointKind) -> usize {
    match kind {
        JointKind::Revolute | JointKind::Continuous => 3,
        JointKind::Prismatic => 0,
    }
}

/// Rapier's shape for a URDF geometry, and the shape's pose in the URDF shape
/// frame (Rapier's cylinder runs along y, URDF's along z).
fn collider_shape(geometry: &Geometry) -> (ColliderBuilder, Pose) {
    let f = |x: f64| x as f32;
    match *geometry {
        Geometry::Box { size } => (
            ColliderBuilder::cuboid(f(size.x / 2.0), f(size.y / 2.0), f(size.z / 2.0)),
            Pose::IDENTITY,
        ),
        Geometry::Sphere { radius } => (ColliderBuilder::ball(f(radius)), Pose::IDENTITY),
        Geometry::Cylinder { radius, length } => (
            ColliderBuilder::cylinder(f(length / 2.0), f(radius)),
            Pose::from_rotation(Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2)),
        ),
        Geometry::Capsule { radius, length } => (
            ColliderBuilder::capsule_z(f(length / 2.0), f(radius)),
            Pose::IDENTITY,
        ),
    }
}

/// Rapier mass properties from a URDF inertial (principal axes found in f64).
fn mass_properties(inertial: &Inertial) -> MassProperties {
    let eigen = inertial.inertia.symmetric_eigen();
    let mut axes = eigen.eigenvectors;
    if axes.determinant() < 0.0 {
        axes.column_mut(2).neg_mut();
    }
    let frame = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(axes));
    let principal = eigen.eigenvalues.map(|e| e.max(0.0));
    MassProperties::with_principal_inertia_frame(
        to_vector(&inertial.com),
        inertial.mass as f32,
        to_vector(&principal),
        to_rotation(&frame),
    )
}

fn to_vector(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x as f32, v.y as f32, v.z as f32)
}

fn to_rotation(q: &UnitQuaternion<f64>) -> Rotation {
    let c = q.coords;
    Rotation::from_xyzw(c.x as f32, c.y as f32, c.z as f32, c.w as f32).normalize()
}

fn to_pose(iso: &Isometry3<f64>) -> Pose {
    Pose::from_parts(
        to_vector(&iso.translation.vector),
        to_rotation(&iso.rotation),
    )
}
