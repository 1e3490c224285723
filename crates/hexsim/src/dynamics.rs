//! Equations of motion `M(q) q̈ + b(q, q̇) + G(q) = τ + Σ J_tipᵀ F` (Eq. 2-19, 2-21), derived
//! from the body Jacobians rather than Appendix A (docs/conventions.md):
//!
//! - `M = diag(m_b, m_b, I_b) + Σ_i [m_l J_iᵀ J_i + I_l w_iᵀ w_i] + (n² J_m + J_g) on φ_i`, with
//!   `J_i` the Jacobian of leg `i`'s centre of mass and `w_i = e_β − e_φi` its angular rate;
//! - `b = Σ_i m_l J_iᵀ (J̇_i q̇)`, the velocity-product (Coriolis and centripetal) terms;
//! - `G = ∂/∂q Σ m g z`, gravity;
//! - `τ` the drive torques on the φ coordinates (Section 2-1-2), `F` the contact forces at the
//!   tips (Section 2-1-3, Eq. 2-36).
//!
//! Dimensions: q, q̇, forces are 9-vectors `[x, z, β, φ_1..φ_6]`; `M` is a symmetric
//! [`Arrowhead`].

use nalgebra::Vector2;

use crate::arrowhead::Arrowhead;
use crate::kinematics::LegKinematics;
use crate::state::{BETA, SimState, Vec9, X, Z, phi};
use crate::{Model, N_LEGS};

/// The mass matrix `M(q)` (Eq. 2-15, 2-16) from the legs' kinematics.
pub fn mass_matrix_from(model: &Model, kin: &[LegKinematics; N_LEGS]) -> Arrowhead {
    let mut m = Arrowhead::zeros();
    mass_matrix_into(model, kin, &mut m);
    m
}

/// [`mass_matrix_from`] written into `m` (the integrator's scratch: no copy of the matrix).
pub fn mass_matrix_into(model: &Model, kin: &[LegKinematics; N_LEGS], m: &mut Arrowhead) {
    let l = model.params().legs;
    let half = l.length_m / 2.0;
    *m = Arrowhead::zeros();
    let mb = model.params().body.mass_kg;
    m.a[(0, 0)] = mb;
    m.a[(1, 1)] = mb;
    m.a[(2, 2)] = model.body_inertia_kg_m2;
    let w = Vector2::new(l.mass_kg, l.mass_kg);
    for (i, k) in kin.iter().enumerate() {
        m.add_point(i, k.beta_jacobian(half), k.leg_jacobian(half), w);
        // rotation of the leg (ω = β̇ − φ̇) and the reflected rotor and gear inertia
        m.a[(2, 2)] += model.leg_inertia_kg_m2;
        m.b[i].z -= model.leg_inertia_kg_m2;
    }
    m.d = [model.leg_diagonal_kg_m2; N_LEGS];
}

/// `M(q)` of a state.
pub fn mass_matrix(model: &Model, state: &SimState) -> Arrowhead {
    mass_matrix_from(model, &crate::kinematics::legs(model, state))
}

/// `−b(q, q̇) − G(q)`: the velocity-product and gravity forces moved to the right-hand side.
pub fn passive_forces(model: &Model, kin: &[LegKinematics; N_LEGS], beta_dot: f64) -> Vec9 {
    let p = model.params();
    let g = p.gravity_m_s2;
    let half = p.legs.length_m / 2.0;
    let mut f = Vec9::zeros();
    f[Z] = -p.body.mass_kg * g;
    for (i, k) in kin.iter().enumerate() {
        // m_l (J̇ q̇ + g e_z), projected by J_iᵀ
        let w = p.legs.mass_kg * (k.velocity_product(half, beta_dot) + Vector2::new(0.0, g));
        add_point_force(&mut f, i, k, half, -w);
    }
    f
}

/// Adds `Jᵀ F` for a force `F` (N) at distance `s` (m) from leg `i`'s hinge.
pub fn add_point_force(f: &mut Vec9, i: usize, k: &LegKinematics, s: f64, force: Vector2<f64>) {
    f[X] += force.x;
    f[Z] += force.y;
    f[BETA] += k.beta_jacobian(s).dot(&force);
    f[phi(i)] += k.leg_jacobian(s).dot(&force);
}

/// Kinetic energy `½ q̇ᵀ M q̇` (J), Eq. 2-15.
pub fn kinetic_energy(model: &Model, state: &SimState) -> f64 {
    0.5 * state.v.dot(&mass_matrix(model, state).mul(&state.v))
}

/// Potential energy `Σ m g z` of the body and the legs' centres of mass (J), Eq. 2-24.
pub fn potential_energy(model: &Model, state: &SimState) -> f64 {
    potential_energy_from(model, state.q[Z], &crate::kinematics::legs(model, state))
}

/// Potential energy (J) from the body height `z` (m) and the legs' kinematics.
pub fn potential_energy_from(model: &Model, z: f64, kin: &[LegKinematics; N_LEGS]) -> f64 {
    let p = model.params();
    let half = p.legs.length_m / 2.0;
    let legs: f64 = kin
        .iter()
        .map(|k| p.legs.mass_kg * (k.hinge.y + half * k.dir.y))
        .sum();
    p.gravity_m_s2 * (p.body.mass_kg * z + legs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gravity_only_at_rest_is_the_weight() {
        let m = Model::zebro();
        let s = SimState::at_rest(0.15);
        let k = crate::kinematics::legs(&m, &s);
        let f = passive_forces(&m, &k, 0.0);
        assert!((f[Z] + 10.6 * 9.81).abs() < 1e-12);
        assert!(f[X].abs() < 1e-15);
        // legs hanging straight down have no gravity torque
        for i in 0..N_LEGS {
            assert!(f[phi(i)].abs() < 1e-15);
        }
        // a horizontal leg pointing backwards feels m g l/2 pulling it down (φ decreasing
        // when the leg points backwards means rotating down)
        let mut s = s;
        s.q[phi(0)] = std::f64::consts::FRAC_PI_2;
        let k = crate::kinematics::legs(&m, &s);
        let f = passive_forces(&m, &k, 0.0);
        assert!(
            (f[phi(0)] + 0.1 * 9.81 * 0.075).abs() < 1e-12,
            "{}",
            f[phi(0)]
        );
    }
}
