//! The return landscape of constant policies (a tool beyond the thesis): every pair of
//! lift-off and touchdown angles `(φ_l, φ_t)` of a grid, held for a whole deterministic
//! episode from the nominal start of the experiment's task, with its return, velocity, power,
//! cost of transport and body contact. It shows where a learner can go and what it can
//! reach: the best *feasible* point (no body contact, the body at least the experiment's
//! `body_margin_m` above the ground, φ_t < φ_l) is the yardstick of the experiments
//! (docs/learning.md).

use std::fmt::Write as _;

use anyhow::Context;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::config::ConstantPolicy;
use crate::experiment::{Compiled, ExperimentConfig, evaluate};

/// An evenly spaced axis `start..=end` in `n` points.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// First value (rad).
    pub start: f64,
    /// Last value (rad).
    pub end: f64,
    /// Points, at least 2.
    pub n: usize,
}

impl Axis {
    /// Parses `START:END:N` (radians, N ≥ 2; range −2π..2π).
    pub fn parse(flag: &str, text: &str) -> anyhow::Result<Self> {
        let parts: Vec<&str> = text.split(':').collect();
        anyhow::ensure!(
            parts.len() == 3,
            "{flag} {text:?}: expected START:END:N, e.g. 0.1:1.8:35"
        );
        let num = |s: &str, what: &str| -> anyhow::Result<f64> {
            let v: f64 = s
                .parse()
                .with_context(|| format!("{flag} {text:?}: {what} {s:?} is not a number"))?;
            anyhow::ensure!(
                v.is_finite() && v.abs() <= std::f64::consts::TAU,
                "{flag} {text:?}: {what} {s} must be an angle within ±2π rad"
            );
            Ok(v)
        };
        let (start, end) = (num(parts[0], "START")?, num(parts[1], "END")?);
        let n: usize = parts[2]
            .parse()
            .with_context(|| format!("{flag} {text:?}: N {:?} is not a count", parts[2]))?;
        anyhow::ensure!(
            (2..=400).contains(&n),
            "{flag} {text:?}: N = {n}, expected 2..=400 points"
        );
        anyhow::ensure!(end > start, "{flag} {text:?}: END must exceed START");
        Ok(Self { start, end, n })
    }

    /// The i-th value.
    pub fn value(&self, i: usize) -> f64 {
        self.start + (self.end - self.start) * i as f64 / (self.n - 1) as f64
    }

    /// The spacing (rad).
    pub fn step(&self) -> f64 {
        (self.end - self.start) / (self.n - 1) as f64
    }
}

/// One constant policy's episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// Lift-off angle φ_l (rad).
    pub phi_l: f64,
    /// Touchdown angle φ_t (rad).
    pub phi_t: f64,
    /// The task's average return; `None` where the simulation failed.
    pub average_return: Option<f64>,
    /// Mean forward velocity (m/s).
    pub mean_velocity: Option<f64>,
    /// Mean power (W).
    pub mean_power: Option<f64>,
    /// Mean power after the first cycle (W).
    pub steady_power: Option<f64>,
    /// Cost of transport after the first cycle.
    pub cost_of_transport: Option<f64>,
    /// Whether the body touched the ground.
    pub body_touched: bool,
    /// The body's least clearance above the ground (m).
    #[serde(default)]
    pub min_body_clearance_m: Option<f64>,
    /// No body contact, the body at least `experiment.body_margin_m` above the ground,
    /// φ_t < φ_l and a finished simulation: what the experiment's learner may hand over.
    pub feasible: bool,
    /// Why the simulation failed, if it did.
    pub error: Option<String>,
}

/// The landscape: the grid, its points (φ_l major) and the best feasible point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Landscape {
    /// Lift-off angle φ_l (rad).
    pub phi_l: Axis,
    /// Touchdown angle φ_t (rad).
    pub phi_t: Axis,
    /// Every point, φ_t fastest.
    pub points: Vec<Point>,
    /// The best feasible point: no body contact, the body margin kept, φ_t < φ_l; the
    /// refinement's where it found a better one.
    pub best: Option<Point>,
    /// A finer grid around the coarse grid's best feasible point, when asked for: the best
    /// of a landscape whose optimum lies on a cliff's edge moves by more than the grid's
    /// spacing resolves.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refinement: Option<Refinement>,
}

/// The finer grid of [`Landscape::refinement`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Refinement {
    /// Lift-off angle φ_l (rad).
    pub phi_l: Axis,
    /// Touchdown angle φ_t (rad).
    pub phi_t: Axis,
    /// Its best feasible point.
    pub best: Option<Point>,
}

/// Evaluates the constant policy `(phi_l, phi_t)` of the experiment's task.
pub fn point(
    config: &ExperimentConfig,
    compiled: &Compiled,
    phi_l: f64,
    phi_t: f64,
) -> anyhow::Result<Point> {
    let mut c = config.clone();
    c.policy.initial = ConstantPolicy { phi_l, phi_t };
    let policy = c.initial_policy()?;
    Ok(match evaluate(compiled, &policy) {
        Ok(e) => Point {
            phi_l,
            phi_t,
            average_return: Some(e.average_return),
            mean_velocity: Some(e.mean_velocity),
            mean_power: Some(e.mean_power),
            steady_power: e.steady_power,
            cost_of_transport: e.cost_of_transport,
            body_touched: e.body_touched,
            min_body_clearance_m: Some(e.min_body_clearance_m),
            feasible: !e.body_touched
                && e.min_body_clearance_m >= config.experiment.body_margin_m
                && phi_t < phi_l,
            error: None,
        },
        Err(err) => Point {
            phi_l,
            phi_t,
            average_return: None,
            mean_velocity: None,
            mean_power: None,
            steady_power: None,
            cost_of_transport: None,
            body_touched: false,
            min_body_clearance_m: None,
            feasible: false,
            error: Some(format!("{err:#}")),
        },
    })
}

/// Points of a refinement per axis: one coarse step either side of the best, in tenths.
pub const REFINEMENT_POINTS: usize = 21;

/// The best feasible point of `points`.
fn best_of(points: &[Point]) -> Option<Point> {
    points
        .iter()
        .filter(|p| p.feasible)
        .max_by(|a, b| {
            let v = |p: &Point| p.average_return.unwrap_or(f64::NEG_INFINITY);
            v(a).total_cmp(&v(b))
        })
        .cloned()
}

/// Every point of the grid `phi_l` × `phi_t` (φ_t fastest) in `pool`, calling `tick` after
/// each.
fn grid(
    (config, compiled): (&ExperimentConfig, &Compiled),
    (phi_l, phi_t): (Axis, Axis),
    pool: &rayon::ThreadPool,
    tick: &(dyn Fn() + Sync),
) -> anyhow::Result<Vec<Point>> {
    pool.install(|| {
        (0..phi_l.n * phi_t.n)
            .into_par_iter()
            .map(|k| {
                let p = point(
                    config,
                    compiled,
                    phi_l.value(k / phi_t.n),
                    phi_t.value(k % phi_t.n),
                );
                tick();
                p
            })
            .collect()
    })
}

/// Computes the landscape on `jobs` threads (all cores by default), calling `tick` after
/// each point; with `refine`, also a grid of [`REFINEMENT_POINTS`]² around the best
/// feasible point, a coarse step either side. Points do not depend on the threads.
pub fn compute(
    config: &ExperimentConfig,
    (phi_l, phi_t): (Axis, Axis),
    (jobs, refine): (Option<usize>, bool),
    tick: &(dyn Fn() + Sync),
) -> anyhow::Result<Landscape> {
    let compiled = Compiled::new(config)?;
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(j) = jobs {
        anyhow::ensure!((1..=256).contains(&j), "--jobs {j}: expected 1..=256");
        pool = pool.num_threads(j);
    }
    let pool = pool.build().context("thread pool")?;
    let points = grid((config, &compiled), (phi_l, phi_t), &pool, tick)?;
    let mut best = best_of(&points);
    let refinement = match (&best, refine) {
        (Some(b), true) => {
            let around = |centre: f64, axis: Axis| Axis {
                start: centre - axis.step(),
                end: centre + axis.step(),
                n: REFINEMENT_POINTS,
            };
            let (l, t) = (around(b.phi_l, phi_l), around(b.phi_t, phi_t));
            let fine = best_of(&grid((config, &compiled), (l, t), &pool, tick)?);
            Some(Refinement {
                phi_l: l,
                phi_t: t,
                best: fine,
            })
        }
        _ => None,
    };
    if let Some(fine) = refinement.as_ref().and_then(|r| r.best.as_ref())
        && best
            .as_ref()
            .is_none_or(|b| fine.average_return > b.average_return)
    {
        best = Some(fine.clone());
    }
    Ok(Landscape {
        phi_l,
        phi_t,
        points,
        best,
        refinement,
    })
}

impl Landscape {
    /// Reads `landscape.json`.
    pub fn load(path: &std::path::Path) -> anyhow::Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("reading the landscape {}", path.display()))?;
        serde_json::from_str(&text).with_context(|| format!("the landscape {}", path.display()))
    }

    /// `landscape.csv`: one row per point.
    pub fn csv(&self) -> String {
        let mut out = String::from(
            "phi_l,phi_t,average_return,mean_velocity,mean_power,steady_power,cost_of_transport,body_touched,min_body_clearance_m,feasible\n",
        );
        let opt = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:.6}"));
        for p in &self.points {
            writeln!(
                out,
                "{:.4},{:.4},{},{},{},{},{},{},{},{}",
                p.phi_l,
                p.phi_t,
                opt(p.average_return),
                opt(p.mean_velocity),
                opt(p.mean_power),
                opt(p.steady_power),
                opt(p.cost_of_transport),
                p.body_touched,
                p.min_body_clearance_m
                    .map_or(String::new(), |c| format!("{c:.6}")),
                p.feasible
            )
            .expect("write to String");
        }
        out
    }
}
