//! hexsim: the sagittal-plane model of the hexapod Zebro (thesis Chapter 2 Section 2-1 and
//! Section 4-3).
//!
//! Its modules (each re-exported here once, so that every item has one path):
//! - `model`: parameters with the thesis's values (Tables 4-2..4-6) and the validated,
//!   immutable [`Model`].
//! - `state`: the small serializable [`SimState`] `(t, q, q̇, contact anchors)` and the
//!   coordinate indices [`X`], [`Z`], [`BETA`], [`phi`].
//! - `kinematics`: hinge, leg CoM and tip positions, velocities, Jacobians (Eq. 2-26, 2-27,
//!   2-37), body corners ([`LegKinematics`]).
//! - `dynamics`: `M(q) q̈ + b(q, q̇) + G(q) = τ + Jᵀ F` (Eq. 2-19, 2-21) from body Jacobians;
//!   energies.
//! - `drive`: the PD tracker (Eq. 4-44) and the DC drives (Eq. 2-29..2-35).
//! - `terrain`: ground profiles and the body-ground test ([`Terrain`]).
//! - `measures`: velocity, power, cost of transport, specific resistance, tracking error
//!   ([`Measures`], [`Interval`]).
//! - `integrate`: the adaptive linearly-implicit scheme with events, the fixed-step one,
//!   RK4, blow-up detection, and the [`Simulator`] facade.
//! - `arrowhead`: the symmetric arrowhead matrices and their Schur-complement solve.
//!
//! hexsim knows nothing of gaits or learning: the legs' references come in as a function
//! of time.

mod arrowhead;
mod drive;
mod dynamics;
mod integrate;
mod kinematics;
mod measures;
mod model;
mod state;
mod terrain;

pub use arrowhead::Arrowhead;
pub use drive::LegRef;
pub use dynamics::{kinetic_energy, mass_matrix, potential_energy};
pub use integrate::{
    DEFAULT_FRICTION_TOLERANCE, DEFAULT_MAX_DT_S, DEFAULT_TOLERANCE, Integrator, SimError,
    Simulator, StepReport, VELOCITY_ERROR_SCALE_S,
};
pub use kinematics::LegKinematics;
pub use measures::{Accumulator, Interval, Measures, specific_resistance};
pub use model::{
    BackEmf, Body, Contact, Gearbox, Legs, Model, ModelParams, Motor, N_LEGS, ParamError, Pd,
};
pub use state::{BETA, NQ, SimState, Vec9, X, Z, phi};
pub use terrain::{Profile, Terrain, TerrainError};
