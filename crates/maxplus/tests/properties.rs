//! Property tests of the max-plus algebra: eigenpairs, Howard against Karp, Kleene star.

use maxplus::{Matrix, MaxPlus, max_cycle_mean_per_node};
use proptest::prelude::*;

/// Random square matrices with entries in tenths, each entry ε with probability `eps_prob`.
fn matrix(max_n: usize, eps_prob: f64) -> impl Strategy<Value = Matrix> {
    (1..=max_n).prop_flat_map(move |n| {
        prop::collection::vec((any::<f64>(), -100i32..100), n * n).prop_map(move |cells| {
            let rows: Vec<Vec<f64>> = cells
                .chunks(n)
                .map(|row| {
                    row.iter()
                        .map(|&(u, v)| {
                            if u.abs().fract() < eps_prob {
                                f64::NEG_INFINITY
                            } else {
                                f64::from(v) / 10.0
                            }
                        })
                        .collect()
                })
                .collect();
            Matrix::from_f64_rows(&rows).unwrap()
        })
    })
}

/// Random irreducible matrices: a Hamiltonian cycle of finite entries is forced.
fn irreducible(max_n: usize) -> impl Strategy<Value = Matrix> {
    matrix(max_n, 0.6).prop_map(|mut a| {
        let n = a.rows();
        for i in 0..n {
            let j = (i + 1) % n;
            if a[(i, j)].is_epsilon() {
                a[(i, j)] = MaxPlus::new(i as f64 * 0.3 - 1.0);
            }
        }
        a
    })
}

fn close(a: MaxPlus, b: MaxPlus) -> bool {
    (a.is_epsilon() && b.is_epsilon()) || (a.value() - b.value()).abs() < 1e-9
}

proptest! {
    #![proptest_config(ProptestConfig { failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn howard_returns_an_eigenpair_for_irreducible_matrices(a in irreducible(8)) {
        let eig = a.eigen().unwrap();
        let lambda = eig.cycle_time().expect("irreducible: one cycle time");
        let lhs = a.otimes_vec(&eig.eigenvector).unwrap();
        let rhs = eig.eigenvector.scale(MaxPlus::new(lambda));
        for i in 0..a.rows() {
            prop_assert!(close(lhs[i], rhs[i]), "row {}: {} vs {}", i, lhs[i], rhs[i]);
        }
    }

    #[test]
    fn howard_agrees_with_karp_per_node(a in matrix(7, 0.55)) {
        let howard = a.eigen().unwrap().eigenvalues;
        let karp = max_cycle_mean_per_node(&a).unwrap();
        for (i, (h, k)) in howard.iter().zip(&karp).enumerate() {
            prop_assert!(close(*h, *k), "node {}: Howard {} Karp {}", i, h, k);
        }
    }

    #[test]
    fn star_satisfies_its_fixed_point_equation(a in matrix(7, 0.4), margin in 0u8..3) {
        // Shift A so that its heaviest cycle weighs at most zero: A* then exists.
        let lambda = max_cycle_mean_per_node(&a).unwrap()
            .into_iter().fold(MaxPlus::EPSILON, MaxPlus::oplus);
        let shift = if lambda.is_finite() { -lambda.value() - f64::from(margin) * 0.1 } else { 0.0 };
        let b = a.scale(MaxPlus::new(shift));
        let star = b.star().unwrap();
        let rhs = Matrix::identity(b.rows()).oplus(&b.otimes(&star).unwrap()).unwrap();
        for i in 0..b.rows() {
            for j in 0..b.rows() {
                prop_assert!(close(star[(i, j)], rhs[(i, j)]), "({}, {})", i, j);
            }
        }
        // and a positive shift makes it fail whenever there is a cycle
        if lambda.is_finite() {
            prop_assert!(b.scale(MaxPlus::new(0.5)).star().is_err());
        }
    }
}
