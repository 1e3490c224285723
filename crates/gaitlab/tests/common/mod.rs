//! Helpers shared by the command-line tests.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the `gaitlab` binary with `args`.
pub fn gaitlab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gaitlab"))
        .args(args)
        .output()
        .expect("gaitlab starts")
}

/// The standard output of a `gaitlab` run that must succeed (its standard error otherwise).
#[allow(dead_code)] // not every test file that includes this module uses it
pub fn success(out: Output) -> String {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

/// Runs `gaitlab` with `args`, which must succeed; its standard output.
#[allow(dead_code)]
pub fn ok(args: &[&str]) -> String {
    success(gaitlab(args))
}

/// A fresh, empty temporary folder path for test `name` (not created).
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitlab-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// An experiment configuration of `configs/` (`name`, e.g. "thesis/exp1-flat.toml") with
/// short episodes (3.2 s, 4 samples), a small policy (order-1 features: 11 per action, where
/// it has state features), no landscape and no RK4 check, and `changes` applied
/// (`[section, key, value]`), written to `dir/small.toml`, so that CI runs it in seconds.
#[allow(dead_code)] // not every test file that includes this module uses it
pub fn small_config(dir: &Path, name: &str, changes: &[(&str, &str, toml::Value)]) -> PathBuf {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../configs")
        .join(name);
    let text = std::fs::read_to_string(&path).unwrap();
    let mut config: toml::Table = toml::from_str(&text).unwrap();
    config["episode"]["duration_s"] = toml::Value::Float(3.2);
    let features = config["policy"]["features"].as_table_mut().unwrap();
    if features["polynomial_order"].as_integer() != Some(0) {
        features["polynomial_order"] = toml::Value::Integer(1);
        features["fourier_order"] = toml::Value::Integer(1);
        config["learner"]["max_episodes"] = toml::Value::Integer(40);
    }
    if let Some(file) = config["terrain"].get("file").and_then(|f| f.as_str()) {
        let absolute = path.parent().unwrap().join(file);
        config["terrain"]["file"] = toml::Value::String(absolute.to_str().unwrap().into());
    }
    let experiment = config["experiment"].as_table_mut().unwrap();
    experiment.remove("landscape");
    experiment.insert("reference_check".into(), toml::Value::Boolean(false));
    for (section, key, value) in changes {
        config[*section]
            .as_table_mut()
            .unwrap()
            .insert((*key).into(), value.clone());
    }
    std::fs::create_dir_all(dir).unwrap();
    let out = dir.join("small.toml");
    std::fs::write(&out, toml::to_string(&config).unwrap()).unwrap();
    out
}
