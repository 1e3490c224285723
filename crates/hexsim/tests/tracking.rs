//! The PD tuning experiment of Section 4-3 (Figures 4-6, 4-7): legs {1,4,5} and {2,3,6} kept
//! π rad apart follow a ramp of π rad/s, so the body is lifted to its top and dropped onto
//! the ground again every half turn (the thesis chose it for its hard impacts).

use std::sync::Arc;

use std::f64::consts::PI;

use hexsim::phi;
use hexsim::{Integrator, LegRef, Model, N_LEGS, SimState, Simulator, Terrain};

const SECOND_SET: [usize; 3] = [1, 2, 5];

fn ramp(t: f64, out: &mut [LegRef; N_LEGS]) {
    *out = std::array::from_fn(|i| LegRef {
        angle_rad: PI * t + if SECOND_SET.contains(&i) { PI } else { 0.0 },
        rate_rad_s: PI,
        ..LegRef::default()
    });
}

#[test]
fn pd_follows_the_ramp_within_the_thesis_bound_except_at_impacts() {
    let model = Model::zebro();
    let terrain = Terrain::flat();
    let mut sim = Simulator::new(
        Arc::new(model.clone()),
        Arc::new(terrain.clone()),
        Integrator::default(),
    )
    .unwrap();
    let mut s = SimState::at_rest(0.15);
    for i in SECOND_SET {
        s.q[phi(i)] = PI;
    }
    let mut errors = Vec::new();
    let mut worst: f64 = 0.0;
    let mut max_voltage: f64 = 0.0;
    // sampled every millisecond: the first step from each grid time reports there
    for k in 1..=6000 {
        let before = s.clone();
        let t_end = k as f64 * 1e-3;
        let r = sim.step(&mut s, t_end, ramp).unwrap();
        sim.advance(&mut s, t_end, ramp, |_, _, _| Ok(())).unwrap();
        if before.t < 1.0 {
            continue;
        }
        for i in 0..N_LEGS {
            let e = before.q[phi(i)] - r.references[i];
            errors.push(e.abs());
            worst = worst.max(e.abs());
            max_voltage = max_voltage.max(r.commanded_v[i].abs());
        }
    }
    errors.sort_by(f64::total_cmp);
    let median = errors[errors.len() / 2];
    let p75 = errors[errors.len() * 3 / 4];
    // The steady lag of this PD on a ramp ω is asin((K_d ω + c ω / a) / K_p) = 0.110 rad:
    // the thesis reports "less than 0.1 rad" (Figure 4-6), and errors up to 0.2 rad at impact.
    let steady = ((10.0 * PI + 0.3557 * PI / 0.7630) / 300.0f64).asin();
    assert!(
        (median - steady).abs() < 0.01,
        "median error {median}, expected about {steady}"
    );
    assert!(
        p75 < 0.115,
        "three quarters of the time at the steady lag, got {p75}"
    );
    // At the impacts of a tripod coming down the error peaks at 0.30 rad here; the thesis
    // shows 0.2 rad (docs/deviations.md).
    assert!(
        worst < 0.35,
        "impact errors stay below 0.35 rad, got {worst}"
    );
    // Figure 4-7: the voltage crosses 24 V only at impacts.
    assert!(max_voltage > 24.0);
}
