//! Max-plus matrix operations (`gaitlab maxplus`, thesis Section 2-2-1) on JSON matrices:
//! rows of numbers, `null` for ε; each result a JSON document.

use anyhow::Context;
use maxplus::{Matrix, MaxPlus};
use serde_json::{Value, json};

/// Parses a JSON matrix named `name` (in messages): rows of numbers, `null` for ε.
pub fn parse_matrix(name: &str, text: &str) -> anyhow::Result<Matrix> {
    let rows: Vec<Vec<Option<f64>>> = serde_json::from_str(text).with_context(|| {
        format!("matrix {name}: expected a JSON array of rows of numbers or null (null = epsilon)")
    })?;
    Matrix::from_option_rows(&rows).with_context(|| format!("matrix {name}"))
}

fn options(values: &[MaxPlus]) -> Vec<Option<f64>> {
    values.iter().map(|v| v.to_option()).collect()
}

/// `{"star": A*}`: the Kleene star (Eq. 2-46); an error if `a` has a positive cycle.
pub fn star(a: &Matrix) -> anyhow::Result<Value> {
    Ok(json!({ "star": a.star()?.to_option_rows() }))
}

/// `{"eigenvalue", "eigenvector", "cycle_time"}` (Eq. 2-48), by Howard's policy iteration.
pub fn eigen(a: &Matrix) -> anyhow::Result<Value> {
    let e = a.eigen()?;
    Ok(json!({
        "eigenvalue": options(&e.eigenvalues),
        "eigenvector": options(&e.eigenvector.0),
        "cycle_time": e.cycle_time(),
    }))
}

/// `{"product": A ⊗ B}` (Eq. 2-41).
pub fn mul(a: &Matrix, b: &Matrix) -> anyhow::Result<Value> {
    Ok(json!({ "product": a.otimes(b)?.to_option_rows() }))
}
