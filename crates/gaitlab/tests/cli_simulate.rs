//! `gaitlab simulate` and `gaitlab bench` as a user runs them.

use serde_json::Value;

mod common;
use common::{gaitlab, temp_dir};

fn stderr_of_failure(args: &[&str]) -> String {
    let out = gaitlab(args);
    assert!(!out.status.success(), "expected failure: {args:?}");
    assert!(out.stdout.is_empty());
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn simulate_json_has_the_documented_keys() {
    let out = gaitlab(&["simulate", "--duration", "3.2", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "mean_velocity",
        "mean_power",
        "cost_of_transport",
        "specific_resistance",
        "body_touched",
        "max_tracking_error",
        "steps",
        "wall_time_s",
        "steady_power",
        "body_contact_spans_s",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    // the adaptive default takes fewer steps than a 1 ms grid, and ends on time
    let steps = v["steps"].as_u64().unwrap();
    assert!(steps > 0 && steps < 3200, "steps {steps}");
    assert!((v["duration_s"].as_f64().unwrap() - 3.2).abs() < 1e-9);
    assert_eq!(v["body_touched"], false);
    assert_eq!(v["body_contact_spans_s"], serde_json::json!([]));
}

#[test]
fn simulate_out_writes_trajectory_config_and_summary() {
    let dir = temp_dir("out");
    let out = gaitlab(&[
        "simulate",
        "--duration",
        "1.6",
        "--seed",
        "3",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for col in [
        "t", "x", "phi1", "x_dot", "phi_ref6", "u1", "power", "contact6",
    ] {
        assert!(
            header.split(',').any(|c| c == col),
            "column {col} in {header}"
        );
    }
    let columns = header.split(',').count();
    assert!(csv.lines().skip(1).all(|l| l.split(',').count() == columns));
    assert_eq!(csv.lines().count(), 1 + 320, "one row per 5 ms");
    // The resolved configuration reproduces the run.
    let config = dir.join("config.toml");
    let again = gaitlab(&["simulate", "--config", config.to_str().unwrap(), "--json"]);
    let first: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let second: Value = serde_json::from_slice(&again.stdout).unwrap();
    assert_eq!(first["mean_velocity"], second["mean_velocity"]);
    assert_eq!(first["seed"], 3);
    let meta: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("meta.json")).unwrap()).unwrap();
    assert_eq!(meta["seed"], 3);
    assert!(
        meta["code_version"]
            .as_str()
            .unwrap()
            .starts_with(env!("CARGO_PKG_VERSION"))
    );
    assert!(
        std::fs::read_dir(&dir).unwrap().all(|e| !e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .ends_with(".tmp"))
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_input_is_a_clear_error_and_writes_nothing() {
    let dir = temp_dir("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("bad.toml");
    std::fs::write(&config, "[robot.legs]\nlenght_m = 0.2\n").unwrap();
    let msg = stderr_of_failure(&["simulate", "--config", config.to_str().unwrap()]);
    assert!(msg.contains("lenght_m"), "names the unknown key: {msg}");
    std::fs::write(&config, "[robot.legs]\nlength_m = -0.2\n").unwrap();
    let out = dir.join("run");
    let msg = stderr_of_failure(&[
        "simulate",
        "--config",
        config.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(msg.contains("legs.length_m"), "{msg}");
    assert!(!out.exists(), "nothing written for a failed run");
    let msg = stderr_of_failure(&["simulate", "--phi-l", "-0.5", "--phi-t", "0.5"]);
    assert!(msg.contains("phi_t"), "{msg}");
    let msg = stderr_of_failure(&["simulate", "--terrain", "/nonexistent/ground.csv"]);
    assert!(msg.contains("/nonexistent/ground.csv"), "{msg}");
    std::fs::write(dir.join("ground.csv"), "0,0\n1,oops\n").unwrap();
    let msg = stderr_of_failure(&[
        "simulate",
        "--terrain",
        dir.join("ground.csv").to_str().unwrap(),
    ]);
    assert!(msg.contains("line 2") && msg.contains("oops"), "{msg}");
    let msg = stderr_of_failure(&["simulate", "--duration", "0"]);
    assert!(msg.contains("episode.duration_s"), "{msg}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_reports_speed() {
    let out = gaitlab(&["bench", "--no-reference", "--repeats", "1", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["real_time_factor"].as_f64().unwrap() > 0.0);
    assert!(v["steps"].as_u64().unwrap() > 0);
    assert!(v["substeps"].as_u64().unwrap() >= v["steps"].as_u64().unwrap());
    assert!(v["accuracy"].is_null());
}

#[test]
fn bench_only_selects_cases_by_name() {
    let out = gaitlab(&["bench", "--cases", "--only", "corner"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines.len(),
        14 + 30,
        "the set's corner cases and the corner's learned gaits: {text}"
    );
    for line in lines {
        let fields: Vec<&str> = line.split('\t').collect();
        assert!(fields[0].starts_with("corner"), "{line}");
        assert_eq!(
            fields[7..],
            ["0.4", "0.1", "-"],
            "the corner's timing, the thesis's robot: {line}"
        );
    }
    let err = stderr_of_failure(&["bench", "--set", "--only", "no such case"]);
    assert!(err.contains("--only \"no such case\": expected part of a case's name"));
    let out = gaitlab(&["bench", "--only", "corner"]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "--only needs --set, --verdicts or --cases"
    );
}

#[test]
fn bench_times_the_task_on_seeded_episodes() {
    let config = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/exp2-rough.toml");
    let run = || {
        let out = gaitlab(&["bench", "--task", config, "--episodes", "2", "--json"]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice::<Value>(&out.stdout).unwrap()
    };
    let (a, b) = (run(), run());
    // 16 s at 3.75 Hz: 60 samples per episode
    assert_eq!(a["steps"], 120);
    let returns = a["returns"].as_array().unwrap();
    assert_eq!(returns.len(), 2);
    assert_ne!(returns[0], returns[1], "seeds 0 and 1 start differently");
    assert_eq!(a["returns"], b["returns"], "the same episodes every time");
    let out = gaitlab(&["bench", "--task", config, "--episodes", "0"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--episodes 0: expected 1..=100000"));
}

#[test]
fn shipped_config_runs_with_its_relative_terrain_path() {
    let config = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../configs/walk-exp2-ground.toml"
    );
    let out = gaitlab(&[
        "simulate",
        "--config",
        config,
        "--duration",
        "1.6",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
