//! Nothing lost: a command never overwrites a folder it did not create, a resume never runs
//! another experiment than the one in its folder, a checkpoint from elsewhere is refused,
//! two commands never write one folder at once. Each refusal exits with status 2 and names
//! what is wrong, and leaves every file as it was.

use std::collections::BTreeMap;
use std::path::Path;

mod common;
use common::{gaitlab, ok, small_config, temp_dir};

/// Every file below `dir` with its contents.
fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let name = p.strip_prefix(dir).unwrap().display().to_string();
                out.insert(name, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

/// Runs `gaitlab args`, which must fail with status 2 and a message containing `expected`.
fn refused(args: &[&str], expected: &str) {
    let out = gaitlab(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.contains(expected), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
}

fn experiment(config: &Path, out: &Path, extra: &[&str]) -> Vec<String> {
    let mut a: Vec<String> = ["experiment", config.to_str().unwrap()]
        .into_iter()
        .map(String::from)
        .collect();
    a.extend(extra.iter().map(|s| s.to_string()));
    a.extend(["--out".to_string(), out.display().to_string()]);
    a
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

#[test]
fn simulate_and_landscape_never_write_into_a_used_folder() {
    let base = temp_dir("folders-used");
    let config = small_config(&base, "exp1-flat.toml", &[]);
    let exp = base.join("exp");
    let small = ["--runs", "1", "--updates", "1"];
    ok(&strs(&experiment(&config, &exp, &small)));
    let before = snapshot(&exp);
    refused(
        &[
            "simulate",
            "--duration",
            "0.8",
            "--out",
            exp.to_str().unwrap(),
        ],
        "already exists and holds files",
    );
    refused(
        &[
            "landscape",
            config.to_str().unwrap(),
            "--phi-l",
            "0.4:0.6:2",
            "--phi-t",
            "-0.4:-0.2:2",
            "--out",
            exp.to_str().unwrap(),
        ],
        "already exists and holds files",
    );
    let sim = base.join("sim");
    ok(&[
        "simulate",
        "--duration",
        "0.8",
        "--out",
        sim.to_str().unwrap(),
    ]);
    let sim_before = snapshot(&sim);
    refused(
        &[
            "simulate",
            "--duration",
            "1.6",
            "--out",
            sim.to_str().unwrap(),
        ],
        "choose another --out",
    );
    assert_eq!(snapshot(&exp), before);
    assert_eq!(snapshot(&sim), sim_before);
    // `report` of the experiment still works, and of a file or a folder without results is
    // a clear error
    ok(&["report", exp.to_str().unwrap()]);
    refused(&["report", config.to_str().unwrap()], "no such folder");
    refused(&["report", base.to_str().unwrap()], "holds no config.toml");
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn an_experiment_name_cannot_leave_runs() {
    let base = temp_dir("folders-name");
    for name in ["../../../evil", "", ".hidden", "a/b"] {
        let config = small_config(
            &base,
            "exp1-flat.toml",
            &[("experiment", "name", toml::Value::String(name.into()))],
        );
        let out = gaitlab(&["experiment", config.to_str().unwrap(), "--runs", "1"]);
        assert_eq!(out.status.code(), Some(2), "{name:?}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("experiment.name"));
    }
    assert!(!Path::new("runs/../../../evil").exists());
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn a_resume_runs_only_the_experiment_in_its_folder() {
    let base = temp_dir("folders-resume");
    let config = small_config(&base, "exp1-flat.toml", &[]);
    let other = small_config(&base.join("other"), "exp2-rough.toml", &[]);
    let exp = base.join("exp");
    ok(&strs(&experiment(
        &config,
        &exp,
        &["--runs", "2", "--updates", "2"],
    )));
    let before = snapshot(&exp);
    refused(
        &strs(&experiment(&config, &exp, &["--resume", "--updates", "1"])),
        "a resume can only extend it",
    );
    refused(
        &strs(&experiment(&other, &exp, &["--resume"])),
        "differs from the experiment in",
    );
    assert_eq!(snapshot(&exp), before, "every file as it was");
    // a checkpoint edited to another run or seed is refused
    let checkpoint = exp.join("runs/run-001.json");
    let text = std::fs::read_to_string(&checkpoint).unwrap();
    let mut record: serde_json::Value = serde_json::from_str(&text).unwrap();
    record["seed"] = serde_json::json!(12345);
    std::fs::write(&checkpoint, record.to_string()).unwrap();
    refused(
        &strs(&experiment(&config, &exp, &["--resume", "--updates", "3"])),
        "expected run 1 with seed",
    );
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn two_commands_never_write_one_folder_at_once() {
    let base = temp_dir("folders-lock");
    let config = small_config(&base, "exp1-flat.toml", &[]);
    let exp = base.join("exp");
    ok(&strs(&experiment(
        &config,
        &exp,
        &["--runs", "1", "--updates", "1"],
    )));
    // another process holds the folder's lock (as a running `--resume` does)
    let lock = std::fs::OpenOptions::new()
        .write(true)
        .open(exp.join(".lock"))
        .unwrap();
    lock.try_lock().unwrap();
    refused(
        &strs(&experiment(&config, &exp, &["--resume", "--updates", "2"])),
        "in use by another gaitlab command",
    );
    drop(lock);
    ok(&strs(&experiment(
        &config,
        &exp,
        &["--resume", "--updates", "2"],
    )));
    let _ = std::fs::remove_dir_all(&base);
}
