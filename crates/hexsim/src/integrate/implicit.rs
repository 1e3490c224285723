//! The linearly-implicit Euler step (module docs of `integrate`): one step of a given length,
//! which the fixed-step scheme (`fixed`), the event location (`events`) and the adaptive
//! scheme (`adaptive`) take.

use super::check::SimError;
use super::evaluation::StateEval;
use crate::arrowhead::Arrowhead;
use crate::dynamics::add_point_force;
use crate::model::Model;
use crate::model::N_LEGS;
use crate::state::SimState;
use crate::state::Vec9;
use crate::state::phi;
use nalgebra::Vector3;

/// Shortest sub-step an event may split off (s); a crossing closer than this starts the
/// contact at once.
pub(super) const MIN_SUBSTEP_S: f64 = 1e-7;

/// Sub-steps after which a step finishes without looking for more touchdowns (a guard:
/// six touchdowns and the impact refinement need far fewer).
pub(super) const MAX_SUBSTEPS: u32 = 32;

/// A tip in contact moving faster than this (m/s) is an impact: the step is split into
/// [`IMPACT_REFINEMENT`] sub-steps while it lasts.
pub(super) const IMPACT_SPEED_M_S: f64 = 0.01;
pub(super) const IMPACT_REFINEMENT: u32 = 3;

/// Whether a tip in contact moves fast enough to call for shorter sub-steps.
pub(super) fn impacting(e: &StateEval, anchors: &[Option<f64>; N_LEGS]) -> bool {
    e.kin
        .iter()
        .zip(anchors)
        .any(|(k, a)| a.is_some() && k.tip_vel.norm_squared() > IMPACT_SPEED_M_S * IMPACT_SPEED_M_S)
}

/// One linearly-implicit Euler step of length `h` from `state` (module docs): the new
/// coordinates and velocities.
pub(super) fn implicit_step(
    model: &Model,
    state: &SimState,
    e: &StateEval,
    h: f64,
) -> Result<(Vec9, Vec9), SimError> {
    let l = model.params().legs.length_m;
    // M with the implicit terms, copied leg by leg (a copy of the whole matrix at once is a
    // library call that costs twice as much)
    let mut lhs = Arrowhead {
        a: e.mass.a,
        b: [Vector3::zeros(); N_LEGS],
        d: [0.0; N_LEGS],
    };
    let mut stiff = Vec9::zeros(); // K v + ∂f/∂t
    for i in 0..N_LEGS {
        let d = &e.drives[i];
        lhs.b[i] = e.mass.b[i];
        lhs.d[i] = e.mass.d[i] - (h * d.damping + h * h * d.stiffness);
        stiff[phi(i)] += d.stiffness * (state.v[phi(i)] - e.refs[i].rate_rad_s);
        if state.anchors[i].is_some() {
            let k = &e.kin[i];
            let w = h * e.contact_d[i] + h * h * e.contact_k[i];
            lhs.add_point(i, k.beta_jacobian(l), k.leg_jacobian(l), w);
            let kv = -e.contact_k[i].component_mul(&k.tip_vel);
            add_point_force(&mut stiff, i, k, l, kv);
        }
    }
    let rhs = h * e.force + h * h * stiff;
    let dv = lhs.solve(&rhs).ok_or(SimError::Singular { t_s: state.t })?;
    let v = state.v + dv;
    Ok((state.q + h * v, v))
}
