//! `[terrain]`: flat ground, a profile from a CSV file, a staircase or seeded rough ground.

use std::path::{Path, PathBuf};

use anyhow::Context;
use hexsim::{Profile, Terrain};
use serde::{Deserialize, Serialize};

/// The ground.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TerrainConfig {
    /// Level ground at `height_m` (m).
    Flat {
        #[serde(default)]
        /// Ground height (m).
        height_m: f64,
    },
    /// A piecewise-linear profile from a CSV file of `x,z` (m); a relative path is relative
    /// to the configuration file.
    Profile {
        /// The CSV file of `x,z` points (m); relative to the configuration file.
        file: PathBuf,
    },
    /// A staircase from `start_x_m`: `count` steps of `rise_m` every `run_m` (m).
    Steps {
        /// Where it starts (m).
        start_x_m: f64,
        /// Length of a step (m).
        run_m: f64,
        /// Height of a step (m).
        rise_m: f64,
        /// Number of steps.
        count: usize,
    },
    /// Seeded random rough ground from `start_x_m` over `length_m`, a height in
    /// ±`amplitude_m` every `spacing_m` (m).
    Rough {
        /// Seed of the heights.
        seed: u64,
        /// Where it starts (m).
        start_x_m: f64,
        /// Length of the rough stretch (m).
        length_m: f64,
        /// Distance between the random heights (m).
        spacing_m: f64,
        /// Largest height, up or down (m).
        amplitude_m: f64,
    },
}

impl Default for TerrainConfig {
    fn default() -> Self {
        Self::Flat { height_m: 0.0 }
    }
}

impl TerrainConfig {
    /// The terrain; profile files are read here.
    pub fn build(&self) -> anyhow::Result<Terrain> {
        Ok(match self {
            Self::Flat { height_m } => Terrain::Flat {
                height_m: *height_m,
            },
            Self::Profile { file } => {
                let text = std::fs::read_to_string(file)
                    .with_context(|| format!("terrain.file: reading {}", file.display()))?;
                Terrain::Profile(
                    Profile::from_csv(&text)
                        .with_context(|| format!("terrain.file {}", file.display()))?,
                )
            }
            Self::Steps {
                start_x_m,
                run_m,
                rise_m,
                count,
            } => Terrain::Profile(
                Profile::steps(*start_x_m, *run_m, *rise_m, *count).context("terrain (steps)")?,
            ),
            Self::Rough {
                seed,
                start_x_m,
                length_m,
                spacing_m,
                amplitude_m,
            } => Terrain::Profile(
                Profile::rough(*seed, *start_x_m, *length_m, *spacing_m, *amplitude_m)
                    .context("terrain (rough)")?,
            ),
        })
    }

    /// Makes a relative profile path relative to `base` (the configuration's folder).
    pub fn resolve_paths(&mut self, base: &Path) {
        if let Self::Profile { file } = self
            && file.is_relative()
        {
            *file = base.join(&*file);
        }
    }
}
