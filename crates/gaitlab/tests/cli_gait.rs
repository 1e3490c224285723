//! The `gaitlab gait` and `gaitlab maxplus` commands, run as a user runs them.

use std::io::Write;
use std::process::{Command, Output, Stdio};

use serde_json::Value;

fn gaitlab(args: &[&str], stdin: Option<&str>) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_gaitlab"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("gaitlab starts");
    if let Some(text) = stdin {
        child
            .stdin
            .take()
            .unwrap()
            .write_all(text.as_bytes())
            .unwrap();
    }
    drop(child.stdin.take());
    child.wait_with_output().unwrap()
}

fn json_ok(args: &[&str], stdin: Option<&str>) -> Value {
    let out = gaitlab(args, stdin);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

fn fail(args: &[&str], stdin: Option<&str>) -> String {
    let out = gaitlab(args, stdin);
    assert!(!out.status.success(), "expected failure for {args:?}");
    assert!(out.stdout.is_empty(), "nothing on stdout on error");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn close(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9)
}

#[test]
fn tripod_json_matches_the_thesis() {
    let v = json_ok(
        &[
            "gait",
            "--gait",
            "{1,4,5}<{2,3,6}",
            "--flight-time",
            "0.6",
            "--double-stance",
            "0.2",
            "--cycles",
            "4",
            "--json",
        ],
        None,
    );
    assert!((v["ground_time"].as_f64().unwrap() - 1.0).abs() < 1e-12);
    assert!((v["cycle_time"].as_f64().unwrap() - 1.6).abs() < 1e-12);
    let ev = floats(&v["eigenvector"]);
    assert!(close(
        &ev,
        &[0.6, 1.4, 1.4, 0.6, 0.6, 1.4, 0.0, 0.8, 0.8, 0.0, 0.0, 0.8]
    ));
    let events = v["events"].as_array().unwrap();
    assert_eq!(events.len(), 4);
    assert!(close(&floats(&events[0]["liftoff"]), &ev[6..]));
    for k in 1..4 {
        let prev = floats(&events[k - 1]["touchdown"]);
        let cur = floats(&events[k]["touchdown"]);
        assert!(
            cur.iter()
                .zip(&prev)
                .all(|(c, p)| (c - p - 1.6).abs() < 1e-9)
        );
    }
    let a = v["gait_matrix"].as_array().unwrap();
    assert_eq!(a.len(), 12);
    assert!(a.iter().all(|row| row.as_array().unwrap().len() == 12));
    assert!(a[0][3].is_null(), "epsilon is null");
    // the named gait gives the same document
    let named = json_ok(
        &["gait", "--gait", "tripod", "--json", "--cycles", "4"],
        None,
    );
    assert_eq!(named, v);
}

#[test]
fn text_output_names_the_figures() {
    let out = gaitlab(&["gait", "--gait", "tripod"], None);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("cycle time     1.600 s"), "{text}");
    assert!(text.contains("ground time    1.000 s"), "{text}");
}

#[test]
fn bad_gaits_and_times_are_clear_errors() {
    assert!(fail(&["gait", "--gait", "{1,4,5}<{2,3,7}"], None).contains("unknown leg 7"));
    assert!(fail(&["gait", "--gait", "{1,4,5}<{2,3}"], None).contains("[6]"));
    assert!(fail(&["gait", "--gait", "gallop"], None).contains("tripod"));
    assert!(fail(&["gait", "--flight-time", "0"], None).contains("flight_time"));
    assert!(fail(&["gait", "--double-stance", "-0.5"], None).contains("ground time"));
    let biped = json_ok(
        &["gait", "--gait", "{1}<{2}", "--legs", "2", "--json"],
        None,
    );
    assert!((biped["cycle_time"].as_f64().unwrap() - 1.6).abs() < 1e-12);
}

#[test]
fn maxplus_eigen_star_and_mul() {
    let e = json_ok(&["maxplus", "eigen", "[[3,7],[2,4]]"], None);
    assert_eq!(floats(&e["eigenvalue"]), vec![4.5, 4.5]);
    let r = json_ok(&["maxplus", "eigen"], Some("[[3,null],[2,4]]"));
    assert_eq!(floats(&r["eigenvalue"]), vec![3.0, 4.0]);
    assert!(r["cycle_time"].is_null());
    let s = json_ok(&["maxplus", "star", "-"], Some("[[null,-1],[null,null]]"));
    assert_eq!(s["star"], serde_json::json!([[0.0, -1.0], [null, 0.0]]));
    let p = json_ok(
        &["maxplus", "mul", "[[1,null],[2,0]]", "[[0,3],[null,1]]"],
        None,
    );
    assert_eq!(p["product"], serde_json::json!([[1.0, 4.0], [2.0, 5.0]]));
}

#[test]
fn maxplus_errors() {
    assert!(fail(&["maxplus", "star", "[[null,1],[1,null]]"], None).contains("positive"));
    assert!(fail(&["maxplus", "eigen", "[[1,2],[3]]"], None).contains("row 1"));
    assert!(fail(&["maxplus", "eigen", "[[1,\"x\"]]"], None).contains("null"));
    assert!(fail(&["maxplus", "mul", "[[1,2]]", "[[1,2]]"], None).contains("dimension"));
    assert!(fail(&["maxplus", "mul", "-", "-"], Some("[[1]]")).contains("already read"));
}
