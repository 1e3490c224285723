//! Feature maps of the deterministic policy (thesis Section 4-2-1-1, Eq. 4-24..4-30).
//!
//! For non-periodic states `s`: the powers `s, s², …, s^n` (Eq. 4-24 without its constant);
//! for periodic states (angles, period 2π): `cos(k s), sin(k s)` for `k = 1..n` (Eq. 4-25
//! without its constant); one shared constant (Section 4-2-1-1, "Constant"); optionally the
//! bilinear parts: products of pairs of non-periodic states (Eq. 4-27), of the first
//! harmonics of pairs of periodic states (Eq. 4-28), and of each non-periodic state with the
//! first harmonics of each periodic state (Eq. 4-29).
//!
//! Periodic states are declared, not hard-coded. They are angles in radians: the thesis
//! scales them by the cycle time λ (`cos(2π s/λ)`, Table 5-5); for an angle the natural
//! period is 2π (docs/conventions.md), so environments pass angles (the gait phase as `2π · fraction`).

use serde::{Deserialize, Serialize};

/// Which features to build (Table 5-2 gives the thesis's choice: constant, order 2, order 2,
/// no bilinear part).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FeatureConfig {
    /// One constant feature (Table 5-2: yes).
    pub constant: bool,
    /// Order n of the polynomial in each non-periodic state (Table 5-2: 2). Range 0..=8.
    pub polynomial_order: usize,
    /// Order n of the Fourier series in each periodic state (Table 5-2: 2). Range 0..=8.
    pub fourier_order: usize,
    /// The bilinear parts of Eq. 4-27..4-29 (Table 5-2: no).
    pub bilinear: bool,
}

/// The highest polynomial or Fourier order a feature map takes (the thesis uses 2).
pub const MAX_FEATURE_ORDER: usize = 8;

impl FeatureConfig {
    /// Checks the orders (0..=[`MAX_FEATURE_ORDER`]) and that there is a feature at all.
    pub fn validate(&self) -> Result<(), crate::ConfigError> {
        for (field, order) in [
            ("features.polynomial_order", self.polynomial_order),
            ("features.fourier_order", self.fourier_order),
        ] {
            if order > MAX_FEATURE_ORDER {
                return Err(crate::ConfigError {
                    field,
                    value: order.to_string(),
                    expected: "an order in 0..=8",
                });
            }
        }
        if !self.constant && self.polynomial_order == 0 && self.fourier_order == 0 {
            return Err(crate::ConfigError {
                field: "features",
                value: "no constant and orders 0".into(),
                expected: "at least one feature: constant = true or an order above 0",
            });
        }
        Ok(())
    }
}

impl Default for FeatureConfig {
    fn default() -> Self {
        Self {
            constant: true,
            polynomial_order: 2,
            fourier_order: 2,
            bilinear: false,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Term {
    Constant,
    Power { state: usize, power: i32 },
    Cos { state: usize, k: f64 },
    Sin { state: usize, k: f64 },
    Product { a: Factor, b: Factor },
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Factor {
    State(usize),
    Cos(usize),
    Sin(usize),
}

impl Factor {
    fn eval(self, s: &[f64]) -> f64 {
        match self {
            Self::State(i) => s[i],
            Self::Cos(i) => s[i].cos(),
            Self::Sin(i) => s[i].sin(),
        }
    }

    fn name(self, names: &[String]) -> String {
        match self {
            Self::State(i) => names[i].clone(),
            Self::Cos(i) => format!("cos({})", names[i]),
            Self::Sin(i) => format!("sin({})", names[i]),
        }
    }
}

/// A feature map `φ(s)` over states of a fixed dimension.
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureMap {
    config: FeatureConfig,
    terms: Vec<Term>,
    names: Vec<String>,
    state_dim: usize,
}

impl FeatureMap {
    /// Features for states named `state_names`, of which those with `periodic[i]` are angles.
    pub fn new(config: FeatureConfig, state_names: &[&str], periodic: &[bool]) -> Self {
        assert_eq!(
            state_names.len(),
            periodic.len(),
            "one periodicity flag per state"
        );
        let names: Vec<String> = state_names.iter().map(|s| s.to_string()).collect();
        let plain: Vec<usize> = (0..periodic.len()).filter(|&i| !periodic[i]).collect();
        let angles: Vec<usize> = (0..periodic.len()).filter(|&i| periodic[i]).collect();
        let mut terms = Vec::new();
        if config.constant {
            terms.push(Term::Constant);
        }
        for &state in &plain {
            for power in 1..=config.polynomial_order as i32 {
                terms.push(Term::Power { state, power });
            }
        }
        for &state in &angles {
            for k in 1..=config.fourier_order {
                terms.push(Term::Cos { state, k: k as f64 });
                terms.push(Term::Sin { state, k: k as f64 });
            }
        }
        if config.bilinear {
            for (n, &i) in plain.iter().enumerate() {
                for &j in &plain[n + 1..] {
                    terms.push(Term::Product {
                        a: Factor::State(i),
                        b: Factor::State(j),
                    });
                }
            }
            for (n, &i) in angles.iter().enumerate() {
                for &j in &angles[n + 1..] {
                    for a in [Factor::Cos(i), Factor::Sin(i)] {
                        for b in [Factor::Cos(j), Factor::Sin(j)] {
                            terms.push(Term::Product { a, b });
                        }
                    }
                }
            }
            for &i in &plain {
                for &j in &angles {
                    for b in [Factor::Cos(j), Factor::Sin(j)] {
                        terms.push(Term::Product {
                            a: Factor::State(i),
                            b,
                        });
                    }
                }
            }
        }
        let feature_names = terms.iter().map(|t| term_name(*t, &names)).collect();
        Self {
            config,
            terms,
            names: feature_names,
            state_dim: periodic.len(),
        }
    }

    /// The configuration.
    pub fn config(&self) -> FeatureConfig {
        self.config
    }

    /// Number of features.
    pub fn dim(&self) -> usize {
        self.terms.len()
    }

    /// Dimension of the states it takes.
    pub fn state_dim(&self) -> usize {
        self.state_dim
    }

    /// A readable name of each feature ("z^2", "cos(2 phase)", …), for plots and tables.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// `φ(s)` into `out` (length [`FeatureMap::dim`]).
    pub fn eval_into(&self, s: &[f64], out: &mut [f64]) {
        assert_eq!(s.len(), self.state_dim, "state dimension");
        for (o, t) in out.iter_mut().zip(&self.terms) {
            *o = match *t {
                Term::Constant => 1.0,
                Term::Power { state, power } => s[state].powi(power),
                Term::Cos { state, k } => (k * s[state]).cos(),
                Term::Sin { state, k } => (k * s[state]).sin(),
                Term::Product { a, b } => a.eval(s) * b.eval(s),
            };
        }
    }

    /// `φ(s)` as a vector.
    pub fn eval(&self, s: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.dim()];
        self.eval_into(s, &mut out);
        out
    }
}

fn term_name(t: Term, names: &[String]) -> String {
    match t {
        Term::Constant => "constant".into(),
        Term::Power { state, power: 1 } => names[state].clone(),
        Term::Power { state, power } => format!("{}^{power}", names[state]),
        Term::Cos { state, k: 1.0 } => format!("cos({})", names[state]),
        Term::Cos { state, k } => format!("cos({k} {})", names[state]),
        Term::Sin { state, k: 1.0 } => format!("sin({})", names[state]),
        Term::Sin { state, k } => format!("sin({k} {})", names[state]),
        Term::Product { a, b } => format!("{}*{}", a.name(names), b.name(names)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const NAMES: [&str; 8] = [
        "z",
        "beta",
        "phi_bar",
        "x_dot",
        "z_dot",
        "beta_dot",
        "phi_bar_dot",
        "phase",
    ];
    const PERIODIC: [bool; 8] = [false, false, true, false, false, false, false, true];

    #[test]
    fn thesis_policy_has_21_features_per_action() {
        // Table 5-2 / 5-5: constant + 6 × 2 polynomial + 2 × 4 Fourier = 21.
        let f = FeatureMap::new(FeatureConfig::default(), &NAMES, &PERIODIC);
        assert_eq!(f.dim(), 21);
        assert_eq!(f.names()[0], "constant");
        assert_eq!(f.names()[2], "z^2");
        assert!(f.names().contains(&"sin(2 phase)".to_string()));
    }

    #[test]
    fn bilinear_counts_match_the_thesis() {
        // n = 6 non-periodic, m = 2 periodic: (n² − n)/2 = 15, 2m² − 2m = 4, 2nm = 24.
        let config = FeatureConfig {
            bilinear: true,
            ..FeatureConfig::default()
        };
        let f = FeatureMap::new(config, &NAMES, &PERIODIC);
        assert_eq!(f.dim(), 21 + 15 + 4 + 24);
    }

    #[test]
    fn values() {
        let config = FeatureConfig {
            constant: true,
            polynomial_order: 2,
            fourier_order: 2,
            bilinear: true,
        };
        let f = FeatureMap::new(config, &["x", "a"], &[false, true]);
        let v = f.eval(&[2.0, 0.5]);
        let expected = [
            1.0,
            2.0,
            4.0,
            0.5f64.cos(),
            0.5f64.sin(),
            1.0f64.cos(),
            1.0f64.sin(),
            2.0 * 0.5f64.cos(),
            2.0 * 0.5f64.sin(),
        ];
        assert_eq!(v.len(), expected.len());
        for (a, b) in v.iter().zip(expected) {
            assert!((a - b).abs() < 1e-15);
        }
        assert_eq!(f.names()[7], "x*cos(a)");
    }
}
