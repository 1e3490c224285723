//! The gait's timing learned by the policy (`[policy.timing]`, beyond the thesis's Section
//! 4-1): the first action's τ_f and τ_Δ schedule the episode's gait.

use std::path::Path;

use gaittask::experiment::{Compiled, ExperimentConfig, evaluate};

/// configs/exp1-timing.toml with 4.8 s episodes (six samples) and the constant policy
/// (φ_l, φ_t, τ_f, τ_Δ).
fn config(weights: [f64; 4]) -> ExperimentConfig {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/exp1-timing.toml");
    let mut c = ExperimentConfig::load(&path).unwrap();
    c.scenario.episode.duration_s = 4.8;
    c.policy.initial.phi_l = weights[0];
    c.policy.initial.phi_t = weights[1];
    c.scenario.gait.flight_time_s = weights[2];
    c.scenario.gait.double_stance_s = weights[3];
    c
}

/// A policy whose timing differs from `[gait]`'s walks as the fixed gait of that timing does,
/// to the bit, and the evaluation reports the timing.
#[test]
fn the_learned_timing_walks_as_the_fixed_gait_of_that_timing() {
    let learned = config([1.2, 0.1, 0.6, 0.2]);
    let compiled = Compiled::new(&learned).unwrap();
    let policy = learned
        .initial_policy()
        .unwrap()
        .with_weights(&[1.2, 0.1, 0.5, 0.12])
        .unwrap();
    let e = evaluate(&compiled, &policy).unwrap();
    assert_eq!(e.timing, Some([0.5, 0.12]));
    assert_eq!(e.constraint_violations, 0);
    let mut fixed = config([1.2, 0.1, 0.5, 0.12]);
    fixed.policy.timing = None;
    let fixed_policy = fixed.initial_policy().unwrap();
    let f = evaluate(&Compiled::new(&fixed).unwrap(), &fixed_policy).unwrap();
    assert_eq!(f.timing, None);
    assert_eq!(e.mean_velocity, f.mean_velocity);
    // (the configuration fixes the reward's scale: x_dot_max, not the ground time)
    assert_eq!(e.average_return, f.average_return);
    assert_eq!(e.mean_power, f.mean_power);
    // and another timing walks otherwise
    let other = learned.initial_policy().unwrap();
    let o = evaluate(&compiled, &other).unwrap();
    assert_ne!(o.mean_velocity, e.mean_velocity);
}

/// A timing the gait cannot have (no flight) is a forbidden action: the evaluation counts it.
#[test]
fn an_impossible_timing_is_a_forbidden_action() {
    let c = config([1.2, 0.1, 0.6, 0.2]);
    let compiled = Compiled::new(&c).unwrap();
    let policy = c
        .initial_policy()
        .unwrap()
        .with_weights(&[1.2, 0.1, -0.1, 0.2])
        .unwrap();
    let e = evaluate(&compiled, &policy).unwrap();
    assert!(e.constraint_violations >= 1, "{e:?}");
}

/// configs/gait-switching.toml's switches.
fn config_with_switch() -> Vec<gaittask::config::GaitSwitch> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/gait-switching.toml");
    let c = gaittask::config::SimulateConfig::load(&path).unwrap();
    c.scenario.gait.switches
}

/// The configuration is checked: the learner's box has one pair per action, and the timing
/// does not go with gait switches.
#[test]
fn the_timing_configuration_is_checked() {
    let mut c = config([0.4, -0.4, 0.6, 0.2]);
    c.validate().unwrap();
    assert_eq!(
        c.initial_policy().unwrap().weights(),
        &[0.4, -0.4, 0.6, 0.2]
    );
    c.policy.timing = None;
    let e = format!("{:#}", c.validate().unwrap_err());
    assert!(
        e.contains("learner.bounds") && e.contains("2 actions"),
        "{e}"
    );
    let mut c = config([0.4, -0.4, 0.6, 0.2]);
    c.scenario.gait.switches = config_with_switch();
    let e = format!("{:#}", c.validate().unwrap_err());
    assert!(e.contains("gait.switches"), "{e}");
    let mut c = config([0.4, -0.4, 0.6, 0.2]);
    c.policy.timing.as_mut().unwrap().sigma = [0.0, 0.1];
    let e = format!("{:#}", c.validate().unwrap_err());
    assert!(e.contains("policy.timing.sigma"), "{e}");
}
