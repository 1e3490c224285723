//! Configuration: the [`Scenario`] (robot, gait, terrain, episode, integrator) that
//! `simulate` and the experiments share, and `simulate`'s [`SimulateConfig`]; TOML through
//! serde, every default the thesis's value, every numeric field with a documented range,
//! unknown keys errors.

mod control;
mod episode;
mod gait_config;
mod scenario;
mod simulate;
mod source;
mod terrain;

pub use control::*;
pub use episode::*;
pub use gait_config::*;
pub use scenario::{Scenario, World};
pub use simulate::*;
pub use source::*;
pub use terrain::*;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::ExperimentConfig;

    /// `text` written to `name` in a temporary folder, removed when the folder is dropped.
    fn file(name: &str, text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        (dir, path)
    }

    fn simulate_error(name: &str, text: &str) -> String {
        let (_dir, path) = file(name, text);
        let loaded = SimulateConfig::load(&path);
        match loaded.and_then(|c| c.validate()) {
            Ok(()) => panic!("{text:?} was accepted"),
            Err(e) => format!("{e:#}"),
        }
    }

    #[test]
    fn unknown_keys_are_named_at_every_level() {
        let e = simulate_error("top.toml", "[robt]\n");
        assert!(
            e.contains("unknown key robt") && e.contains("episode"),
            "{e}"
        );
        let e = simulate_error("policy.toml", "[policy]\nphi_k = 0.3\n");
        assert!(e.contains("unknown key policy.phi_k"), "{e}");
        let e = simulate_error("episode.toml", "[episode]\nduraton_s = 3.0\n");
        assert!(e.contains("episode.duraton_s: unknown field"), "{e}");
        let e = simulate_error(
            "two.toml",
            "[episode]\nduraton_s = 3.0\n[gait]\nduraton_s = 3.0\n",
        );
        assert!(
            e.contains(": unknown field `duraton_s`"),
            "two places: none named; {e}"
        );
        let (_dir, path) = file(
            "exp.toml",
            "[policy]\nfeatures = { constant = true }\nsigmas = [0.1, 0.1]\n",
        );
        let e = format!("{:#}", ExperimentConfig::load(&path).unwrap_err());
        assert!(e.contains("unknown key policy.sigmas"), "{e}");
    }

    #[test]
    fn overrides_go_over_the_file_table_into_table() {
        let (_dir, path) = file(
            "base.toml",
            "[episode]\nduration_s = 8.0\nsample_rate_hz = 2.5\n[policy]\nphi_l = 0.5\n",
        );
        let overrides: toml::Table =
            toml::from_str("[episode]\nduration_s = 4.0\n[gait]\nflight_time_s = 0.5\n").unwrap();
        let source = ConfigSource::file(&path).unwrap().with_overrides(overrides);
        let c = SimulateConfig::from_source(&source).unwrap();
        let e = &c.scenario.episode;
        assert_eq!(
            (e.duration_s, e.sample_rate_hz),
            (4.0, 2.5),
            "the rest of a section stays"
        );
        assert_eq!(c.scenario.gait.flight_time_s, 0.5);
        assert_eq!(c.policy.phi_l, 0.5);
        let bad: toml::Table = toml::from_str("[gait]\nflight_tim = 0.5\n").unwrap();
        let source = ConfigSource::file(&path).unwrap().with_overrides(bad);
        let e = format!("{:#}", SimulateConfig::from_source(&source).unwrap_err());
        assert!(
            e.contains("base.toml with the overrides: gait.flight_tim: unknown field"),
            "{e}"
        );
    }

    #[test]
    fn each_section_is_checked_with_its_field_named() {
        for (text, field) in [
            ("[episode]\nduration_s = 0.0\n", "episode.duration_s"),
            ("[episode]\nduration_s = 1e9\n", "episode.duration_s"),
            (
                "[episode]\nsample_rate_hz = 0.001\n",
                "episode.sample_rate_hz",
            ),
            (
                "[episode]\nsample_rate_hz = 1e9\n",
                "episode.sample_rate_hz",
            ),
            (
                "[episode]\nrecord_interval_s = 1e-9\n",
                "episode.record_interval_s",
            ),
            (
                "[episode]\nstart_height_m = -1.0\n",
                "episode.start_height_m",
            ),
            ("[episode]\nsample_jitter = 0.5\n", "episode.sample_jitter"),
            ("[gait]\nflight_time_s = -1.0\n", "gait"),
            ("[integrator]\nscheme = \"rk4\"\ndt_s = 1.0\n", "integrator"),
            (
                "[policy]\nphi_l = -0.4\nphi_t = 0.4\n",
                "policy.phi_l / policy.phi_t",
            ),
            (
                "[policy]\nphi_l = 3.0\nphi_t = -3.5\n",
                "policy.phi_l / policy.phi_t",
            ),
        ] {
            let e = simulate_error("range.toml", text);
            assert!(e.contains(field), "{text:?}: {e}");
        }
        assert!(SimulateConfig::default().validate().is_ok());
    }

    #[test]
    fn an_experiment_takes_its_seeds_from_the_experiment() {
        let (_dir, path) = file("seeded.toml", "[episode]\nseed = 3\n");
        let e = format!(
            "{:#}",
            ExperimentConfig::load(&path)
                .unwrap()
                .validate()
                .unwrap_err()
        );
        assert!(
            e.contains("episode.seed") && e.contains("experiment.seed"),
            "{e}"
        );
        assert!(ExperimentConfig::default().validate().is_ok());
    }
}
