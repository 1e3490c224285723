//! The simulation state: exactly what a restart needs.

use nalgebra::SVector;
use serde::{Deserialize, Serialize};

use crate::N_LEGS;

/// Number of generalized coordinates: `q = [x, z, β, φ_1..φ_6]` (Eq. 2-25).
pub const NQ: usize = 3 + N_LEGS;

/// A vector of generalized coordinates, velocities or forces (dim 9).
pub type Vec9 = SVector<f64, NQ>;

/// Index of the body's forward position x (m).
pub const X: usize = 0;
/// Index of the body's height z (m).
pub const Z: usize = 1;
/// Index of the body pitch β (rad, counter-clockwise positive).
pub const BETA: usize = 2;

/// Index of leg `i`'s angle φ_i (rad, 0 straight down, positive backwards), `i` from 0.
pub const fn phi(i: usize) -> usize {
    3 + i
}

/// The state of a simulation: time, coordinates, velocities and the contact anchors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimState {
    /// Simulated time (s).
    pub t: f64,
    /// Generalized coordinates `q = [x, z, β, φ_1..φ_6]` (m, m, rad, rad…).
    pub q: Vec9,
    /// Generalized velocities `q̇` (m/s, m/s, rad/s, rad/s…).
    pub v: Vec9,
    /// For each leg in ground contact, the tip's x at touchdown, `x_0` of Eq. 2-36 (m).
    pub anchors: [Option<f64>; N_LEGS],
    /// The adaptive integrator's proposal for its next step (s); `None` at the start of an
    /// episode (it then tries its longest step). Part of the state so that a run continued
    /// from a saved state takes the same steps.
    #[serde(default)]
    pub next_dt_s: Option<f64>,
}

impl SimState {
    /// The start state of Table 5-3: the body at height `z` (m), everything else zero.
    pub fn at_rest(z: f64) -> Self {
        let mut q = Vec9::zeros();
        q[Z] = z;
        Self {
            t: 0.0,
            q,
            v: Vec9::zeros(),
            anchors: [None; N_LEGS],
            next_dt_s: None,
        }
    }
}
