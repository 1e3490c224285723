//! Dense max-plus matrices and vectors (Eq. 2-41..2-43).

use std::fmt;
use std::ops::{Index, IndexMut};

use crate::{MaxPlus, MaxPlusError};

/// A max-plus column vector, `x ∈ R_max^n`.
#[derive(Debug, Clone, PartialEq)]
pub struct Vector(pub Vec<MaxPlus>);

impl Vector {
    /// The vector of `n` times `ε`.
    pub fn epsilon(n: usize) -> Self {
        Self(vec![MaxPlus::EPSILON; n])
    }

    /// The vector of `n` times `e = 0` (the **0** of Eq. 2-69).
    pub fn zeros(n: usize) -> Self {
        Self(vec![MaxPlus::E; n])
    }

    /// A vector of finite entries.
    pub fn from_f64(values: &[f64]) -> Self {
        Self(values.iter().map(|&v| MaxPlus::new(v)).collect())
    }

    /// Dimension `n`.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether the vector has no entries.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Entry-wise `x ⊕ y`.
    pub fn oplus(&self, other: &Self) -> Result<Self, MaxPlusError> {
        if self.len() != other.len() {
            return Err(MaxPlusError::DimensionMismatch {
                op: "vector ⊕",
                left_rows: self.len(),
                left_cols: 1,
                right_rows: other.len(),
                right_cols: 1,
            });
        }
        Ok(Self(
            self.0
                .iter()
                .zip(&other.0)
                .map(|(a, b)| a.oplus(*b))
                .collect(),
        ))
    }

    /// `λ ⊗ x`: every entry shifted by `λ`.
    pub fn scale(&self, lambda: MaxPlus) -> Self {
        Self(self.0.iter().map(|a| a.otimes(lambda)).collect())
    }

    /// Entries as `f64` (`-∞` for `ε`).
    pub fn to_f64(&self) -> Vec<f64> {
        self.0.iter().map(|a| a.value()).collect()
    }

    /// Entries as options (`None` for `ε`).
    pub fn to_options(&self) -> Vec<Option<f64>> {
        self.0.iter().map(|a| a.to_option()).collect()
    }
}

impl Index<usize> for Vector {
    type Output = MaxPlus;
    fn index(&self, i: usize) -> &MaxPlus {
        &self.0[i]
    }
}

impl IndexMut<usize> for Vector {
    fn index_mut(&mut self, i: usize) -> &mut MaxPlus {
        &mut self.0[i]
    }
}

/// The largest magnitude of a finite entry: sums and products of such entries over any
/// path of any matrix that fits in memory stay finite, so no operation overflows to +∞.
pub const MAX_ENTRY: f64 = 1e15;

/// A dense max-plus matrix `A ∈ R_max^{rows × cols}`, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Matrix {
    rows: usize,
    cols: usize,
    data: Vec<MaxPlus>,
}

impl Matrix {
    /// The zero matrix `ℰ` (all `ε`, Eq. 2-42).
    pub fn epsilon(rows: usize, cols: usize) -> Self {
        Self {
            rows,
            cols,
            data: vec![MaxPlus::EPSILON; rows * cols],
        }
    }

    /// The identity `E` (`e` on the diagonal, `ε` elsewhere, Eq. 2-42).
    pub fn identity(n: usize) -> Self {
        let mut m = Self::epsilon(n, n);
        for i in 0..n {
            m[(i, i)] = MaxPlus::E;
        }
        m
    }

    /// `c ⊗ E`: `c` on the diagonal, `ε` elsewhere.
    pub fn diagonal(n: usize, c: MaxPlus) -> Self {
        Self::identity(n).scale(c)
    }

    /// A matrix from rows of elements: ε or finite values within ±[`MAX_ENTRY`].
    pub fn from_rows(rows: &[Vec<MaxPlus>]) -> Result<Self, MaxPlusError> {
        let cols = rows.first().map_or(0, Vec::len);
        let mut data = Vec::with_capacity(rows.len() * cols);
        for (r, row) in rows.iter().enumerate() {
            if row.len() != cols {
                return Err(MaxPlusError::RaggedRows {
                    row: r,
                    len: row.len(),
                    expected: cols,
                });
            }
            if let Some(c) = row
                .iter()
                .position(|x| x.is_finite() && x.value().abs() > MAX_ENTRY)
            {
                return Err(MaxPlusError::TooLarge {
                    row: r,
                    col: c,
                    value: row[c].value(),
                });
            }
            data.extend_from_slice(row);
        }
        Ok(Self {
            rows: rows.len(),
            cols,
            data,
        })
    }

    /// A matrix from rows of `f64`, `-∞` standing for `ε`; NaN and `+∞` are errors.
    pub fn from_f64_rows(rows: &[Vec<f64>]) -> Result<Self, MaxPlusError> {
        Self::from_checked(rows, |v| MaxPlus::try_new(*v), |v| *v)
    }

    /// A matrix from rows of options, `None` standing for `ε` (JSON `null`).
    pub fn from_option_rows(rows: &[Vec<Option<f64>>]) -> Result<Self, MaxPlusError> {
        Self::from_checked(
            rows,
            |v| MaxPlus::from_option(*v),
            |v| v.unwrap_or(f64::NAN),
        )
    }

    fn from_checked<T>(
        rows: &[Vec<T>],
        convert: impl Fn(&T) -> Option<MaxPlus>,
        raw: impl Fn(&T) -> f64,
    ) -> Result<Self, MaxPlusError> {
        let converted = rows
            .iter()
            .enumerate()
            .map(|(r, row)| {
                row.iter()
                    .enumerate()
                    .map(|(c, v)| {
                        convert(v).ok_or(MaxPlusError::NotInRmax {
                            row: r,
                            col: c,
                            value: raw(v),
                        })
                    })
                    .collect::<Result<Vec<_>, _>>()
            })
            .collect::<Result<Vec<_>, _>>()?;
        Self::from_rows(&converted)
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Whether rows == cols.
    pub fn is_square(&self) -> bool {
        self.rows == self.cols
    }

    /// Row `i` as a slice.
    pub fn row(&self, i: usize) -> &[MaxPlus] {
        &self.data[i * self.cols..(i + 1) * self.cols]
    }

    /// Rows as options (`None` for `ε`).
    pub fn to_option_rows(&self) -> Vec<Vec<Option<f64>>> {
        (0..self.rows)
            .map(|i| self.row(i).iter().map(|a| a.to_option()).collect())
            .collect()
    }

    /// Whether every entry is `ε` (`A = ℰ`).
    pub fn is_epsilon(&self) -> bool {
        self.data.iter().all(|a| a.is_epsilon())
    }

    /// The largest absolute finite entry (0 for `ℰ`): the scale for tolerances.
    pub fn max_abs_finite(&self) -> f64 {
        self.data
            .iter()
            .filter(|a| a.is_finite())
            .fold(0.0, |m, a| m.max(a.value().abs()))
    }

    pub(crate) fn require_square(&self, op: &'static str) -> Result<usize, MaxPlusError> {
        if self.is_square() {
            Ok(self.rows)
        } else {
            Err(MaxPlusError::NotSquare {
                op,
                rows: self.rows,
                cols: self.cols,
            })
        }
    }

    fn mismatch(&self, op: &'static str, rows: usize, cols: usize) -> MaxPlusError {
        MaxPlusError::DimensionMismatch {
            op,
            left_rows: self.rows,
            left_cols: self.cols,
            right_rows: rows,
            right_cols: cols,
        }
    }

    /// `c ⊗ A`: every entry shifted by `c`.
    pub fn scale(&self, c: MaxPlus) -> Self {
        Self {
            rows: self.rows,
            cols: self.cols,
            data: self.data.iter().map(|a| a.otimes(c)).collect(),
        }
    }

    /// `(A ⊕ B)_ij = a_ij ⊕ b_ij` (Eq. 2-41).
    pub fn oplus(&self, other: &Self) -> Result<Self, MaxPlusError> {
        if self.rows != other.rows || self.cols != other.cols {
            return Err(self.mismatch("matrix ⊕", other.rows, other.cols));
        }
        Ok(Self {
            rows: self.rows,
            cols: self.cols,
            data: self
                .data
                .iter()
                .zip(&other.data)
                .map(|(a, b)| a.oplus(*b))
                .collect(),
        })
    }

    /// `(A ⊗ C)_ij = ⊕_k a_ik ⊗ c_kj` (Eq. 2-41).
    pub fn otimes(&self, other: &Self) -> Result<Self, MaxPlusError> {
        if self.cols != other.rows {
            return Err(self.mismatch("matrix ⊗", other.rows, other.cols));
        }
        let mut out = Self::epsilon(self.rows, other.cols);
        for i in 0..self.rows {
            for k in 0..self.cols {
                let a = self[(i, k)];
                if a.is_epsilon() {
                    continue;
                }
                for j in 0..other.cols {
                    let v = a.otimes(other[(k, j)]);
                    let cell = &mut out[(i, j)];
                    *cell = cell.oplus(v);
                }
            }
        }
        Ok(out)
    }

    /// `(A ⊗ x)_i = ⊕_j a_ij ⊗ x_j`.
    pub fn otimes_vec(&self, x: &Vector) -> Result<Vector, MaxPlusError> {
        if self.cols != x.len() {
            return Err(self.mismatch("matrix ⊗ vector", x.len(), 1));
        }
        Ok(Vector(
            (0..self.rows)
                .map(|i| {
                    self.row(i)
                        .iter()
                        .zip(&x.0)
                        .fold(MaxPlus::EPSILON, |acc, (a, b)| acc.oplus(a.otimes(*b)))
                })
                .collect(),
        ))
    }

    /// `D^{⊗k}` (Eq. 2-41), with `D^{⊗0} = E`; by repeated squaring.
    pub fn pow(&self, k: u32) -> Result<Self, MaxPlusError> {
        let n = self.require_square("matrix power")?;
        let mut result = Self::identity(n);
        let mut base = self.clone();
        let mut k = k;
        while k > 0 {
            if k & 1 == 1 {
                result = result.otimes(&base)?;
            }
            k >>= 1;
            if k > 0 {
                base = base.otimes(&base)?;
            }
        }
        Ok(result)
    }

    /// Nilpotency (Eq. 2-47): `D^{⊗p} = ℰ` for some finite `p`. For an `n × n` matrix this
    /// holds iff `D^{⊗n} = ℰ` (its precedence graph has no cycle).
    pub fn is_nilpotent(&self) -> Result<bool, MaxPlusError> {
        let n = self.require_square("nilpotency test")?;
        Ok(self.pow(n as u32)?.is_epsilon())
    }
}

impl Index<(usize, usize)> for Matrix {
    type Output = MaxPlus;
    fn index(&self, (i, j): (usize, usize)) -> &MaxPlus {
        assert!(
            i < self.rows && j < self.cols,
            "index ({i}, {j}) out of range"
        );
        &self.data[i * self.cols + j]
    }
}

impl IndexMut<(usize, usize)> for Matrix {
    fn index_mut(&mut self, (i, j): (usize, usize)) -> &mut MaxPlus {
        assert!(
            i < self.rows && j < self.cols,
            "index ({i}, {j}) out of range"
        );
        &mut self.data[i * self.cols + j]
    }
}

impl fmt::Display for Matrix {
    /// One row a line, entries right-aligned; the precision flag is honoured (`{:.2}`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let cells: Vec<String> = self
            .data
            .iter()
            .map(|a| match f.precision() {
                Some(p) => format!("{a:.p$}"),
                None => a.to_string(),
            })
            .collect();
        let width = cells.iter().map(|c| c.chars().count()).max().unwrap_or(1);
        for i in 0..self.rows {
            let line: Vec<String> = cells[i * self.cols..(i + 1) * self.cols]
                .iter()
                .map(|c| format!("{c:>width$}"))
                .collect();
            writeln!(f, "{}", line.join("  "))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(rows: &[Vec<f64>]) -> Matrix {
        Matrix::from_f64_rows(rows).unwrap()
    }

    const EPS: f64 = f64::NEG_INFINITY;

    #[test]
    fn product_by_hand() {
        let a = m(&[vec![1.0, EPS], vec![2.0, 0.0]]);
        let b = m(&[vec![0.0, 3.0], vec![EPS, 1.0]]);
        // (A⊗B)_00 = max(1+0, ε) = 1; _01 = max(1+3, ε+1) = 4
        // _10 = max(2+0, 0+ε) = 2;   _11 = max(2+3, 0+1) = 5
        assert_eq!(a.otimes(&b).unwrap(), m(&[vec![1.0, 4.0], vec![2.0, 5.0]]));
        assert_eq!(a.oplus(&b).unwrap(), m(&[vec![1.0, 3.0], vec![2.0, 1.0]]));
    }

    #[test]
    fn neutral_matrices() {
        // Eq. 2-43: A ⊕ ℰ = A, A ⊗ E = A.
        let a = m(&[
            vec![1.0, EPS, 2.0],
            vec![-3.0, 0.5, EPS],
            vec![EPS, EPS, 4.0],
        ]);
        assert_eq!(a.oplus(&Matrix::epsilon(3, 3)).unwrap(), a);
        assert_eq!(a.otimes(&Matrix::identity(3)).unwrap(), a);
        assert_eq!(Matrix::identity(3).otimes(&a).unwrap(), a);
    }

    #[test]
    fn powers() {
        let a = m(&[vec![1.0, 2.0], vec![3.0, 4.0]]);
        let a3 = a.otimes(&a).unwrap().otimes(&a).unwrap();
        assert_eq!(a.pow(3).unwrap(), a3);
        assert_eq!(a.pow(0).unwrap(), Matrix::identity(2));
    }

    #[test]
    fn nilpotency() {
        let strict_lower = m(&[
            vec![EPS, EPS, EPS],
            vec![1.0, EPS, EPS],
            vec![2.0, 3.0, EPS],
        ]);
        assert!(strict_lower.is_nilpotent().unwrap());
        assert!(!strict_lower.pow(2).unwrap().is_epsilon());
        let with_loop = m(&[vec![EPS, 1.0], vec![-5.0, EPS]]);
        assert!(!with_loop.is_nilpotent().unwrap());
    }

    #[test]
    fn matrix_vector() {
        let a = m(&[vec![1.0, EPS], vec![2.0, 0.0]]);
        let x = Vector::from_f64(&[0.0, 5.0]);
        assert_eq!(a.otimes_vec(&x).unwrap(), Vector::from_f64(&[1.0, 5.0]));
    }

    #[test]
    fn errors() {
        let a = m(&[vec![1.0, 2.0]]);
        assert!(matches!(
            a.otimes(&a),
            Err(MaxPlusError::DimensionMismatch { .. })
        ));
        assert!(matches!(a.pow(2), Err(MaxPlusError::NotSquare { .. })));
        assert!(matches!(
            Matrix::from_f64_rows(&[vec![1.0], vec![1.0, 2.0]]),
            Err(MaxPlusError::RaggedRows { row: 1, .. })
        ));
        assert!(matches!(
            Matrix::from_f64_rows(&[vec![f64::NAN]]),
            Err(MaxPlusError::NotInRmax { row: 0, col: 0, .. })
        ));
    }

    #[test]
    fn display_uses_epsilon_symbol() {
        let a = m(&[vec![1.0, EPS]]);
        assert_eq!(format!("{a:.1}"), "1.0    ε\n");
    }
}
