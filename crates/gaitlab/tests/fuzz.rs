//! Property-based fuzzing of every parser a user's text reaches, on a fixed budget: gait
//! specifications, max-plus matrices (JSON), terrain profiles (CSV) and experiment
//! configurations (TOML, random text and a valid file with a field set to an extreme value or
//! removed). Each must return a value or an error, never panic.

use std::path::Path;

use gaitlab::cli::{run, try_parse_from};
use gaittask::experiment::ExperimentConfig;
use proptest::prelude::*;

/// Runs a command line in the process; Ok or Err, never a panic.
fn command(args: &[&str]) {
    if let Ok(cli) = try_parse_from(std::iter::once("gaitlab").chain(args.iter().copied())) {
        let _ = run(cli);
    }
}

/// Text made mostly of a parser's own alphabet, so that it gets past the first character.
fn text_of(alphabet: &'static str, max: usize) -> impl Strategy<Value = String> {
    let chars: Vec<char> = alphabet.chars().collect();
    prop::collection::vec(
        prop_oneof![9 => prop::sample::select(chars), 1 => any::<char>()],
        0..max,
    )
    .prop_map(|v| v.into_iter().collect())
}

/// Loads and checks a configuration text; Ok or Err, never a panic.
fn config(text: &str, name: &str) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    if let Ok(c) = ExperimentConfig::load(&path) {
        let _ = c.validate();
    }
}

/// The numeric leaves of a TOML table, as paths.
fn leaves(table: &toml::Table, prefix: &[String], out: &mut Vec<Vec<String>>) {
    for (k, v) in table {
        let mut path = prefix.to_vec();
        path.push(k.clone());
        match v {
            toml::Value::Table(t) => leaves(t, &path, out),
            toml::Value::Integer(_) | toml::Value::Float(_) => out.push(path),
            _ => {}
        }
    }
}

fn shipped() -> toml::Table {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/exp1-flat.toml");
    toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn gait_specifications_never_panic(spec in text_of("{}<,0123456789 ", 40), legs in 0usize..30) {
        let _ = gait::Gait::parse(&spec, legs);
        command(&["gait", "--gait", &spec, "--legs", &legs.to_string(), "--cycles", "2"]);
    }

    #[test]
    fn matrices_never_panic(text in text_of("[],0123456789.-e null", 60)) {
        command(&["maxplus", "eigen", &text]);
        command(&["maxplus", "star", &text]);
        command(&["maxplus", "mul", &text, &text]);
    }

    #[test]
    fn terrain_profiles_never_panic(text in text_of("xz,\n0123456789.-e", 120)) {
        let _ = hexsim::Profile::from_csv(&text);
    }

    #[test]
    fn configuration_text_never_panics(text in text_of("[]=\"\n abcdefghijklmnopqrstuvwxyz_.0123456789", 120)) {
        config(&text, "random.toml");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn a_shipped_configuration_with_one_extreme_field_never_panics(
        pick in any::<prop::sample::Index>(),
        value in prop_oneof![
            Just(f64::NAN), Just(f64::INFINITY), Just(-f64::INFINITY), Just(0.0), Just(-1.0),
            Just(1e308), Just(-1e308), Just(1e-308), any::<f64>(),
        ],
        integer in any::<bool>(),
        remove in any::<bool>(),
    ) {
        let mut table = shipped();
        let mut paths = Vec::new();
        leaves(&table, &[], &mut paths);
        let path = pick.get(&paths).clone();
        let (last, parents) = path.split_last().unwrap();
        let mut t = &mut table;
        for p in parents {
            t = t.get_mut(p).unwrap().as_table_mut().unwrap();
        }
        if remove {
            t.remove(last);
        } else if integer && value.is_finite() && value.abs() < 9e18 {
            t.insert(last.clone(), toml::Value::Integer(value as i64));
        } else {
            t.insert(last.clone(), toml::Value::Float(value));
        }
        // the shipped file names its landscape relative to configs/
        table["experiment"].as_table_mut().unwrap().remove("landscape");
        config(&toml::to_string(&table).unwrap(), "extreme.toml");
    }
}
