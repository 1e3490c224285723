//! What a step reports: the measures at its start and the energy flows that the energy audit
//! checks (docs/simulator.md, "The energy audit").

use super::evaluation::StateEval;
use super::scene::Scene;
use crate::dynamics::potential_energy_from;
use crate::kinematics::body_corners;
use crate::model::N_LEGS;
use crate::state::SimState;
use crate::state::Vec9;
use crate::state::Z;
use crate::state::phi;
use nalgebra::Vector2;

/// What happened during one step, evaluated at its start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Start of the step (s).
    pub t_s: f64,
    /// Length of the step (s).
    pub dt_s: f64,
    /// The references tracked (rad).
    pub references: [f64; N_LEGS],
    /// The voltage each PD asked for, before the limit (V).
    pub commanded_v: [f64; N_LEGS],
    /// The voltage applied to each motor (V).
    pub voltages_v: [f64; N_LEGS],
    /// Electrical power of each motor, `U I` (W).
    pub motor_power_w: [f64; N_LEGS],
    /// Total power over the step, electronics plus the six motors (W): at its start for the
    /// fixed-step schemes, at its middle for the adaptive one (the midpoint rule that its
    /// extrapolation amounts to), so that `power_w · dt_s` is the step's electrical energy.
    pub power_w: f64,
    /// Ground force on each tip (N), zero without contact.
    pub contact_forces: [Vector2<f64>; N_LEGS],
    /// Which tips are in contact.
    pub in_contact: [bool; N_LEGS],
    /// Least clearance between body box and ground (m); ≤ 0 means the body touches.
    pub body_clearance_m: f64,
    /// Sub-steps taken (more than one when a touchdown split the step).
    pub substeps: u32,
    /// Mechanical energy at the start: kinetic, gravitational and stored in the contact
    /// springs (J).
    pub energy_j: f64,
    /// Power of the non-conservative forces at the start (W): the drives `Σ τ φ̇` and the
    /// contact forces less their spring parts, `Σ (F − F_spring)·v_tip`. With it, `energy_j`
    /// must follow `dE/dt = external_power_w` up to the integration error (exactly so on flat
    /// ground; a profile's slope adds a small term).
    pub external_power_w: f64,
    /// The work of those forces over the step (J), where the scheme knows it (the adaptive
    /// scheme: its midpoint rule); `None`: the energy audit uses the trapezoidal rule on
    /// `external_power_w` between step starts.
    pub external_work_j: Option<f64>,
}

impl Scene<'_> {
    /// The report of a step from its start; `substeps` is counted by the caller.
    pub(super) fn report(&self, state: &SimState, e: &StateEval, dt: f64) -> StepReport {
        let motor_power_w: [f64; N_LEGS] =
            std::array::from_fn(|i| e.drives[i].power_w(self.model, state.v[phi(i)]));
        let potential = potential_energy_from(self.model, state.q[Z], &e.kin);
        let kinetic = 0.5 * e.mass.quadratic_form(&state.v);
        let (springs, external) = self.energy_flows(&state.anchors, &state.v, e);
        StepReport {
            t_s: state.t,
            dt_s: dt,
            references: e.refs.map(|r| r.angle_rad),
            commanded_v: e.drives.map(|d| d.commanded_v),
            voltages_v: e.drives.map(|d| d.voltage_v),
            motor_power_w,
            power_w: self.model.params().electronics_power_w + motor_power_w.iter().sum::<f64>(),
            contact_forces: e.contact_forces,
            in_contact: state.anchors.map(|a| a.is_some()),
            body_clearance_m: self
                .terrain
                .body_clearance(&body_corners(self.model, &state.q, e.pitch)),
            substeps: 0,
            energy_j: kinetic + potential + springs,
            external_power_w: external,
            external_work_j: None,
        }
    }

    /// The energy stored in the contact springs (J) and the power of the non-conservative
    /// forces (W) at the evaluation `e` with velocities `v`. The springs' stored energy counts
    /// as energy, their forces as conservative: only the drives and the rest of the contact
    /// force (damping, the clipped part) do external work, so that a contact compressed in one
    /// step and released in the next balances exactly.
    pub(super) fn energy_flows(
        &self,
        anchors: &[Option<f64>; N_LEGS],
        v: &Vec9,
        e: &StateEval,
    ) -> (f64, f64) {
        let c = self.model.params().contact;
        let (mut springs, mut external) = (0.0, 0.0);
        for (i, k) in e.kin.iter().enumerate() {
            external += e.drives[i].torque_nm * v[phi(i)];
            let Some(x0) = anchors[i] else { continue };
            let dx = k.tip.x - x0;
            let dz = self.gap(k).min(0.0);
            springs += 0.5 * (c.stiffness_x_n_per_m * dx * dx + c.stiffness_z_n_per_m * dz * dz);
            let spring = Vector2::new(-c.stiffness_x_n_per_m * dx, -c.stiffness_z_n_per_m * dz);
            external += (e.contact_forces[i] - spring).dot(&k.tip_vel);
        }
        (springs, external)
    }
}
