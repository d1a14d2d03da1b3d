//! dm_control's stacker arm (suite/stacker.xml) as `robots/stacker.urdf`: a planar arm on
//! a fixed base with a two-digit gripper, its names, sites and sensors, and its model from
//! the copies compiled into the crate.
//!
//! The arm moves in the world x-z plane; every hinge turns about −y of its frame, so a
//! positive angle tilts the hand toward −x. At every joint 0 the arm stands upright with
//! the hand's +z pointing up.

use rapier3d::prelude::{CoefficientCombineRule, InteractionGroups, Pose, Vector};

use super::{InsertOptions, RobotError, RobotExtras, RobotModel};

/// The stacker URDF, compiled in so that no file path is needed at run time.
pub const URDF: &str = include_str!("../../robots/stacker.urdf");
/// Its sidecar (actuator order, finger = thumb coupling, fingertip springs).
pub const SIDECAR: &str = include_str!("../../robots/stacker.toml");
/// The name [`model`] gives the URDF in errors.
pub const URDF_NAME: &str = "robots/stacker.urdf";
/// The name [`model`] gives the sidecar in errors.
pub const SIDECAR_NAME: &str = "robots/stacker.toml";

/// The movable joints in URDF order (also the order of [`crate::robot::RobotHandles::joints`]).
pub const JOINTS: [&str; 8] = [
    "arm_root",
    "arm_shoulder",
    "arm_elbow",
    "arm_wrist",
    "thumb",
    "thumbtip",
    "finger",
    "fingertip",
];
/// The joints in dm_control's `arm_pos` observation order.
pub const OBSERVED_JOINTS: [&str; 8] = [
    "arm_root",
    "arm_shoulder",
    "arm_elbow",
    "arm_wrist",
    "finger",
    "fingertip",
    "thumb",
    "thumbtip",
];
/// The actuated joints, in action order: root, shoulder, elbow, wrist, grasp (thumb, with
/// the finger coupled to it).
pub const ACTION_JOINTS: [&str; 5] = [
    "arm_root",
    "arm_shoulder",
    "arm_elbow",
    "arm_wrist",
    "thumb",
];
/// Arm link lengths joint to joint (m): upper, middle, lower arm.
pub const LINK_LENGTHS: [f32; 3] = [0.18, 0.15, 0.12];
/// World position of the arm root hinge (m).
pub const ROOT_POSITION: [f32; 3] = [0.0, 0.0, 0.4];
/// The `grasp` site on the hand's z axis, in the hand frame (m).
pub const GRASP_SITE: f32 = 0.065;
/// The `pinch` site on the hand's z axis, in the hand frame (m).
pub const PINCH_SITE: f32 = 0.09;
/// Friction of every arm, box and arena collider (dm_control's geom default 0.7).
pub const FRICTION: f32 = 0.7;

/// A touch sensor of stacker.xml: a box site on one link; it reads the normal contact
/// forces whose contact points fall inside the box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TouchSite {
    /// The sensor's name.
    pub name: &'static str,
    /// The link carrying the site.
    pub link: &'static str,
    /// Site centre in the link frame (m).
    pub center: [f32; 3],
    /// Site rotation about the link's y axis (rad).
    pub angle_y: f32,
    /// Half-extents of the site box (m).
    pub half_extents: [f32; 3],
}

/// The five touch sensors, in observation order (dm_control's `stacker.xml` sensor list).
pub const TOUCH_SITES: [TouchSite; 5] = [
    TouchSite {
        name: "palm_touch",
        link: "hand",
        center: [0.0, 0.0, 0.043],
        angle_y: 0.0,
        half_extents: [0.025, 0.005, 0.008],
    },
    TouchSite {
        name: "finger_touch",
        link: "finger",
        center: [0.022, 0.0, -0.002],
        angle_y: 15.0 * std::f32::consts::PI / 180.0,
        half_extents: [0.018, 0.005, 0.005],
    },
    TouchSite {
        name: "thumb_touch",
        link: "thumb",
        center: [0.022, 0.0, -0.002],
        angle_y: 15.0 * std::f32::consts::PI / 180.0,
        half_extents: [0.018, 0.005, 0.005],
    },
    TouchSite {
        name: "fingertip_touch",
        link: "fingertip",
        center: [0.003, 0.0, 0.003],
        angle_y: 0.0,
        half_extents: [0.012, 0.005, 0.008],
    },
    TouchSite {
        name: "thumbtip_touch",
        link: "thumbtip",
        center: [0.003, 0.0, 0.003],
        angle_y: 0.0,
        half_extents: [0.012, 0.005, 0.008],
    },
];

/// The stacker model from the compiled-in URDF and sidecar.
pub fn model() -> Result<RobotModel, RobotError> {
    let extras = RobotExtras::from_toml_str(SIDECAR, SIDECAR_NAME)?;
    RobotModel::from_urdf_str(URDF, URDF_NAME, Some(extras))
}

/// The arm's insert options: welded to the world at the origin (the URDF's `arm_root`
/// joint lifts it to [`ROOT_POSITION`]), friction 0.7 combined by maximum, `groups`,
/// self-contacts between every link pair except a joint's parent and child (MuJoCo).
pub fn insert_options(groups: InteractionGroups, contact_skin: f32) -> InsertOptions {
    InsertOptions {
        root_pose: Pose::from_translation(Vector::ZERO),
        fixed_base: true,
        friction: FRICTION,
        friction_combine_rule: CoefficientCombineRule::Max,
        collision_groups: groups,
        contact_skin,
        self_contacts: true,
    }
}
