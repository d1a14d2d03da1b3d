//! The URDF loader: a URDF file and its sidecar become a [`RobotModel`], the
//! robot's kinematic tree with every `fixed` joint merged away.
//!
//! The model is pure data in `f64`, exactly as the file says (units m, kg, rad;
//! frames are URDF link frames). [`super::insert`] turns it into Rapier bodies.
//!
//! What is read: per link its `<inertial>` and `<collision>` elements (`<visual>`
//! is ignored); per joint its type, `<origin>`, `<parent>`, `<child>`, `<axis>`,
//! `<limit lower upper effort>` and `<dynamics damping friction>`. What URDF
//! cannot say (armature, actuator order, joint springs, joint couplings) comes from
//! the sidecar, [`RobotExtras`].

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};
use serde::Deserialize;

use super::RobotError;

/// Joint properties that URDF cannot express, read from the sidecar TOML file
/// `<urdf stem>.toml` next to the URDF (schema in `robots/README.md`).
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotExtras {
    /// Where these extras came from (a file name), for error messages.
    #[serde(skip)]
    pub source: String,
    /// Armature (reflected rotor inertia) per movable joint name, in kg·m² for
    /// revolute and continuous joints, kg for prismatic ones. Joints not listed get 0.
    #[serde(default)]
    pub armature: BTreeMap<String, f64>,
    /// Actuator (= action vector) order by joint name. `None`: every movable joint,
    /// in file order.
    #[serde(default)]
    pub actuators: Option<Vec<String>>,
    /// Passive joint springs per movable joint name.
    #[serde(default)]
    pub springs: BTreeMap<String, JointSpring>,
    /// Couplings per follower joint name: the follower's coordinate is held at
    /// `ratio ×` the leader's (MuJoCo's joint or fixed-tendon equality).
    #[serde(default)]
    pub couplings: BTreeMap<String, CouplingSpec>,
}

/// A passive joint spring: generalized force `−stiffness · (q − rest)`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpring {
    /// Stiffness (N·m/rad, or N/m for prismatic joints).
    pub stiffness: f64,
    /// Rest coordinate (rad or m).
    #[serde(default)]
    pub rest: f64,
}

/// A sidecar coupling entry: the follower joint (the table key) moves as `ratio ×` `leader`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CouplingSpec {
    /// The leading joint's name.
    pub leader: String,
    /// Follower coordinate per unit of leader coordinate.
    pub ratio: f64,
}

/// A holonomic coupling between two movable joints: `q[follower] = ratio · q[leader]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CouplingModel {
    /// Index of the leading joint in [`RobotModel::joints`].
    pub leader: usize,
    /// Index of the following joint in [`RobotModel::joints`].
    pub follower: usize,
    /// Follower coordinate per unit of leader coordinate.
    pub ratio: f64,
}

impl RobotExtras {
    /// Parses sidecar TOML text; `source` names it in errors.
    pub fn from_toml_str(text: &str, source: &str) -> Result<Self, RobotError> {
        let mut extras: Self = toml::from_str(text).map_err(|e| RobotError::Sidecar {
            file: source.to_owned(),
            message: e.to_string(),
        })?;
        extras.source = source.to_owned();
        Ok(extras)
    }

    /// Reads and parses a sidecar file.
    pub fn from_file(path: &Path) -> Result<Self, RobotError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|error| RobotError::Io {
            file: file.clone(),
            error,
        })?;
        Self::from_toml_str(&text, &file)
    }

    /// The sidecar path of a URDF file: the same path with the extension `toml`.
    pub fn sidecar_path(urdf: &Path) -> PathBuf {
        urdf.with_extension("toml")
    }
}

/// A robot as a tree of rigid bodies joined by movable joints.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotModel {
    /// The `<robot name>`.
    pub name: String,
    /// The file (or other source) the model came from, for error messages.
    pub source: String,
    /// The rigid bodies, depth-first from the root (`links[0]`), children in
    /// the file order of their joints; a parent always precedes its children.
    pub links: Vec<LinkModel>,
    /// The movable joints, in file order (for the ant: MuJoCo's qpos order).
    pub joints: Vec<JointModel>,
    /// The actuators, in action-vector order.
    pub actuators: Vec<ActuatorModel>,
    /// Joint couplings from the sidecar.
    pub couplings: Vec<CouplingModel>,
}

/// One rigid body: a URDF link with the links welded to it by `fixed` joints.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkModel {
    /// The URDF link that owns the body frame.
    pub name: String,
    /// The links merged into this one by `fixed` joints (depth-first order).
    pub merged: Vec<String>,
    /// Index into [`RobotModel::joints`] of the joint from the parent body; `None` for the root.
    pub parent_joint: Option<usize>,
    /// Combined mass properties of the link and its merged links, in the link frame.
    pub inertial: Inertial,
    /// Collision shapes of the link and its merged links, posed in the link frame.
    pub collisions: Vec<Collision>,
}

/// Mass properties of a body, in its link frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertial {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass (m), in the link frame.
    pub com: Vector3<f64>,
    /// Inertia tensor (kg·m²) about the centre of mass, in link-frame axes.
    pub inertia: Matrix3<f64>,
}

/// A collision shape posed in its body's link frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Collision {
    /// Shape frame in the link frame.
    pub origin: Isometry3<f64>,
    /// The shape, in its own frame.
    pub geometry: Geometry,
}

/// A URDF collision geometry, centred on its frame's origin (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Geometry {
    /// Full edge lengths along x, y, z.
    Box { size: Vector3<f64> },
    /// A ball.
    Sphere { radius: f64 },
    /// A cylinder along local z; `length` is its full height.
    Cylinder { radius: f64, length: f64 },
    /// A capsule along local z (urdf-rs extension); `length` is the cylindrical
    /// part between the two cap centres.
    Capsule { radius: f64, length: f64 },
}

/// The movable joint types.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// A hinge with limits; coordinate in rad.
    Revolute,
    /// A hinge without limits; coordinate in rad.
    Continuous,
    /// A slider; coordinate in m.
    Prismatic,
}

impl JointKind {
    /// The URDF spelling of the type.
    pub fn as_str(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
        }
    }
}

/// One movable joint between two bodies.
#[derive(Debug, Clone, PartialEq)]
pub struct JointModel {
    /// The `<joint name>`.
    pub name: String,
    /// Its type.
    pub kind: JointKind,
    /// Index of the parent body in [`RobotModel::links`].
    pub parent: usize,
    /// Index of the child body in [`RobotModel::links`].
    pub child: usize,
    /// The child link frame in the parent body's link frame at coordinate 0
    /// (the URDF origin composed with any `fixed` joints above it).
    pub origin: Isometry3<f64>,
    /// Unit joint axis in the child link frame (the URDF joint frame).
    pub axis: Unit<Vector3<f64>>,
    /// Position limits `[lower, upper]` (rad or m); `None` for continuous joints.
    pub limits: Option<[f64; 2]>,
    /// `<limit effort>` [N·m or N]: the actuator gear.
    pub effort: f64,
    /// Viscous damping [N·m·s/rad or N·s/m] from `<dynamics damping>`.
    pub damping: f64,
    /// Dry friction [N·m or N] from `<dynamics friction>` (MuJoCo `frictionloss`).
    pub friction: f64,
    /// Armature [kg·m² or kg] from the sidecar.
    pub armature: f64,
    /// Passive spring from the sidecar; `None`: no spring.
    pub spring: Option<JointSpring>,
}

/// One actuator: a joint driven by `gear × clip(u, −1, 1)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorModel {
    /// Index into [`RobotModel::joints`].
    pub joint: usize,
    /// Gear [N·m or N per unit of action]: the joint's `<limit effort>`.
    pub gear: f64,
}

impl RobotModel {
    /// Loads a URDF file and, when it exists, its sidecar
    /// [`RobotExtras::sidecar_path`] (`robots/ant.urdf` → `robots/ant.toml`).
    pub fn from_urdf_file(path: &Path) -> Result<Self, RobotError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|error| RobotError::Io {
            file: file.clone(),
            error,
        })?;
        let sidecar = RobotExtras::sidecar_path(path);
        let extras = if sidecar.is_file() {
            Some(RobotExtras::from_file(&sidecar)?)
        } else {
            None
        };
        Self::from_urdf_str(&text, &file, extras)
    }

    /// Parses URDF text; `source_name` names it in errors. Without `extras`,
    /// every armature is 0 and every movable joint is an actuator, in file order.
    pub fn from_urdf_str(
        text: &str,
        source_name: &str,
        extras: Option<RobotExtras>,
    ) -> Result<Self, RobotError> {
        let robot = urdf_rs::read_from_string(text).map_err(|e| RobotError::Urdf {
            file: source_name.to_owned(),
            message: e.to_string(),
        })?;
        let mut model = Builder {
            file: source_name,
            robot: &robot,
        }
        .build()?;
        model.apply_extras(extras.unwrap_or_default())?;
        Ok(model)
    }

    /// Total mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.links.iter().map(|l| l.inertial.mass).sum()
    }

    /// Index of the movable joint with this name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    fn apply_extras(&mut self, extras: RobotExtras) -> Result<(), RobotError> {
        let unknown = |field: &str, joint: &str| RobotError::UnknownJoint {
            file: extras.source.clone(),
            field: field.to_owned(),
            joint: joint.to_owned(),
            urdf: self.source.clone(),
        };
        for (name, &value) in &extras.armature {
            let i = self
                .joint_index(name)
                .ok_or_else(|| unknown("armature", name))?;
            if !(value.is_finite() && value >= 0.0) {
                return Err(RobotError::InvalidValue {
                    file: extras.source.clone(),
                    element: "armature",
                    name: name.clone(),
                    field: "value",
                    expected: format!("a finite value >= 0, got {value}"),
                });
            }
            self.joints[i].armature = value;
        }
        let invalid = |element: &'static str, name: &str, field: &'static str, got: f64| {
            RobotError::InvalidValue {
                file: extras.source.clone(),
                element,
                name: name.to_owned(),
                field,
                expected: format!("a finite value >= 0, got {got}"),
            }
        };
        for (name, spring) in &extras.springs {
            let i = self
                .joint_index(name)
                .ok_or_else(|| unknown("springs", name))?;
            if !(spring.stiffness.is_finite() && spring.stiffness >= 0.0) {
                return Err(invalid("springs", name, "stiffness", spring.stiffness));
            }
            if !spring.rest.is_finite() {
                return Err(invalid("springs", name, "rest", spring.rest));
            }
            self.joints[i].spring = Some(*spring);
        }
        self.couplings = Vec::with_capacity(extras.couplings.len());
        for (name, spec) in &extras.couplings {
            let follower = self
                .joint_index(name)
                .ok_or_else(|| unknown("couplings", name))?;
            let leader = self
                .joint_index(&spec.leader)
                .ok_or_else(|| unknown(&format!("couplings.{name}.leader"), &spec.leader))?;
            if leader == follower || !spec.ratio.is_finite() {
                return Err(RobotError::InvalidValue {
                    file: extras.source.clone(),
                    element: "couplings",
                    name: name.clone(),
                    field: "leader, ratio",
                    expected: "another joint as leader and a finite ratio".to_owned(),
                });
            }
            self.couplings.push(CouplingModel {
                leader,
                follower,
                ratio: spec.ratio,
            });
        }
        let order: Vec<usize> = match &extras.actuators {
            None => (0..self.joints.len()).collect(),
            Some(names) => {
                let mut order = Vec::with_capacity(names.len());
                for name in names {
                    let i = self
                        .joint_index(name)
                        .ok_or_else(|| unknown("actuators", name))?;
                    if order.contains(&i) {
                        return Err(RobotError::InvalidValue {
                            file: extras.source.clone(),
                            element: "actuators",
                            name: name.clone(),
                            field: "entry",
                            expected: "each joint at most once".to_owned(),
                        });
                    }
                    order.push(i);
                }
                order
            }
        };
        self.actuators = Vec::with_capacity(order.len());
        for joint in order {
            let j = &self.joints[joint];
            if !j.effort.is_finite() {
                return Err(RobotError::InvalidValue {
                    file: self.source.clone(),
                    element: "joint",
                    name: j.name.clone(),
                    field: "limit effort",
                    expected: "a finite effort: it is the actuator gear".to_owned(),
                });
            }
            self.actuators.push(ActuatorModel {
                joint,
                gear: j.effort,
            });
        }
        Ok(())
    }
}

/// The joint structure of a URDF, by index into its links and joints.
struct Tree {
    root: usize,
    /// Per link: the joint whose child it is.
    parent_joint: Vec<Option<usize>>,
    /// Per link: the joints whose parent it is, in file order.
    children: Vec<Vec<usize>>,
    /// Per joint: (parent link, child link).
    ends: Vec<(usize, usize)>,
    /// Per joint: its movable kind, `None` for `fixed`.
    kinds: Vec<Option<JointKind>>,
}

/// One pass over a parsed URDF: validation, tree order and fixed-joint merging.
struct Builder<'a> {
    file: &'a str,
    robot: &'a urdf_rs::Robot,
}

impl Builder<'_> {
    fn invalid(
        &self,
        element: &'static str,
        name: &str,
        field: &'static str,
        expected: impl Into<String>,
    ) -> RobotError {
        RobotError::InvalidValue {
            file: self.file.to_owned(),
            element,
            name: name.to_owned(),
            field,
            expected: expected.into(),
        }
    }

    fn topology(&self, problem: String) -> RobotError {
        RobotError::Topology {
            file: self.file.to_owned(),
            problem,
        }
    }

    /// Checks names, joint types and links, and that they form one tree.
    fn tree(&self) -> Result<Tree, RobotError> {
        let robot = self.robot;
        let mut link_index = HashMap::new();
        for (i, link) in robot.links.iter().enumerate() {
            if link_index.insert(link.name.as_str(), i).is_some() {
                return Err(self.duplicate("link", &link.name));
            }
        }
        let mut joint_names = HashMap::new();
        let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
        let mut ends = Vec::with_capacity(robot.joints.len());
        let mut kinds = Vec::with_capacity(robot.joints.len());
        for (ji, joint) in robot.joints.iter().enumerate() {
            if joint_names.insert(joint.name.as_str(), ji).is_some() {
                return Err(self.duplicate("joint", &joint.name));
            }
            kinds.push(self.joint_kind(joint)?);
            let find = |link: &str| {
                link_index
                    .get(link)
                    .copied()
                    .ok_or_else(|| RobotError::MissingLink {
                        file: self.file.to_owned(),
                        joint: joint.name.clone(),
                        link: link.to_owned(),
                    })
            };
            let (parent, child) = (find(&joint.parent.link)?, find(&joint.child.link)?);
            if let Some(other) = parent_joint[child] {
                return Err(self.topology(format!(
                    "link `{}` is the child of two joints, `{}` and `{}`",
                    robot.links[child].name, robot.joints[other].name, joint.name
                )));
            }
            parent_joint[child] = Some(ji);
            children[parent].push(ji);
            ends.push((parent, child));
        }

        let roots: Vec<usize> = (0..robot.links.len())
            .filter(|&l| parent_joint[l].is_none())
            .collect();
        let root = match roots.as_slice() {
            [root] => *root,
            [] if robot.links.is_empty() => {
                return Err(self.topology("the robot has no <link>".to_owned()))
            }
            [] => {
                return Err(self.topology(
                    "every link is the child of a joint, so the joints form a cycle".to_owned(),
                ))
            }
            several => {
                let names: Vec<&str> = several
                    .iter()
                    .map(|&l| robot.links[l].name.as_str())
                    .collect();
                return Err(self.topology(format!(
                    "several root links ({}): a robot must be a single tree",
                    names.join(", ")
                )));
            }
        };
        Ok(Tree {
            root,
            parent_joint,
            children,
            ends,
            kinds,
        })
    }

    fn build(&self) -> Result<RobotModel, RobotError> {
        let robot = self.robot;
        let Tree {
            root,
            parent_joint,
            children,
            ends,
            kinds,
        } = self.tree()?;

        // Depth-first from the root: each URDF link gets its body and its pose in
        // that body's frame (identity for a body's own link).
        let mut body_of = vec![usize::MAX; robot.links.len()];
        let mut in_body = vec![Isometry3::identity(); robot.links.len()];
        let mut links: Vec<LinkModel> = Vec::new();
        let mut members: Vec<Vec<usize>> = Vec::new();
        let mut joint_of_body: Vec<Option<usize>> = Vec::new();
        let mut stack = vec![root];
        while let Some(l) = stack.pop() {
            match parent_joint[l] {
                Some(ji) if kinds[ji].is_none() => {
                    let parent = ends[ji].0;
                    body_of[l] = body_of[parent];
                    in_body[l] = in_body[parent]
                        * self.pose("joint", &robot.joints[ji].name, &robot.joints[ji].origin)?;
                    members[body_of[l]].push(l);
                    links[body_of[l]].merged.push(robot.links[l].name.clone());
                }
                joint => {
                    body_of[l] = links.len();
                    links.push(LinkModel {
                        name: robot.links[l].name.clone(),
                        merged: Vec::new(),
                        parent_joint: None,
                        inertial: Inertial {
                            mass: 0.0,
                            com: Vector3::zeros(),
                            inertia: Matrix3::zeros(),
                        },
                        collisions: Vec::new(),
                    });
                    members.push(vec![l]);
                    joint_of_body.push(joint);
                }
            }
            stack.extend(children[l].iter().rev().map(|&ji| ends[ji].1));
        }
        if let Some(l) = (0..robot.links.len()).find(|&l| body_of[l] == usize::MAX) {
            return Err(self.topology(format!(
                "link `{}` is not reachable from the root link `{}`: its joints form a cycle",
                robot.links[l].name, robot.links[root].name
            )));
        }

        for (body, link) in links.iter_mut().enumerate() {
            let mut parts = Vec::with_capacity(members[body].len());
            for &l in &members[body] {
                let urdf_link = &robot.links[l];
                parts.push(self.inertial(urdf_link, &in_body[l])?);
                for collision in &urdf_link.collision {
                    link.collisions.push(Collision {
                        origin: in_body[l]
                            * self.pose("link", &urdf_link.name, &collision.origin)?,
                        geometry: self.geometry(&urdf_link.name, &collision.geometry)?,
                    });
                }
            }
            link.inertial = merge_inertials(&parts);
        }

        let mut joints = Vec::new();
        let mut joint_slot = vec![None; robot.joints.len()];
        for (ji, joint) in robot.joints.iter().enumerate() {
            let Some(kind) = kinds[ji] else {
                continue;
            };
            let (parent, child) = ends[ji];
            joint_slot[ji] = Some(joints.len());
            joints.push(self.joint(
                joint,
                kind,
                body_of[parent],
                body_of[child],
                &in_body[parent],
            )?);
        }
        for (body, link) in links.iter_mut().enumerate() {
            link.parent_joint = joint_of_body[body].and_then(|ji| joint_slot[ji]);
            if link.parent_joint.is_some() && link.inertial.mass <= 0.0 {
                return Err(self.invalid(
                    "link",
                    &link.name,
                    "inertial mass",
                    "a positive mass: the link moves on a joint",
                ));
            }
        }
        Ok(RobotModel {
            name: robot.name.clone(),
            source: self.file.to_owned(),
            links,
            joints,
            actuators: Vec::new(),
            couplings: Vec::new(),
        })
    }

    fn duplicate(&self, element: &'static str, name: &str) -> RobotError {
        RobotError::DuplicateName {
            file: self.file.to_owned(),
            element,
            name: name.to_owned(),
        }
    }

    /// The movable kind of a joint, `None` for `fixed`, an error for the rest.
    fn joint_kind(&self, joint: &urdf_rs::Joint) -> Result<Option<JointKind>, RobotError> {
        use urdf_rs::JointType as T;
        Ok(Some(match joint.joint_type {
            T::Fixed => return Ok(None),
            T::Revolute => JointKind::Revolute,
            T::Continuous => JointKind::Continuous,
            T::Prismatic => JointKind::Prismatic,
            T::Floating | T::Planar | T::Spherical => {
                return Err(RobotError::UnsupportedJointType {
                    file: self.file.to_owned(),
                    joint: joint.name.clone(),
                    kind: format!("{:?}", joint.joint_type).to_lowercase(),
                })
            }
        }))
    }

    fn finite(
        &self,
        element: &'static str,
        name: &str,
        field: &'static str,
        values: &[f64],
    ) -> Result<(), RobotError> {
        if values.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(self.invalid(
                element,
                name,
                field,
                format!("finite numbers, got {values:?}"),
            ))
        }
    }

    /// A URDF `<origin xyz rpy>`: rotation Rz(yaw)·Ry(pitch)·Rx(roll), then translation.
    fn pose(
        &self,
        element: &'static str,
        name: &str,
        pose: &urdf_rs::Pose,
    ) -> Result<Isometry3<f64>, RobotError> {
        let ([x, y, z], [roll, pitch, yaw]) = (pose.xyz.0, pose.rpy.0);
        self.finite(element, name, "origin", &[x, y, z, roll, pitch, yaw])?;
        Ok(Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_euler_angles(roll, pitch, yaw),
        ))
    }

    /// A link's own inertial, expressed in its body's frame (`link_in_body`).
    fn inertial(
        &self,
        link: &urdf_rs::Link,
        link_in_body: &Isometry3<f64>,
    ) -> Result<Inertial, RobotError> {
        let inertial = &link.inertial;
        let i = &inertial.inertia;
        let mass = inertial.mass.value;
        if !(mass.is_finite() && mass >= 0.0) {
            return Err(self.invalid(
                "link",
                &link.name,
                "inertial mass",
                format!("a finite mass >= 0, got {mass}"),
            ));
        }
        let values = [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz];
        self.finite("link", &link.name, "inertia", &values)?;
        if i.ixx < 0.0 || i.iyy < 0.0 || i.izz < 0.0 {
            return Err(self.invalid("link", &link.name, "inertia", "ixx, iyy, izz >= 0"));
        }
        let frame = link_in_body * self.pose("link", &link.name, &inertial.origin)?;
        let tensor = Matrix3::new(
            i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
        );
        let r = frame.rotation.to_rotation_matrix();
        Ok(Inertial {
            mass,
            com: frame.translation.vector,
            inertia: r.matrix() * tensor * r.matrix().transpose(),
        })
    }

    fn geometry(&self, link: &str, geometry: &urdf_rs::Geometry) -> Result<Geometry, RobotError> {
        let positive = |field: &'static str, values: &[f64]| {
            if values.iter().all(|v| v.is_finite() && *v > 0.0) {
                Ok(())
            } else {
                Err(self.invalid(
                    "link",
                    link,
                    field,
                    format!("positive finite numbers, got {values:?}"),
                ))
            }
        };
        Ok(match *geometry {
            urdf_rs::Geometry::Box { ref size } => {
                positive("collision box size", &size.0)?;
                Geometry::Box {
                    size: Vector3::from(size.0),
                }
            }
            urdf_rs::Geometry::Sphere { radius } => {
                positive("collision sphere radius", &[radius])?;
                Geometry::Sphere { radius }
            }
            urdf_rs::Geometry::Cylinder { radius, length } => {
                positive("collision cylinder radius, length", &[radius, length])?;
                Geometry::Cylinder { radius, length }
            }
            urdf_rs::Geometry::Capsule { radius, length } => {
                positive("collision capsule radius", &[radius])?;
                if !(length.is_finite() && length >= 0.0) {
                    return Err(self.invalid(
                        "link",
                        link,
                        "collision capsule length",
                        format!("a finite length >= 0, got {length}"),
                    ));
                }
                Geometry::Capsule { radius, length }
            }
            urdf_rs::Geometry::Mesh { .. } => {
                return Err(RobotError::MeshGeometry {
                    file: self.file.to_owned(),
                    link: link.to_owned(),
                })
            }
        })
    }

    fn joint(
        &self,
        joint: &urdf_rs::Joint,
        kind: JointKind,
        parent: usize,
        child: usize,
        parent_link_in_body: &Isometry3<f64>,
    ) -> Result<JointModel, RobotError> {
        let name = &joint.name;
        let axis = Vector3::from(joint.axis.xyz.0);
        self.finite("joint", name, "axis", axis.as_slice())?;
        let axis = Unit::try_new(axis, 1e-12).ok_or_else(|| {
            self.invalid("joint", name, "axis", "a non-zero vector, got (0, 0, 0)")
        })?;
        let limit = &joint.limit;
        let limits = match kind {
            JointKind::Continuous => None,
            JointKind::Revolute | JointKind::Prismatic => {
                let (lower, upper) = (limit.lower, limit.upper);
                if lower == f64::NEG_INFINITY && upper == f64::INFINITY {
                    None // URDF 1.2: an omitted limit means none.
                } else if lower.is_finite() && upper.is_finite() && lower < upper {
                    Some([lower, upper])
                } else {
                    return Err(self.invalid(
                        "joint",
                        name,
                        "limit",
                        format!("<limit lower upper> with lower < upper, got lower={lower}, upper={upper}"),
                    ));
                }
            }
        };
        let effort = limit.effort;
        if effort.is_nan() || effort < 0.0 {
            return Err(self.invalid(
                "joint",
                name,
                "limit effort",
                format!("an effort >= 0, got {effort}"),
            ));
        }
        let (damping, friction) = joint
            .dynamics
            .as_ref()
            .map_or((0.0, 0.0), |d| (d.damping, d.friction));
        for (field, value) in [
            ("dynamics damping", damping),
            ("dynamics friction", friction),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(self.invalid(
                    "joint",
                    name,
                    field,
                    format!("a finite value >= 0, got {value}"),
                ));
            }
        }
        Ok(JointModel {
            name: name.clone(),
            kind,
            parent,
            child,
            origin: parent_link_in_body * self.pose("joint", name, &joint.origin)?,
            axis,
            limits,
            effort,
            damping,
            friction,
            armature: 0.0,
            spring: None,
        })
    }
}

/// Combines mass properties given in one frame: total mass, mass-weighted centre
/// of mass, and the inertias moved to that centre (parallel-axis theorem).
fn merge_inertials(parts: &[Inertial]) -> Inertial {
    let mass: f64 = parts.iter().map(|p| p.mass).sum();
    let com = if mass > 0.0 {
        parts.iter().map(|p| p.com * p.mass).sum::<Vector3<f64>>() / mass
    } else {
        Vector3::zeros()
    };
    let inertia = parts
        .iter()
        .map(|p| {
            let d = p.com - com;
            p.inertia + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * p.mass
        })
        .sum();
    Inertial { mass, com, inertia }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merging_two_point_masses_gives_the_parallel_axis_inertia() {
        let point = |x: f64| Inertial {
            mass: 2.0,
            com: Vector3::new(x, 0.0, 0.0),
            inertia: Matrix3::zeros(),
        };
        let merged = merge_inertials(&[point(1.0), point(-1.0)]);
        assert_eq!(merged.mass, 4.0);
        assert_eq!(merged.com, Vector3::zeros());
        // Two 2 kg points 1 m from the centre: 4 kg·m² about y and z, 0 about x.
        assert_eq!(
            merged.inertia,
            Matrix3::from_diagonal(&Vector3::new(0.0, 4.0, 4.0))
        );
    }

    #[test]
    fn urdf_rpy_is_yaw_pitch_roll_about_fixed_axes() {
        // rpy (0, π/2, π/4) turns local z onto (1, 1, 0)/√2, as the ant's capsules need.
        let q = UnitQuaternion::from_euler_angles(
            0.0,
            std::f64::consts::FRAC_PI_2,
            std::f64::consts::FRAC_PI_4,
        );
        let z = q * Vector3::z();
        let s = std::f64::consts::FRAC_1_SQRT_2;
        assert!((z - Vector3::new(s, s, 0.0)).norm() < 1e-12);
    }
}
