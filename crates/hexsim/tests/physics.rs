//! Physics invariants of the model: the mass matrix, energy and momentum, static sink.

use std::sync::Arc;

use hexsim::{BETA, X, Z, phi};
use hexsim::{
    Integrator, LegKinematics, LegRef, Model, ModelParams, N_LEGS, SimState, Simulator, Terrain,
    Vec9,
};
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

/// Leg 3 turning at `RATE` under its PD while the others point up, the body floating without
/// gravity, over `passes` turns on flat ground at `height_m` (contact on): the steps, leg 3's
/// touchdowns and lift-offs, and its tip's lowest height.
fn skimming_leg(height_m: f64, passes: u32, integrator: Integrator) -> (u32, u32, u32, f64) {
    const RATE: f64 = 4.0;
    let mut params = ModelParams::zebro();
    params.gravity_m_s2 = 0.0;
    let model = Arc::new(Model::new(params).unwrap());
    let terrain = Terrain::Flat { height_m };
    let mut sim = Simulator::new(Arc::clone(&model), Arc::new(terrain), integrator).unwrap();
    let mut s = SimState::at_rest(params.legs.length_m);
    let up = std::f64::consts::PI;
    s.q[phi(2)] = -up;
    s.v[phi(2)] = RATE;
    for i in [0, 1, 3, 4, 5] {
        s.q[phi(i)] = up;
    }
    let refs = |t: f64, out: &mut [LegRef; N_LEGS]| {
        *out = [LegRef {
            angle_rad: up,
            ..LegRef::default()
        }; N_LEGS];
        out[2] = LegRef {
            angle_rad: -up + RATE * t,
            rate_rad_s: RATE,
            ..LegRef::default()
        };
    };
    let t_end = f64::from(passes) * std::f64::consts::TAU / RATE;
    let (mut steps, mut touchdowns, mut liftoffs, mut lowest) = (0, 0, 0, f64::INFINITY);
    sim.advance(&mut s, t_end, refs, |before, _, after| {
        steps += 1;
        match (before.anchors[2].is_some(), after.anchors[2].is_some()) {
            (false, true) => touchdowns += 1,
            (true, false) => liftoffs += 1,
            _ => {}
        }
        lowest = lowest.min(LegKinematics::new(&model, &after.q, &after.v, 2).tip.y);
        Ok(())
    })
    .unwrap();
    (steps, touchdowns, liftoffs, lowest)
}

/// A tip that skims the ground: the ground set so that a turning leg's tip dips into it by
/// `dip` at its first pass (30 µm to 1 mm), with little normal force. The thesis's contact
/// law (no release gap) must not make the event logic chase it (Zeno chatter): each pass is
/// at most one touchdown and one lift-off (the first pass touches; the recoil can lift the
/// later ones clear), and the contacts cost a few dozen steps each. (A dip of
/// 10 µm or less that begins and ends within one step of the default tolerance goes unseen;
/// at tolerance 1e-8 a 1 µm dip is found: docs/simulator.md.)
#[test]
fn a_skimming_tip_touches_down_once_a_pass_without_chatter() {
    let passes = 3;
    // the tip's lowest point in the air, at RK4's 10 µs steps (within 1e-10 m: the tip
    // passes its lowest point at about 1.2 m/s² t²)
    let (_, _, _, lowest) = skimming_leg(-1.0, 1, Integrator::Rk4 { dt_s: 1e-5 });
    let (free_steps, ..) = skimming_leg(-1.0, passes, Integrator::default());
    for dip in [3e-5, 1e-4, 1e-3] {
        let (steps, touchdowns, liftoffs, _) =
            skimming_leg(lowest + dip, passes, Integrator::default());
        assert!(
            (1..=passes).contains(&touchdowns) && liftoffs == touchdowns,
            "dip {dip}: {touchdowns} touchdowns and {liftoffs} lift-offs in {passes} passes"
        );
        assert!(
            steps < free_steps + 60 * passes,
            "dip {dip}: {steps} steps, {free_steps} in the air"
        );
    }
}
