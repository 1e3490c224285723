//! Bad input is a clear error: it names the field, flag or token and what was expected,
//! exits with status 2, never panics, and writes nothing.

mod common;
use common::{gaitlab, temp_dir};

/// Runs `gaitlab args`: it must fail with status 2, a message containing each of
/// `expected`, no panic and no number printed with more than 20 digits.
fn refused(args: &[&str], expected: &[&str]) {
    let out = gaitlab(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    for e in expected {
        assert!(err.contains(e), "{args:?}: {err}");
    }
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "{err}"
    );
    assert!(
        !err.as_bytes()
            .windows(21)
            .any(|w| w.iter().all(u8::is_ascii_digit)),
        "a number printed in full: {err}"
    );
    assert!(err.len() < 2000, "{} bytes of error", err.len());
}

#[test]
fn the_gait_and_maxplus_commands_refuse_what_they_cannot_compute() {
    refused(
        &["gait", "--flight-time", "1e308"],
        &["flight_time", "1e308", "(0, 10000]"],
    );
    refused(
        &["gait", "--double-stance", "1e308"],
        &["double_stance", "1e308"],
    );
    refused(
        &["simulate", "--flight-time", "1e308"],
        &["gait.flight_time_s"],
    );
    refused(
        &["gait", "--cycles", "1000000000"],
        &["--cycles", "1..=10000"],
    );
    refused(&["gait", "--legs", "1000000"], &["--legs", "1..=100"]);
    refused(
        &["gait", "--legs", "4", "--gait", "tripod"],
        &["\"tripod\" is for six legs", "4 legs"],
    );
    refused(
        &["gait", "--gait", "{99999999999999999999}"],
        &["leg number", "position 1"],
    );
    refused(
        &["gait", "--double-stance", "-0.5"],
        &["the double stance time must exceed -0.3 s"],
    );
    refused(
        &["maxplus", "mul", "[[1e308]]", "[[1e308]]"],
        &["entry (0, 0)", "1e15"],
    );
    refused(
        &["maxplus", "eigen", "[[null,1e308],[1e308,null]]"],
        &["entry (0, 1)", "1e15"],
    );
}

#[test]
fn a_negative_number_after_a_space_is_a_value_that_reaches_the_range_check() {
    refused(
        &["simulate", "--duration", "-1"],
        &["episode.duration_s = -1", "(0, 3600]"],
    );
    refused(
        &["experiment", "configs/exp1-flat.toml", "--runs", "-1"],
        &["-1"],
    );
}

#[test]
fn a_configuration_out_of_range_names_its_field() {
    let dir = temp_dir("inputs");
    std::fs::create_dir_all(&dir).unwrap();
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "simulate",
            "[integrator]\ndt_s = 0.001\n",
            &["dt_s needs scheme"],
        ),
        (
            "simulate",
            "[integrator]\nscheme = \"rk4\"\n",
            &["needs dt_s"],
        ),
        (
            "simulate",
            "[integrator]\nscheme = \"rk4\"\ndt_s = 1e-9\n",
            &["1e-9", "[1e-6, 0.02]"],
        ),
        (
            "simulate",
            "[episode]\nduration_s = 1e9\n",
            &["episode.duration_s"],
        ),
        (
            "simulate",
            "[robot.legs]\nhinge_offsets_m = [0.1, 0.2, 0.3, 0.4]\n",
            &["robot.legs.hinge_offsets_m", "invalid length 4", "length 6"],
        ),
        (
            "experiment",
            "[[learners]]\nkind = \"enac\"\nstep = { kind = \"trust_region\", delta_radd = 0.1 }\n",
            &["learners[0].step.delta_radd: unknown field"],
        ),
        (
            "experiment",
            "[reward]\nkind = \"weighted_average\"\nalpha = nan\n",
            &["reward.alpha = NaN"],
        ),
        (
            "experiment",
            "[reward]\nkind = \"weighted_average\"\nalpha = 2.0\n",
            &["reward.alpha = 2.0", "[0, 1]"],
        ),
        (
            "experiment",
            "[reward]\nkind = \"weighted_average\"\nalpha = 1.0\np_min = 500.0\n",
            &["reward.p_min", "p_min < p_max"],
        ),
        (
            "experiment",
            "[policy]\nsigma_floor = 0.5\n",
            &["policy.sigma_floor"],
        ),
        (
            "experiment",
            "[policy]\nsigma = [0.1, 0.1, 0.1]\n",
            &["policy.sigma"],
        ),
        (
            "experiment",
            "[policy.features]\nconstant = false\npolynomial_order = 0\nfourier_order = 0\n",
            &["policy.features", "at least one feature"],
        ),
        (
            "experiment",
            "[policy.features]\npolynomial_order = 1000\n",
            &["policy.features.polynomial_order", "0..=8"],
        ),
        (
            "experiment",
            "[policy.features]\nfourier_order = 100000\n",
            &["policy.features.fourier_order"],
        ),
        (
            "experiment",
            "[episode]\nsample_rate_hz = 0.001\n",
            &["episode.sample_rate_hz", "[0.1, 100]"],
        ),
        (
            "experiment",
            "[episode]\nsample_rate_hz = 1e9\n",
            &["episode.sample_rate_hz"],
        ),
        (
            "experiment",
            "[experiment]\nruns = 100000\n",
            &["experiment.runs", "1..=10000"],
        ),
    ];
    for (k, (command, text, expected)) in cases.iter().enumerate() {
        let path = dir.join(format!("case{k}.toml"));
        std::fs::write(&path, text).unwrap();
        let out = dir.join(format!("out{k}"));
        let args: Vec<&str> = match *command {
            "simulate" => vec![
                "simulate",
                "--config",
                path.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
            _ => vec![
                "experiment",
                path.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
        };
        refused(&args, expected);
        assert!(!out.exists(), "{text:?}: nothing written");
    }
    let good = dir.join("good.toml");
    std::fs::write(&good, "[experiment]\nruns = 1\nupdates = 1\n").unwrap();
    let out = dir.join("jobs");
    refused(
        &[
            "experiment",
            good.to_str().unwrap(),
            "--jobs",
            "10000",
            "--out",
            out.to_str().unwrap(),
        ],
        &["--jobs 10000", "1..=256"],
    );
    assert!(!out.exists(), "--jobs is checked before the folder is made");
    let _ = std::fs::remove_dir_all(&dir);
}
