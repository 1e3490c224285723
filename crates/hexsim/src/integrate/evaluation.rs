//! One evaluation of the equations of motion (thesis Eq. 2-31): kinematics, mass matrix,
//! drives and contact forces at a `(t, q, q̇)`, and the piecewise regime it is in.

use super::contact::raw_normal_force;
use super::contact::tangential_force;
use super::scene::Scene;
use crate::arrowhead::Arrowhead;
use crate::drive::DriveOutput;
use crate::drive::LegRef;
use crate::dynamics::add_point_force;
use crate::dynamics::mass_matrix_into;
use crate::dynamics::passive_forces;
use crate::kinematics::LegKinematics;
use crate::kinematics::legs_into;
use crate::model::Model;
use crate::model::N_LEGS;
use crate::state::BETA;
use crate::state::SimState;
use crate::state::Vec9;
use crate::state::phi;
use crate::terrain::Terrain;
use nalgebra::Vector2;

/// Forces, mass matrix and outputs at one `(t, q, q̇)`: the simulator's scratch space,
/// filled in place at every (sub-)step.
#[derive(Debug, Clone, Default)]
pub(super) struct StateEval {
    pub(super) kin: [LegKinematics; N_LEGS],
    pub(super) mass: Arrowhead,
    /// `f = τ + Σ Jᵀ F − b − G`.
    pub(super) force: Vec9,
    pub(super) refs: [LegRef; N_LEGS],
    pub(super) drives: [DriveOutput; N_LEGS],
    pub(super) contact_forces: [Vector2<f64>; N_LEGS],
    /// Contact stiffness and damping weights for the implicit terms (x, z), zero when off.
    pub(super) contact_k: [Vector2<f64>; N_LEGS],
    pub(super) contact_d: [Vector2<f64>; N_LEGS],
    /// `(sin β, cos β)`.
    pub(super) pitch: (f64, f64),
}

/// Fills `e` with the forces at `(q, q̇)`, its `kin` and `refs` already holding the legs'
/// kinematics and references there, `anchors` the contacts.
pub(super) fn evaluate_into(
    model: &Model,
    terrain: &Terrain,
    e: &mut StateEval,
    q: &Vec9,
    v: &Vec9,
    anchors: &[Option<f64>; N_LEGS],
) {
    let p = model.params();
    let l = p.legs.length_m;
    mass_matrix_into(model, &e.kin, &mut e.mass);
    e.force = passive_forces(model, &e.kin, v[BETA]);
    let c = p.contact;
    for i in 0..N_LEGS {
        let k = &e.kin[i];
        e.drives[i] = DriveOutput::new(model, q[phi(i)], v[phi(i)], e.refs[i]);
        e.force[phi(i)] += e.drives[i].torque_nm;
        e.contact_forces[i] = Vector2::zeros();
        e.contact_k[i] = Vector2::zeros();
        e.contact_d[i] = Vector2::zeros();
        let Some(x0) = anchors[i] else { continue };
        let fx = tangential_force(&c, k.tip.x, k.tip_vel.x, x0);
        let fz = raw_normal_force(&c, k.tip.y - terrain.height(k.tip.x), k.tip_vel.y);
        // The ground pushes, never pulls: a clipped normal force has no stiffness.
        let (fz, kz, dz) = if fz > 0.0 {
            (fz, c.stiffness_z_n_per_m, c.damping_z_n_s_per_m)
        } else {
            (0.0, 0.0, 0.0)
        };
        // A tip at the friction limit slides: its force is μ f_z, with no tangential
        // stiffness or damping.
        let (fx, kx, dx) = match c.friction {
            Some(mu) if fx.abs() > mu * fz => (mu * fz * fx.signum(), 0.0, 0.0),
            _ => (fx, c.stiffness_x_n_per_m, c.damping_x_n_s_per_m),
        };
        let f = Vector2::new(fx, fz);
        add_point_force(&mut e.force, i, k, l, f);
        e.contact_forces[i] = f;
        e.contact_k[i] = Vector2::new(kx, kz);
        e.contact_d[i] = Vector2::new(dx, dz);
    }
}

/// The piecewise-smooth regime of each leg at an evaluation: whether its contact pushes on
/// the ground (normal force on), whether it sticks (tangential spring on; off while sliding
/// at the friction limit, and when free) and whether its drive is at the voltage limit. The
/// linearly-implicit step linearizes each regime differently (no stiffness or damping of a
/// clipped force), so a step whose middle is in another regime than its start is not
/// extrapolated: across a switch the extrapolation can create energy. Three bits per leg.
pub(super) fn regime(e: &StateEval) -> u32 {
    (0..N_LEGS).fold(0, |bits, i| {
        let d = &e.drives[i];
        bits | u32::from(e.contact_k[i].y > 0.0) << (3 * i)
            | u32::from(e.contact_k[i].x > 0.0) << (3 * i + 1)
            | u32::from(d.commanded_v != d.voltage_v) << (3 * i + 2)
    })
}

impl Scene<'_> {
    /// Updates the contacts of `state` from its kinematics and evaluates the forces there
    /// into `e`; `held` are the legs whose touchdown was located in this step.
    pub(super) fn eval(
        &self,
        state: &mut SimState,
        refs: &mut impl FnMut(f64, &mut [LegRef; N_LEGS]),
        e: &mut StateEval,
        held: &[Option<bool>; N_LEGS],
    ) {
        e.pitch = legs_into(self.model, &state.q, &state.v, &mut e.kin);
        self.update_contacts(state, &e.kin, held);
        refs(state.t, &mut e.refs);
        evaluate_into(
            self.model,
            self.terrain,
            e,
            &state.q,
            &state.v,
            &state.anchors,
        );
    }
}
