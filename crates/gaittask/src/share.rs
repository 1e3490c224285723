//! When a learner's runs first reach a share of the landscape's best feasible return
//! (beyond the thesis, which reports means only): the median over the runs of the episodes
//! until it, a run that never reaches it counting as later than any, so that the runs that
//! fail are not hidden by those that do not.

use serde::{Deserialize, Serialize};

/// When the valid runs first reached a share of the landscape's optimum.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShareReached {
    /// The share.
    pub share: f64,
    /// The median over all valid runs of the learner episodes until it, a run that never
    /// reached it counting as later than any; none where half the runs or more never did.
    pub median: Option<f64>,
    /// The mean over the runs that reached it.
    pub mean: Option<f64>,
    /// How many reached it.
    pub runs: usize,
}

impl ShareReached {
    /// The episodes to `share` of `best` of runs given as `(episodes, return)` points.
    pub fn of(share: f64, best: f64, runs: &[Vec<(f64, f64)>]) -> Self {
        let mut firsts: Vec<f64> = runs
            .iter()
            .map(|p| {
                p.iter()
                    .find(|q| q.1 >= share * best)
                    .map_or(f64::INFINITY, |q| q.0)
            })
            .collect();
        firsts.sort_by(f64::total_cmp);
        let reached: Vec<f64> = firsts.iter().copied().filter(|e| e.is_finite()).collect();
        let median = median(&firsts).filter(|m| m.is_finite());
        Self {
            share,
            median,
            mean: (!reached.is_empty()).then(|| reached.iter().sum::<f64>() / reached.len() as f64),
            runs: reached.len(),
        }
    }

    /// As tables show it: `72 (8/10)` or `12.5 (30/30)`, the median and the runs that reached the share;
    /// `never (2/10)` where half the runs or more did not.
    pub fn text(&self, valid: usize) -> String {
        match self.median {
            Some(m) if m.fract() == 0.0 => format!("{m:.0} ({}/{valid})", self.runs),
            Some(m) => format!("{m:.1} ({}/{valid})", self.runs),
            None => format!("never ({}/{valid})", self.runs),
        }
    }
}

/// The median of sorted values (the mean of the middle two of an even count); none of none.
pub fn median(sorted: &[f64]) -> Option<f64> {
    let n = sorted.len();
    (n > 0).then(|| {
        if n % 2 == 1 {
            sorted[n / 2]
        } else {
            0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_median_counts_runs_that_never_reach_the_share() {
        let run = |e: f64| vec![(0.0, 0.0), (e, 1.0)];
        let never = vec![(0.0, 0.0), (10.0, 0.5)];
        let s = ShareReached::of(0.9, 1.0, &[run(10.0), run(30.0), never.clone()]);
        assert_eq!((s.median, s.mean, s.runs), (Some(30.0), Some(20.0), 2));
        let s = ShareReached::of(0.9, 1.0, &[run(10.0), never.clone(), never]);
        assert_eq!((s.median, s.runs), (None, 1));
        assert_eq!(s.text(3), "never (1/3)");
        let s = ShareReached::of(0.9, 1.0, &[run(10.0), run(15.0)]);
        assert_eq!(s.text(2), "12.5 (2/2)");
        assert_eq!(median(&[1.0, 2.0, 4.0]), Some(2.0));
        assert_eq!(median(&[]), None);
    }
}
