use thiserror::Error;

/// Errors of the max-plus operations. None of them returns a partial result.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MaxPlusError {
    /// Operand shapes do not fit the operation.
    #[error(
        "dimension mismatch in {op}: left is {left_rows}x{left_cols}, right is {right_rows}x{right_cols}"
    )]
    DimensionMismatch {
        /// The operation.
        op: &'static str,
        /// Rows of the left operand.
        left_rows: usize,
        /// Columns of the left operand.
        left_cols: usize,
        /// Rows of the right operand.
        right_rows: usize,
        /// Columns of the right operand.
        right_cols: usize,
    },
    /// The operation needs a square matrix.
    #[error("{op} needs a square matrix, got {rows}x{cols}")]
    NotSquare {
        /// The operation.
        op: &'static str,
        /// Rows.
        rows: usize,
        /// Columns.
        cols: usize,
    },
    /// Rows of a matrix literal have different lengths.
    #[error("row {row} has {len} entries, expected {expected}")]
    RaggedRows {
        /// Row index, from 0.
        row: usize,
        /// Entries in the row.
        len: usize,
        /// What was expected.
        expected: usize,
    },
    /// An entry is NaN or +∞, which is not an element of R_max.
    #[error("entry ({row}, {col}) is {value}, which is not in R_max (a finite number or -inf)")]
    NotInRmax {
        /// Row index, from 0.
        row: usize,
        /// Column index, from 0.
        col: usize,
        /// The value given.
        value: f64,
    },
    /// A finite entry beyond ±[`crate::MAX_ENTRY`]: results could overflow to +∞.
    #[error(
        "entry ({row}, {col}) is {value:e}: expected a magnitude up to 1e15 (or null for ε), so that no sum overflows"
    )]
    TooLarge {
        /// Row index, from 0.
        row: usize,
        /// Column index, from 0.
        col: usize,
        /// The value given.
        value: f64,
    },
    /// The precedence graph has a cycle of positive weight through `node`: `A*` (Eq. 2-46)
    /// does not converge.
    #[error("A* does not exist: the graph has a cycle of positive weight through node {node}")]
    PositiveCycle {
        /// A node on the cycle.
        node: usize,
    },
    /// Howard's policy iteration did not converge within its iteration limit.
    #[error("Howard's policy iteration did not converge in {iterations} iterations")]
    NoConvergence {
        /// Iterations done.
        iterations: usize,
    },
}
