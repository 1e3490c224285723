//! Karp's maximum cycle mean (Karp 1978), an independent check of Howard's algorithm.

use crate::{Matrix, MaxPlus, MaxPlusError};

/// The maximum cycle mean among the cycles that each node depends on (reaches along arcs
/// `i → j` for finite `a_ij`): the same per-node cycle time as [`Matrix::eigen`] returns,
/// computed by Karp's formula on the reachable subgraph with a zero-weight super-source,
/// `λ = max_v min_k (D_N(v) - D_k(v)) / (N - k)`. `O(n⁴)`: meant for checks, not speed.
pub fn max_cycle_mean_per_node(a: &Matrix) -> Result<Vec<MaxPlus>, MaxPlusError> {
    let n = a.require_square("maximum cycle mean")?;
    Ok((0..n).map(|i| karp_on(a, &reachable_from(a, i))).collect())
}

fn reachable_from(a: &Matrix, start: usize) -> Vec<usize> {
    let n = a.rows();
    let mut seen = vec![false; n];
    let mut stack = vec![start];
    seen[start] = true;
    while let Some(i) = stack.pop() {
        for j in 0..n {
            if !seen[j] && a[(i, j)].is_finite() {
                seen[j] = true;
                stack.push(j);
            }
        }
    }
    (0..n).filter(|&j| seen[j]).collect()
}

/// Karp's formula on the subgraph `nodes`, walks starting at a super-source.
fn karp_on(a: &Matrix, nodes: &[usize]) -> MaxPlus {
    let size = nodes.len() + 1; // with the super-source
    // d[k][v]: heaviest walk of k arcs from the source to nodes[v].
    let mut d = vec![vec![f64::NEG_INFINITY; nodes.len()]; size + 1];
    d[1].fill(0.0);
    for k in 2..=size {
        for (vi, &v) in nodes.iter().enumerate() {
            d[k][vi] = nodes
                .iter()
                .enumerate()
                .filter(|&(_, &u)| a[(u, v)].is_finite())
                .map(|(ui, &u)| d[k - 1][ui] + a[(u, v)].value())
                .fold(f64::NEG_INFINITY, f64::max);
        }
    }
    let mut best = MaxPlus::EPSILON;
    for (vi, &dn) in d[size].iter().enumerate() {
        if !dn.is_finite() {
            continue;
        }
        let worst = d[..size]
            .iter()
            .enumerate()
            .filter(|(_, dk)| dk[vi].is_finite())
            .map(|(k, dk)| (dn - dk[vi]) / (size - k) as f64)
            .fold(f64::INFINITY, f64::min);
        best = best.oplus(MaxPlus::new(worst));
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    const EPS: f64 = f64::NEG_INFINITY;

    #[test]
    fn worked_examples() {
        let a = Matrix::from_f64_rows(&[vec![3.0, 7.0], vec![2.0, 4.0]]).unwrap();
        assert_eq!(
            max_cycle_mean_per_node(&a).unwrap(),
            vec![MaxPlus::new(4.5); 2]
        );
        let r = Matrix::from_f64_rows(&[vec![3.0, EPS], vec![2.0, 4.0]]).unwrap();
        assert_eq!(
            max_cycle_mean_per_node(&r).unwrap(),
            vec![MaxPlus::new(3.0), MaxPlus::new(4.0)]
        );
        let acyclic = Matrix::from_f64_rows(&[vec![EPS, 1.0], vec![EPS, EPS]]).unwrap();
        assert_eq!(
            max_cycle_mean_per_node(&acyclic).unwrap(),
            vec![MaxPlus::EPSILON; 2]
        );
    }
}
