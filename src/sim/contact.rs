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

/// The contact wrench of one body: `[tx, ty, tz, fx, fy, fz]` (N·m, N), world frame.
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
    /// physics step (impulses divided by `dt`), with torques about `reference` (m, world).
    pub fn update(&mut self, world: &World, reference: Vector) {
        for w in &mut self.wrenches {
            *w = [0.0; 6];
        }
        let p = &world.physics;
        let body_of = |c: ColliderHandle| {
            p.colliders
                .get(c)
                .and_then(|c| c.parent())
                .and_then(|b| self.bodies.iter().position(|&h| h == b))
        };
        let wrenches = &mut self.wrenches;
        for_each_normal_force(world, |c1, c2, at, f| {
            let torque = (at - reference).cross(f);
            for (idx, sign) in [(body_of(c1), 1.0), (body_of(c2), -1.0)] {
                if let Some(i) = idx {
                    let w = &mut wrenches[i];
                    for k in 0..3 {
                        w[k] += sign * torque[k];
                        w[k + 3] += sign * f[k];
                    }
                }
            }
        });
    }
}

/// Calls `f(collider1, collider2, point, force)` for every contact point the solver used
/// in the world's last physics step with a non-zero normal impulse: `point` is the contact
/// point on collider 1 (m, world) and `force` the normal force on collider 1's body (N,
/// world; the impulse divided by `dt`; collider 2's body gets `−force`).
pub fn for_each_normal_force(
    world: &World,
    mut f: impl FnMut(ColliderHandle, ColliderHandle, Vector, Vector),
) {
    let p = &world.physics;
    let inv_dt = 1.0 / p.integration_parameters.dt;
    for pair in p.narrow_phase.contact_pairs() {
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
                f(
                    pair.collider1,
                    pair.collider2,
                    pose1 * pt.local_p1,
                    impulse * inv_dt,
                );
            }
        }
    }
}
