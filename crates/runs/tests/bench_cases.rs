//! The benchmark set's cases at the timing task's fast corner (docs/simulator.md, "The fast
//! timing's reference"): they walk the corner's timing, are judged at a quarter of the set's
//! reference step, and carry the timing task's reference best; so do the corner experiment's
//! final gaits. The other experiments' final gaits are judged in their own scenarios (the
//! Experiment 2 ground, the changed robots).

use std::path::Path;

use gaittask::experiment::ExperimentConfig;
use gaittask::landscape::Landscape;
use hexsim::Integrator;
use runs::bench::{Ground, SET, all_cases, learned_cases};

fn corner_config() -> ExperimentConfig {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/exp1-timing-corner.toml");
    ExperimentConfig::load(&path).unwrap()
}

#[test]
fn the_corner_cases_walk_the_corners_timing_with_a_finer_reference() {
    let gait = corner_config().scenario.gait;
    let corner: Vec<_> = SET.iter().filter(|c| c.timing.is_some()).collect();
    assert_eq!(corner.len(), 14);
    for case in corner {
        let c = case.config(Integrator::default()).unwrap();
        let timing = [
            c.scenario.gait.flight_time_s,
            c.scenario.gait.double_stance_s,
        ];
        assert_eq!(
            timing,
            [gait.flight_time_s, gait.double_stance_s],
            "{}",
            case.name
        );
        assert_eq!(case.reference(1e-5), Integrator::Rk4 { dt_s: 2.5e-6 });
        assert_eq!(case.tsv().split('\t').nth(7), Some("0.4"), "τ_f listed");
    }
    // the thesis's timing elsewhere, at the set's own step, listed without one
    let walk = &all_cases().unwrap()[0];
    let thesis = walk.config(Integrator::default()).unwrap().scenario.gait;
    assert_eq!([thesis.flight_time_s, thesis.double_stance_s], [0.6, 0.2]);
    assert_eq!(walk.reference(1e-5), Integrator::Rk4 { dt_s: 1e-5 });
    assert!(walk.tsv().ends_with("\t-\t-\t-"));
}

#[test]
fn the_corner_best_is_the_corner_landscapes_best() {
    let config = corner_config();
    let landscape = Landscape::load(config.experiment.landscape.as_ref().unwrap()).unwrap();
    let best = landscape.best.unwrap();
    let case = SET.iter().find(|c| c.name == "corner best").unwrap();
    assert_eq!([case.phi_l, case.phi_t], [best.phi_l, best.phi_t]);
}

#[test]
fn the_corners_learned_gaits_are_judged_at_the_corner() {
    let timing = corner_config().scenario.gait;
    let learned = learned_cases().unwrap();
    let (corner, thesis): (Vec<_>, Vec<_>) = learned
        .iter()
        .filter(|c| {
            c.name.contains("learned, run ") && c.robot.is_none() && c.ground == Ground::Flat
        })
        .partition(|c| c.name.starts_with("corner learned, run "));
    assert_eq!((corner.len(), thesis.len()), (30, 30));
    for case in corner {
        let gait = case.config(Integrator::default()).unwrap().scenario.gait;
        assert_eq!(
            [gait.flight_time_s, gait.double_stance_s],
            [timing.flight_time_s, timing.double_stance_s],
            "{}",
            case.name
        );
        assert_eq!(case.reference(1e-5), Integrator::Rk4 { dt_s: 2.5e-6 });
        assert!(case.phi_t < case.phi_l, "{}", case.name);
    }
    for case in thesis {
        assert!(case.timing.is_none(), "{}", case.name);
        assert_eq!(case.reference(1e-5), Integrator::Rk4 { dt_s: 1e-5 });
    }
}

#[test]
fn each_experiments_learned_gaits_are_judged_in_its_scenario() {
    let configs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
    let learned = learned_cases().unwrap();
    let named = |prefix: &str| -> Vec<_> {
        let prefix = format!("{prefix}, run ");
        learned
            .iter()
            .filter(|c| c.name.starts_with(&prefix))
            .collect()
    };
    let exp2 = ExperimentConfig::load(&configs.join("exp2-rough.toml")).unwrap();
    let cases = named("Exp. 2 learned");
    assert_eq!(cases.len(), 30);
    for case in cases {
        let c = case.config(Integrator::default()).unwrap();
        assert_eq!(case.ground, Ground::Exp2, "{}", case.name);
        assert_eq!(
            c.scenario.terrain.build().unwrap(),
            exp2.scenario.terrain.build().unwrap()
        );
        assert_eq!(c.scenario.robot, exp2.scenario.robot, "{}", case.name);
        assert_eq!(case.reference(1e-5), Integrator::Rk4 { dt_s: 1e-5 });
    }
    let thesis = all_cases().unwrap()[0]
        .config(Integrator::default())
        .unwrap()
        .scenario
        .robot;
    for (prefix, file) in [
        ("payload learned", "exp1-payload.toml"),
        ("weak motor learned", "exp1-weak-motor.toml"),
        ("payload cold learned", "exp1-payload.toml"),
        ("weak motor cold learned", "exp1-weak-motor.toml"),
    ] {
        let robot = ExperimentConfig::load(&configs.join(file))
            .unwrap()
            .scenario
            .robot;
        assert_ne!(robot, thesis, "{file} changes the robot");
        let cases = named(prefix);
        assert_eq!(cases.len(), 30, "{prefix}");
        for case in cases {
            let c = case.config(Integrator::default()).unwrap();
            assert_eq!(c.scenario.robot, robot, "{}", case.name);
            assert_eq!(case.ground, Ground::Flat);
            assert!(case.tsv().ends_with(&format!("\t{file}")), "{}", case.tsv());
        }
    }
}
