//! Kleene star and implicit systems (Eq. 2-45, 2-46, 2-62, 2-63).

use crate::{Matrix, MaxPlus, MaxPlusError, Vector};

/// Relative tolerance under which a cycle weight counts as zero, not positive: sums of
/// decimal times such as 0.6 + 0.2 - 0.8 are not exactly zero in binary floating point.
const CYCLE_TOLERANCE: f64 = 1e-9;

impl Matrix {
    /// The Kleene star `A* = ⊕_{k≥0} A^{⊗k}` (Eq. 2-46).
    ///
    /// `A*` exists iff the precedence graph of `A` has no cycle of positive weight; then
    /// `(A*)_ij` is the weight of the heaviest path from `j` to `i` (`e` on the diagonal).
    /// Computed by the Floyd–Warshall recursion in `O(n³)`; a positive cycle is reported as
    /// [`MaxPlusError::PositiveCycle`], never returned as a wrong matrix.
    pub fn star(&self) -> Result<Self, MaxPlusError> {
        let n = self.require_square("Kleene star")?;
        let tol = CYCLE_TOLERANCE * self.max_abs_finite().max(1.0);
        let mut d = self.clone();
        for k in 0..n {
            for i in 0..n {
                let dik = d[(i, k)];
                if dik.is_epsilon() {
                    continue;
                }
                for j in 0..n {
                    let through = dik.otimes(d[(k, j)]);
                    if through > d[(i, j)] {
                        d[(i, j)] = through;
                    }
                }
            }
            for i in 0..n {
                if d[(i, i)].value() > tol * (n as f64) {
                    return Err(MaxPlusError::PositiveCycle { node: i });
                }
            }
        }
        for i in 0..n {
            d[(i, i)] = MaxPlus::E;
        }
        Ok(d)
    }

    /// The least solution `x = A* ⊗ b` of the implicit system `x = A ⊗ x ⊕ b` (Eq. 2-45).
    pub fn solve_implicit(&self, b: &Vector) -> Result<Vector, MaxPlusError> {
        self.star()?.otimes_vec(b)
    }

    /// The explicit form `A = A0* ⊗ A1` of `x(k) = A0 ⊗ x(k) ⊕ A1 ⊗ x(k-1)`, so that
    /// `x(k) = A ⊗ x(k-1)` (Eq. 2-62, 2-63).
    pub fn explicit_form(a0: &Self, a1: &Self) -> Result<Self, MaxPlusError> {
        a0.star()?.otimes(a1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EPS: f64 = f64::NEG_INFINITY;

    fn m(rows: &[Vec<f64>]) -> Matrix {
        Matrix::from_f64_rows(rows).unwrap()
    }

    #[test]
    fn star_of_acyclic_matrix() {
        // Paths: 0 -> 1 weight 2 (entry (1,0)), 1 -> 2 weight 3, so 0 -> 2 weighs 5.
        let a = m(&[
            vec![EPS, EPS, EPS],
            vec![2.0, EPS, EPS],
            vec![EPS, 3.0, EPS],
        ]);
        let s = a.star().unwrap();
        assert_eq!(
            s,
            m(&[
                vec![0.0, EPS, EPS],
                vec![2.0, 0.0, EPS],
                vec![5.0, 3.0, 0.0]
            ])
        );
        // For a nilpotent matrix the series is finite: E ⊕ A ⊕ A².
        let series = Matrix::identity(3)
            .oplus(&a)
            .unwrap()
            .oplus(&a.pow(2).unwrap())
            .unwrap();
        assert_eq!(s, series);
    }

    #[test]
    fn star_with_nonpositive_cycle() {
        let a = m(&[vec![-1.0, 2.0], vec![-3.0, EPS]]);
        // cycle 0 -> 1 -> 0 weighs -1; heaviest paths: (0,1) = 2, (1,0) = -3.
        assert_eq!(a.star().unwrap(), m(&[vec![0.0, 2.0], vec![-3.0, 0.0]]));
    }

    #[test]
    fn zero_weight_cycle_in_decimal_times_is_not_positive() {
        let a = m(&[vec![EPS, 0.6 + 0.2], vec![-0.8, EPS]]);
        assert!(a.star().is_ok());
    }

    #[test]
    fn positive_cycle_is_an_error() {
        let a = m(&[vec![EPS, 1.0], vec![0.5, EPS]]);
        assert!(matches!(a.star(), Err(MaxPlusError::PositiveCycle { .. })));
        let loop_ = m(&[vec![0.1]]);
        assert_eq!(loop_.star(), Err(MaxPlusError::PositiveCycle { node: 0 }));
    }

    #[test]
    fn implicit_system_solution_is_a_fixed_point() {
        let a = m(&[
            vec![EPS, -1.0, EPS],
            vec![EPS, EPS, 2.0],
            vec![-4.0, EPS, EPS],
        ]);
        let b = Vector::from_f64(&[0.0, 1.0, EPS]);
        let x = a.solve_implicit(&b).unwrap();
        assert_eq!(a.otimes_vec(&x).unwrap().oplus(&b).unwrap(), x);
        assert_eq!(x, Vector::from_f64(&[0.0, 1.0, -4.0]));
    }

    #[test]
    fn explicit_form_matches_definition() {
        let a0 = m(&[vec![EPS, 1.0], vec![EPS, EPS]]);
        let a1 = m(&[vec![0.0, EPS], vec![2.0, 0.0]]);
        let a = Matrix::explicit_form(&a0, &a1).unwrap();
        let x0 = Vector::from_f64(&[0.0, 0.0]);
        let x1 = a.otimes_vec(&x0).unwrap();
        // x1 must satisfy x1 = A0 x1 ⊕ A1 x0
        let rhs = a0
            .otimes_vec(&x1)
            .unwrap()
            .oplus(&a1.otimes_vec(&x0).unwrap())
            .unwrap();
        assert_eq!(x1, rhs);
        assert_eq!(x1, Vector::from_f64(&[3.0, 2.0]));
    }
}
