//! Max-plus algebra (thesis Section 2-2-1, Eq. 2-39..2-48).
//!
//! The semiring `R_max = (R ∪ {ε}, ⊕, ⊗, ε, e)` with `a ⊕ b = max(a, b)`, `a ⊗ b = a + b`,
//! `ε = -∞` and `e = 0` (Eq. 2-39, 2-40); dense matrices and vectors with `⊕`, `⊗` and powers
//! (Eq. 2-41), the zero matrix `ℰ` and the identity `E` (Eq. 2-42); the Kleene star `A*`
//! (Eq. 2-46) and the least solution of the implicit system `x = A ⊗ x ⊕ b` (Eq. 2-45); the
//! nilpotency test (Eq. 2-47); and the eigenproblem `A ⊗ v = λ ⊗ v` (Eq. 2-48), solved by
//! Howard's policy iteration with a cycle time per node so that reducible matrices are handled,
//! and checked by Karp's maximum-cycle-mean algorithm.
//!
//! The crate depends on nothing else in gaitlab. Operations are named methods (`oplus`,
//! `otimes`), not overloaded operators, so that a reader never mistakes `⊗` for `×`.
//!
//! ```
//! use maxplus::{Matrix, MaxPlus};
//! let a = Matrix::from_f64_rows(&[vec![3.0, 7.0], vec![2.0, 4.0]]).unwrap();
//! let eig = a.eigen().unwrap();
//! assert_eq!(eig.cycle_time(), Some(4.5));
//! assert_eq!(MaxPlus::new(2.0).otimes(MaxPlus::EPSILON), MaxPlus::EPSILON);
//! ```

mod eigen;
mod error;
mod karp;
mod matrix;
mod scalar;
mod star;

pub use eigen::Eigen;
pub use error::MaxPlusError;
pub use karp::max_cycle_mean_per_node;
pub use matrix::{MAX_ENTRY, Matrix, Vector};
pub use scalar::MaxPlus;
