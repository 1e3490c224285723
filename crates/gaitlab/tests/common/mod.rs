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

/// A fresh, empty temporary folder path for test `name` (not created).
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitlab-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Experiment 1's configuration with short episodes (3.2 s, 4 samples) and a small policy
/// (order-1 features: 11 per action), written to `dir/small.toml`, so that CI runs it in
/// seconds.
#[allow(dead_code)] // not every test file that includes this module uses it
pub fn small_config(dir: &Path) -> PathBuf {
    let exp1 = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../configs/exp1-flat.toml"
    ))
    .unwrap();
    let mut config: toml::Table = toml::from_str(&exp1).unwrap();
    config["episode"]["duration_s"] = toml::Value::Float(3.2);
    config["policy"]["features"]["polynomial_order"] = toml::Value::Integer(1);
    config["policy"]["features"]["fourier_order"] = toml::Value::Integer(1);
    config["enac"]["max_episodes"] = toml::Value::Integer(40);
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join("small.toml");
    std::fs::write(&path, toml::to_string(&config).unwrap()).unwrap();
    path
}
