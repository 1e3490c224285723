//! `gaitlab config`: the table of every field, and a configuration checked and printed
//! resolved, run as a user runs them.

mod common;

use std::path::PathBuf;

use common::{gaitlab, ok, temp_dir};
use gaittask::config::SimulateConfig;
use gaittask::experiment::ExperimentConfig;

/// A configuration of `configs/` as a relative path (tests run in the package's folder).
fn configs(name: &str) -> PathBuf {
    PathBuf::from("../../configs").join(name)
}

#[test]
fn without_a_file_it_prints_the_table_of_every_field() {
    let table = ok(&["config"]);
    assert_eq!(table, ok(&["config", "--defaults"]));
    assert!(
        table.contains("| `robot.body.mass_kg` | `10.0` | kg |"),
        "{table}"
    );
}

#[test]
fn a_configuration_printed_resolved_loads_back_as_the_same() {
    let dir = temp_dir("config-resolved");
    std::fs::create_dir_all(&dir).unwrap();
    // loaded from another folder, the copy reads the same landscapes and profile: its paths
    // are absolute
    for name in ["exp1-flat.toml", "exp2-rough.toml", "exp1-payload.toml"] {
        let path = configs(name);
        let printed = ok(&["config", path.to_str().unwrap()]);
        let first = printed.lines().next().unwrap();
        assert!(
            first.contains("as gaitlab experiment runs it") && first.contains(" runs x "),
            "{first}"
        );
        let copy = dir.join(name);
        std::fs::write(&copy, &printed).unwrap();
        assert_eq!(
            ExperimentConfig::load(&copy).unwrap(),
            ExperimentConfig::load(&std::path::absolute(&path).unwrap()).unwrap(),
            "{name}"
        );
    }
    let path = configs("walk-exp2-ground.toml");
    let printed = ok(&["config", "--simulate", path.to_str().unwrap()]);
    let copy = dir.join("walk-exp2-ground.toml");
    std::fs::write(&copy, &printed).unwrap();
    assert_eq!(
        SimulateConfig::load(&copy).unwrap(),
        SimulateConfig::load(&std::path::absolute(&path).unwrap()).unwrap()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_configuration_out_of_range_is_refused_naming_the_field() {
    let dir = temp_dir("config-refused");
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(configs("exp1-flat.toml")).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, text.replace("runs = 30 ", "runs = 0 ")).unwrap();
    let out = gaitlab(&["config", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let error = String::from_utf8_lossy(&out.stderr);
    assert!(error.contains("experiment.runs = 0"), "{error}");
    // an experiment's configuration is not simulate's, and simulate's is hinted at
    let exp1 = configs("exp1-flat.toml");
    let out = gaitlab(&["config", "--simulate", exp1.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown key experiment"));
    let walk = configs("walk-feedback.toml");
    let printed = ok(&["config", walk.to_str().unwrap()]);
    assert!(
        printed
            .lines()
            .nth(1)
            .unwrap()
            .contains("check it with --simulate")
    );
    assert!(!ok(&["config", exp1.to_str().unwrap()]).contains("--simulate"));
    std::fs::remove_dir_all(&dir).unwrap();
}
