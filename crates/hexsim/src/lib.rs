//! hexsim: the sagittal-plane model of the hexapod Zebro (thesis Chapter 2 Section 2-1 and
//! Section 4-3).
//!
//! - [`model`]: parameters with the thesis's values (Tables 4-2..4-6) and the validated,
//!   immutable [`Model`].
//! - [`state`]: the small serializable [`SimState`] `(t, q, q̇, contact anchors)`.
//! - [`kinematics`]: hinge, leg CoM and tip positions, velocities, Jacobians (Eq. 2-26, 2-27,
//!   2-37), body corners.
//! - [`dynamics`]: `M(q) q̈ + b(q, q̇) + G(q) = τ + Jᵀ F` (Eq. 2-19, 2-21) from body Jacobians;
//!   energies.
//! - [`drive`]: the PD tracker (Eq. 4-44) and the DC drives (Eq. 2-29..2-35).
//! - [`terrain`]: ground profiles and the body-ground test.
//! - [`measures`]: velocity, power, cost of transport, specific resistance, tracking error.
//! - [`integrate`]: the linearly-implicit step with touchdown events, RK4, blow-up
//!   detection, and the [`Simulator`] facade.
//! - [`arrowhead`]: the symmetric arrowhead matrices and their Schur-complement solve.
//!
//! hexsim knows nothing of gaits or learning: the legs' references come in as a function
//! of time.

pub mod arrowhead;
pub mod drive;
pub mod dynamics;
pub mod integrate;
pub mod kinematics;
pub mod measures;
pub mod model;
pub mod state;
pub mod terrain;

pub use drive::{DriveOutput, LegRef};
pub use integrate::{Integrator, SimError, Simulator, StepReport};
pub use measures::{Accumulator, Interval, Measures, specific_resistance};
pub use model::{Model, ModelParams, N_LEGS, ParamError};
pub use state::{SimState, Vec9};
pub use terrain::{Profile, Terrain, TerrainError};
