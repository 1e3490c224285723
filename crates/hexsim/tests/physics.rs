//! Physics invariants of the model: the mass matrix, energy and momentum, static sink.

use std::sync::Arc;

use hexsim::{BETA, X, Z, phi};
use hexsim::{Integrator, LegRef, Model, ModelParams, N_LEGS, SimState, Simulator, Terrain, Vec9};
use hexsim::{kinetic_energy, mass_matrix, potential_energy};
use nalgebra::{SMatrix, Vector2};
use proptest::prelude::*;

/// Kinetic energy computed independently of `M`: from finite-difference velocities of each
/// body's centre of mass and the absolute angular rates (Eq. 2-12, 2-13, 2-23).
fn kinetic_energy_of_points(model: &Model, q: &Vec9, v: &Vec9) -> f64 {
    let p = model.params();
    let com = |q: &Vec9, i: usize| {
        let hinge = Vector2::new(
            q[X] + p.legs.hinge_offsets_m[i] * q[BETA].cos(),
            q[Z] + p.legs.hinge_offsets_m[i] * q[BETA].sin(),
        );
        let theta = q[BETA] - q[phi(i)];
        hinge + p.legs.length_m / 2.0 * Vector2::new(theta.sin(), -theta.cos())
    };
    let eps = 1e-6;
    let (b, l) = (p.body, p.legs);
    let body_inertia = b.mass_kg * (b.length_m.powi(2) + b.height_m.powi(2)) / 12.0;
    let leg_inertia = l.mass_kg * l.length_m.powi(2) / 12.0;
    let rotor = p.gearbox.reduction.powi(2) * p.motor.rotor_inertia_kg_m2 + p.gearbox.inertia_kg_m2;
    let mut ke =
        0.5 * b.mass_kg * (v[X].powi(2) + v[Z].powi(2)) + 0.5 * body_inertia * v[BETA].powi(2);
    for i in 0..N_LEGS {
        let c_dot = (com(&(q + eps * v), i) - com(&(q - eps * v), i)) / (2.0 * eps);
        let omega = v[BETA] - v[phi(i)];
        ke += 0.5 * l.mass_kg * c_dot.norm_squared()
            + 0.5 * leg_inertia * omega.powi(2)
            + 0.5 * rotor * v[phi(i)].powi(2);
    }
    ke
}

fn coords() -> impl Strategy<Value = Vec9> {
    prop::collection::vec(-3.0..3.0f64, 9).prop_map(|v| Vec9::from_column_slice(&v))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mass_matrix_is_symmetric_positive_definite_and_matches_the_energy(q in coords()) {
        let model = Model::zebro();
        let state = SimState { t: 0.0, q, v: Vec9::zeros(), anchors: [None; N_LEGS], next_dt_s: None };
        let m: SMatrix<f64, 9, 9> = mass_matrix(&model, &state).to_dense();
        prop_assert!((m - m.transpose()).norm() < 1e-15);
        let eig = m.symmetric_eigenvalues();
        prop_assert!(eig.iter().all(|&l| l > 0.0), "{:?}", eig);
        // M_jk by polarization of the independently computed kinetic energy.
        let e = |j: usize| Vec9::from_fn(|r, _| if r == j { 1.0 } else { 0.0 });
        for j in 0..9 {
            for k in 0..9 {
                let ke = |v: Vec9| kinetic_energy_of_points(&model, &q, &v);
                let mjk = ke(e(j) + e(k)) - ke(e(j)) - ke(e(k));
                let expected = if j == k { 2.0 * ke(e(j)) } else { mjk };
                prop_assert!((m[(j, k)] - expected).abs() < 1e-7, "M[{},{}] = {} vs {}", j, k, m[(j, k)], expected);
            }
        }
    }
}

fn free_model() -> Model {
    let mut p = ModelParams::zebro();
    p.motor.enabled = false;
    p.contact.enabled = false;
    Model::new(p).unwrap()
}

fn tumbling_state() -> SimState {
    let mut s = SimState::at_rest(1.0);
    s.v = Vec9::from_column_slice(&[0.4, 1.0, 2.0, 6.0, -4.0, 3.0, -8.0, 5.0, 1.0]);
    s.q[phi(1)] = 1.0;
    s.q[phi(4)] = -2.0;
    s
}

fn no_refs(_t: f64, out: &mut [LegRef; N_LEGS]) {
    *out = [LegRef::default(); N_LEGS];
}

#[test]
fn energy_is_conserved_with_drives_damping_and_contact_off() {
    // Tolerance: 1e-7 relative over 2 s with RK4 at 0.1 ms (the velocity-product terms and
    // gravity are right if the total energy stays put while the legs whirl).
    let model = free_model();
    let terrain = Terrain::flat();
    let mut sim = Simulator::new(
        Arc::new(model.clone()),
        Arc::new(terrain.clone()),
        Integrator::Rk4 { dt_s: 1e-4 },
    )
    .unwrap();
    let mut s = tumbling_state();
    let e0 = kinetic_energy(&model, &s) + potential_energy(&model, &s);
    let ke0 = kinetic_energy(&model, &s);
    sim.advance(&mut s, 2.0, no_refs, |_, _, _| Ok(())).unwrap();
    let e1 = kinetic_energy(&model, &s) + potential_energy(&model, &s);
    assert!(
        (e1 - e0).abs() < 1e-7 * ke0.max(1.0),
        "E drifted from {e0} to {e1}"
    );
    assert!((s.t - 2.0).abs() < 1e-9);
}

#[test]
fn horizontal_momentum_is_conserved_in_flight() {
    let model = free_model();
    let terrain = Terrain::flat();
    // RK4 conserves it to round-off; the first-order implicit step to O(h) (1.2e-4 relative
    // over 1 s at 1 ms here, legs whirling at up to 8 rad/s), because M(q) changes in a step;
    // the adaptive scheme to its tolerance.
    for (integrator, tol) in [
        (Integrator::Rk4 { dt_s: 1e-4 }, 1e-9),
        (Integrator::LinearlyImplicit { dt_s: 1e-3 }, 2e-4),
        (Integrator::default(), 2e-5),
    ] {
        let mut sim = Simulator::new(
            Arc::new(model.clone()),
            Arc::new(terrain.clone()),
            integrator,
        )
        .unwrap();
        let mut s = tumbling_state();
        let px = |s: &SimState| mass_matrix(&model, s).mul(&s.v)[X];
        let p0 = px(&s);
        while s.t < 1.0 {
            sim.step(&mut s, 1.0, no_refs).unwrap();
            assert!(
                (px(&s) - p0).abs() < tol * p0.abs(),
                "{integrator:?}: {} vs {p0}",
                px(&s)
            );
        }
        // and the centre of mass falls freely: vertical momentum changes by m g t
        assert!(s.v[Z] < 1.0 - 9.0);
    }
}

#[test]
fn standing_robot_settles_at_the_static_sink() {
    // Six legs straight down, PD holding φ = 0: the body sinks by m g / (6 K_z) (Figure 4-5's
    // one-leg analysis, with six legs). With Coulomb friction too: the three-level scheme
    // that a friction limit uses must not hover either.
    for friction in [None, Some(0.6)] {
        let mut params = hexsim::ModelParams::zebro();
        params.contact.friction = friction;
        let model = Model::new(params).unwrap();
        let mut sim = Simulator::new(
            Arc::new(model),
            Arc::new(Terrain::flat()),
            Integrator::default(),
        )
        .unwrap();
        let mut s = SimState::at_rest(0.15);
        sim.advance(&mut s, 2.0, no_refs, |_, _, _| Ok(())).unwrap();
        let sink = 10.6 * 9.81 / (6.0 * 1.5e5);
        assert!(
            (s.q[Z] - (0.15 - sink)).abs() < 0.01 * sink,
            "friction {friction:?}: z = {}, expected {}",
            s.q[Z],
            0.15 - sink
        );
        assert!(s.q[BETA].abs() < 1e-9);
        assert!(s.v.norm() < 1e-6);
        assert!(s.anchors.iter().all(Option::is_some));
    }
}
