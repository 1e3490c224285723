//! The landscape: each point is the episode `simulate` runs for that constant policy, and the
//! landscape shipped in configs/ is the current simulator's.

use std::path::Path;

use gaittask::config::SimulateConfig;
use gaittask::experiment::{Compiled, ExperimentConfig, LearnerConfig};
use gaittask::landscape::{Landscape, point};
use gaittask::simulate;

fn load(name: &str) -> ExperimentConfig {
    ExperimentConfig::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../configs")
            .join(name),
    )
    .unwrap()
}

fn exp1() -> ExperimentConfig {
    load("exp1-flat.toml")
}

#[test]
fn a_landscape_point_is_the_simulated_episode() {
    let config = exp1();
    let compiled = Compiled::new(&config).unwrap();
    for (phi_l, phi_t) in [(0.4, -0.4), (1.4, -0.1)] {
        let p = point(&config, &compiled, phi_l, phi_t).unwrap();
        let mut sim = SimulateConfig::default();
        sim.policy.phi_l = phi_l;
        sim.policy.phi_t = phi_t;
        let m = simulate(&sim, false).unwrap().0.measures;
        // The task holds the action over 0.8 s samples, so its steps end on the sample
        // times; the episode is the same to the integrator's tolerance.
        let v = p.mean_velocity.unwrap();
        assert!(
            (v - m.mean_velocity).abs() < 1e-3 * m.mean_velocity,
            "{v} vs {}",
            m.mean_velocity
        );
        let power = p.mean_power.unwrap();
        assert!(
            (power - m.mean_power).abs() < 1e-3 * m.mean_power,
            "{power} vs {}",
            m.mean_power
        );
        assert_eq!(p.body_touched, m.body_touched);
        // velocity reward, x_dot_max = 0.5 m / τ_g: the return is v / 0.5 m/s, less penalties
        assert!((p.average_return.unwrap() - v / 0.5).abs() < 0.02);
    }
}

#[test]
fn the_shipped_landscapes_are_the_current_simulators() {
    for name in [
        "exp1-flat.toml",
        "exp1-cot.toml",
        "exp1-weighted.toml",
        "exp1-timing-corner.toml",
    ] {
        check_shipped(&load(name));
    }
}

/// configs/exp1-timing.toml's reference best is the landscape of the two angles at the fast
/// corner of its timing box (configs/exp1-timing-corner.toml), to the four digits it gives.
#[test]
fn the_timing_tasks_reference_is_its_corner_landscapes_best() {
    let timing = load("exp1-timing.toml");
    let corner = load("exp1-timing-corner.toml");
    let LearnerConfig::Bayes(bayes) = &timing.learner else {
        panic!("the timing task learns with Bayesian optimisation");
    };
    let gait = &corner.scenario.gait;
    assert_eq!(
        [gait.flight_time_s, gait.double_stance_s],
        [bayes.bounds[2][0], bayes.bounds[3][0]],
        "the corner is the box's fast one"
    );
    let shipped = Landscape::load(corner.experiment.landscape.as_ref().unwrap()).unwrap();
    let best = shipped.best.unwrap().average_return.unwrap();
    let reference = timing.experiment.best_return.unwrap();
    assert!((reference - best).abs() < 5e-5, "{reference} vs {best}");
}

fn check_shipped(config: &ExperimentConfig) {
    let config = config.clone();
    let shipped = Landscape::load(config.experiment.landscape.as_ref().unwrap()).unwrap();
    let compiled = Compiled::new(&config).unwrap();
    let best = shipped.best.clone().unwrap();
    // its best point and a corner, recomputed bit for bit (else: rerun
    // `gaitlab landscape configs/<name>.toml` and copy its landscape.json there)
    for p in [best, shipped.points[0].clone()] {
        let now = point(&config, &compiled, p.phi_l, p.phi_t).unwrap();
        assert_eq!(now, p);
    }
    assert!(
        shipped.points.iter().all(|p| p.error.is_none()),
        "no point fails"
    );
}
