//! The robust verdict on a learned gait (thesis Section 5-1's start distribution): a final
//! policy re-simulated from the nominal start and from seeded random starts.

use std::path::Path;

use gaittask::experiment::{Compiled, ExperimentConfig, reference_check};
use hexsim::Integrator;

/// Experiment 1's task, 4.8 s episodes (three cycles), the constant policy (φ_l, φ_t), and
/// the default scheme as the judge: a test of the verdict's logic, not of the reference.
fn config(phi_l: f64, phi_t: f64) -> ExperimentConfig {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/exp1-flat.toml");
    let mut c = ExperimentConfig::load(&path).unwrap();
    c.scenario.episode.duration_s = 4.8;
    c.policy.initial.phi_l = phi_l;
    c.policy.initial.phi_t = phi_t;
    c.experiment.reference_integrator = Integrator::default();
    c.experiment.reference_starts = 10;
    c
}

/// (1.6, 0.315) lies on the cliff's edge: from the nominal start the body stays clear, but
/// from some of the 10 random starts of this run seed it comes down on the ground. The gait
/// holds from the nominal start and not robustly; the clearance and spread say why.
#[test]
fn a_gait_on_the_edge_holds_from_the_nominal_start_only() {
    let c = config(1.6, 0.315);
    let compiled = Compiled::new(&c).unwrap();
    let policy = c.initial_policy().unwrap();
    let check = reference_check(&c, &compiled, &policy, 3).unwrap();
    assert!(check.holds(), "nominal: {check:?}");
    assert_eq!(check.starts.len(), 10);
    let touched = check.starts.iter().filter(|s| s.body_touched).count();
    assert!((1..10).contains(&touched), "{touched} of 10 starts touch");
    assert!(!check.holds_robustly());
    assert!(check.min_clearance_m() < 0.0);
    assert!(check.return_spread() > 0.0);
    // the same seeds give the same verdict
    assert_eq!(check, reference_check(&c, &compiled, &policy, 3).unwrap());
}

/// A gait well clear of the edge holds from every start.
#[test]
fn a_gait_clear_of_the_edge_holds_robustly() {
    let c = config(1.55, 0.25);
    let compiled = Compiled::new(&c).unwrap();
    let policy = c.initial_policy().unwrap();
    let check = reference_check(&c, &compiled, &policy, 3).unwrap();
    assert!(check.holds_robustly(), "{check:?}");
    assert!(
        check.min_clearance_m() > 5e-3,
        "{}",
        check.min_clearance_m()
    );
}

/// The reference is the thesis's model: a release gap configured for the learner's
/// simulations stays out of it, so the check of a gait judged with one is the check of the
/// same gait without it.
#[test]
fn the_reference_leaves_a_configured_release_gap_out() {
    let mut without = config(1.55, 0.25);
    without.experiment.reference_starts = 1;
    let mut with = without.clone();
    with.scenario.robot.contact.release_gap_m = 1e-4;
    let check = |c: &ExperimentConfig| {
        let policy = c.initial_policy().unwrap();
        reference_check(c, &Compiled::new(c).unwrap(), &policy, 3).unwrap()
    };
    let (gap, thesis) = (check(&with), check(&without));
    assert_eq!(gap.average_return, thesis.average_return);
    assert_eq!(gap.min_body_clearance_m, thesis.min_body_clearance_m);
    // while the learner's own simulation of it differs
    assert_ne!(gap.return_rel_error, thesis.return_rel_error);
}
