//! Symmetric arrowhead matrices `[A B; Bᵀ diag(d)]` and their solution by a Schur complement.
//!
//! The mass matrix of the robot has this shape: the body block `A` (x, z, β; 3 × 3), one
//! coupling column `b_i ∈ R³` per leg, and a diagonal `d` for the legs (each leg couples to the
//! body but not to another leg). So do the contact and drive stiffness and damping added by
//! the linearly-implicit integrator. A solve costs a 3 × 3 factorization plus O(6) work
//! instead of a 9 × 9 one.

use nalgebra::{Matrix3, SMatrix, Vector2, Vector3};

use crate::N_LEGS;
use crate::state::{NQ, Vec9};

/// `[A B; Bᵀ diag(d)]` with `A` symmetric 3 × 3, `B = [b_1 … b_6]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arrowhead {
    /// The body block (x, z, β).
    pub a: Matrix3<f64>,
    /// The coupling of each leg's φ with x, z, β.
    pub b: [Vector3<f64>; N_LEGS],
    /// The leg diagonal.
    pub d: [f64; N_LEGS],
}

impl Default for Arrowhead {
    fn default() -> Self {
        Self::zeros()
    }
}

impl Arrowhead {
    /// The zero matrix.
    pub fn zeros() -> Self {
        Self {
            a: Matrix3::zeros(),
            b: [Vector3::zeros(); N_LEGS],
            d: [0.0; N_LEGS],
        }
    }

    /// Adds `Jᵀ diag(w) J` for a point of leg `i` whose Jacobian is `J = [e_x, e_z, jb, jl]`
    /// in the columns x, z, β, φ_i (every point of a leg has this shape, see
    /// `crate::kinematics`).
    pub fn add_point(&mut self, i: usize, jb: Vector2<f64>, jl: Vector2<f64>, w: Vector2<f64>) {
        let (wbx, wby) = (w.x * jb.x, w.y * jb.y);
        self.a[(0, 0)] += w.x;
        self.a[(1, 1)] += w.y;
        self.a[(0, 2)] += wbx;
        self.a[(2, 0)] += wbx;
        self.a[(1, 2)] += wby;
        self.a[(2, 1)] += wby;
        self.a[(2, 2)] += wbx * jb.x + wby * jb.y;
        self.b[i] += Vector3::new(w.x * jl.x, w.y * jl.y, wbx * jl.x + wby * jl.y);
        self.d[i] += w.x * jl.x * jl.x + w.y * jl.y * jl.y;
    }

    /// The dense 9 × 9 matrix (for tests and checks).
    pub fn to_dense(&self) -> SMatrix<f64, NQ, NQ> {
        let mut m = SMatrix::<f64, NQ, NQ>::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.a);
        for i in 0..N_LEGS {
            m.fixed_view_mut::<3, 1>(0, 3 + i).copy_from(&self.b[i]);
            m.fixed_view_mut::<1, 3>(3 + i, 0)
                .copy_from(&self.b[i].transpose());
            m[(3 + i, 3 + i)] = self.d[i];
        }
        m
    }

    /// The product with a vector.
    pub fn mul(&self, x: &Vec9) -> Vec9 {
        let xb = x.fixed_rows::<3>(0).into_owned();
        let mut top = self.a * xb;
        let mut out = Vec9::zeros();
        for i in 0..N_LEGS {
            top += self.b[i] * x[3 + i];
            out[3 + i] = self.b[i].dot(&xb) + self.d[i] * x[3 + i];
        }
        out.fixed_rows_mut::<3>(0).copy_from(&top);
        out
    }

    /// The quadratic form `xᵀ · self · x` (for `M`, twice the kinetic energy).
    pub fn quadratic_form(&self, x: &Vec9) -> f64 {
        let xb = Vector3::new(x[0], x[1], x[2]);
        let mut q = xb.dot(&(self.a * xb));
        for i in 0..N_LEGS {
            let xi = x[3 + i];
            q += xi * (2.0 * self.b[i].dot(&xb) + self.d[i] * xi);
        }
        q
    }

    /// Solves `self · x = rhs` by the Schur complement of the leg diagonal:
    /// `(A − Σ b_i b_iᵀ / d_i) u = r_b − Σ b_i r_i / d_i`, then `x_i = (r_i − b_i·u) / d_i`.
    /// `None` if a leg diagonal is not positive or the complement is singular.
    pub fn solve(&self, rhs: &Vec9) -> Option<Vec9> {
        let mut s = self.a;
        let mut r = Vector3::new(rhs[0], rhs[1], rhs[2]);
        let mut inv = [0.0; N_LEGS];
        for i in 0..N_LEGS {
            if self.d[i] <= 0.0 || !self.d[i].is_finite() {
                return None;
            }
            inv[i] = 1.0 / self.d[i];
            let b = self.b[i];
            let w = b * inv[i];
            // the symmetric rank-one update s -= b bᵀ / d, lower triangle (solve_spd3 reads it)
            s[(0, 0)] -= w.x * b.x;
            s[(1, 0)] -= w.y * b.x;
            s[(2, 0)] -= w.z * b.x;
            s[(1, 1)] -= w.y * b.y;
            s[(2, 1)] -= w.z * b.y;
            s[(2, 2)] -= w.z * b.z;
            r -= w * rhs[3 + i];
        }
        let u = solve_spd3(&s, &r)?;
        let mut x = Vec9::zeros();
        x[0] = u.x;
        x[1] = u.y;
        x[2] = u.z;
        for i in 0..N_LEGS {
            x[3 + i] = (rhs[3 + i] - self.b[i].dot(&u)) * inv[i];
        }
        Some(x)
    }
}

/// Solves `s u = r` for a symmetric positive definite 3 × 3 `s`, of which only the lower
/// triangle is read, by an unrolled LDLᵀ factorization; `None` when a pivot is not positive
/// (not positive definite).
fn solve_spd3(s: &Matrix3<f64>, r: &Vector3<f64>) -> Option<Vector3<f64>> {
    let d0 = s[(0, 0)];
    if d0 <= 0.0 {
        return None;
    }
    let l10 = s[(1, 0)] / d0;
    let l20 = s[(2, 0)] / d0;
    let d1 = s[(1, 1)] - l10 * l10 * d0;
    if d1 <= 0.0 {
        return None;
    }
    let l21 = (s[(2, 1)] - l20 * l10 * d0) / d1;
    let d2 = s[(2, 2)] - l20 * l20 * d0 - l21 * l21 * d1;
    if d2.is_nan() || d2 <= 0.0 {
        return None;
    }
    // L y = r, D z = y, Lᵀ u = z
    let y0 = r.x;
    let y1 = r.y - l10 * y0;
    let y2 = r.z - l20 * y0 - l21 * y1;
    let u2 = y2 / d2;
    let u1 = y1 / d1 - l21 * u2;
    let u0 = y0 / d0 - l10 * u1 - l20 * u2;
    Some(Vector3::new(u0, u1, u2))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example() -> Arrowhead {
        let mut m = Arrowhead::zeros();
        m.a = Matrix3::new(10.6, 0.0, 0.3, 0.0, 10.6, -0.2, 0.3, -0.2, 0.5);
        for i in 0..N_LEGS {
            m.b[i] = Vector3::new(0.01 * i as f64, -0.02, 0.005 * (i as f64 - 2.0));
            m.d[i] = 0.002 + 0.0001 * i as f64;
        }
        m
    }

    #[test]
    fn solve_matches_dense_solve() {
        let m = example();
        let rhs = Vec9::from_fn(|i, _| (i as f64 * 0.7).sin());
        let x = m.solve(&rhs).unwrap();
        let dense = m.to_dense().lu().solve(&rhs).unwrap();
        assert!((x - dense).norm() < 1e-9 * dense.norm());
        assert!((m.mul(&x) - rhs).norm() < 1e-10);
        assert!((m.to_dense() * x - m.mul(&x)).norm() < 1e-12);
        assert!((m.quadratic_form(&x) - x.dot(&m.mul(&x))).abs() < 1e-12);
    }

    #[test]
    fn point_term_matches_dense_product() {
        let mut m = Arrowhead::zeros();
        let jb = Vector2::new(0.3, -0.1);
        let jl = Vector2::new(0.05, -0.12);
        m.add_point(4, jb, jl, Vector2::new(2.0, 3.0));
        let mut j = SMatrix::<f64, 2, NQ>::zeros();
        j[(0, 0)] = 1.0;
        j[(1, 1)] = 1.0;
        j[(0, 2)] = jb.x;
        j[(1, 2)] = jb.y;
        j[(0, 7)] = jl.x;
        j[(1, 7)] = jl.y;
        let w = nalgebra::Matrix2::new(2.0, 0.0, 0.0, 3.0);
        let dense = j.transpose() * w * j;
        assert!((m.to_dense() - dense).norm() < 1e-14);
    }

    #[test]
    fn spd3_solve_matches_nalgebra() {
        let s = Matrix3::new(4.0, 1.0, -0.5, 1.0, 3.0, 0.25, -0.5, 0.25, 2.0);
        let r = Vector3::new(1.0, -2.0, 0.5);
        let u = solve_spd3(&s, &r).unwrap();
        assert!((s * u - r).norm() < 1e-14);
        assert!(
            solve_spd3(
                &Matrix3::new(1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0),
                &r
            )
            .is_none()
        );
    }

    #[test]
    fn singular_is_none() {
        let mut m = example();
        m.d[3] = 0.0;
        assert!(m.solve(&Vec9::zeros()).is_none());
    }
}
