//! The learners beside eNAC on the hexapod task (reduced Experiment 1): each is bit-identical
//! across `--jobs` and `--resume`; `gaitlab compare` runs them all on the same seeds and
//! budget; `gaitlab pareto` learns one policy per weight; bad lists are clear errors.

use std::path::{Path, PathBuf};

use serde_json::Value;

mod common;
use common::{gaitlab, ok, small_config, temp_dir};

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The reduced Experiment 1 with `[learner] kind = kind` and that learner's defaults.
fn learner_config(dir: &Path, kind: &str) -> PathBuf {
    let path = small_config(dir, "exp1-flat.toml", &[]);
    let mut config: toml::Table = toml::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let mut learner = toml::Table::new();
    learner.insert("kind".into(), toml::Value::String(kind.into()));
    if kind == "bayes" {
        // (Bayesian optimisation has no default box)
        let bounds: toml::Table = toml::from_str("bounds = [[0.0, 2.0], [-1.5, 0.8]]").unwrap();
        learner.extend(bounds);
    }
    config.insert("learner".into(), toml::Value::Table(learner));
    // (a [[learners]] entry of the same kind would name it twice)
    if let Some(toml::Value::Array(entries)) = config.get_mut("learners") {
        entries.retain(|e| e.get("kind").and_then(|k| k.as_str()) != Some(kind));
    }
    let out = dir.join(format!("{kind}.toml"));
    std::fs::write(&out, toml::to_string(&config).unwrap()).unwrap();
    out
}

fn experiment(config: &Path, out: &Path, extra: &[&str]) -> Value {
    let mut args = vec![
        "experiment",
        config.to_str().unwrap(),
        "--runs",
        "2",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    ok(&args);
    json(&out.join("results.json"))
}

#[test]
fn every_learner_is_bit_identical_across_jobs_and_resume() {
    let base = temp_dir("learners-determinism");
    for kind in ["vpg", "fd", "pgpe", "cmaes", "ars", "bayes"] {
        let config = learner_config(&base, kind);
        let one = experiment(
            &config,
            &base.join(format!("{kind}-1")),
            &["--updates", "3", "--jobs", "1"],
        );
        let two = experiment(
            &config,
            &base.join(format!("{kind}-2")),
            &["--updates", "3", "--jobs", "2"],
        );
        assert_eq!(one, two, "{kind}: bit-identical whatever --jobs is");
        let split = base.join(format!("{kind}-split"));
        experiment(&config, &split, &["--updates", "2"]);
        let resumed = experiment(&config, &split, &["--updates", "3", "--resume"]);
        assert_eq!(
            one, resumed,
            "{kind}: a resumed run ends where a straight one does"
        );
        let records = one["runs"][0]["learner"].as_array().unwrap();
        assert_eq!(records.len(), 3);
        assert!(
            records.iter().all(|r| r["kind"] == kind),
            "{kind}: {:?}",
            records[0]
        );
    }
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn a_budget_of_simulated_time_ends_the_runs() {
    let base = temp_dir("simulated-budget");
    let config = learner_config(&base, "cmaes");
    let mut table: toml::Table =
        toml::from_str(&std::fs::read_to_string(&config).unwrap()).unwrap();
    // 3.2 s episodes: 32 s are 10 episodes, which CMA-ES's 6 a generation pass in 2
    table["experiment"]
        .as_table_mut()
        .unwrap()
        .insert("simulated_budget_s".into(), toml::Value::Float(32.0));
    table["experiment"]
        .as_table_mut()
        .unwrap()
        .remove("episode_budget");
    std::fs::write(&config, toml::to_string(&table).unwrap()).unwrap();
    let r = experiment(&config, &base.join("out"), &["--updates", "10"]);
    for run in r["runs"].as_array().unwrap() {
        assert_eq!(run["updates"].as_array().unwrap().len(), 2);
    }
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn compare_runs_every_learner_on_the_same_seeds_and_budget() {
    let base = temp_dir("compare");
    // with the main job's landscape, for the shares of its optimum
    let landscape = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../configs/landscape/exp1-flat.json"
    );
    let config = small_config(
        &base,
        "exp1-flat.toml",
        &[(
            "experiment",
            "landscape",
            toml::Value::String(landscape.into()),
        )],
    );
    let out = base.join("out");
    let text = ok(&[
        "compare",
        config.to_str().unwrap(),
        "--runs",
        "2",
        "--budget",
        "12",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        text.contains("cmaes") && text.contains("eps to 99%") && text.contains("learner s"),
        "{text}"
    );
    let c = json(&out.join("compare.json"));
    let learners = c["learners"].as_array().unwrap();
    let kinds: Vec<&str> = learners
        .iter()
        .map(|l| l["kind"].as_str().unwrap())
        .collect();
    assert_eq!(
        kinds,
        ["enac", "vpg", "fd", "pgpe", "cmaes", "ars", "bayes"]
    );
    for l in learners {
        let sub = json(&out.join(l["kind"].as_str().unwrap()).join("results.json"));
        for r in sub["runs"].as_array().unwrap() {
            let episodes: u64 = r["updates"]
                .as_array()
                .unwrap()
                .iter()
                .map(|u| u["episodes"].as_u64().unwrap())
                .sum();
            // the budget is reached, and the last update started below it
            let last = r["updates"].as_array().unwrap().last().unwrap()["episodes"]
                .as_u64()
                .unwrap();
            assert!(
                episodes >= 12 && episodes - last < 12,
                "{}: {episodes}",
                l["kind"]
            );
        }
        // every learner's runs start from the same seeds
        assert_eq!(
            sub["runs"][1]["seed"],
            json(&out.join("enac/results.json"))["runs"][1]["seed"]
        );
        assert_eq!(
            l["by_episodes"]["x"].as_array().unwrap().last().unwrap(),
            12.0
        );
        // the median run is never below the worst, and the learner's own time is apart
        let curve = &l["by_episodes"];
        for (m, w) in curve["median"]
            .as_array()
            .unwrap()
            .iter()
            .zip(curve["worst"].as_array().unwrap())
        {
            assert!(m.as_f64().unwrap() >= w.as_f64().unwrap(), "{m} < {w}");
        }
        let t = &l["time_split"];
        assert!(t["simulation_s"].as_f64().unwrap() > 0.0, "{t}");
        assert!(t["learner_s"].as_f64().unwrap() >= 0.0, "{t}");
        assert_eq!(l["episodes_to_share"].as_array().unwrap().len(), 4);
    }
    let report = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(report.contains("compare-episodes.svg") && report.contains("cmaes/report.html"));
    assert!(report.contains("compare-worst.svg") && report.contains("to 99%"));
    // redrawn from the folder
    ok(&["report", out.to_str().unwrap()]);
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn pareto_learns_one_policy_per_weight() {
    let base = temp_dir("pareto");
    let config = small_config(
        &base,
        "exp1-flat.toml",
        &[("experiment", "updates", toml::Value::Integer(2))],
    );
    let out = base.join("out");
    let text = ok(&[
        "pareto",
        config.to_str().unwrap(),
        "--alphas",
        "0,1",
        "--runs",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        text.contains("start") && text.contains("cost of transport"),
        "{text}"
    );
    let p = json(&out.join("pareto.json"));
    let alphas = p["alphas"].as_array().unwrap();
    assert_eq!(alphas.len(), 2);
    assert_eq!(alphas[1]["alpha"], 1.0);
    let sub = std::fs::read_to_string(out.join("alpha-0/config.toml")).unwrap();
    assert!(sub.contains("alpha = 0.0"), "{sub}");
    assert!(out.join("pareto-cot.svg").exists());
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn bad_learner_and_weight_lists_are_clear_errors() {
    let base = temp_dir("learner-lists");
    let config = small_config(&base, "exp1-flat.toml", &[]);
    let c = config.to_str().unwrap();
    for (args, expected) in [
        (
            vec!["compare", c, "--learners", "enac,sgd"],
            "invalid value 'sgd' for '--learners <LEARNERS>'",
        ),
        (
            vec!["compare", c, "--learners", "ars,ars"],
            "--learners: ars is named twice",
        ),
        (
            vec!["compare", c, "--budget", "0"],
            "--budget 0: expected 1..=10000000",
        ),
        (
            vec!["compare", c, "--runs", "0"],
            "error: experiment.runs = 0: expected 1..=10000 runs",
        ),
        (
            vec!["pareto", c, "--alphas", "0.5,1.5"],
            "--alphas: 1.5 is not a weight",
        ),
        (
            vec!["experiment", c, "--learner", "sgd"],
            "invalid value 'sgd' for '--learner <LEARNER>'",
        ),
    ] {
        let out = gaitlab(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(expected), "{args:?}: {err}");
    }
    let bad = learner_config(&base, "cmaes");
    let text = std::fs::read_to_string(&bad)
        .unwrap()
        .replace("kind = \"cmaes\"", "kind = \"cmaes\"\npopulation = 1");
    std::fs::write(&bad, text).unwrap();
    let out = gaitlab(&[
        "experiment",
        bad.to_str().unwrap(),
        "--out",
        base.join("x").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("learner.population = 1"));
    assert!(!base.join("x").exists(), "nothing written");
    // the thesis's specific resistance from a start at rest divides by a velocity of 0
    let sr = base.join("sr");
    std::fs::create_dir_all(&sr).unwrap();
    let mut reward = toml::Table::new();
    reward.insert(
        "kind".into(),
        toml::Value::String("specific_resistance".into()),
    );
    let config = small_config(&sr, "exp1-flat.toml", &[]);
    let mut table: toml::Table =
        toml::from_str(&std::fs::read_to_string(&config).unwrap()).unwrap();
    table.insert("reward".into(), toml::Value::Table(reward));
    std::fs::write(&config, toml::to_string(&table).unwrap()).unwrap();
    let out = gaitlab(&[
        "experiment",
        config.to_str().unwrap(),
        "--runs",
        "1",
        "--out",
        sr.join("out").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("the reward of the sample interval is -inf"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&base);
}
