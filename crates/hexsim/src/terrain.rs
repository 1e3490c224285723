//! Terrain: the ground height `z_ground(x)` of Eq. 2-36, 2-38 and the body-ground test.
//!
//! Flat ground, or a piecewise-linear profile through points `(x, z)` (constant beyond its
//! ends). Profiles come from CSV data, from a staircase, or from a seeded random generator.
//! Two points with the same `x` make a vertical step; at that `x` the later point counts.

use nalgebra::Vector2;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use thiserror::Error;

/// The ground under the robot.
#[derive(Debug, Clone, PartialEq)]
pub enum Terrain {
    /// Level ground at `height_m` (m).
    Flat {
        /// Ground height (m).
        height_m: f64,
    },
    /// A piecewise-linear height profile.
    Profile(Profile),
}

/// A piecewise-linear height profile through points sorted by `x`.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    xs: Vec<f64>,
    zs: Vec<f64>,
}

/// Why a terrain could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TerrainError {
    #[error("a terrain profile needs at least 2 points, got {0}")]
    /// A profile needs at least two points.
    TooFewPoints(usize),
    #[error("point {index} ({x:?}, {z:?}) is not finite")]
    /// A point that is not finite.
    NotFinite {
        /// Point index, from 0.
        index: usize,
        /// Its x (m).
        x: f64,
        /// Its z (m).
        z: f64,
    },
    #[error(
        "point {index}: x = {x:?} m comes before the previous point's x = {previous:?} m; points must be sorted by x"
    )]
    /// Points not in increasing x.
    NotSorted {
        /// Point index, from 0.
        index: usize,
        /// Its x (m).
        x: f64,
        /// The previous point's x (m).
        previous: f64,
    },
    #[error("line {line}: {message}")]
    /// A line that is not `x,z`.
    Csv {
        /// Line number, from 1.
        line: usize,
        /// What is wrong.
        message: String,
    },
    #[error("{field} = {value:?}: expected {expected}")]
    /// A generator parameter out of its range.
    Parameter {
        /// The parameter.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
}

impl Profile {
    /// A profile through `points` (x, z) in metres, sorted by x.
    pub fn new(points: &[(f64, f64)]) -> Result<Self, TerrainError> {
        if points.len() < 2 {
            return Err(TerrainError::TooFewPoints(points.len()));
        }
        for (index, &(x, z)) in points.iter().enumerate() {
            if !(x.is_finite() && z.is_finite()) {
                return Err(TerrainError::NotFinite { index, x, z });
            }
            if index > 0 && x < points[index - 1].0 {
                return Err(TerrainError::NotSorted {
                    index,
                    x,
                    previous: points[index - 1].0,
                });
            }
        }
        Ok(Self {
            xs: points.iter().map(|p| p.0).collect(),
            zs: points.iter().map(|p| p.1).collect(),
        })
    }

    /// Parses CSV text with two columns `x,z` (m). Blank lines and lines starting with `#`
    /// are skipped, and so is a first line that is not numeric (a header).
    pub fn from_csv(text: &str) -> Result<Self, TerrainError> {
        let mut points = Vec::new();
        let mut seen_data = false;
        for (n, raw) in text.lines().enumerate() {
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            let parsed: Vec<Result<f64, _>> = fields.iter().map(|f| f.parse::<f64>()).collect();
            if !seen_data && parsed.iter().any(Result::is_err) {
                seen_data = true; // a header line
                continue;
            }
            seen_data = true;
            if fields.len() != 2 {
                return Err(TerrainError::Csv {
                    line: n + 1,
                    message: format!("expected 2 columns x,z, found {}", fields.len()),
                });
            }
            let value = |k: usize| {
                parsed[k].clone().map_err(|_| TerrainError::Csv {
                    line: n + 1,
                    message: format!("{:?} is not a number ({} in m)", fields[k], ["x", "z"][k]),
                })
            };
            points.push((value(0)?, value(1)?));
        }
        Self::new(&points)
    }

    /// A staircase: flat at 0 until `start_x_m`, then `count` steps of `rise_m` (m, may be
    /// negative) every `run_m` (m), with vertical risers.
    pub fn steps(
        start_x_m: f64,
        run_m: f64,
        rise_m: f64,
        count: usize,
    ) -> Result<Self, TerrainError> {
        if !(run_m.is_finite() && run_m > 0.0) {
            return Err(TerrainError::Parameter {
                field: "run_m",
                value: run_m,
                expected: "a positive step length in metres",
            });
        }
        let mut points = vec![(start_x_m - 1.0, 0.0)];
        for k in 0..count {
            let x = start_x_m + k as f64 * run_m;
            points.push((x, k as f64 * rise_m));
            points.push((x, (k + 1) as f64 * rise_m));
        }
        points.push((start_x_m + count as f64 * run_m, count as f64 * rise_m));
        Self::new(&points)
    }

    /// Seeded random rough ground: flat at 0 until `start_x_m`, then a new height drawn
    /// uniformly from ±`amplitude_m` every `spacing_m` over `length_m`, joined linearly.
    /// The same seed gives the same ground.
    pub fn rough(
        seed: u64,
        start_x_m: f64,
        length_m: f64,
        spacing_m: f64,
        amplitude_m: f64,
    ) -> Result<Self, TerrainError> {
        for (field, value) in [("length_m", length_m), ("spacing_m", spacing_m)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(TerrainError::Parameter {
                    field,
                    value,
                    expected: "a positive length in metres",
                });
            }
        }
        if !(amplitude_m.is_finite() && amplitude_m >= 0.0) {
            return Err(TerrainError::Parameter {
                field: "amplitude_m",
                value: amplitude_m,
                expected: "a non-negative height in metres",
            });
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = (length_m / spacing_m).ceil() as usize;
        let mut points = vec![(start_x_m - 1.0, 0.0), (start_x_m, 0.0)];
        for k in 1..=n {
            let z = if amplitude_m > 0.0 {
                rng.random_range(-amplitude_m..=amplitude_m)
            } else {
                0.0
            };
            points.push((start_x_m + k as f64 * spacing_m, z));
        }
        Self::new(&points)
    }

    /// The points (x, z) of the profile.
    pub fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.xs.iter().copied().zip(self.zs.iter().copied())
    }

    /// The lowest and the highest ground (m) over `lo ≤ x ≤ hi`: each at an end of the
    /// interval or at a profile point within it (the profile is piecewise linear).
    pub fn height_range(&self, lo: f64, hi: f64) -> (f64, f64) {
        let start = self.xs.partition_point(|&x| x < lo);
        let end = self.xs.partition_point(|&x| x <= hi);
        let (a, b) = (self.height(lo), self.height(hi));
        self.zs[start..end]
            .iter()
            .fold((a.min(b), a.max(b)), |(low, high), &z| {
                (low.min(z), high.max(z))
            })
    }

    /// `z_ground(x)` (m).
    pub fn height(&self, x: f64) -> f64 {
        let j = self.xs.partition_point(|&xi| xi <= x);
        if j == 0 {
            return self.zs[0];
        }
        if j == self.xs.len() {
            return self.zs[j - 1];
        }
        let (x0, x1) = (self.xs[j - 1], self.xs[j]);
        let (z0, z1) = (self.zs[j - 1], self.zs[j]);
        z0 + (z1 - z0) * (x - x0) / (x1 - x0)
    }
}

impl Terrain {
    /// Level ground at z = 0.
    pub fn flat() -> Self {
        Self::Flat { height_m: 0.0 }
    }

    /// `z_ground(x)` (m).
    pub fn height(&self, x: f64) -> f64 {
        match self {
            Self::Flat { height_m } => *height_m,
            Self::Profile(p) => p.height(x),
        }
    }

    /// The lowest and the highest ground (m) over `lo ≤ x ≤ hi`.
    pub fn height_range(&self, lo: f64, hi: f64) -> (f64, f64) {
        match self {
            Self::Flat { height_m } => (*height_m, *height_m),
            Self::Profile(p) => p.height_range(lo, hi),
        }
    }

    /// The least vertical clearance (m) between the body box and the ground: negative or
    /// zero when the body touches the ground. `corners` are the box's corners in order
    /// around it. The clearance of a convex box over a piecewise-linear ground is smallest
    /// at a corner or at a profile point under the box, so those are the candidates.
    pub fn body_clearance(&self, corners: &[Vector2<f64>; 4]) -> f64 {
        let corner_clearance = corners
            .iter()
            .map(|c| c.y - self.height(c.x))
            .fold(f64::INFINITY, f64::min);
        let Self::Profile(p) = self else {
            return corner_clearance;
        };
        let lo = corners.iter().map(|c| c.x).fold(f64::INFINITY, f64::min);
        let hi = corners
            .iter()
            .map(|c| c.x)
            .fold(f64::NEG_INFINITY, f64::max);
        let start = p.xs.partition_point(|&x| x < lo);
        let end = p.xs.partition_point(|&x| x <= hi);
        (start..end)
            .map(|k| lower_edge(corners, p.xs[k]) - p.zs[k])
            .fold(corner_clearance, f64::min)
    }
}

/// The lowest point of the convex polygon `corners` on the vertical line at `x`.
fn lower_edge(corners: &[Vector2<f64>; 4], x: f64) -> f64 {
    (0..4)
        .filter_map(|k| {
            let (a, b) = (corners[k], corners[(k + 1) % 4]);
            let (lo, hi) = if a.x <= b.x { (a, b) } else { (b, a) };
            if x < lo.x || x > hi.x {
                return None;
            }
            if hi.x - lo.x < 1e-15 {
                return Some(lo.y.min(hi.y));
            }
            Some(lo.y + (hi.y - lo.y) * (x - lo.x) / (hi.x - lo.x))
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_extends() {
        let p = Profile::new(&[(0.0, 0.0), (1.0, 0.1), (2.0, 0.1)]).unwrap();
        assert!((p.height(0.5) - 0.05).abs() < 1e-15);
        assert_eq!(p.height(-3.0), 0.0);
        assert_eq!(p.height(5.0), 0.1);
    }

    #[test]
    fn ground_range_over_an_interval() {
        let p = Profile::new(&[(0.0, 0.0), (1.0, 0.1), (1.0, -0.05), (2.0, 0.0)]).unwrap();
        // both sides of the vertical step count, and the ends of the interval
        assert_eq!(p.height_range(0.5, 1.5), (-0.05, 0.1));
        let (low, high) = p.height_range(1.2, 1.6);
        assert!((low - p.height(1.2)).abs() < 1e-15 && (high - p.height(1.6)).abs() < 1e-15);
        assert_eq!(p.height_range(-3.0, -2.0), (0.0, 0.0));
        let t = Terrain::Profile(Profile::rough(7, -1.0, 2.0, 0.02, 0.05).unwrap());
        for k in 0..200 {
            let lo = -1.2 + 0.011 * k as f64;
            let hi = lo + 0.037;
            let (low, high) = t.height_range(lo, hi);
            for j in 0..=100 {
                let z = t.height(lo + (hi - lo) * j as f64 / 100.0);
                assert!(low <= z && z <= high, "[{lo}, {hi}]");
            }
        }
        assert_eq!(Terrain::flat().height_range(-1.0, 1.0), (0.0, 0.0));
    }

    #[test]
    fn vertical_steps() {
        let s = Profile::steps(1.0, 0.5, 0.01, 3).unwrap();
        assert_eq!(s.height(0.99), 0.0);
        assert_eq!(s.height(1.0), 0.01);
        assert!((s.height(1.7) - 0.02).abs() < 1e-15);
        assert!((s.height(9.0) - 0.03).abs() < 1e-15);
    }

    #[test]
    fn csv_parsing_and_errors() {
        let p = Profile::from_csv("# comment\nx,z\n0,0\n1, 0.01\n\n2,0\n").unwrap();
        assert_eq!(p.points().count(), 3);
        assert_eq!(
            Profile::from_csv("0,0\n1,abc\n"),
            Err(TerrainError::Csv {
                line: 2,
                message: "\"abc\" is not a number (z in m)".into()
            })
        );
        assert!(matches!(
            Profile::from_csv("0,0,1\n1,1,1\n"),
            Err(TerrainError::Csv { line: 1, .. })
        ));
        assert!(matches!(
            Profile::from_csv("1,0\n0,0\n"),
            Err(TerrainError::NotSorted { index: 1, .. })
        ));
        assert_eq!(
            Profile::from_csv("0,0\n"),
            Err(TerrainError::TooFewPoints(1))
        );
    }

    #[test]
    fn rough_ground_is_seeded() {
        let a = Profile::rough(7, 0.5, 2.0, 0.05, 0.01).unwrap();
        let b = Profile::rough(7, 0.5, 2.0, 0.05, 0.01).unwrap();
        let c = Profile::rough(8, 0.5, 2.0, 0.05, 0.01).unwrap();
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert!(a.points().all(|(_, z)| z.abs() <= 0.01));
        assert_eq!(a.height(0.2), 0.0);
    }

    #[test]
    fn body_clearance_sees_a_peak_between_corners() {
        let corners = [
            Vector2::new(-0.2, 0.05),
            Vector2::new(0.2, 0.05),
            Vector2::new(0.2, 0.1),
            Vector2::new(-0.2, 0.1),
        ];
        assert!((Terrain::flat().body_clearance(&corners) - 0.05).abs() < 1e-15);
        let peak = Terrain::Profile(
            Profile::new(&[
                (-1.0, 0.0),
                (-0.01, 0.0),
                (0.0, 0.06),
                (0.01, 0.0),
                (1.0, 0.0),
            ])
            .unwrap(),
        );
        assert!((peak.body_clearance(&corners) + 0.01).abs() < 1e-12);
    }
}
