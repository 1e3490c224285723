//! Time integration: a linearly-implicit Euler step that keeps the arrowhead structure (the
//! default), and classical RK4 as the reference.
//!
//! **Why implicit.** The ground contact (K = 1.5e5 N/m, D = 2200 N s/m at a leg tip) and the
//! PD's speed damping (`n K_t/R · K_d ≈ 7.6 N m s/rad` on a leg of inertia ≈ 1.8e-3 kg m²) give
//! modes near −1e4 1/s: explicit RK4 needs steps under about 0.1 ms. The stiff forces are
//! linear in the tip's position and velocity and in the leg speed, so the step linearizes
//! them and solves for the velocity change:
//!
//! `(M − h D − h² K) Δv = h f(t, q, v) + h² (K v + ∂f/∂t)`,  `v⁺ = v + Δv`,  `q⁺ = q + h v⁺`,
//!
//! with `D = ∂f/∂q̇` and `K = ∂f/∂q` of the contact spring-dampers (`−J_tipᵀ diag(·) J_tip`, by
//! leg) and of the drives (diagonal in φ), and `∂f/∂t` from the moving PD reference. Each
//! term couples only `x, z, β, φ_i` of one leg, so `M − hD − h²K` is an [`Arrowhead`] and the
//! solve costs a 3 × 3 factorization. The velocity-product and gravity forces stay explicit.
//! The step is stable at 1 ms (see the benchmark `gaitlab bench` for its accuracy).
//!
//! **Events.** A tip that crosses the ground within a step splits the step at the crossing
//! (located by linear interpolation of the gap), so the contact starts at the right time with
//! its anchor `x_0` at the touchdown point (Eq. 2-36). A contact ends when the tip is above
//! the ground at the start of a step.

use nalgebra::{SVector, Vector2};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::arrowhead::Arrowhead;
use crate::drive::{DriveOutput, LegRef};
use crate::dynamics::{add_point_force, mass_matrix_from, passive_forces, potential_energy_from};
use crate::kinematics::{LegKinematics, body_corners, legs_into};
use crate::state::{BETA, NQ, SimState, Vec9, X, Z, phi};
use crate::{Model, N_LEGS, Terrain};

/// Shortest sub-step an event may split off (s); a crossing closer than this starts the
/// contact at once.
const MIN_SUBSTEP_S: f64 = 1e-7;

/// Sub-steps after which a step finishes without looking for more touchdowns (a guard:
/// six touchdowns and the impact refinement need far fewer).
const MAX_SUBSTEPS: u32 = 32;

/// A tip in contact moving faster than this (m/s) is an impact: the step is split into
/// [`IMPACT_REFINEMENT`] sub-steps while it lasts.
const IMPACT_SPEED_M_S: f64 = 0.01;
const IMPACT_REFINEMENT: u32 = 3;

/// Whether a tip in contact moves fast enough to call for shorter sub-steps.
fn impacting(e: &Evaluation, anchors: &[Option<f64>; N_LEGS]) -> bool {
    e.kin
        .iter()
        .zip(anchors)
        .any(|(k, a)| a.is_some() && k.tip_vel.norm_squared() > IMPACT_SPEED_M_S * IMPACT_SPEED_M_S)
}

/// The integration scheme and its step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "scheme", rename_all = "snake_case", deny_unknown_fields)]
pub enum Integrator {
    /// Linearly-implicit Euler with touchdown events (module docs); `dt_s` (s).
    LinearlyImplicit { dt_s: f64 },
    /// Classical fourth-order Runge–Kutta, contacts fixed over a step; `dt_s` (s). Needs
    /// `dt_s` ≲ 1e-4 s; the reference solution uses 1e-5 s.
    Rk4 { dt_s: f64 },
}

impl Default for Integrator {
    fn default() -> Self {
        Self::LinearlyImplicit { dt_s: 1e-3 }
    }
}

impl Integrator {
    /// The step (s).
    pub fn dt_s(&self) -> f64 {
        match *self {
            Self::LinearlyImplicit { dt_s } | Self::Rk4 { dt_s } => dt_s,
        }
    }
}

/// A simulation that failed instead of returning a wrong result.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// The state became non-finite or left any physical range (NaN, runaway speeds, the robot
    /// flung away): reported with the time and the state, never returned as a result.
    #[error("simulation blew up at t = {t_s:.6} s: {reason}; state q = {q:?}, q_dot = {v:?}", q = state.q.as_slice(), v = state.v.as_slice())]
    BlowUp {
        t_s: f64,
        reason: String,
        state: Box<SimState>,
    },
    /// The step's linear system could not be solved.
    #[error("singular system matrix at t = {t_s:.6} s")]
    Singular { t_s: f64 },
    /// The integrator's step is not usable.
    #[error("integrator step dt_s = {0}: expected a positive, finite time in seconds")]
    BadStep(f64),
}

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
    /// Total power: electronics plus the six motors (W).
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
}

/// Forces, mass matrix and outputs at one `(t, q, q̇)`: the simulator's scratch space,
/// filled in place at every (sub-)step.
#[derive(Debug, Clone, Default)]
struct Evaluation {
    kin: [LegKinematics; N_LEGS],
    mass: Arrowhead,
    /// `f = τ + Σ Jᵀ F − b − G`.
    force: Vec9,
    refs: [LegRef; N_LEGS],
    drives: [DriveOutput; N_LEGS],
    contact_forces: [Vector2<f64>; N_LEGS],
    /// Contact stiffness and damping weights for the implicit terms (x, z), zero when off.
    contact_k: [Vector2<f64>; N_LEGS],
    contact_d: [Vector2<f64>; N_LEGS],
    /// `(sin β, cos β)`.
    pitch: (f64, f64),
}

/// Fills `e` with the forces at `(q, q̇)`, its `kin` already holding the legs' kinematics
/// there and `anchors` the contacts.
fn evaluate_into(
    model: &Model,
    terrain: &Terrain,
    e: &mut Evaluation,
    q: &Vec9,
    v: &Vec9,
    anchors: &[Option<f64>; N_LEGS],
    refs: [LegRef; N_LEGS],
) {
    let p = model.params();
    let l = p.legs.length_m;
    e.mass = mass_matrix_from(model, &e.kin);
    e.force = passive_forces(model, &e.kin, v[BETA]);
    e.refs = refs;
    let c = p.contact;
    for i in 0..N_LEGS {
        let k = &e.kin[i];
        e.drives[i] = DriveOutput::new(model, q[phi(i)], v[phi(i)], refs[i]);
        e.force[phi(i)] += e.drives[i].torque_nm;
        e.contact_forces[i] = Vector2::zeros();
        e.contact_k[i] = Vector2::zeros();
        e.contact_d[i] = Vector2::zeros();
        let Some(x0) = anchors[i] else { continue };
        let gap = k.tip.y - terrain.height(k.tip.x);
        let fx = -c.damping_x_n_s_per_m * k.tip_vel.x - c.stiffness_x_n_per_m * (k.tip.x - x0);
        let fz = -c.damping_z_n_s_per_m * k.tip_vel.y - c.stiffness_z_n_per_m * gap;
        // The ground pushes, never pulls (NOTES.md): a clipped normal force has no stiffness.
        let (fz, kz, dz) = if fz > 0.0 {
            (fz, c.stiffness_z_n_per_m, c.damping_z_n_s_per_m)
        } else {
            (0.0, 0.0, 0.0)
        };
        let f = Vector2::new(fx, fz);
        add_point_force(&mut e.force, i, k, l, f);
        e.contact_forces[i] = f;
        e.contact_k[i] = Vector2::new(c.stiffness_x_n_per_m, kz);
        e.contact_d[i] = Vector2::new(c.damping_x_n_s_per_m, dz);
    }
}

/// One linearly-implicit Euler step of length `h` from `state` (module docs): the new
/// coordinates and velocities.
fn implicit_step(
    model: &Model,
    state: &SimState,
    e: &Evaluation,
    h: f64,
) -> Result<(Vec9, Vec9), SimError> {
    let l = model.params().legs.length_m;
    let mut lhs = e.mass;
    let mut stiff = Vec9::zeros(); // K v + ∂f/∂t
    for i in 0..N_LEGS {
        let d = &e.drives[i];
        lhs.d[i] -= h * d.damping + h * h * d.stiffness;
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

/// One classical RK4 step of `ẋ = f(t, x)` for any dimension.
pub fn rk4_step<const N: usize>(
    mut f: impl FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
    t: f64,
    x: &SVector<f64, N>,
    h: f64,
) -> SVector<f64, N> {
    let k1 = f(t, x);
    let k2 = f(t + h / 2.0, &(x + h / 2.0 * k1));
    let k3 = f(t + h / 2.0, &(x + h / 2.0 * k2));
    let k4 = f(t + h, &(x + h * k3));
    x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
}

/// The robot on its terrain with an integrator: the facade that steps a [`SimState`]. It
/// holds only references to the immutable model and terrain, the integrator's settings and
/// its scratch space; everything a restart needs is in the state.
#[derive(Debug, Clone)]
pub struct Simulator<'a> {
    pub model: &'a Model,
    pub terrain: &'a Terrain,
    pub integrator: Integrator,
    scratch: Evaluation,
}

impl<'a> Simulator<'a> {
    /// A simulator; the step must be positive and finite.
    pub fn new(
        model: &'a Model,
        terrain: &'a Terrain,
        integrator: Integrator,
    ) -> Result<Self, SimError> {
        let dt = integrator.dt_s();
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SimError::BadStep(dt));
        }
        Ok(Self {
            model,
            terrain,
            integrator,
            scratch: Evaluation::default(),
        })
    }

    /// Advances `state` by one step of the integrator; `refs(t)` gives the legs' references
    /// at time `t` (the continuous-time scheduler). Returns what happened in the step, or an
    /// error if the simulation blew up.
    pub fn step(
        &mut self,
        state: &mut SimState,
        mut refs: impl FnMut(f64) -> [LegRef; N_LEGS],
    ) -> Result<StepReport, SimError> {
        let env = Env {
            model: self.model,
            terrain: self.terrain,
        };
        let e = &mut self.scratch;
        let report = match self.integrator {
            Integrator::LinearlyImplicit { dt_s } => {
                env.implicit_with_events(state, dt_s, &mut refs, e)?
            }
            Integrator::Rk4 { dt_s } => env.rk4(state, dt_s, &mut refs, e)?,
        };
        check(self.model, state)?;
        Ok(report)
    }
}

/// The immutable parts a step works with.
#[derive(Clone, Copy)]
struct Env<'a> {
    model: &'a Model,
    terrain: &'a Terrain,
}

impl Env<'_> {
    fn gap(&self, k: &LegKinematics) -> f64 {
        k.tip.y - self.terrain.height(k.tip.x)
    }

    /// Contacts by geometry (Eq. 2-38): a tip at or below the ground is in contact, keeping
    /// its anchor or anchoring where it is now; a tip above the ground is free, unless `held`
    /// (its touchdown was located earlier in this step: it stays in contact until the step
    /// ends, so that a tip landing a hair short of the ground is not released and split
    /// again and again). `kin` are the legs' kinematics in `state`.
    fn update_contacts(
        &self,
        state: &mut SimState,
        kin: &[LegKinematics; N_LEGS],
        held: &[bool; N_LEGS],
    ) {
        if !self.model.params().contact.enabled {
            state.anchors = [None; N_LEGS];
            return;
        }
        for ((anchor, k), &held) in state.anchors.iter_mut().zip(kin).zip(held) {
            if held || self.gap(k) <= 0.0 {
                anchor.get_or_insert(k.tip.x);
            } else {
                *anchor = None;
            }
        }
    }

    /// The report of a step from its start; `substeps` is counted by the caller.
    fn report(&self, state: &SimState, e: &Evaluation, dt: f64) -> StepReport {
        let motor_power_w: [f64; N_LEGS] =
            std::array::from_fn(|i| e.drives[i].power_w(self.model, state.v[phi(i)]));
        let potential = potential_energy_from(self.model, state.q[Z], &e.kin);
        let kinetic = 0.5 * e.mass.quadratic_form(&state.v);
        // The contact springs' stored energy counts as energy, their forces as conservative:
        // only the drives and the rest of the contact force (damping, the clipped part) do
        // external work, so that a contact compressed in one step and released in the next
        // balances exactly.
        let c = self.model.params().contact;
        let (mut springs, mut external) = (0.0, 0.0);
        for (i, k) in e.kin.iter().enumerate() {
            external += e.drives[i].torque_nm * state.v[phi(i)];
            let Some(x0) = state.anchors[i] else { continue };
            let dx = k.tip.x - x0;
            let dz = self.gap(k).min(0.0);
            springs += 0.5 * (c.stiffness_x_n_per_m * dx * dx + c.stiffness_z_n_per_m * dz * dz);
            let spring = Vector2::new(-c.stiffness_x_n_per_m * dx, -c.stiffness_z_n_per_m * dz);
            external += (e.contact_forces[i] - spring).dot(&k.tip_vel);
        }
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
        }
    }

    /// Updates the contacts of `state` from its kinematics and evaluates the forces there
    /// into `e`; `held` are the legs whose touchdown was located in this step.
    fn eval(
        &self,
        state: &mut SimState,
        refs: &mut impl FnMut(f64) -> [LegRef; N_LEGS],
        e: &mut Evaluation,
        held: &[bool; N_LEGS],
    ) {
        e.pitch = legs_into(self.model, &state.q, &state.v, &mut e.kin);
        self.update_contacts(state, &e.kin, held);
        let refs = refs(state.t);
        evaluate_into(
            self.model,
            self.terrain,
            e,
            &state.q,
            &state.v,
            &state.anchors,
            refs,
        );
    }

    fn implicit_with_events(
        &self,
        state: &mut SimState,
        dt: f64,
        refs: &mut impl FnMut(f64) -> [LegRef; N_LEGS],
        e: &mut Evaluation,
    ) -> Result<StepReport, SimError> {
        let mut held = [false; N_LEGS];
        self.eval(state, refs, e, &held);
        let mut report = self.report(state, e, dt);
        let end = state.t + dt;
        let mut remaining = dt;
        let enabled = self.model.params().contact.enabled;
        let l = self.model.params().legs.length_m;
        loop {
            report.substeps += 1;
            let h = if impacting(e, &state.anchors) {
                remaining.min(dt / IMPACT_REFINEMENT as f64)
            } else {
                remaining
            };
            let (q1, v1) = implicit_step(self.model, state, e, h)?;
            // The earliest new touchdown within the step, as a fraction of it.
            let mut earliest: Option<(usize, f64)> = None;
            if enabled && report.substeps < MAX_SUBSTEPS {
                for i in (0..N_LEGS).filter(|&i| state.anchors[i].is_none()) {
                    let k = &e.kin[i];
                    let g0 = self.gap(k);
                    // The tip at the end of the step, to first order in h: exact enough to
                    // find the crossing, which is then located by interpolation.
                    let vel = Vector2::new(v1[X], v1[Z])
                        + k.beta_jacobian(l) * v1[BETA]
                        + k.leg_jacobian(l) * v1[phi(i)];
                    let tip = k.tip + h * vel;
                    let g1 = tip.y - self.terrain.height(tip.x);
                    if g0 > 0.0 && g1 <= 0.0 {
                        let s = g0 / (g0 - g1);
                        if earliest.is_none_or(|(_, best)| s < best) {
                            earliest = Some((i, s));
                        }
                    }
                }
            }
            match earliest {
                None => {
                    (state.q, state.v) = (q1, v1);
                    state.t += h;
                    remaining -= h;
                }
                Some((leg, s)) => {
                    let sub = s * h;
                    if sub >= MIN_SUBSTEP_S {
                        (state.q, state.v) = implicit_step(self.model, state, e, sub)?;
                        state.t += sub;
                        remaining -= sub;
                    }
                    held[leg] = true;
                }
            }
            if remaining <= MIN_SUBSTEP_S {
                state.t = end;
                return Ok(report);
            }
            self.eval(state, refs, e, &held);
        }
    }

    fn rk4(
        &self,
        state: &mut SimState,
        dt: f64,
        refs: &mut impl FnMut(f64) -> [LegRef; N_LEGS],
        e: &mut Evaluation,
    ) -> Result<StepReport, SimError> {
        self.eval(state, refs, e, &[false; N_LEGS]);
        let mut report = self.report(state, e, dt);
        report.substeps = 1;
        let mut x = SVector::<f64, { 2 * NQ }>::zeros();
        x.fixed_rows_mut::<NQ>(0).copy_from(&state.q);
        x.fixed_rows_mut::<NQ>(NQ).copy_from(&state.v);
        let anchors = state.anchors;
        let mut singular = false;
        let next = rk4_step(
            |t, x| {
                let q: Vec9 = x.fixed_rows::<NQ>(0).into_owned();
                let v: Vec9 = x.fixed_rows::<NQ>(NQ).into_owned();
                e.pitch = legs_into(self.model, &q, &v, &mut e.kin);
                evaluate_into(self.model, self.terrain, e, &q, &v, &anchors, refs(t));
                let a = e.mass.solve(&e.force).unwrap_or_else(|| {
                    singular = true;
                    Vec9::zeros()
                });
                let mut dx = SVector::<f64, { 2 * NQ }>::zeros();
                dx.fixed_rows_mut::<NQ>(0).copy_from(&v);
                dx.fixed_rows_mut::<NQ>(NQ).copy_from(&a);
                dx
            },
            state.t,
            &x,
            dt,
        );
        if singular {
            return Err(SimError::Singular { t_s: state.t });
        }
        state.q = next.fixed_rows::<NQ>(0).into_owned();
        state.v = next.fixed_rows::<NQ>(NQ).into_owned();
        state.t += dt;
        Ok(report)
    }
}

/// Limits beyond which a state is a numerical blow-up rather than physics.
const MAX_BODY_SPEED_M_S: f64 = 50.0;
const MAX_BODY_RATE_RAD_S: f64 = 500.0;
const MAX_LEG_RATE_RAD_S: f64 = 2000.0;
const MAX_HEIGHT_M: f64 = 10.0;

/// Detects a blown-up state: non-finite values, runaway speeds, the robot flung away.
pub fn check(model: &Model, state: &SimState) -> Result<(), SimError> {
    let fail = |reason: String| {
        Err(SimError::BlowUp {
            t_s: state.t,
            reason,
            state: Box::new(state.clone()),
        })
    };
    if !(state.q.iter().chain(state.v.iter()).all(|x| x.is_finite()) && state.t.is_finite()) {
        return fail("a coordinate or velocity is not finite (NaN or infinite)".into());
    }
    let speed = Vector2::new(state.v[X], state.v[Z]).norm();
    if speed > MAX_BODY_SPEED_M_S {
        return fail(format!(
            "body speed {speed:.1} m/s exceeds {MAX_BODY_SPEED_M_S} m/s"
        ));
    }
    if state.v[BETA].abs() > MAX_BODY_RATE_RAD_S {
        return fail(format!(
            "body pitch rate {:.1} rad/s exceeds {MAX_BODY_RATE_RAD_S} rad/s",
            state.v[BETA]
        ));
    }
    for i in 0..N_LEGS {
        if state.v[phi(i)].abs() > MAX_LEG_RATE_RAD_S {
            return fail(format!(
                "leg {} turns at {:.1} rad/s, beyond {MAX_LEG_RATE_RAD_S} rad/s",
                i + 1,
                state.v[phi(i)]
            ));
        }
    }
    if state.q[Z] > MAX_HEIGHT_M {
        return fail(format!(
            "body height {:.2} m: the robot was flung away",
            state.q[Z]
        ));
    }
    if model.params().contact.enabled && state.q[Z] < -MAX_HEIGHT_M {
        return fail(format!(
            "body height {:.2} m: the robot fell through the ground",
            state.q[Z]
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2 as V2;

    #[test]
    fn rk4_integrates_a_harmonic_oscillator() {
        let f = |_t: f64, x: &V2<f64>| V2::new(x.y, -x.x);
        let mut x = V2::new(1.0, 0.0);
        let h = 0.01;
        for k in 0..500 {
            x = rk4_step(f, k as f64 * h, &x, h);
        }
        let t = 5.0_f64;
        assert!((x.x - t.cos()).abs() < 1e-8 && (x.y + t.sin()).abs() < 1e-8);
    }

    #[test]
    fn blow_up_is_reported_with_time_and_state() {
        let m = Model::zebro();
        let mut s = SimState::at_rest(0.15);
        s.t = 1.25;
        s.v[Z] = f64::NAN;
        match check(&m, &s) {
            Err(SimError::BlowUp { t_s, state, .. }) => {
                assert_eq!(t_s, 1.25);
                assert!(state.v[Z].is_nan());
            }
            other => panic!("{other:?}"),
        }
        let mut s = SimState::at_rest(0.15);
        s.v[phi(3)] = 5000.0;
        let msg = check(&m, &s).unwrap_err().to_string();
        assert!(msg.contains("leg 4"), "{msg}");
    }
}
