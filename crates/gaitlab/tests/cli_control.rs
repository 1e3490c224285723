//! The thesis's future work from the command line: reference generators, impact-aware
//! tracking, feedback, policy changes, the events table and the figures they get.

use std::path::Path;

use serde_json::Value;

mod common;
use common::{gaitlab, ok, temp_dir};

fn configs() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs"))
}

fn summary(args: &[&str]) -> Value {
    serde_json::from_str(&ok(&[&["simulate", "--json"], args].concat())).unwrap()
}

#[test]
fn generators_differ_only_where_the_policy_changes() {
    let walk = configs().join("references/walk-changes.toml");
    let walk = walk.to_str().unwrap();
    let with = |kind: &str| summary(&["--config", walk, "--reference", kind]);
    let (linear, latched, monotone) = (with("linear"), with("latched"), with("monotone"));
    // the step at each change costs the linear reference power; the others step less or not
    let steady = |v: &Value| v["steady_power"].as_f64().unwrap();
    assert!(steady(&monotone) < steady(&linear), "{monotone} {linear}");
    assert!(steady(&latched) < steady(&linear));
    let peak = |v: &Value| v["peak_power"].as_f64().unwrap();
    assert!(peak(&monotone) < 0.5 * peak(&linear));
    // a constant policy: every generator is the thesis's, to the bit
    let constant = |kind| {
        let mut v = summary(&["--duration", "3.2", "--reference", kind]);
        for timing in ["wall_time_s", "real_time_factor"] {
            v.as_object_mut().unwrap().remove(timing);
        }
        v
    };
    assert_eq!(constant("linear"), constant("monotone"));
}

fn peak(v: &Value) -> f64 {
    v["touchdown_peak_power_w"].as_f64().unwrap()
}

fn velocity(v: &Value) -> f64 {
    v["mean_velocity"].as_f64().unwrap()
}

/// Issue 26's target for impact-aware tracking, `aware` against the same gait without it
/// (`pd`): the touchdown peak halved or better, the velocity within 5%, no new body contact.
fn meets_the_impact_target(pd: &Value, aware: &Value) {
    assert!(
        peak(aware) < 0.5 * peak(pd),
        "{} against {}",
        peak(aware),
        peak(pd)
    );
    let change = velocity(aware) / velocity(pd) - 1.0;
    assert!(change.abs() < 0.05, "velocity {change:+.3}");
    let contacts = |v: &Value| v["body_contacts"].as_u64().unwrap();
    assert!(
        contacts(aware) <= contacts(pd),
        "{} against {}",
        contacts(aware),
        contacts(pd)
    );
}

#[test]
fn impact_aware_tracking_lowers_the_touchdown_peak() {
    let walk = |impact: &[&str]| summary(&[&["--duration", "6.4"], impact].concat());
    meets_the_impact_target(&walk(&[]), &walk(&["--impact"]));
}

#[test]
fn impact_aware_tracking_keeps_a_fast_gait_up() {
    // (1.2, -0.3): the landing legs strike far out in front, so the hold's limit grows with
    // the angle they strike at; a fixed 2 N m limit speeds the gait up by 6% instead
    let fast = |impact: &[&str]| {
        summary(
            &[
                &["--phi-l", "1.2", "--phi-t", "-0.3", "--duration", "8"],
                impact,
            ]
            .concat(),
        )
    };
    let dir = temp_dir("impact-fixed");
    std::fs::create_dir_all(&dir).unwrap();
    let fixed = dir.join("fixed.toml");
    std::fs::write(&fixed, "[impact]\nenabled = true\nstrike_gain_nm = 0.0\n").unwrap();
    let (pd, aware) = (fast(&[]), fast(&["--impact"]));
    meets_the_impact_target(&pd, &aware);
    let flat = fast(&["--config", fixed.to_str().unwrap()]);
    assert!(peak(&flat) < peak(&aware), "the fixed limit brakes more");
    let change = velocity(&flat) / velocity(&pd) - 1.0;
    assert!(change > 0.05, "the fixed limit's velocity {change:+.3}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn simulate_writes_the_events_and_the_gait_diagram() {
    let dir = temp_dir("events");
    let walk = configs().join("references/walk-changes.toml");
    ok(&[
        "simulate",
        "--config",
        walk.to_str().unwrap(),
        "--feedback",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let events = std::fs::read_to_string(dir.join("events.csv")).unwrap();
    let mut lines = events.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header, gaittask::episode::EVENT_COLUMNS);
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert!(
        rows.len() >= 2 * 6,
        "two cycles of six legs at least: {}",
        rows.len()
    );
    let col = |name| header.iter().position(|h| *h == name).unwrap();
    for r in &rows {
        let f = |name| r[col(name)].parse::<f64>().unwrap();
        // the schedule never runs ahead of the plan; each flight lasts τ_f at least
        assert!(f("liftoff_s") >= f("planned_liftoff_s") - 1e-9);
        assert!(f("touchdown_s") >= f("liftoff_s") + 0.6 - 1e-9);
        // an actual touchdown is the first contact after the scheduled lift-off
        if let Ok(actual) = r[col("actual_touchdown_s")].parse::<f64>() {
            assert!(actual >= f("liftoff_s"));
        }
    }
    // with feedback, late touchdowns delay the schedule
    assert!(
        rows.iter()
            .any(|r| r[col("touchdown_s")] != r[col("planned_touchdown_s")])
    );
    for figure in ["gait.svg", "references.svg"] {
        assert!(dir.join(figure).exists(), "{figure}");
    }
    let report = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(report.contains("gait.svg") && report.contains("events.csv"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_control_settings_are_clear_errors() {
    let out = gaitlab(&["simulate", "--reference", "smooth"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("linear, latched or monotone"));
    let dir = temp_dir("bad-control");
    std::fs::create_dir_all(&dir).unwrap();
    for (text, field) in [
        (
            "[impact]\ntorque_limit_nm = -1.0\n",
            "impact.torque_limit_nm",
        ),
        ("[reference]\nkind = \"cubic\"\n", "monotone"),
        (
            "[gait]\nfeedback_max_delay_s = 0.0\n",
            "gait.feedback_max_delay_s",
        ),
        (
            "[gait]\nfeedback_seek_rate_rad_s = 60.0\n",
            "gait.feedback_seek_rate_rad_s",
        ),
        (
            "[[policy_changes]]\nat_s = 20.0\nphi_l = 0.5\nphi_t = -0.5\n",
            "policy_changes[0].at_s",
        ),
        (
            "[[policy_changes]]\nat_s = 2.0\nphi_l = -0.5\nphi_t = 0.5\n",
            "policy_changes[0].phi_l",
        ),
    ] {
        let config = dir.join("c.toml");
        std::fs::write(&config, text).unwrap();
        let out = gaitlab(&["simulate", "--config", config.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2), "{text}");
        let msg = String::from_utf8_lossy(&out.stderr);
        assert!(msg.contains(field), "{text}: {msg}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
