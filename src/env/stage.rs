//! The six stages of moving one box, recomputed from geometry at every step, and the stage
//! potential whose decrease is the 8-Pickup&Place reward (the authors' code: its
//! `get_stage` and `cost_by_stage`).
//!
//! Positions are `[x, z]` (m, world); `bs` = [`BOX_HALF`] = 0.022 m is the authors' "box
//! size". One departure: `finger_dist` is the gap between the two fingertips' surfaces
//! (hinge distance minus two tip radii), not the hinge distance. With this gripper a box
//! held between the tip spheres keeps the hinges 0.06 m apart, above the authors' "closed"
//! threshold 2.5 bs = 0.055 m, while the surface gap is the box width, 0.044 m.

use super::stacker::BOX_HALF;

/// Radius of the fingertip spheres (m).
pub const TIP_RADIUS: f32 = 0.008;
/// Number of stages of one box.
pub const NUM_STAGES: usize = 6;
/// Potential of each stage still to come after the current one.
pub const STAGE_WEIGHT: f32 = 10.0;
/// Potential of each drop still to come after the current one.
pub const DROP_WEIGHT: f32 = 70.0;

/// The stage of the current box.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stage {
    /// 0: bring the grasp site above the box.
    ReachAbove = 0,
    /// 1: lower the open fingers around the box.
    LowerTo = 1,
    /// 2: close the fingers.
    Grasp = 2,
    /// 3: lift the box.
    PickUp = 3,
    /// 4: carry it above its target.
    Carry = 4,
    /// 5: put it down and release it.
    Drop = 5,
}

impl Stage {
    /// Every stage, in order.
    pub const ALL: [Stage; NUM_STAGES] = [
        Stage::ReachAbove,
        Stage::LowerTo,
        Stage::Grasp,
        Stage::PickUp,
        Stage::Carry,
        Stage::Drop,
    ];

    /// The stage's index 0..6.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The stage's name.
    pub fn name(self) -> &'static str {
        [
            "reach-above",
            "lower-to",
            "grasp",
            "pick-up",
            "carry",
            "drop",
        ][self.index()]
    }
}

/// What the stage rules read: the geometry of one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometry {
    /// The grasp site (m).
    pub grasp: [f32; 2],
    /// The thumbtip and fingertip hinges (m).
    pub tips: [[f32; 2]; 2],
    /// The box centre (m).
    pub box_position: [f32; 2],
    /// The box's target centre (m).
    pub target: [f32; 2],
}

/// The outcome of the stage rules for one box.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StageOutcome {
    /// The box is in this stage.
    In(Stage),
    /// The box rests on its target and the hand has let go: the drop is complete.
    Done,
}

fn sub(a: [f32; 2], b: [f32; 2]) -> [f32; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn norm(v: [f32; 2]) -> f32 {
    (v[0] * v[0] + v[1] * v[1]).sqrt()
}

fn dist(a: [f32; 2], b: [f32; 2]) -> f32 {
    norm(sub(a, b))
}

/// `p` raised by `m` box sizes.
fn above(p: [f32; 2], m: f32) -> [f32; 2] {
    [p[0], p[1] + m * BOX_HALF]
}

impl Geometry {
    /// Midpoint of the two fingertip hinges (m).
    pub fn midtip(&self) -> [f32; 2] {
        let [a, b] = self.tips;
        [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0]
    }

    /// Gap between the fingertips' surfaces (m): hinge distance minus two tip radii.
    pub fn finger_dist(&self) -> f32 {
        dist(self.tips[0], self.tips[1]) - 2.0 * TIP_RADIUS
    }

    /// The point 3 box sizes above the target, where the box is carried to (m).
    pub fn above_target(&self) -> [f32; 2] {
        above(self.target, 3.0)
    }

    /// Whether the hand points down: the grasp site above the fingertips' midpoint, within
    /// one box size horizontally.
    pub fn face_down(&self) -> bool {
        let d = sub(self.grasp, self.midtip());
        d[0].abs() < BOX_HALF && d[1] > 0.0
    }

    /// The stage rules, in the authors' order.
    pub fn stage(&self) -> StageOutcome {
        let bs = BOX_HALF;
        let (b, t, g) = (self.box_position, self.target, self.grasp);
        let fd = self.finger_dist();
        if (b[1] - t[1]).abs() < 0.002 && dist(b, t) < 1.5 * bs {
            return if (g[0] - b[0]).abs() > bs || (g[1] - b[1]).abs() > 1.5 * bs {
                StageOutcome::Done
            } else {
                StageOutcome::In(Stage::Drop)
            };
        }
        let at = self.above_target();
        if dist(at, g) < 1.5 * bs && b[1] - t[1] >= -0.002 && (b[0] - t[0]).abs() < 1.5 * bs {
            return StageOutcome::In(Stage::Drop);
        }
        let face_down = self.face_down();
        if dist(g, b) < 2.0 * bs && face_down {
            return StageOutcome::In(if fd < 2.5 * bs {
                if (b[1] - at[1]).abs() < 2.0 * bs {
                    Stage::Carry
                } else {
                    Stage::PickUp
                }
            } else {
                Stage::Grasp
            });
        }
        let m = self.midtip();
        if b[1] < m[1]
            && m[1] < b[1] + 4.0 * bs
            && (m[0] - b[0]).abs() < 2.0 * bs
            && face_down
            && fd > 2.0 * bs
        {
            return StageOutcome::In(Stage::LowerTo);
        }
        StageOutcome::In(Stage::ReachAbove)
    }

    /// The cost of being in `stage` (the authors' `cost_by_stage`).
    pub fn stage_cost(&self, stage: Stage) -> f32 {
        let (b, t, g) = (self.box_position, self.target, self.grasp);
        let fd = self.finger_dist();
        match stage {
            Stage::ReachAbove => 10.0 * dist(above(b, 4.0), g),
            Stage::LowerTo => 20.0 * dist(g, b),
            Stage::Grasp => 50.0 * fd - 5.0 * dist(b, t).min(0.08),
            Stage::PickUp => fd + 20.0 * (b[1] - self.above_target()[1]).abs(),
            Stage::Carry => 10.0 * dist(b, self.above_target()) + fd,
            Stage::Drop => 5.0 - 20.0 * fd - 2.0 * dist(g, b),
        }
    }
}

/// The stage potential: the current box's stage cost, plus [`STAGE_WEIGHT`] per stage
/// still to come in this drop (6 − stage) and [`DROP_WEIGHT`] per drop after this one.
pub fn potential(geometry: &Geometry, stage: Stage, drops_after: usize) -> f32 {
    geometry.stage_cost(stage)
        + STAGE_WEIGHT * (NUM_STAGES - stage.index()) as f32
        + DROP_WEIGHT * drops_after as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hand pointing down with its grasp site at `g` and the fingertip hinges `gap`
    /// apart (surface gap `gap − 2 r`) 0.03 m below it.
    fn geometry(g: [f32; 2], gap: f32, b: [f32; 2], t: [f32; 2]) -> Geometry {
        Geometry {
            grasp: g,
            tips: [
                [g[0] - gap / 2.0, g[1] - 0.03],
                [g[0] + gap / 2.0, g[1] - 0.03],
            ],
            box_position: b,
            target: t,
        }
    }

    const B: [f32; 2] = [0.11, 0.022];
    const T: [f32; 2] = [-0.11, 0.022];

    #[test]
    fn stages_in_constructed_poses() {
        let open = 0.097;
        let closed = 0.06;
        let stage = |g, gap, b, t| geometry(g, gap, b, t).stage();
        use Stage::*;
        use StageOutcome::{Done, In};
        assert_eq!(stage([0.0, 0.3], open, B, T), In(ReachAbove));
        // Fingertips 0.022 m above the box centre, open: lowering.
        assert_eq!(stage([0.11, 0.074], open, B, T), In(LowerTo));
        // Grasp site within 2 bs of the box, open: grasp.
        assert_eq!(stage([0.11, 0.05], open, B, T), In(Grasp));
        assert_eq!(stage([0.11, 0.05], closed, B, T), In(PickUp));
        // Lifted to within 2 bs of 3 bs above the target's height: carry.
        let lifted = [0.11, 0.09];
        assert_eq!(stage([0.11, 0.12], closed, lifted, T), In(Carry));
        // Grasp site above the target, box not below the target: drop.
        assert_eq!(stage([-0.11, 0.088], closed, [-0.11, 0.06], T), In(Drop));
        // Box on the target, hand still on it: drop; hand lifted away: done.
        assert_eq!(stage([-0.11, 0.05], closed, T, T), In(Drop));
        assert_eq!(stage([-0.11, 0.06], open, T, T), Done);
        // Pointing up is never face down.
        let mut g = geometry([0.11, 0.05], open, B, T);
        g.tips = [[0.09, 0.08], [0.13, 0.08]];
        assert_eq!(g.stage(), In(ReachAbove));
    }

    #[test]
    fn stage_costs_by_hand() {
        let g = geometry([0.11, 0.2], 0.097, B, T);
        // 10 × |(0.11, 0.022 + 0.088) − (0.11, 0.2)| = 10 × 0.09.
        assert!((g.stage_cost(Stage::ReachAbove) - 0.9).abs() < 1e-5);
        // 20 × 0.178.
        assert!((g.stage_cost(Stage::LowerTo) - 3.56).abs() < 1e-5);
        // 50 × (0.097 − 0.016) − 5 × min(0.08, 0.22).
        assert!((g.stage_cost(Stage::Grasp) - (50.0 * 0.081 - 0.4)).abs() < 1e-4);
        // 0.081 + 20 × |0.022 − 0.088|.
        assert!((g.stage_cost(Stage::PickUp) - (0.081 + 1.32)).abs() < 1e-5);
        let carry = 10.0 * ((0.22f32).powi(2) + 0.066f32.powi(2)).sqrt() + 0.081;
        assert!((g.stage_cost(Stage::Carry) - carry).abs() < 1e-4);
        assert!((g.stage_cost(Stage::Drop) - (5.0 - 20.0 * 0.081 - 2.0 * 0.178)).abs() < 1e-4);
        // Potential: reach-above cost + 6 stages × 10 + 2 drops × 70.
        assert!((potential(&g, Stage::ReachAbove, 2) - (0.9 + 60.0 + 140.0)).abs() < 1e-4);
        assert!((potential(&g, Stage::Drop, 0) - (g.stage_cost(Stage::Drop) + 10.0)).abs() < 1e-5);
    }

    /// The last drop of a two-drop task, seen from its drop stage: what hovering, finishing
    /// and a failed release are worth, and the release success rate at which letting go
    /// pays (issue 12: hovering is a local optimum of this reward).
    #[test]
    fn reward_endpoints_of_the_last_drop() {
        let bs = BOX_HALF;
        let t = [-0.11, 3.0 * bs];
        // Hovering: the box held 1 bs above its target, fingers closed on it (surface gap
        // one box width), the grasp site 0.03 m above the box centre.
        let held = [t[0], t[1] + bs];
        let hold_gap = 2.0 * bs + 2.0 * TIP_RADIUS;
        let hover = geometry([t[0], held[1] + 0.03], hold_gap, held, t);
        assert_eq!(hover.stage(), StageOutcome::In(Stage::Drop));
        let hover_potential = potential(&hover, Stage::Drop, 0);
        let expected = STAGE_WEIGHT + 5.0 - 20.0 * 2.0 * bs - 2.0 * 0.03;
        assert!(
            (hover_potential - expected).abs() < 1e-5,
            "{hover_potential}"
        );
        assert!((hover_potential - 14.06).abs() < 1e-3);
        // Finishing: the potential is 0, so a hovering episode gives up `hover_potential`.
        let finish_gain = hover_potential;
        // A failed release: the box slid off onto the table beside the slot and the hand,
        // open, is 0.05 m from the point 4 bs above it: back to reach-above.
        let fallen = [t[0] + 2.0 * bs, bs];
        let g = [fallen[0], fallen[1] + 4.0 * bs + 0.05];
        let failed = geometry(g, 0.097, fallen, t);
        assert_eq!(failed.stage(), StageOutcome::In(Stage::ReachAbove));
        let failed_potential = potential(&failed, Stage::ReachAbove, 0);
        let stages = STAGE_WEIGHT * NUM_STAGES as f32;
        assert!((failed_potential - (stages + 10.0 * 0.05)).abs() < 1e-4);
        let release_loss = failed_potential - hover_potential;
        assert!((release_loss - 46.44).abs() < 1e-2, "{release_loss}");
        // Letting go beats hovering only if p · gain > (1 − p) · loss.
        let break_even = release_loss / (release_loss + finish_gain);
        assert!((break_even - 0.7676).abs() < 1e-3, "{break_even}");
    }
}
