//! External contact forces per robot body, as MuJoCo's `cfrc_ext`: for each body the
//! total contact wrench `[torque(3), force(3)]` in the world frame, the torque taken
//! about a reference point (the whole robot's centre of mass, as MuJoCo's com-based
//! spatial forces).
//!
//! Only the normal contact forces enter the wrench. MuJoCo's `cfrc_ext` also holds
//! friction, but Rapier 0.36 keeps a multibody contact's total friction impulse in a
//! per-step solver basis that it does not expose (only the last substep's impulse is
//! stored as a world vector), so the friction part cannot be read back reliably. At rest
//! the wrenches sum to the weight (`tests/ant_fidelity.rs`).

use rapier3d::prelude::*;

use crate::sim::World;

/// The contact wrench of one body: `[tx, ty, tz, fx, fy, fz]` [N·m, N], world frame.
pub type BodyContactForces = [f32; 6];

/// Contact wrenches of a fixed list of bodies, recomputed after a physics step.
#[derive(Clone, Debug, Default)]
pub struct ContactForces {
    bodies: Vec<RigidBodyHandle>,
    wrenches: Vec<BodyContactForces>,
}

impl ContactForces {
    /// Tracks the contact wrenches of `bodies`, in that order.
    pub fn new(bodies: Vec<RigidBodyHandle>) -> Self {
        let wrenches = vec![[0.0; 6]; bodies.len()];
        Self { bodies, wrenches }
    }

    /// The wrenches, one per tracked body, from the last [`ContactForces::update`].
    pub fn wrenches(&self) -> &[BodyContactForces] {
        &self.wrenches
    }

    /// Overwrites the wrenches (restoring a saved state); `wrenches` has one per body.
    pub fn set_wrenches(&mut self, wrenches: &[BodyContactForces]) {
        self.wrenches.copy_from_slice(wrenches);
    }

    /// Recomputes the wrenches from the contacts the solver used in the world's last
    /// physics step (impulses divided by `dt`), with torques about `reference` [m, world].
    pub fn update(&mut self, world: &World, reference: Vector) {
        for w in &mut self.wrenches {
            *w = [0.0; 6];
        }
        let p = &world.physics;
        let inv_dt = 1.0 / p.integration_parameters.dt;
        for pair in p.narrow_phase.contact_pairs() {
            let body_of = |c: ColliderHandle| {
                p.colliders
                    .get(c)
                    .and_then(|c| c.parent())
                    .and_then(|b| self.bodies.iter().position(|&h| h == b))
            };
            let (i1, i2) = (body_of(pair.collider1), body_of(pair.collider2));
            if i1.is_none() && i2.is_none() {
                continue;
            }
            let Some(c1) = p.colliders.get(pair.collider1) else {
                continue;
            };
            let pose1 = *c1.position();
            for m in pair.solver_manifolds() {
                for pt in &m.points {
                    // Normal impulse on collider 1's body over the step: it pushes the body
                    // along −n (n points from 1 to 2).
                    let impulse = -m.data.normal * pt.data.impulse;
                    if impulse == Vector::ZERO {
                        continue;
                    }
                    let f = impulse * inv_dt;
                    let at = pose1 * pt.local_p1;
                    let torque = (at - reference).cross(f);
                    for (idx, sign) in [(i1, 1.0), (i2, -1.0)] {
                        if let Some(i) = idx {
                            let w = &mut self.wrenches[i];
                            for k in 0..3 {
                                w[k] += sign * torque[k];
                                w[k + 3] += sign * f[k];
                            }
                        }
                    }
                }
            }
        }
    }
}
