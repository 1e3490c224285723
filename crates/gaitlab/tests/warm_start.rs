//! A warm start of Bayesian optimisation (`[experiment.warm_start]`): the changed robot's
//! experiment starts from the nominal robot's landscape, runs its cold counterpart into
//! cold/, prints both, and resumes to the same results.

use std::path::Path;

use serde_json::Value;

mod common;
use common::{ok, small_config, temp_dir};

fn results(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap()
}

/// Whether the first evaluated weights of every run are `w` (to rounding: the learner works
/// in its unit box).
fn all_start_at(r: &Value, w: [f64; 2]) -> bool {
    r["runs"].as_array().unwrap().iter().all(|run| {
        let first = &run["learner"][0]["samples"][0]["weights"];
        (0..2).all(|i| (first[i].as_f64().unwrap() - w[i]).abs() < 1e-12)
    })
}

#[test]
fn a_warm_start_runs_beside_its_cold_counterpart_and_resumes() {
    let base = temp_dir("warm");
    let landscape = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../configs/landscape/exp1-flat.json"
    );
    let mut warm = toml::Table::new();
    warm.insert("landscape".into(), toml::Value::String(landscape.into()));
    warm.insert("against_cold".into(), toml::Value::Boolean(true));
    let config = small_config(
        &base,
        "exp1-payload.toml",
        &[("experiment", "warm_start", toml::Value::Table(warm))],
    );
    let c = config.to_str().unwrap();
    let out = base.join("straight");
    let o = out.to_str().unwrap();
    let text = ok(&["experiment", c, "--runs", "2", "--updates", "4", "--out", o]);
    assert!(
        text.contains("warm start") && text.contains("cold start"),
        "{text}"
    );
    assert!(out.join("prior-landscape.json").exists());
    assert!(out.join("cold/report.html").exists());
    // the warm runs start at the nominal landscape's best, the cold ones at the policy's start
    let nominal: Value =
        serde_json::from_str(&std::fs::read_to_string(landscape).unwrap()).unwrap();
    let best = ["phi_l", "phi_t"].map(|k| nominal["best"][k].as_f64().unwrap());
    assert!(all_start_at(&results(&out), best), "{best:?}");
    let cold = results(&out.join("cold"));
    assert!(all_start_at(&cold, [0.4, -0.4]));
    assert_ne!(results(&out)["runs"], cold["runs"]);
    // stopped after 2 updates and resumed to 4: the same results, warm and cold
    let split = base.join("split");
    let s = split.to_str().unwrap();
    ok(&["experiment", c, "--runs", "2", "--updates", "2", "--out", s]);
    ok(&["experiment", c, "--resume", "--updates", "4", "--out", s]);
    assert_eq!(results(&out), results(&split));
    assert_eq!(cold, results(&split.join("cold")));
    let _ = std::fs::remove_dir_all(&base);
}
