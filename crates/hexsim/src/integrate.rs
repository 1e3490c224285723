//! Time integration (thesis Section 4-3 asks for a simulator; the scheme is gaitlab's): an
//! adaptive linearly-implicit scheme with events (the default), the fixed-step
//! linearly-implicit Euler step it grew from, and classical RK4 as the reference.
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
//!
//! **The adaptive scheme** ([`Integrator::Adaptive`], docs/simulator.md). Each step of
//! length `h` is taken once whole and once as two halves (the second half linearized at the
//! middle); their difference estimates the local error, and the step is accepted when it is
//! within the tolerance, else retried shorter (`h` follows the error's square root). An
//! accepted step keeps the Richardson extrapolation `2 y_{h/2} − y_h`, which is second order,
//! and whose electrical energy and external work are the midpoint rule. Where a contact's
//! normal force or a drive's voltage limit switched between the start and the middle, the
//! two paths were linearized in different regimes and the halves are kept instead. With a
//! friction limit the step is also taken as three thirds (the Euler sequence 1, 2, 3): the
//! third-order extrapolation is kept, the step controlled by the second-order value's error
//! (`h` follows its cube root), and across a switch the thirds are kept. Events are located in
//! time before the step is taken: a free tip's touchdown, a touching tip's lift-off, the
//! switch of a contact's normal force, and the body's first touch of the ground; the step is
//! shortened (regula falsi, Illinois variant, on the step length) to end within 5 µs past
//! the earliest. The search needs the legs' kinematics at the step's end only where an event
//! can happen: a free tip that cannot reach the ground within the step (a bound on how far
//! its tip moves, `Env::stays_free`) is skipped, and so is a touching tip whose gap and
//! forces at the end, bounded by a Taylor expansion of its direction, cannot switch
//! (`Env::keeps_contact`). The step size is proposed in the state
//! ([`SimState::next_dt_s`]), so that a saved state continues with the same steps.
//!
//! **Events of the fixed-step scheme.** A tip that crosses the ground within a step splits
//! the step at the crossing (located by linear interpolation of the gap), so the contact
//! starts at the right time with its anchor `x_0` at the touchdown point (Eq. 2-36). While a
//! tip in contact moves fast the step is cut into three sub-steps.
//!
//! **Contacts.** The thesis's law (Eq. 2-36..2-38) in every scheme, RK4 included: a contact
//! begins when the tip reaches the ground and ends when it is above it, or
//! [`crate::Contact::release_gap_m`] above it where a configuration sets that deviation.

use std::sync::Arc;

use nalgebra::{SVector, Vector2, Vector3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::arrowhead::Arrowhead;
use crate::drive::{DriveOutput, LegRef};
use crate::dynamics::{add_point_force, mass_matrix_into, passive_forces, potential_energy_from};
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

/// The integration scheme and its step (`[integrator] scheme = …`; without `scheme`, the
/// adaptive one).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(
    tag = "scheme",
    rename_all = "snake_case",
    try_from = "IntegratorSection"
)]
pub enum Integrator {
    /// Linearly-implicit Euler with step doubling, local extrapolation and step-size control
    /// (module docs, "The adaptive scheme"); touchdowns, lift-offs and the body's first
    /// contact located in time. The default.
    Adaptive {
        /// Bound on the local error estimate per step (without a friction limit): metres or
        /// radians for the coordinates, and the same times [`VELOCITY_ERROR_SCALE_S`] for
        /// the velocities. Range (0, 1e-2].
        tolerance: f64,
        /// The bound used instead of `tolerance` where the contact has a friction limit
        /// (`[robot.contact] friction`), on the second-order error of the three-level
        /// scheme that such a model uses: its stick-slip switches make the two-level scheme
        /// fall back to first order across them (docs/simulator.md). Range (0, 1e-2].
        friction_tolerance: f64,
        /// Longest step (s). Range [1e-6, 0.02].
        max_dt_s: f64,
    },
    /// Linearly-implicit Euler with touchdown events, a fixed step `dt_s` (s): the scheme of
    /// the first versions, kept selectable.
    LinearlyImplicit {
        /// Step (s). Range [1e-6, 0.02].
        dt_s: f64,
    },
    /// Classical fourth-order Runge–Kutta, contacts fixed over a step; `dt_s` (s). Needs
    /// `dt_s` ≲ 1e-4 s; the reference solution uses 1e-5 s.
    Rk4 {
        /// Step (s).
        dt_s: f64,
    },
}

/// The shortest fixed step, or longest adaptive one, accepted (s): a 16 s episode at this
/// step takes 16 million steps, about a minute.
pub const MIN_DT_S: f64 = 1e-6;
/// The default local error bound of [`Integrator::Adaptive`].
pub const DEFAULT_TOLERANCE: f64 = 1.5e-5;
/// The default local error bound of [`Integrator::Adaptive`] with a friction limit.
pub const DEFAULT_FRICTION_TOLERANCE: f64 = 6e-6;
/// The default longest step of [`Integrator::Adaptive`] (s).
pub const DEFAULT_MAX_DT_S: f64 = 8e-3;
/// Velocities enter the adaptive scheme's error norm multiplied by this time (s): an error
/// of 1 m/s counts as one of this many metres.
pub const VELOCITY_ERROR_SCALE_S: f64 = 3e-4;
/// Shortest step the adaptive scheme takes (s); a step this short is accepted whatever its
/// error estimate.
const MIN_ADAPTIVE_DT_S: f64 = 1e-6;

/// The `[integrator]` section as written: every key optional, so that a missing `scheme`
/// gets a message that says what to write.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct IntegratorSection {
    scheme: Option<String>,
    tolerance: Option<f64>,
    friction_tolerance: Option<f64>,
    max_dt_s: Option<f64>,
    dt_s: Option<f64>,
}

impl TryFrom<IntegratorSection> for Integrator {
    type Error = String;

    fn try_from(s: IntegratorSection) -> Result<Self, String> {
        let adaptive_keys =
            s.tolerance.is_some() || s.friction_tolerance.is_some() || s.max_dt_s.is_some();
        let fixed = |scheme: &str| {
            if adaptive_keys {
                return Err(format!(
                    "scheme = \"{scheme}\" takes dt_s only, not tolerance, friction_tolerance or max_dt_s"
                ));
            }
            s.dt_s
                .ok_or_else(|| format!("scheme = \"{scheme}\" needs dt_s, its step in seconds"))
        };
        match s.scheme.as_deref() {
            None | Some("adaptive") => {
                if s.dt_s.is_some() {
                    return Err(
                        "dt_s needs scheme = \"linearly_implicit\" or \"rk4\" (the default scheme, \"adaptive\", takes tolerance, friction_tolerance and max_dt_s)"
                            .into(),
                    );
                }
                Ok(Self::Adaptive {
                    tolerance: s.tolerance.unwrap_or(DEFAULT_TOLERANCE),
                    friction_tolerance: s.friction_tolerance.unwrap_or(DEFAULT_FRICTION_TOLERANCE),
                    max_dt_s: s.max_dt_s.unwrap_or(DEFAULT_MAX_DT_S),
                })
            }
            Some("linearly_implicit") => Ok(Self::LinearlyImplicit {
                dt_s: fixed("linearly_implicit")?,
            }),
            Some("rk4") => Ok(Self::Rk4 {
                dt_s: fixed("rk4")?,
            }),
            Some(other) => Err(format!(
                "scheme = {other:?}: expected \"adaptive\", \"linearly_implicit\" or \"rk4\""
            )),
        }
    }
}

impl Default for Integrator {
    fn default() -> Self {
        Self::Adaptive {
            tolerance: DEFAULT_TOLERANCE,
            friction_tolerance: DEFAULT_FRICTION_TOLERANCE,
            max_dt_s: DEFAULT_MAX_DT_S,
        }
    }
}

impl Integrator {
    /// The fixed step, or the adaptive scheme's longest one (s).
    pub fn max_dt_s(&self) -> f64 {
        match *self {
            Self::LinearlyImplicit { dt_s } | Self::Rk4 { dt_s } => dt_s,
            Self::Adaptive { max_dt_s, .. } => max_dt_s,
        }
    }

    /// Checks the settings.
    pub fn validate(&self) -> Result<(), SimError> {
        let dt = self.max_dt_s();
        if !(MIN_DT_S..=0.02).contains(&dt) {
            return Err(SimError::BadStep(dt));
        }
        if let Self::Adaptive {
            tolerance,
            friction_tolerance,
            ..
        } = *self
        {
            for (field, value) in [
                ("tolerance", tolerance),
                ("friction_tolerance", friction_tolerance),
            ] {
                if !(value.is_finite() && value > 0.0 && value <= 1e-2) {
                    return Err(SimError::BadTolerance { field, value });
                }
            }
        }
        Ok(())
    }
}

/// A simulation that failed instead of returning a wrong result.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// The state became non-finite or left any physical range (NaN, runaway speeds, the robot
    /// flung away): reported with the time and the state, never returned as a result.
    #[error("simulation blew up at t = {t_s:.6} s: {reason}; state q = {q:?}, q_dot = {v:?}", q = state.q.as_slice(), v = state.v.as_slice())]
    BlowUp {
        /// Simulated time (s).
        t_s: f64,
        /// What went wrong.
        reason: String,
        /// The state when it happened.
        state: Box<SimState>,
    },
    /// The step's linear system could not be solved.
    #[error("singular system matrix at t = {t_s:.6} s")]
    Singular {
        /// Simulated time (s).
        t_s: f64,
    },
    /// The integrator's step is not usable.
    #[error("integrator step (dt_s or max_dt_s) = {0:?}: expected a time in [1e-6, 0.02] seconds")]
    BadStep(f64),
    /// The adaptive integrator's tolerance is not usable.
    #[error("integrator {field} = {value:?}: expected a number in (0, 0.01]")]
    BadTolerance {
        /// Which tolerance.
        field: &'static str,
        /// The value given.
        value: f64,
    },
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

/// A contact's tangential spring-damper force before any friction limit (N), Eq. 2-36: the
/// tip at `x` moving at `vx`, anchored at `x0`.
fn tangential_force(c: &crate::model::Contact, x: f64, vx: f64, x0: f64) -> f64 {
    -c.damping_x_n_s_per_m * vx - c.stiffness_x_n_per_m * (x - x0)
}

/// A contact's normal force before the clipping at zero (N), Eq. 2-38: the tip at `gap`
/// above the ground, moving up at `vz`.
fn raw_normal_force(c: &crate::model::Contact, gap: f64, vz: f64) -> f64 {
    -c.damping_z_n_s_per_m * vz - c.stiffness_z_n_per_m * gap
}

/// Fills `e` with the forces at `(q, q̇)`, its `kin` and `refs` already holding the legs'
/// kinematics and references there, `anchors` the contacts.
fn evaluate_into(
    model: &Model,
    terrain: &Terrain,
    e: &mut Evaluation,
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

/// One linearly-implicit Euler step of length `h` from `state` (module docs): the new
/// coordinates and velocities.
fn implicit_step(
    model: &Model,
    state: &SimState,
    e: &Evaluation,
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

/// The piecewise-smooth regime of each leg at an evaluation: whether its contact pushes on
/// the ground (normal force on), whether it sticks (tangential spring on; off while sliding
/// at the friction limit, and when free) and whether its drive is at the voltage limit. The
/// linearly-implicit step linearizes each regime differently (no stiffness or damping of a
/// clipped force), so a step whose middle is in another regime than its start is not
/// extrapolated: across a switch the extrapolation can create energy. Three bits per leg.
fn regime(e: &Evaluation) -> u32 {
    (0..N_LEGS).fold(0, |bits, i| {
        let d = &e.drives[i];
        bits | u32::from(e.contact_k[i].y > 0.0) << (3 * i)
            | u32::from(e.contact_k[i].x > 0.0) << (3 * i + 1)
            | u32::from(d.commanded_v != d.voltage_v) << (3 * i + 2)
    })
}

/// The adaptive scheme's error norm: the largest coordinate difference (m, rad) or
/// velocity difference times [`VELOCITY_ERROR_SCALE_S`].
fn error_norm(dq: &Vec9, dv: &Vec9) -> f64 {
    dq.amax().max(dv.amax() * VELOCITY_ERROR_SCALE_S)
}

/// The factor on the step after an error estimate `err` (in tolerances): the two-level
/// estimate (Euler's local error) grows as h², hence the square root; the three-level one as
/// h³, hence the cube root.
fn growth(err: f64, levels: Levels) -> f64 {
    if err > 0.0 {
        let root = match levels {
            Levels::Two => err.sqrt(),
            Levels::Three => err.cbrt(),
        };
        (0.9 / root).clamp(0.2, 4.0)
    } else {
        4.0
    }
}

/// One classical RK4 step of `ẋ = f(t, x)` for any dimension, `k1 = f(t, x)` given (the
/// caller has it from the step's start).
pub fn rk4_step<const N: usize>(
    mut f: impl FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
    (t, x, k1): (f64, &SVector<f64, N>, SVector<f64, N>),
    h: f64,
) -> SVector<f64, N> {
    let k2 = f(t + h / 2.0, &(x + h / 2.0 * k1));
    let k3 = f(t + h / 2.0, &(x + h / 2.0 * k2));
    let k4 = f(t + h, &(x + h * k3));
    x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
}

/// The robot on its terrain with an integrator: the facade that steps a [`SimState`]. It
/// holds only references to the immutable model and terrain, the integrator's settings and
/// its scratch space; everything a restart needs is in the state.
#[derive(Debug, Clone)]
pub struct Simulator {
    model: Arc<Model>,
    terrain: Arc<Terrain>,
    integrator: Integrator,
    scratch: Evaluation,
    /// The adaptive scheme's evaluations inside a step: at the middle, and at the thirds
    /// where it takes three levels.
    mid: [Evaluation; 1],
    thirds: [Evaluation; 2],
}

impl Simulator {
    /// A simulator of `model` on `terrain` (shared, immutable); checks the integrator's
    /// settings.
    pub fn new(
        model: Arc<Model>,
        terrain: Arc<Terrain>,
        integrator: Integrator,
    ) -> Result<Self, SimError> {
        integrator.validate()?;
        Ok(Self {
            model,
            terrain,
            integrator,
            scratch: Evaluation::default(),
            mid: Default::default(),
            thirds: Default::default(),
        })
    }

    /// The robot.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// The ground.
    pub fn terrain(&self) -> &Arc<Terrain> {
        &self.terrain
    }

    /// The integration scheme.
    pub fn integrator(&self) -> Integrator {
        self.integrator
    }

    /// Advances `state` by one step of the integrator that ends no later than `t_end`
    /// (a fixed step, or the adaptive scheme's choice); `refs(t, out)` writes the legs' references
    /// at time `t` (the continuous-time scheduler). Returns what happened in the step, or an
    /// error if the simulation blew up. Call it until `state.t` reaches `t_end`
    /// ([`Simulator::advance`] does).
    pub fn step(
        &mut self,
        state: &mut SimState,
        t_end: f64,
        mut refs: impl FnMut(f64, &mut [LegRef; N_LEGS]),
    ) -> Result<StepReport, SimError> {
        let env = Env {
            model: &self.model,
            terrain: &self.terrain,
        };
        let e = &mut self.scratch;
        let remaining = t_end - state.t;
        let report = match self.integrator {
            Integrator::LinearlyImplicit { dt_s } => {
                env.implicit_with_events(state, dt_s.min(remaining), &mut refs, e)?
            }
            Integrator::Rk4 { dt_s } => env.rk4(state, dt_s.min(remaining), &mut refs, e)?,
            Integrator::Adaptive {
                tolerance,
                friction_tolerance,
                max_dt_s,
            } => {
                let (tolerance, levels) = if self.model.params().contact.friction.is_some() {
                    (friction_tolerance, Levels::Three)
                } else {
                    (tolerance, Levels::Two)
                };
                env.adaptive(
                    state,
                    t_end,
                    Tolerance {
                        tolerance,
                        max_dt_s,
                        levels,
                    },
                    &mut refs,
                    e,
                    (&mut self.mid, &mut self.thirds),
                )?
            }
        };
        if t_end - state.t < MIN_SUBSTEP_S {
            state.t = t_end;
        }
        check(&self.model, state)?;
        Ok(report)
    }

    /// Steps `state` to `t_end`, calling `observe(before, report, after)` after every step.
    pub fn advance(
        &mut self,
        state: &mut SimState,
        t_end: f64,
        mut refs: impl FnMut(f64, &mut [LegRef; N_LEGS]),
        mut observe: impl FnMut(&SimState, &StepReport, &SimState) -> Result<(), SimError>,
    ) -> Result<(), SimError> {
        while state.t < t_end {
            let before = state.clone();
            let report = self.step(state, t_end, &mut refs)?;
            observe(&before, &report, state)?;
        }
        Ok(())
    }
}

/// The adaptive scheme's settings.
#[derive(Debug, Clone, Copy)]
struct Tolerance {
    tolerance: f64,
    max_dt_s: f64,
    levels: Levels,
}

/// How many Euler paths a step of the adaptive scheme takes (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Levels {
    /// One step and two halves: the second-order extrapolation, controlled by the
    /// first-order error (without a friction limit).
    Two,
    /// Also three thirds: the third-order extrapolation, controlled by the second-order
    /// error (with a friction limit, whose stick-slip switches the two-level scheme handles
    /// at first order; docs/simulator.md).
    Three,
}

/// An Euler path across a step: its end, the velocities at its inner points (where a
/// sub-step starts, after the first), and whether every inner point is in the step start's
/// regime.
struct Path<const N: usize> {
    end: (Vec9, Vec9),
    inner_v: [Vec9; N],
    same_regime: bool,
}

/// An event located within a step: where a tip touches down or lifts off, its normal force
/// or its slip switches, or the body first reaches the ground.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Event {
    Touchdown(usize),
    LiftOff(usize),
    /// A touching tip's normal force switches off (`on` at the start) or on.
    Normal {
        leg: usize,
        on: bool,
    },
    /// A touching tip starts to slide at the friction limit (`sticking` at the start) or
    /// sticks again.
    Slip {
        leg: usize,
        sticking: bool,
    },
    Body,
}

/// An event located within a step: the event, the step length that ends just past it, and
/// the linearly-implicit Euler step's end `(q, q̇)` there.
struct Located {
    event: Event,
    h: f64,
    end: (Vec9, Vec9),
}

/// A normal-force switch or body touch predicted within this time (s) is taken as now.
const NORMAL_EVENT_RESOLUTION_S: f64 = 5e-5;
/// An event predicted within this time (s) happens at once: a touching tip starts its
/// contact now (its damping force acts at once), a lifting one lets go now.
const EVENT_RESOLUTION_S: f64 = 5e-6;
/// Added to the reach of a free tip in [`Env::stays_free`] (m): far more than the rounding
/// of its kinematics.
const REACH_MARGIN_M: f64 = 1e-9;
/// Added to the bound on a touching tip's speed in [`Env::keeps_contact`] (m/s): far more
/// than the rounding of its kinematics.
const SPEED_MARGIN_M_S: f64 = 1e-9;
/// Events that can be pending at once: three per touching leg and the body.
const MAX_PENDING: usize = 3 * N_LEGS + 1;
/// Event locations per step (a guard against a loop; a step needs a few). A step that used
/// them up is an error, never a silently missed contact.
const MAX_EVENT_SPLITS: u32 = 64;
/// Root-finding iterations per event location (a guard; it needs about five).
const MAX_EVENT_ITERATIONS: u32 = 30;
/// Attempts per step before the shortest one is accepted (a guard).
const MAX_ATTEMPTS: u32 = 64;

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

    fn raw_normal_force(&self, k: &LegKinematics) -> f64 {
        raw_normal_force(&self.model.params().contact, self.gap(k), k.tip_vel.y)
    }

    /// Contacts by geometry (Eq. 2-38): a tip at or below the ground is in contact, keeping
    /// its anchor or anchoring where it is now; a tip above the ground is free. `held`
    /// overrides the geometry for a leg whose event was located in this step a hair before
    /// it happened: `Some(true)` keeps it in contact (a tip landing a hair short of the ground
    /// is not released and split again and again), `Some(false)` frees it. `kin` are the
    /// legs' kinematics in `state`.
    fn update_contacts(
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

    /// The report of a step from its start; `substeps` is counted by the caller.
    fn report(&self, state: &SimState, e: &Evaluation, dt: f64) -> StepReport {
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
    fn energy_flows(
        &self,
        anchors: &[Option<f64>; N_LEGS],
        v: &Vec9,
        e: &Evaluation,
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

    /// Updates the contacts of `state` from its kinematics and evaluates the forces there
    /// into `e`; `held` are the legs whose touchdown was located in this step.
    fn eval(
        &self,
        state: &mut SimState,
        refs: &mut impl FnMut(f64, &mut [LegRef; N_LEGS]),
        e: &mut Evaluation,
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

    fn implicit_with_events(
        &self,
        state: &mut SimState,
        dt: f64,
        refs: &mut impl FnMut(f64, &mut [LegRef; N_LEGS]),
        e: &mut Evaluation,
    ) -> Result<StepReport, SimError> {
        let mut held = [None; N_LEGS];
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
                    held[leg] = Some(true);
                }
            }
            if remaining <= MIN_SUBSTEP_S {
                state.t = end;
                return Ok(report);
            }
            self.eval(state, refs, e, &held);
        }
    }

    /// The value whose sign change is `event` at a point of the step: positive before the
    /// event, zero or negative from it on. `kin(i)` gives leg `i`'s kinematics there and
    /// `body()` the body's clearance; only the one the event needs is asked for.
    #[inline(always)]
    fn crossing(
        &self,
        event: Event,
        anchors: &[Option<f64>; N_LEGS],
        kin: &mut impl FnMut(usize) -> LegKinematics,
        body: impl FnOnce() -> f64,
    ) -> f64 {
        match event {
            Event::Touchdown(i) => self.gap(&kin(i)),
            Event::LiftOff(i) => self.model.params().contact.release_gap_m - self.gap(&kin(i)),
            Event::Normal { leg, on } => {
                let f = self.raw_normal_force(&kin(leg));
                if on { f } else { -f }
            }
            Event::Slip { leg, sticking } => {
                let k = kin(leg);
                let margin = self.friction_margin(&k, anchors[leg].unwrap_or(k.tip.x));
                if sticking { margin } else { -margin }
            }
            Event::Body => body(),
        }
    }

    /// Whether free leg `i`, with kinematics `k0` at the step's start `q0`, surely stays
    /// above the ground at the step's end `q1`: its tip moves at most
    /// `‖Δ(x, z)‖₁ + |p_i| |Δβ| + l |Δθ_i|` (a rotation moves a point by at most its radius
    /// times the angle), and the ground within that reach stays below it. The event search
    /// then needs no kinematics of the leg at the end (the same events, at less cost).
    fn stays_free(&self, k0: &LegKinematics, i: usize, q0: &Vec9, q1: &Vec9) -> bool {
        let legs = &self.model.params().legs;
        let d_beta = (q1[BETA] - q0[BETA]).abs();
        let d_theta = (q1[BETA] - q1[phi(i)] - k0.theta).abs();
        let reach = (q1[X] - q0[X]).abs()
            + (q1[Z] - q0[Z]).abs()
            + legs.hinge_offsets_m[i].abs() * d_beta
            + legs.length_m * d_theta
            + REACH_MARGIN_M;
        k0.tip.y - reach
            > self
                .terrain
                .height_range(k0.tip.x - reach, k0.tip.x + reach)
                .1
    }

    /// Whether touching leg `i`, anchored at `x0`, surely neither lifts off nor switches
    /// its normal force or (with a friction limit) its slip (Eq. 2-36, 2-38) between the
    /// evaluation `e` at the step's start and the step's end `(q1, v1)` (`(sin β, cos β)` =
    /// `pitch1`), without the leg's kinematics at the end. The hinge there is exact; the leg's
    /// direction `d(θ₁)` is `d(θ₀) + d'(θ₀) Δθ` within `Δθ²/2` in each component (Taylor: sine
    /// and cosine have second derivatives of at most one), and so is `d'(θ₁)` (`d'' = −d`):
    /// the tip's position is known within `l Δθ²/2` and its velocity within `l |θ̇₁| Δθ²/2`,
    /// and the gap and the contact forces follow in intervals.
    fn keeps_contact(
        &self,
        e: &Evaluation,
        i: usize,
        x0: f64,
        (q1, v1, (sb, cb)): (&Vec9, &Vec9, (f64, f64)),
    ) -> bool {
        let p = self.model.params();
        let (k0, c) = (&e.kin[i], &p.contact);
        let (l, offset) = (p.legs.length_m, p.legs.hinge_offsets_m[i]);
        let theta_dot = v1[BETA] - v1[phi(i)];
        let d_theta = q1[BETA] - q1[phi(i)] - k0.theta;
        let remainder = 0.5 * l * d_theta * d_theta;
        let dir = k0.dir + k0.dir_perp * d_theta;
        let dir_perp = k0.dir_perp - k0.dir * d_theta;
        let tip = Vector2::new(q1[X] + offset * cb, q1[Z] + offset * sb) + l * dir;
        let reach = remainder + REACH_MARGIN_M;
        let speed_reach = remainder * theta_dot.abs() + SPEED_MARGIN_M_S;
        let (low, high) = self.terrain.height_range(tip.x - reach, tip.x + reach);
        let gap = (tip.y - reach - high, tip.y + reach - low);
        if gap.1 >= c.release_gap_m {
            return false;
        }
        // the forces fall with the gap (the tip's x) and the tip's speed
        let vz = v1[Z] + offset * cb * v1[BETA] + l * dir_perp.y * theta_dot;
        let fz = (
            raw_normal_force(c, gap.1, vz + speed_reach),
            raw_normal_force(c, gap.0, vz - speed_reach),
        );
        let normal_kept = if e.contact_k[i].y > 0.0 {
            fz.0 > 0.0
        } else {
            fz.1 < 0.0
        };
        let (true, Some(mu)) = (normal_kept, c.friction) else {
            return normal_kept;
        };
        let vx = v1[X] - offset * sb * v1[BETA] + l * dir_perp.x * theta_dot;
        let fx = (
            tangential_force(c, tip.x + reach, vx + speed_reach, x0),
            tangential_force(c, tip.x - reach, vx - speed_reach, x0),
        );
        let largest = fx.0.abs().max(fx.1.abs());
        let least = if fx.0 <= 0.0 && 0.0 <= fx.1 {
            0.0
        } else {
            fx.0.abs().min(fx.1.abs())
        };
        if e.contact_k[i].x > 0.0 {
            mu * fz.0.max(0.0) - largest > 0.0
        } else {
            mu * fz.1.max(0.0) - least < 0.0
        }
    }

    /// How far a touching tip's tangential force is within the friction limit (N):
    /// `μ f_z − |f_x|` (positive while it sticks); infinite without friction.
    fn friction_margin(&self, k: &LegKinematics, x0: f64) -> f64 {
        let c = self.model.params().contact;
        c.friction.map_or(f64::INFINITY, |mu| {
            mu * self.raw_normal_force(k).max(0.0)
                - tangential_force(&c, k.tip.x, k.tip_vel.x, x0).abs()
        })
    }

    /// Leg `i`'s kinematics at `(q, v)` with `(sin β, cos β)` = `pitch`, kept in `cache`
    /// (the event search asks for a leg up to three times).
    fn leg_at(
        &self,
        (q, v, pitch): (&Vec9, &Vec9, (f64, f64)),
        cache: &mut [Option<LegKinematics>; N_LEGS],
        i: usize,
    ) -> LegKinematics {
        *cache[i].get_or_insert_with(|| LegKinematics::with_pitch(self.model, q, v, i, pitch))
    }

    /// The body's clearance at `q` with `(sin β, cos β)` = `pitch`.
    fn body_at(&self, q: &Vec9, pitch: (f64, f64)) -> f64 {
        self.terrain
            .body_clearance(&body_corners(self.model, q, pitch))
    }

    /// The events that can happen next from `state` (kinematics in `e`): a free tip's
    /// touchdown, a touching tip's lift-off, normal-force switch and (with friction) slip
    /// switch, the body reaching the ground.
    fn pending_events(&self, state: &SimState, e: &Evaluation) -> ([Event; MAX_PENDING], usize) {
        let c = &self.model.params().contact;
        let mut out = [Event::Body; MAX_PENDING];
        let mut n = 0;
        let mut push = |event| {
            out[n] = event;
            n += 1;
        };
        for (i, anchor) in state.anchors.iter().enumerate().filter(|_| c.enabled) {
            if anchor.is_none() {
                push(Event::Touchdown(i));
                continue;
            }
            push(Event::LiftOff(i));
            push(Event::Normal {
                leg: i,
                on: e.contact_k[i].y > 0.0,
            });
            if c.friction.is_some() {
                push(Event::Slip {
                    leg: i,
                    sticking: e.contact_k[i].x > 0.0,
                });
            }
        }
        push(Event::Body);
        (out, n)
    }

    /// Locates the earliest event within the linearly-implicit Euler step of length `h` from
    /// `state` (forces in `e`) to `(q1, v1)`: `None` if none happens before its last
    /// [`EVENT_RESOLUTION_S`], else
    /// the event, a step length that ends at most [`EVENT_RESOLUTION_S`] past it, found
    /// by the Illinois variant of regula falsi on the step length, and the Euler step's end
    /// there. The steps are Euler
    /// steps, which end where the accepted step ends to the order of the error tolerance.
    fn locate_event(
        &self,
        state: &SimState,
        e: &Evaluation,
        (h, q1, v1): (f64, &Vec9, &Vec9),
        body0: f64,
    ) -> Result<Option<Located>, SimError> {
        let mut earliest: Option<(Event, f64, f64, f64)> = None;
        let pitch1 = libm::sincos(q1[BETA]);
        let mut end_kin = [None; N_LEGS];
        let mut settled = [None; N_LEGS];
        let mut end = |i| self.leg_at((q1, v1, pitch1), &mut end_kin, i);
        let body1 = self.body_at(q1, pitch1);
        let (pending, n) = self.pending_events(state, e);
        for &event in &pending[..n] {
            let c0 = self.crossing(event, &state.anchors, &mut |i| e.kin[i], || body0);
            if c0 <= 0.0 {
                continue;
            }
            let unchanged = match event {
                Event::Touchdown(i) => self.stays_free(&e.kin[i], i, &state.q, q1),
                Event::LiftOff(i) | Event::Normal { leg: i, .. } | Event::Slip { leg: i, .. } => {
                    *settled[i].get_or_insert_with(|| {
                        let x0 = state.anchors[i].unwrap_or(e.kin[i].tip.x);
                        self.keeps_contact(e, i, x0, (q1, v1, pitch1))
                    })
                }
                Event::Body => false,
            };
            if unchanged {
                continue;
            }
            let c1 = self.crossing(event, &state.anchors, &mut end, || body1);
            if c1 <= 0.0 {
                let s = c0 / (c0 - c1);
                // A normal force that fades out approaches zero only asymptotically (Zeno):
                // within a coarser resolution it counts as switched, and the step takes it
                // as a switch of regime; so does the body's touch, which only is recorded.
                let passive = matches!(
                    event,
                    Event::Normal { .. } | Event::Slip { .. } | Event::Body
                );
                if passive && s * h < NORMAL_EVENT_RESOLUTION_S {
                    continue;
                }
                if earliest.is_none_or(|(_, best, _, _)| s < best) {
                    earliest = Some((event, s, c0, c1));
                }
            }
        }
        let Some((event, s, c0, c1)) = earliest else {
            return Ok(None);
        };
        if (1.0 - s) * h <= EVENT_RESOLUTION_S {
            return Ok(None);
        }
        // bracket [a, b]: the event has not happened at a, has at b
        let (mut a, mut ca, mut b, mut cb) = (0.0, c0, h, c1);
        let mut at_b = (*q1, *v1);
        let mut side = 0i8;
        for _ in 0..MAX_EVENT_ITERATIONS {
            if b - a <= EVENT_RESOLUTION_S {
                break;
            }
            let m = (a + (b - a) * ca / (ca - cb))
                .clamp(a + 0.25 * EVENT_RESOLUTION_S, b - 0.25 * EVENT_RESOLUTION_S);
            let (qm, vm) = implicit_step(self.model, state, e, m)?;
            // only the event's leg, or the body, at the trial point
            let pitch = libm::sincos(qm[BETA]);
            let mut kin = [None; N_LEGS];
            let cm = self.crossing(
                event,
                &state.anchors,
                &mut |i| self.leg_at((&qm, &vm, pitch), &mut kin, i),
                || self.body_at(&qm, pitch),
            );
            if cm <= 0.0 {
                (b, cb, at_b) = (m, cm, (qm, vm));
                if side == -1 {
                    ca *= 0.5;
                }
                side = -1;
            } else {
                (a, ca) = (m, cm);
                if side == 1 {
                    cb *= 0.5;
                }
                side = 1;
            }
        }
        Ok(Some(Located {
            event,
            h: b,
            end: at_b,
        }))
    }

    /// `N + 1` linearly-implicit Euler steps across `h` from `state` (forces in `e`), each
    /// sub-step linearized at its start; `inner` receives the evaluations at the inner points.
    #[inline(always)]
    fn euler_path<const N: usize>(
        &self,
        (state, e, h): (&SimState, &Evaluation, f64),
        inner: &mut [Evaluation; N],
        refs: &mut impl FnMut(f64, &mut [LegRef; N_LEGS]),
    ) -> Result<Path<N>, SimError> {
        let sub = h / (N + 1) as f64;
        let (mut q, mut v) = implicit_step(self.model, state, e, sub)?;
        let mut inner_v = [Vec9::zeros(); N];
        let start = regime(e);
        let mut same_regime = true;
        for (k, ev) in inner.iter_mut().enumerate() {
            let point = SimState {
                t: state.t + (k + 1) as f64 * sub,
                q,
                v,
                anchors: state.anchors,
                next_dt_s: None,
            };
            ev.pitch = legs_into(self.model, &q, &v, &mut ev.kin);
            refs(point.t, &mut ev.refs);
            evaluate_into(self.model, self.terrain, ev, &q, &v, &state.anchors);
            inner_v[k] = v;
            same_regime &= regime(ev) == start;
            (q, v) = implicit_step(self.model, &point, ev, sub)?;
        }
        Ok(Path {
            end: (q, v),
            inner_v,
            same_regime,
        })
    }

    /// The sums over a path's inner points (their evaluations `inner`) of the electrical
    /// power and of the power of the non-conservative forces (W): what the step's energy
    /// needs, computed only for the step that is accepted.
    fn path_powers<const N: usize>(
        &self,
        anchors: &[Option<f64>; N_LEGS],
        inner: &[Evaluation; N],
        path: &Path<N>,
    ) -> (f64, f64) {
        inner
            .iter()
            .zip(&path.inner_v)
            .fold((0.0, 0.0), |(p, w), (ev, v)| {
                let electrical = self.model.params().electronics_power_w
                    + (0..N_LEGS)
                        .map(|i| ev.drives[i].power_w(self.model, v[phi(i)]))
                        .sum::<f64>();
                (p + electrical, w + self.energy_flows(anchors, v, ev).1)
            })
    }

    /// One step of the adaptive scheme (module docs): from `state` towards `t_end`, at most
    /// `tol.max_dt_s` long, shortened to end just past the earliest event and until the
    /// error estimate is within the tolerance.
    fn adaptive(
        &self,
        state: &mut SimState,
        t_end: f64,
        tol: Tolerance,
        refs: &mut impl FnMut(f64, &mut [LegRef; N_LEGS]),
        e: &mut Evaluation,
        (mid, thirds_at): (&mut [Evaluation; 1], &mut [Evaluation; 2]),
    ) -> Result<StepReport, SimError> {
        let mut held = [None; N_LEGS];
        self.eval(state, refs, e, &held);
        let mut report = self.report(state, e, 0.0);
        let remaining = t_end - state.t;
        // `h_err` is the step the error control allows; `h` may be shorter, to end at an
        // event or at `t_end`.
        let mut h_err = state.next_dt_s.unwrap_or(tol.max_dt_s).min(tol.max_dt_s);
        let mut h = h_err.min(remaining);
        let (mut attempts, mut splits) = (0, 0);
        loop {
            attempts += 1;
            let (mut q1, mut v1) = implicit_step(self.model, state, e, h)?;
            if let Some(Located { event, h: at, end }) =
                self.locate_event(state, e, (h, &q1, &v1), report.body_clearance_m)?
            {
                splits += 1;
                if splits > MAX_EVENT_SPLITS {
                    return Err(SimError::BlowUp {
                        t_s: state.t,
                        reason: format!(
                            "{MAX_EVENT_SPLITS} events located in one step without end ({event:?} the last)"
                        ),
                        state: Box::new(state.clone()),
                    });
                }
                if at > EVENT_RESOLUTION_S {
                    h = at;
                    (q1, v1) = end;
                } else {
                    // The event is (all but) now: a tip changes contact at once.
                    let leg = match event {
                        Event::Touchdown(i) => Some((i, true)),
                        Event::LiftOff(i) => Some((i, false)),
                        Event::Normal { .. } | Event::Slip { .. } | Event::Body => None,
                    };
                    // (once per leg and step: a second flip would undo the first)
                    if let Some((i, contact)) = leg
                        && held[i].is_none()
                    {
                        held[i] = Some(contact);
                        self.eval(state, refs, e, &held);
                        continue;
                    }
                }
            }
            let halves = self.euler_path((state, e, h), mid, refs)?;
            let (q2, v2) = halves.end;
            let thirds = match tol.levels {
                Levels::Two => None,
                Levels::Three => Some(self.euler_path((state, e, h), thirds_at, refs)?),
            };
            // the second-order values: the halves' extrapolation, and the thirds'
            let (q22, v22) = (2.0 * q2 - q1, 2.0 * v2 - v1);
            let third_order = thirds.as_ref().map(|t| {
                let (q3, v3) = t.end;
                let (q32, v32) = (3.0 * q3 - 2.0 * q2, 3.0 * v3 - 2.0 * v2);
                (q32, v32, q32 + 0.5 * (q32 - q22), v32 + 0.5 * (v32 - v22))
            });
            let err = match third_order {
                None => error_norm(&(q2 - q1), &(v2 - v1)),
                Some((q32, v32, q33, v33)) => error_norm(&(q33 - q32), &(v33 - v32)),
            } / tol.tolerance;
            if err <= 1.0 || h <= MIN_ADAPTIVE_DT_S || attempts >= MAX_ATTEMPTS {
                let smooth = halves.same_regime && thirds.as_ref().is_none_or(|t| t.same_regime);
                let (p0, w0) = (report.power_w, report.external_power_w);
                // Where a contact's normal force, its slip or a drive's voltage limit switched
                // within the step, the paths were linearized in different regimes, and their
                // extrapolation can create energy (a standing robot hovers): the finest path
                // stands, with its energy.
                let halves_powers = || self.path_powers(&state.anchors, mid, &halves);
                let (end, power_w, work_j) = match (&thirds, third_order, smooth) {
                    // Richardson extrapolation, second order; its energy is the midpoint rule
                    (None, _, true) => {
                        let (p, w) = halves_powers();
                        ((q22, v22), p, h * w)
                    }
                    (None, _, false) => {
                        let (p, w) = halves_powers();
                        ((q2, v2), 0.5 * (p0 + p), 0.5 * h * (w0 + w))
                    }
                    // third order, and its energy the same combination of the paths' rules
                    (Some(t), Some((_, _, q33, v33)), true) => {
                        let (p2, w2) = halves_powers();
                        let (p3, w3) = self.path_powers(&state.anchors, thirds_at, t);
                        ((q33, v33), 1.5 * p3 - 2.0 * p2, h * (1.5 * w3 - 2.0 * w2))
                    }
                    (Some(t), _, _) => {
                        let (p3, w3) = self.path_powers(&state.anchors, thirds_at, t);
                        (t.end, (p0 + p3) / 3.0, h / 3.0 * (w0 + w3))
                    }
                };
                (state.q, state.v) = end;
                report.power_w = power_w;
                report.external_work_j = Some(work_j);
                state.t += h;
                // a step cut short by an event or `t_end` says little about the next one
                let next = (h * growth(err, tol.levels)).max(if h < h_err { h_err } else { 0.0 });
                state.next_dt_s = Some(next.clamp(MIN_ADAPTIVE_DT_S, tol.max_dt_s));
                report.dt_s = h;
                report.substeps = attempts;
                return Ok(report);
            }
            h_err = (h * growth(err, tol.levels)).max(MIN_ADAPTIVE_DT_S);
            h = h_err;
        }
    }

    fn rk4(
        &self,
        state: &mut SimState,
        dt: f64,
        refs: &mut impl FnMut(f64, &mut [LegRef; N_LEGS]),
        e: &mut Evaluation,
    ) -> Result<StepReport, SimError> {
        self.eval(state, refs, e, &[None; N_LEGS]);
        let mut report = self.report(state, e, dt);
        report.substeps = 1;
        let mut x = SVector::<f64, { 2 * NQ }>::zeros();
        x.fixed_rows_mut::<NQ>(0).copy_from(&state.q);
        x.fixed_rows_mut::<NQ>(NQ).copy_from(&state.v);
        let anchors = state.anchors;
        let mut singular = false;
        let mut derivative = |v: &Vec9, e: &Evaluation| {
            let a = e.mass.solve(&e.force).unwrap_or_else(|| {
                singular = true;
                Vec9::zeros()
            });
            let mut dx = SVector::<f64, { 2 * NQ }>::zeros();
            dx.fixed_rows_mut::<NQ>(0).copy_from(v);
            dx.fixed_rows_mut::<NQ>(NQ).copy_from(&a);
            dx
        };
        // the first stage is the evaluation at the step's start, which `eval` made
        let k1 = derivative(&state.v, e);
        let next = rk4_step(
            |t, x| {
                let q: Vec9 = x.fixed_rows::<NQ>(0).into_owned();
                let v: Vec9 = x.fixed_rows::<NQ>(NQ).into_owned();
                e.pitch = legs_into(self.model, &q, &v, &mut e.kin);
                refs(t, &mut e.refs);
                evaluate_into(self.model, self.terrain, e, &q, &v, &anchors);
                derivative(&v, e)
            },
            (state.t, &x, k1),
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
            x = rk4_step(f, (k as f64 * h, &x, f(k as f64 * h, &x)), h);
        }
        let t = 5.0_f64;
        assert!((x.x - t.cos()).abs() < 1e-8 && (x.y + t.sin()).abs() < 1e-8);
    }

    #[test]
    fn each_tolerance_is_checked_by_name() {
        let bad = Integrator::Adaptive {
            tolerance: DEFAULT_TOLERANCE,
            friction_tolerance: 0.0,
            max_dt_s: DEFAULT_MAX_DT_S,
        };
        let msg = bad.validate().unwrap_err().to_string();
        assert!(msg.contains("friction_tolerance = 0"), "{msg}");
        assert!(Integrator::default().validate().is_ok());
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

    /// Whenever the event search skips a free leg's end kinematics, the leg's tip is in fact
    /// above the ground at the end: random states and steps (up to 8 ms, any speed) on a rough
    /// profile. Most free legs are skipped, so the test sees the bound at work.
    #[test]
    fn a_leg_that_stays_free_is_above_the_ground() {
        use rand::{RngExt, SeedableRng};
        let model = Model::zebro();
        let terrain =
            Terrain::Profile(crate::terrain::Profile::rough(3, -3.0, 6.0, 0.02, 0.04).unwrap());
        let env = Env {
            model: &model,
            terrain: &terrain,
        };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (mut free, mut skipped) = (0, 0);
        for _ in 0..20_000 {
            let mut q0 = Vec9::zeros();
            q0[X] = rng.random_range(-1.0..1.0);
            q0[Z] = rng.random_range(0.05..0.3);
            q0[BETA] = rng.random_range(-0.5..0.5);
            for i in 0..N_LEGS {
                q0[phi(i)] = rng.random_range(-20.0..20.0);
            }
            let v = Vec9::from_fn(|_, _| rng.random_range(-30.0..30.0));
            let q1 = q0 + rng.random_range(1e-6..8e-3) * v;
            for i in 0..N_LEGS {
                let k0 = LegKinematics::new(&model, &q0, &v, i);
                if env.gap(&k0) <= 0.0 {
                    continue;
                }
                free += 1;
                if env.stays_free(&k0, i, &q0, &q1) {
                    skipped += 1;
                    let k1 = LegKinematics::new(&model, &q1, &v, i);
                    assert!(env.gap(&k1) > 0.0, "leg {i}: q0 {q0:?}, q1 {q1:?}");
                }
            }
        }
        assert!(skipped > free / 2, "{skipped} of {free} skipped");
    }

    /// Whenever the event search skips a touching leg's end kinematics, the leg has in fact
    /// neither lifted off nor switched its normal force or slip at the end: random legs from
    /// 2 mm deep to 0.2 mm above a rough profile, random steps, with and without friction.
    /// Over a quarter are kept, so the test sees the bound at work.
    #[test]
    fn a_leg_that_keeps_contact_switches_nothing() {
        use rand::{RngExt, SeedableRng};
        let terrain =
            Terrain::Profile(crate::terrain::Profile::rough(5, -3.0, 6.0, 0.02, 0.04).unwrap());
        for friction in [None, Some(0.6)] {
            let mut params = crate::ModelParams::zebro();
            params.contact.friction = friction;
            let model = Model::new(params).unwrap();
            let env = Env {
                model: &model,
                terrain: &terrain,
            };
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
            let (mut touching, mut kept) = (0, 0);
            for _ in 0..20_000 {
                let i = rng.random_range(0..N_LEGS);
                let mut q0 = Vec9::zeros();
                q0[X] = rng.random_range(-1.0..1.0);
                q0[Z] = 0.15;
                q0[BETA] = rng.random_range(-0.3..0.3);
                q0[phi(i)] = rng.random_range(-0.8..0.8)
                    + std::f64::consts::TAU * f64::from(rng.random_range(-3..3));
                // the tip from 2 mm deep to 0.2 mm above the ground
                let k = LegKinematics::new(&model, &q0, &Vec9::zeros(), i);
                q0[Z] -= env.gap(&k) + rng.random_range(-2e-3..2e-4);
                let scale = rng.random_range(0.01..1.0);
                let v = Vec9::from_fn(|_, _| scale * rng.random_range(-10.0..10.0));
                let q1 = q0 + rng.random_range(1e-6..4e-3) * v;
                let v1 = v + Vec9::from_fn(|_, _| scale * rng.random_range(-1.0..1.0));
                let mut e = Evaluation::default();
                e.kin[i] = LegKinematics::new(&model, &q0, &v, i);
                let (k0, k1) = (e.kin[i], LegKinematics::new(&model, &q1, &v1, i));
                let x0 = k0.tip.x + rng.random_range(-1e-3..1e-3);
                let f0 = env.raw_normal_force(&k0);
                let m0 = env.friction_margin(&k0, x0);
                e.contact_k[i] =
                    V2::new(f64::from(u8::from(m0 > 0.0)), f64::from(u8::from(f0 > 0.0)));
                touching += 1;
                if env.keeps_contact(&e, i, x0, (&q1, &v1, libm::sincos(q1[BETA]))) {
                    kept += 1;
                    let at = format!("{friction:?}, leg {i}: q0 {q0:?}, q1 {q1:?}, v1 {v1:?}");
                    assert!(env.gap(&k1) < model.params().contact.release_gap_m, "{at}");
                    assert_eq!(env.raw_normal_force(&k1) > 0.0, f0 > 0.0, "{at}");
                    assert_eq!(env.friction_margin(&k1, x0) > 0.0, m0 > 0.0, "{at}");
                }
            }
            assert!(
                kept > touching / 4,
                "{friction:?}: {kept} of {touching} kept"
            );
        }
    }
}
