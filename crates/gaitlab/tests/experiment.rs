//! A reduced Experiment 1 end to end (the CI-sized integration test), determinism across
//! thread counts, and resumption after an interruption.

use std::path::Path;
use std::process::Command;

use serde_json::Value;

mod common;
use common::{gaitlab, small_config, success as ok, temp_dir};

fn results(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap()
}

#[test]
fn reduced_experiment_runs_end_to_end_and_is_reproducible() {
    let base = temp_dir("e2e");
    let config = small_config(&base, "thesis/exp1-flat.toml", &[]);
    let one = base.join("jobs1");
    let two = base.join("jobs2");
    let text = ok(gaitlab(&[
        "experiment",
        config.to_str().unwrap(),
        "--runs",
        "2",
        "--updates",
        "3",
        "--jobs",
        "1",
        "--out",
        one.to_str().unwrap(),
    ]));
    assert!(text.contains("2 valid"), "{text}");
    ok(gaitlab(&[
        "experiment",
        config.to_str().unwrap(),
        "--runs",
        "2",
        "--updates",
        "3",
        "--jobs",
        "2",
        "--out",
        two.to_str().unwrap(),
    ]));
    let (a, b) = (results(&one), results(&two));
    assert_eq!(a, b, "bit-identical whatever --jobs is");
    let s = &a["summary"];
    assert_eq!(s["runs"], 2);
    assert_eq!(s["mean_return"].as_array().unwrap().len(), 3);
    let runs = a["runs"].as_array().unwrap();
    for r in runs {
        let updates = r["updates"].as_array().unwrap();
        assert_eq!(updates.len(), 3);
        for u in updates {
            assert!(u["episodes"].as_u64().unwrap() >= 5);
            assert_eq!(u["weights"].as_array().unwrap().len(), 2 * 11);
            assert_eq!(u["sigma"].as_array().unwrap().len(), 2);
            assert!(u["deterministic_return"].as_f64().unwrap() > 0.0);
        }
        assert_eq!(r["status"], "valid");
    }
    // the runs differ from each other (their seeds do)
    assert_ne!(
        runs[0]["updates"][0]["mean_return"],
        runs[1]["updates"][0]["mean_return"]
    );
    // the run folder
    for f in [
        "config.toml",
        "meta.json",
        "results.json",
        "returns.csv",
        "summary.csv",
        "runs/run-000.json",
    ] {
        assert!(one.join(f).exists(), "{f}");
    }
    let returns = std::fs::read_to_string(one.join("returns.csv")).unwrap();
    assert_eq!(returns.lines().count(), 1 + 2 * 3);
    let meta: Value =
        serde_json::from_str(&std::fs::read_to_string(one.join("meta.json")).unwrap()).unwrap();
    assert!(meta["code_version"].as_str().is_some());
    // an existing folder is not overwritten without --resume
    let again = gaitlab(&[
        "experiment",
        config.to_str().unwrap(),
        "--out",
        one.to_str().unwrap(),
    ]);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--resume"));
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn resume_reaches_the_same_results_as_an_uninterrupted_run() {
    let base = temp_dir("resume");
    let config = small_config(&base, "thesis/exp1-flat.toml", &[]);
    let c = config.to_str().unwrap();
    let straight = base.join("straight");
    ok(gaitlab(&[
        "experiment",
        c,
        "--runs",
        "2",
        "--updates",
        "3",
        "--out",
        straight.to_str().unwrap(),
    ]));
    // Stopped after 2 updates, then continued to 3.
    let extended = base.join("extended");
    ok(gaitlab(&[
        "experiment",
        c,
        "--runs",
        "2",
        "--updates",
        "2",
        "--out",
        extended.to_str().unwrap(),
    ]));
    ok(gaitlab(&[
        "experiment",
        c,
        "--resume",
        "--updates",
        "3",
        "--out",
        extended.to_str().unwrap(),
    ]));
    assert_eq!(results(&straight), results(&extended));
    // Killed as soon as the first checkpoint is written, then resumed.
    let killed = base.join("killed");
    let mut child = Command::new(env!("CARGO_BIN_EXE_gaitlab"))
        .args([
            "experiment",
            c,
            "--runs",
            "2",
            "--updates",
            "3",
            "--jobs",
            "1",
            "--out",
            killed.to_str().unwrap(),
        ])
        .spawn()
        .unwrap();
    let checkpoint = killed.join("runs/run-000.json");
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while !checkpoint.exists() && std::time::Instant::now() < deadline {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    ok(gaitlab(&[
        "experiment",
        c,
        "--resume",
        "--out",
        killed.to_str().unwrap(),
    ]));
    assert_eq!(results(&straight), results(&killed));
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn the_trust_region_learner_with_jittered_samples_is_reproducible() {
    // gaitlab's eNAC on Experiment 1 (trust region, safeguard, constant features; the
    // configuration's [[learners]] entry, chosen by --learner) with sample times jittered per
    // episode: the same results with one or two threads, and after an interruption.
    let base = temp_dir("trust");
    let config = small_config(
        &base,
        "exp1-flat.toml",
        &[("episode", "sample_jitter", toml::Value::Float(0.3))],
    );
    let c = config.to_str().unwrap();
    let run = |name: &str, args: &[&str]| {
        let dir = base.join(name);
        let mut all = vec![
            "experiment",
            c,
            "--runs",
            "2",
            "--out",
            dir.to_str().unwrap(),
        ];
        all.extend_from_slice(args);
        ok(gaitlab(&all));
        results(&dir)
    };
    let one = run(
        "jobs1",
        &["--learner", "enac", "--updates", "3", "--jobs", "1"],
    );
    let two = run(
        "jobs2",
        &["--learner", "enac", "--updates", "3", "--jobs", "2"],
    );
    assert_eq!(one, two, "bit-identical whatever --jobs is");
    assert_eq!(one["experiment"], "exp1-flat-enac");
    run("resumed", &["--learner", "enac", "--updates", "2"]);
    let resumed = run(
        "resumed",
        &["--learner", "enac", "--resume", "--updates", "3"],
    );
    assert_eq!(one, resumed, "bit-identical after a resume");
    // it learned: the deterministic return rose
    let s = &one["summary"];
    assert!(
        s["final_deterministic_return"].as_f64().unwrap() > s["initial_return"].as_f64().unwrap()
    );
    let runs = one["runs"].as_array().unwrap();
    assert_eq!(runs[0]["learner"][0]["delta_rad"], 0.1);
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn bad_experiment_configs_are_clear_errors() {
    let base = temp_dir("bad");
    std::fs::create_dir_all(&base).unwrap();
    let path = base.join("bad.toml");
    for (text, expected) in [
        (
            "[learner]\nkind = \"enac\"\nlearning_rat = 0.1\n",
            "learning_rat",
        ),
        ("[learner]\nkind = \"enacc\"\n", "enacc"),
        (
            "[learner]\nkind = \"enac\"\nlearning_rate = -1.0\n",
            "learner.learning_rate = -1",
        ),
        ("[enac]\nlearning_rate = 0.1\n", "enac"),
    ] {
        std::fs::write(&path, text).unwrap();
        let out = gaitlab(&[
            "experiment",
            path.to_str().unwrap(),
            "--out",
            base.join("x").to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(2), "{text}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(expected), "{text}: {err}");
    }
    std::fs::write(&path, "[policy]\nphi_l = -0.4\nphi_t = 0.4\n").unwrap();
    let out = gaitlab(&[
        "experiment",
        path.to_str().unwrap(),
        "--out",
        base.join("y").to_str().unwrap(),
    ]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("policy.phi_t"));
    assert!(!base.join("y").exists(), "nothing written");
    let out = gaitlab(&[
        "experiment",
        path.to_str().unwrap(),
        "--resume",
        "--out",
        base.join("none").to_str().unwrap(),
    ]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("nothing to resume"));
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn the_return_criterion_stops_runs_and_resumes_where_they_stopped() {
    let base = temp_dir("return-criterion");
    let criterion = toml::Value::Table(toml::toml! { epsilon = 1.0
    horizon = 1 });
    let config = small_config(
        &base,
        "exp1-flat.toml",
        &[("experiment", "return_criterion", criterion)],
    );
    let dir = base.join("run");
    let args = |extra: &[&str]| {
        let mut a = vec![
            "experiment",
            config.to_str().unwrap(),
            "--runs",
            "2",
            "--updates",
            "5",
            "--out",
            dir.to_str().unwrap(),
        ];
        a.extend_from_slice(extra);
        a.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let run = |extra: &[&str]| {
        let a = args(extra);
        ok(gaitlab(&a.iter().map(String::as_str).collect::<Vec<_>>()))
    };
    // CMA-ES's mean return moves by less than epsilon from its first update to its second
    run(&["--learner", "cmaes"]);
    let first = results(&dir);
    for r in first["runs"].as_array().unwrap() {
        assert_eq!(r["updates"].as_array().unwrap().len(), 2, "{r}");
        assert_eq!(r["stopped_by_return_criterion"], true);
    }
    run(&["--learner", "cmaes", "--resume"]);
    assert_eq!(results(&dir), first, "a resumed run stays where it stopped");
    let _ = std::fs::remove_dir_all(&base);
}
