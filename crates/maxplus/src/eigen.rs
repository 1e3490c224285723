//! The max-plus eigenproblem `A ⊗ v = λ ⊗ v` (Eq. 2-48) by Howard's policy iteration.
//!
//! Following Cochet-Terrasson, Cohen, Gaubert, McGettrick and Quadrat (1998), "Numerical
//! computation of spectral elements in max-plus algebra", the algorithm returns a *cycle time
//! per node*: `χ_i` is the largest mean weight of a cycle that node `i` depends on (reaches in
//! the precedence graph, an arc `i → j` for every finite `a_ij`), and a bias vector `v` with
//!
//! `v_i = max_{j : χ_j = χ_i} (a_ij - χ_i + v_j)`  and  `χ_j ≤ χ_i` for every finite `a_ij`.
//!
//! For an irreducible matrix all `χ_i` equal the eigenvalue `λ` and `v` is an eigenvector.
//! For a reducible one the per-node values are what MaxPlus.jl's and ScicosLab's `howard`
//! report. Nodes that depend on no cycle at all get `χ_i = v_i = ε`.

use crate::{Matrix, MaxPlus, MaxPlusError, Vector};

/// Relative tolerance for comparing values in the policy improvement.
const TOLERANCE: f64 = 1e-10;

/// The result of [`Matrix::eigen`].
#[derive(Debug, Clone, PartialEq)]
pub struct Eigen {
    /// The cycle time `χ_i` of every node (`ε` for a node that depends on no cycle).
    pub eigenvalues: Vec<MaxPlus>,
    /// The bias vector; an eigenvector when all `eigenvalues` are equal.
    pub eigenvector: Vector,
    /// Policy iterations used.
    pub iterations: usize,
}

impl Eigen {
    /// The eigenvalue `λ` when every node has the same finite cycle time (irreducible
    /// matrices, and reducible ones whose classes share it), else `None`.
    pub fn cycle_time(&self) -> Option<f64> {
        let first = self.eigenvalues.first()?.to_option()?;
        let scale = first.abs().max(1.0);
        self.eigenvalues
            .iter()
            .all(|l| l.is_finite() && (l.value() - first).abs() <= TOLERANCE * scale)
            .then_some(first)
    }

    /// The largest cycle time over the nodes: the maximum cycle mean of the matrix.
    pub fn max_eigenvalue(&self) -> MaxPlus {
        self.eigenvalues
            .iter()
            .fold(MaxPlus::EPSILON, |m, l| m.oplus(*l))
    }
}

impl Matrix {
    /// Cycle times per node and a bias (eigen)vector by Howard's policy iteration; see the
    /// module documentation for what is returned for reducible matrices.
    pub fn eigen(&self) -> Result<Eigen, MaxPlusError> {
        let n = self.require_square("eigenproblem")?;
        let tol = TOLERANCE * self.max_abs_finite().max(1.0);
        let alive = nodes_depending_on_a_cycle(self);
        let succ: Vec<Vec<(usize, f64)>> = (0..n)
            .map(|i| {
                if !alive[i] {
                    return Vec::new();
                }
                self.row(i)
                    .iter()
                    .enumerate()
                    .filter(|(j, a)| alive[*j] && a.is_finite())
                    .map(|(j, a)| (j, a.value()))
                    .collect()
            })
            .collect();

        // Initial policy: the heaviest arc out of each node.
        let mut policy: Vec<Option<(usize, f64)>> = succ
            .iter()
            .map(|s| {
                s.iter()
                    .copied()
                    .fold(None, |best: Option<(usize, f64)>, arc| match best {
                        Some(b) if b.1 >= arc.1 => Some(b),
                        _ => Some(arc),
                    })
            })
            .collect();

        let mut eta = vec![f64::NEG_INFINITY; n];
        let mut v = vec![f64::NEG_INFINITY; n];
        let max_iterations = 100 * (n + 1) * (n + 1);
        for iteration in 1..=max_iterations {
            value_determination(&policy, &mut eta, &mut v);
            if !improve_policy(&succ, &mut policy, &eta, &v, tol) {
                let value = |x: f64| {
                    if x.is_finite() {
                        MaxPlus::new(x)
                    } else {
                        MaxPlus::EPSILON
                    }
                };
                return Ok(Eigen {
                    eigenvalues: eta.iter().map(|&x| value(x)).collect(),
                    eigenvector: Vector(v.iter().map(|&x| value(x)).collect()),
                    iterations: iteration,
                });
            }
        }
        Err(MaxPlusError::NoConvergence {
            iterations: max_iterations,
        })
    }
}

/// Nodes from which a cycle can be reached (the others depend on nothing periodic).
fn nodes_depending_on_a_cycle(a: &Matrix) -> Vec<bool> {
    let n = a.rows();
    let mut alive = vec![true; n];
    loop {
        let mut changed = false;
        for i in 0..n {
            if alive[i] && !(0..n).any(|j| alive[j] && a[(i, j)].is_finite()) {
                alive[i] = false;
                changed = true;
            }
        }
        if !changed {
            return alive;
        }
    }
}

/// Cycle means `eta` and bias `v` of the policy graph (each node one successor). A cycle's
/// first node keeps its previous bias (0 when new), which makes the iteration terminate.
fn value_determination(policy: &[Option<(usize, f64)>], eta: &mut [f64], v: &mut [f64]) {
    const UNSEEN: u8 = 0;
    const ON_PATH: u8 = 1;
    const DONE: u8 = 2;
    let n = policy.len();
    let mut state = vec![UNSEEN; n];
    let mut path = Vec::with_capacity(n);
    for start in 0..n {
        if state[start] != UNSEEN || policy[start].is_none() {
            continue;
        }
        path.clear();
        let mut node = start;
        while state[node] == UNSEEN {
            state[node] = ON_PATH;
            path.push(node);
            node = policy[node].expect("alive nodes have a successor").0;
        }
        let mut tail_end = path.len();
        if state[node] == ON_PATH {
            // A new cycle: path[pos..] with policy(path.last) = path[pos].
            let pos = path.iter().position(|&p| p == node).expect("on path");
            let cycle = &path[pos..];
            let weight: f64 = cycle.iter().map(|&c| policy[c].expect("alive").1).sum();
            let mean = weight / cycle.len() as f64;
            let root = cycle[0];
            if !v[root].is_finite() {
                v[root] = 0.0;
            }
            eta[root] = mean;
            for &c in cycle[1..].iter().rev() {
                let (next, w) = policy[c].expect("alive");
                eta[c] = mean;
                v[c] = w - mean + v[next];
            }
            for &c in cycle {
                state[c] = DONE;
            }
            tail_end = pos;
        }
        for &p in path[..tail_end].iter().rev() {
            let (next, w) = policy[p].expect("alive");
            eta[p] = eta[next];
            v[p] = w - eta[next] + v[next];
            state[p] = DONE;
        }
    }
}

/// One policy improvement step; returns whether the policy changed.
fn improve_policy(
    succ: &[Vec<(usize, f64)>],
    policy: &mut [Option<(usize, f64)>],
    eta: &[f64],
    v: &[f64],
    tol: f64,
) -> bool {
    // First criterion: move to a successor with a larger cycle time.
    let mut changed = false;
    for (i, arcs) in succ.iter().enumerate() {
        let Some(best_eta) = arcs.iter().map(|&(j, _)| eta[j]).reduce(f64::max) else {
            continue;
        };
        if best_eta > eta[i] + tol {
            policy[i] = arcs
                .iter()
                .copied()
                .filter(|&(j, _)| eta[j] >= best_eta - tol)
                .reduce(|b, a| if a.1 + v[a.0] > b.1 + v[b.0] { a } else { b });
            changed = true;
        }
    }
    if changed {
        return true;
    }
    // Second criterion: among successors with the same cycle time, a larger bias.
    for (i, arcs) in succ.iter().enumerate() {
        let candidates = arcs
            .iter()
            .copied()
            .filter(|&(j, _)| eta[j] >= eta[i] - tol);
        if let Some(best) =
            candidates.reduce(|b, a| if a.1 + v[a.0] > b.1 + v[b.0] { a } else { b })
        {
            let current = policy[i].expect("alive");
            if best.1 + v[best.0] > current.1 + v[current.0] + tol {
                policy[i] = Some(best);
                changed = true;
            }
        }
    }
    changed
}

#[cfg(test)]
mod tests {
    use super::*;

    const EPS: f64 = f64::NEG_INFINITY;

    fn m(rows: &[Vec<f64>]) -> Matrix {
        Matrix::from_f64_rows(rows).unwrap()
    }

    fn assert_eigenpair(a: &Matrix, eig: &Eigen) {
        let lambda = MaxPlus::new(eig.cycle_time().expect("uniform cycle time"));
        let lhs = a.otimes_vec(&eig.eigenvector).unwrap();
        let rhs = eig.eigenvector.scale(lambda);
        for (l, r) in lhs.0.iter().zip(&rhs.0) {
            assert!((l.value() - r.value()).abs() < 1e-9, "{lhs:?} vs {rhs:?}");
        }
    }

    #[test]
    fn worked_example_two_by_two() {
        // Cycles: 3 (node 0), 4 (node 1), (7 + 2) / 2 = 4.5 (both): λ = 4.5.
        let a = m(&[vec![3.0, 7.0], vec![2.0, 4.0]]);
        let eig = a.eigen().unwrap();
        assert_eq!(eig.cycle_time(), Some(4.5));
        assert_eigenpair(&a, &eig);
    }

    #[test]
    fn worked_example_self_loop_dominates() {
        let a = m(&[vec![1.0, 2.0], vec![3.0, 4.0]]);
        let eig = a.eigen().unwrap();
        assert_eq!(eig.cycle_time(), Some(4.0));
        assert_eigenpair(&a, &eig);
    }

    #[test]
    fn reducible_matrix_has_a_cycle_time_per_node() {
        // Node 1 depends on node 0 (entry (1, 0) = 2): χ = (3, 4).
        let a = m(&[vec![3.0, EPS], vec![2.0, 4.0]]);
        let eig = a.eigen().unwrap();
        assert_eq!(eig.eigenvalues, vec![MaxPlus::new(3.0), MaxPlus::new(4.0)]);
        assert_eq!(eig.cycle_time(), None);
        assert_eq!(eig.max_eigenvalue(), MaxPlus::new(4.0));
        // The other way round the slower node inherits the faster node's time.
        let b = m(&[vec![4.0, EPS], vec![2.0, 3.0]]);
        assert_eq!(b.eigen().unwrap().cycle_time(), Some(4.0));
    }

    #[test]
    fn nodes_without_cycles_get_epsilon() {
        let a = m(&[vec![EPS, EPS], vec![1.0, EPS]]);
        let eig = a.eigen().unwrap();
        assert!(eig.eigenvalues.iter().all(|l| l.is_epsilon()));
        let b = m(&[vec![2.0, EPS], vec![EPS, EPS]]);
        let eig = b.eigen().unwrap();
        assert_eq!(eig.eigenvalues, vec![MaxPlus::new(2.0), MaxPlus::EPSILON]);
    }

    #[test]
    fn eigenvector_relation_holds_for_bias_in_reducible_case() {
        let a = m(&[
            vec![1.0, EPS, EPS, EPS],
            vec![0.0, 2.0, 5.0, EPS],
            vec![EPS, -1.0, 0.0, EPS],
            vec![EPS, EPS, 3.0, 0.5],
        ]);
        let eig = a.eigen().unwrap();
        let chi: Vec<f64> = eig.eigenvalues.iter().map(|l| l.value()).collect();
        assert_eq!(chi, vec![1.0, 2.0, 2.0, 2.0]);
        let v = eig.eigenvector.to_f64();
        for i in 0..4 {
            let best = (0..4)
                .filter(|&j| a[(i, j)].is_finite() && (chi[j] - chi[i]).abs() < 1e-12)
                .map(|j| a[(i, j)].value() - chi[i] + v[j])
                .fold(f64::NEG_INFINITY, f64::max);
            assert!((best - v[i]).abs() < 1e-9, "row {i}");
        }
    }
}
