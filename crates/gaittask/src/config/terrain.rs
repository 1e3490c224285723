//! `[terrain]`: flat ground, a profile from a CSV file or given inline, a staircase or seeded
//! rough ground. A profile file is read once, when the configuration is loaded
//! ([`TerrainConfig::resolve`]): from then on the configuration holds its points, so that
//! whatever carries the configuration (a run folder's config.toml, a worker's portable
//! configuration, a resume's comparison) carries the ground with it.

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
    /// to the configuration file. Read at load into [`TerrainConfig::Points`].
    Profile {
        /// The CSV file of `x,z` points (m); relative to the configuration file.
        file: PathBuf,
    },
    /// A piecewise-linear profile given inline: `[x, z]` points (m), x not decreasing, at
    /// least two (what a profile file becomes once read).
    Points {
        /// The `[x, z]` points (m).
        points: Vec<[f64; 2]>,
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
            Self::Profile { file } => Terrain::Profile(read_profile(file)?),
            Self::Points { points } => {
                let points: Vec<(f64, f64)> = points.iter().map(|&[x, z]| (x, z)).collect();
                Terrain::Profile(Profile::new(&points).context("terrain.points")?)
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

    /// Reads a profile file (a relative path relative to `base`, the configuration's
    /// folder) into its points; any other ground stays as it is.
    pub fn resolve(&mut self, base: &Path) -> anyhow::Result<()> {
        if let Self::Profile { file } = self {
            let profile = read_profile(&base.join(&*file))?;
            *self = Self::Points {
                points: profile.points().map(|(x, z)| [x, z]).collect(),
            };
        }
        Ok(())
    }
}

/// The profile of a CSV file of `x,z` (m).
fn read_profile(file: &Path) -> anyhow::Result<Profile> {
    let text = std::fs::read_to_string(file)
        .with_context(|| format!("terrain.file: reading {}", file.display()))?;
    Profile::from_csv(&text).with_context(|| format!("terrain.file {}", file.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_profile_file_is_read_once_into_its_points() {
        let dir = std::env::temp_dir().join(format!("gaitlab-terrain-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("ground.csv"), "x,z\n0,0\n0.5,0.0125\n2,-0.01\n").unwrap();
        let from_file = TerrainConfig::Profile {
            file: PathBuf::from("ground.csv"),
        };
        let mut resolved = from_file.clone();
        resolved.resolve(&dir).unwrap();
        let points = vec![[0.0, 0.0], [0.5, 0.0125], [2.0, -0.01]];
        assert_eq!(resolved, TerrainConfig::Points { points });
        // the same ground as the file's, to the bit, and the same after a trip through TOML
        let ground = |t: &TerrainConfig| t.build().unwrap().height(1.3);
        let absolute = TerrainConfig::Profile {
            file: dir.join("ground.csv"),
        };
        assert_eq!(ground(&resolved), ground(&absolute));
        let text = toml::to_string(&resolved).unwrap();
        assert_eq!(toml::from_str::<TerrainConfig>(&text).unwrap(), resolved);
        // other grounds stay as they are; a missing file is named
        let mut flat = TerrainConfig::default();
        flat.resolve(&dir).unwrap();
        assert_eq!(flat, TerrainConfig::default());
        let mut missing = TerrainConfig::Profile {
            file: PathBuf::from("none.csv"),
        };
        let e = missing.resolve(&dir).unwrap_err();
        assert!(format!("{e:#}").contains("terrain.file: reading"), "{e:#}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn inline_points_are_checked() {
        let unsorted = TerrainConfig::Points {
            points: vec![[1.0, 0.0], [0.0, 0.0]],
        };
        let e = unsorted.build().unwrap_err();
        assert!(format!("{e:#}").contains("terrain.points"), "{e:#}");
    }
}
