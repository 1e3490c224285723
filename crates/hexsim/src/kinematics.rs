//! Kinematics of the sagittal-plane model (Eq. 2-26, 2-27, 2-37, with the sign convention of
//! docs/conventions.md): hinge, leg centre of mass and tip positions, velocities and Jacobians.
//!
//! Leg `i` is hinged on the body axis at `h_i = (x, z) + p_i (cos β, sin β)` and points along
//! `d_i = (sin θ_i, −cos θ_i)` with the absolute leg angle `θ_i = β − φ_i`. Its centre of mass
//! is at `h_i + (l/2) d_i` and its tip at `h_i + l d_i`. Every point of leg `i` depends only on
//! `x, z, β, φ_i`, so its Jacobian has four non-zero columns: `[e_x, e_z, ∂/∂β, ∂/∂φ_i]`.

use nalgebra::Vector2;

use crate::state::{BETA, SimState, X, Z, phi};
use crate::{Model, N_LEGS};

/// Positions, directions and velocities of one leg.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LegKinematics {
    /// Absolute leg angle θ = β − φ (rad).
    pub theta: f64,
    /// Its rate θ̇ = β̇ − φ̇ (rad/s).
    pub theta_dot: f64,
    /// Unit vector hinge → tip, `d = (sin θ, −cos θ)`.
    pub dir: Vector2<f64>,
    /// `∂d/∂θ = (cos θ, sin θ)`.
    pub dir_perp: Vector2<f64>,
    /// Hinge offset from the body CoM in the world, `p (cos β, sin β)` (m).
    pub hinge_offset: Vector2<f64>,
    /// `∂hinge/∂β = p (−sin β, cos β)` (m/rad).
    pub hinge_perp: Vector2<f64>,
    /// Hinge position (m).
    pub hinge: Vector2<f64>,
    /// Tip position (m).
    pub tip: Vector2<f64>,
    /// Tip velocity (m/s).
    pub tip_vel: Vector2<f64>,
}

impl LegKinematics {
    /// Leg `i`'s kinematics at `(q, q̇)`.
    pub fn new(model: &Model, q: &crate::Vec9, v: &crate::Vec9, i: usize) -> Self {
        Self::with_pitch(model, q, v, i, libm::sincos(q[BETA]))
    }

    /// As [`LegKinematics::new`], with `(sin β, cos β)` given (shared by the six legs).
    pub fn with_pitch(
        model: &Model,
        q: &crate::Vec9,
        v: &crate::Vec9,
        i: usize,
        (sb, cb): (f64, f64),
    ) -> Self {
        let p = model.params().legs.hinge_offsets_m[i];
        let l = model.params().legs.length_m;
        let theta = q[BETA] - q[phi(i)];
        let theta_dot = v[BETA] - v[phi(i)];
        let (st, ct) = libm::sincos(theta);
        let dir = Vector2::new(st, -ct);
        let dir_perp = Vector2::new(ct, st);
        let hinge_offset = Vector2::new(p * cb, p * sb);
        let hinge_perp = Vector2::new(-p * sb, p * cb);
        let base = Vector2::new(q[X], q[Z]);
        let hinge = base + hinge_offset;
        let tip = hinge + l * dir;
        let tip_vel = Vector2::new(v[X], v[Z]) + hinge_perp * v[BETA] + l * dir_perp * theta_dot;
        Self {
            theta,
            theta_dot,
            dir,
            dir_perp,
            hinge_offset,
            hinge_perp,
            hinge,
            tip,
            tip_vel,
        }
    }

    /// Column β of the Jacobian of the point at distance `s` (m) from the hinge; the
    /// columns x and z are the unit vectors.
    pub fn beta_jacobian(&self, s: f64) -> Vector2<f64> {
        self.hinge_perp + s * self.dir_perp
    }

    /// Column φ of the Jacobian of the point at distance `s` (m) from the hinge.
    pub fn leg_jacobian(&self, s: f64) -> Vector2<f64> {
        -s * self.dir_perp
    }

    /// `J̇ q̇` of the point at distance `s` from the hinge: its acceleration at `q̈ = 0`,
    /// `−β̇² p (cos β, sin β) − θ̇² s d` (m/s²).
    pub fn velocity_product(&self, s: f64, beta_dot: f64) -> Vector2<f64> {
        -beta_dot * beta_dot * self.hinge_offset - self.theta_dot * self.theta_dot * s * self.dir
    }
}

/// Fills `out` with the kinematics of the six legs at `(q, q̇)`; returns `(sin β, cos β)`.
pub fn legs_into(
    model: &Model,
    q: &crate::Vec9,
    v: &crate::Vec9,
    out: &mut [LegKinematics; N_LEGS],
) -> (f64, f64) {
    let pitch = libm::sincos(q[BETA]);
    for (i, k) in out.iter_mut().enumerate() {
        *k = LegKinematics::with_pitch(model, q, v, i, pitch);
    }
    pitch
}

/// The kinematics of all six legs of a state.
pub fn legs(model: &Model, state: &SimState) -> [LegKinematics; N_LEGS] {
    let mut out = [LegKinematics::default(); N_LEGS];
    legs_into(model, &state.q, &state.v, &mut out);
    out
}

/// The four corners of the body box in the world (m), counter-clockwise from rear-bottom;
/// `(sb, cb)` is `(sin β, cos β)`.
pub fn body_corners(model: &Model, q: &crate::Vec9, (sb, cb): (f64, f64)) -> [Vector2<f64>; 4] {
    let b = model.params().body;
    let (hl, hh) = (b.length_m / 2.0, b.height_m / 2.0);
    [(-hl, -hh), (hl, -hh), (hl, hh), (-hl, hh)]
        .map(|(bx, bz)| Vector2::new(q[X] + cb * bx - sb * bz, q[Z] + sb * bx + cb * bz))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Vec9;
    use crate::state::Z;

    #[test]
    fn leg_straight_down_at_rest() {
        let m = Model::zebro();
        let s = SimState::at_rest(0.15);
        let k = legs(&m, &s);
        for (i, leg) in k.iter().enumerate() {
            let p = m.params().legs.hinge_offsets_m[i];
            assert!((leg.tip.x - p).abs() < 1e-15);
            assert!(leg.tip.y.abs() < 1e-15);
        }
    }

    #[test]
    fn positive_phi_points_backwards() {
        let m = Model::zebro();
        let mut s = SimState::at_rest(0.15);
        s.q[phi(2)] = 0.3;
        let k = LegKinematics::new(&m, &s.q, &s.v, 2);
        assert!(k.tip.x < 0.0);
    }

    #[test]
    fn tip_velocity_matches_finite_difference_of_position() {
        let m = Model::zebro();
        let q = Vec9::from_column_slice(&[0.3, 0.12, 0.2, 0.5, -1.0, 2.0, 0.1, -0.3, 4.0]);
        let v = Vec9::from_column_slice(&[0.4, -0.2, 1.5, 3.0, -2.0, 1.0, 0.5, 7.0, -1.0]);
        let h = 1e-7;
        for i in 0..N_LEGS {
            let k0 = LegKinematics::new(&m, &q, &v, i);
            let k1 = LegKinematics::new(&m, &(q + h * v), &v, i);
            let fd = (k1.tip - k0.tip) / h;
            assert!((fd - k0.tip_vel).norm() < 1e-5, "leg {i}");
            // the Jacobian gives the same velocity
            let l = m.params().legs.length_m;
            let jv = Vector2::new(v[X], v[Z])
                + k0.beta_jacobian(l) * v[BETA]
                + k0.leg_jacobian(l) * v[phi(i)];
            assert!((jv - k0.tip_vel).norm() < 1e-12);
        }
    }

    #[test]
    fn corners_span_the_box() {
        let m = Model::zebro();
        let c = body_corners(&m, &SimState::at_rest(0.15).q, (0.0, 1.0));
        assert!((c[1].x - c[0].x - 0.464).abs() < 1e-12);
        assert!((c[3].y - c[0].y - 0.06).abs() < 1e-12);
    }
}
