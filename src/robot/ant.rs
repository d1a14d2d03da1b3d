//! The ant quadruped (Gymnasium's Ant, MuJoCo ant.xml) as `robots/ant.urdf`:
//! its names and orders, and its model from the copies compiled into the crate.

use rapier3d::prelude::{Pose, Vector};

use super::{InsertOptions, RobotError, RobotExtras, RobotModel};

/// The ant URDF, compiled in so that no file path is needed at run time.
pub const URDF: &str = include_str!("../../robots/ant.urdf");
/// Its sidecar (armature 1 on every hinge, Gymnasium's actuator order).
pub const SIDECAR: &str = include_str!("../../robots/ant.toml");
/// The name [`model`] gives the URDF in errors.
pub const URDF_NAME: &str = "robots/ant.urdf";
/// The name [`model`] gives the sidecar in errors.
pub const SIDECAR_NAME: &str = "robots/ant.toml";

/// The root link: a 0.25 m sphere carrying the four welded aux capsules.
pub const TORSO: &str = "torso";
/// The hinges in qpos (URDF, body-tree) order.
pub const QPOS_JOINTS: [&str; 8] = [
    "hip_1", "ankle_1", "hip_2", "ankle_2", "hip_3", "ankle_3", "hip_4", "ankle_4",
];
/// The hinges in action (MuJoCo actuator) order.
pub const ACTION_JOINTS: [&str; 8] = [
    "hip_4", "ankle_4", "hip_1", "ankle_1", "hip_2", "ankle_2", "hip_3", "ankle_3",
];
/// The thighs, legs 1-4 (legs point along (±1, ±1, 0): 1 front left (+x, +y),
/// 2 front right (−x, +y), 3 back (−x, −y), 4 right back (+x, −y)).
pub const THIGHS: [&str; 4] = ["aux_1", "aux_2", "aux_3", "aux_4"];
/// The shins, legs 1-4; each shin capsule's far cap is the foot.
pub const SHINS: [&str; 4] = ["shin_1", "shin_2", "shin_3", "shin_4"];
/// Torso centre height (m) of MuJoCo's qpos0 (legs horizontal, joints at 0).
pub const INITIAL_HEIGHT: f32 = 0.75;

/// The ant model from the compiled-in URDF and sidecar.
pub fn model() -> Result<RobotModel, RobotError> {
    let extras = RobotExtras::from_toml_str(SIDECAR, SIDECAR_NAME)?;
    RobotModel::from_urdf_str(URDF, URDF_NAME, Some(extras))
}

/// The ant's insert options: the defaults (friction 1 with `Max`, no
/// self-contact) with the torso at MuJoCo's initial height.
pub fn insert_options() -> InsertOptions {
    InsertOptions {
        root_pose: Pose::from_translation(Vector::new(0.0, 0.0, INITIAL_HEIGHT)),
        ..InsertOptions::default()
    }
}
