//! Results pinned bit for bit: a reduced experiment of every shipped configuration and two
//! simulated episodes, against the files in `tests/golden/`. A change that alters them is a
//! change of behaviour; if it is meant, regenerate them with `GAITLAB_BLESS=1 cargo test -p
//! gaitlab --test pinned` and say why in the commit.

use std::path::{Path, PathBuf};

use serde_json::Value;

mod common;
use common::{ok, small_config, temp_dir};

fn golden(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(name)
}

/// Compares `actual` with the golden file `name`, or writes it when blessing.
fn check(name: &str, actual: &Value) {
    let path = golden(name);
    if std::env::var_os("GAITLAB_BLESS").is_some() {
        std::fs::write(&path, serde_json::to_string_pretty(actual).unwrap() + "\n").unwrap();
        return;
    }
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (bless it first)", path.display()));
    let expected: Value = serde_json::from_str(&text).unwrap();
    assert!(
        *actual == expected,
        "{name} differs from {}: behaviour changed",
        path.display()
    );
}

fn pin_experiment(config: &str) {
    pin_experiment_with(config, None);
}

/// [`pin_experiment`] with `--learner kind`, pinned as `<config>-<kind>.json`.
fn pin_experiment_with(config: &str, learner: Option<&str>) {
    let mut name = config.replace('/', "-").replace(".toml", "");
    if let Some(kind) = learner {
        name = format!("{name}-{kind}");
    }
    let base = temp_dir(&format!("pinned-{name}"));
    let small = small_config(&base, config, &[]);
    let out = base.join("run");
    ok(&[
        "experiment",
        small.to_str().unwrap(),
        "--runs",
        "2",
        "--updates",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]
    .into_iter()
    .chain(learner.into_iter().flat_map(|k| ["--learner", k]))
    .collect::<Vec<_>>());
    let results: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    check(&format!("{name}.json"), &results);
    std::fs::remove_dir_all(&base).unwrap();
}

#[test]
fn gaitlab_experiment_1() {
    pin_experiment("exp1-flat.toml");
}

#[test]
fn gaitlab_experiment_1_with_enac() {
    pin_experiment_with("exp1-flat.toml", Some("enac"));
}

#[test]
fn gaitlab_experiment_1_with_cmaes() {
    pin_experiment_with("exp1-flat.toml", Some("cmaes"));
}

#[test]
fn gaitlab_experiment_2() {
    pin_experiment("exp2-rough.toml");
}

#[test]
fn power_aware_experiments() {
    pin_experiment("exp1-cot.toml");
    pin_experiment("exp1-weighted.toml");
}

#[test]
fn thesis_experiment_1() {
    pin_experiment("thesis/exp1-flat.toml");
}

#[test]
fn thesis_experiment_1_listing() {
    pin_experiment("thesis/exp1-flat-listing.toml");
}

#[test]
fn thesis_experiment_2() {
    pin_experiment("thesis/exp2-rough.toml");
}

/// `simulate --json` without its wall-clock figures.
fn pin_simulate(name: &str, args: &[&str]) {
    let text = ok(&[&["simulate", "--json"], args].concat());
    let mut value: Value = serde_json::from_str(&text).unwrap();
    let object = value.as_object_mut().unwrap();
    for timing in ["wall_time_s", "real_time_factor"] {
        assert!(object.remove(timing).is_some(), "{timing} is reported");
    }
    check(&format!("simulate-{name}.json"), &value);
}

#[test]
fn simulate_thesis_walk() {
    pin_simulate("walk", &[]);
}

#[test]
fn simulate_fast_gait_on_experiment_2_ground() {
    let ground = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/walk-exp2-ground.toml");
    pin_simulate(
        "fast-exp2-ground",
        &[
            "--config",
            ground.to_str().unwrap(),
            "--phi-l",
            "1.2",
            "--phi-t=-0.3",
            "--seed",
            "3",
        ],
    );
}
