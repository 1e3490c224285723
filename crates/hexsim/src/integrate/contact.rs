//! The ground contact's force laws (thesis Eq. 2-36..2-38): the tangential and normal
//! spring-dampers, the friction limit, and each contact's start and end.

use super::scene::Scene;
use crate::kinematics::LegKinematics;
use crate::model::N_LEGS;
use crate::state::SimState;

/// A contact's tangential spring-damper force before any friction limit (N), Eq. 2-36: the
/// tip at `x` moving at `vx`, anchored at `x0`.
pub(super) fn tangential_force(c: &crate::model::Contact, x: f64, vx: f64, x0: f64) -> f64 {
    -c.damping_x_n_s_per_m * vx - c.stiffness_x_n_per_m * (x - x0)
}

/// A contact's normal force before the clipping at zero (N), Eq. 2-38: the tip at `gap`
/// above the ground, moving up at `vz`.
pub(super) fn raw_normal_force(c: &crate::model::Contact, gap: f64, vz: f64) -> f64 {
    -c.damping_z_n_s_per_m * vz - c.stiffness_z_n_per_m * gap
}

impl Scene<'_> {
    pub(super) fn gap(&self, k: &LegKinematics) -> f64 {
        k.tip.y - self.terrain.height(k.tip.x)
    }

    pub(super) fn raw_normal_force(&self, k: &LegKinematics) -> f64 {
        raw_normal_force(&self.model.params().contact, self.gap(k), k.tip_vel.y)
    }

    /// Contacts by geometry (Eq. 2-38): a tip at or below the ground is in contact, keeping
    /// its anchor or anchoring where it is now; a tip above the ground is free. `held`
    /// overrides the geometry for a leg whose event was located in this step a hair before
    /// it happened: `Some(true)` keeps it in contact (a tip landing a hair short of the ground
    /// is not released and split again and again), `Some(false)` frees it. `kin` are the
    /// legs' kinematics in `state`.
    pub(super) fn update_contacts(
        &self,
        state: &mut SimState,
        kin: &[LegKinematics; N_LEGS],
        held: &[Option<bool>; N_LEGS],
    ) {
        if !self.model.params().contact.enabled {
            state.anchors = [None; N_LEGS];
            return;
        }
        let c = self.model.params().contact;
        for ((anchor, k), &held) in state.anchors.iter_mut().zip(kin).zip(held) {
            let release_at = if anchor.is_some() {
                c.release_gap_m
            } else {
                0.0
            };
            if !held.unwrap_or_else(|| self.gap(k) <= release_at) {
                *anchor = None;
                continue;
            }
            let x0 = anchor.get_or_insert(k.tip.x);
            // Sliding: the anchor follows the tip so that the spring holds at most the
            // friction limit (its stored energy only ever drops: the slip dissipates), and
            // sticking resumes from there without a jump (no chatter). The force itself is
            // limited in `evaluate_into`.
            if let Some(mu) = c.friction {
                let limit = mu * self.raw_normal_force(k).max(0.0);
                let spring = c.stiffness_x_n_per_m * (*x0 - k.tip.x);
                if spring.abs() > limit {
                    *x0 = k.tip.x + limit * spring.signum() / c.stiffness_x_n_per_m;
                }
            }
        }
    }

    /// How far a touching tip's tangential force is within the friction limit (N):
    /// `μ f_z − |f_x|` (positive while it sticks); infinite without friction.
    pub(super) fn friction_margin(&self, k: &LegKinematics, x0: f64) -> f64 {
        let c = self.model.params().contact;
        c.friction.map_or(f64::INFINITY, |mu| {
            mu * self.raw_normal_force(k).max(0.0)
                - tangential_force(&c, k.tip.x, k.tip_vel.x, x0).abs()
        })
    }
}
