//! `gaitlab landscape`: its files, its best point, its errors.

use serde_json::Value;

mod common;
use common::{gaitlab, temp_dir};

#[test]
fn the_landscape_command_writes_its_files_and_best_point() {
    let dir = temp_dir("landscape");
    let config = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/exp1-flat.toml");
    let out = gaitlab(&[
        "landscape",
        config,
        "--phi-l",
        "0.4:1.2:3",
        "--phi-t",
        "-0.8:0.0:3",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("best feasible      phi_l 1.200, phi_t 0.000"),
        "{text}"
    );
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("landscape.json")).unwrap())
            .unwrap();
    assert_eq!(json["points"].as_array().unwrap().len(), 9);
    let csv = std::fs::read_to_string(dir.join("landscape.csv")).unwrap();
    assert_eq!(csv.lines().count(), 10);
    for f in [
        "landscape-return.svg",
        "landscape-velocity.svg",
        "landscape-cot.svg",
    ] {
        assert!(
            std::fs::read_to_string(dir.join(f))
                .unwrap()
                .starts_with("<svg"),
            "{f}"
        );
    }
    let bad = gaitlab(&[
        "landscape",
        config,
        "--phi-l",
        "0.4:1.2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--phi-l"));
    let _ = std::fs::remove_dir_all(&dir);
}
