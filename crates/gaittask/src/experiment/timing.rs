//! Where a run's time goes (beyond the thesis; issue 24 asks the main job to print it): the
//! simulation (the learner's episodes and the deterministic evaluations), the learner's own
//! work (everything else inside its updates: for Bayesian optimisation the Gaussian
//! processes), the verification (the reference check) and the checkpoints. Measured with the wall clock of the
//! run's thread, so the figures are not part of any result and do not affect one.

use std::cell::Cell;
use std::time::{Duration, Instant};

use enac::{Environment, Transition};
use nalgebra::DVector;
use serde::{Deserialize, Serialize};

/// Seconds of a run's (or, summed, an experiment's) thread time by part.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct TimeSplit {
    /// Simulated episodes: the learner's and the deterministic evaluations (s).
    pub simulation_s: f64,
    /// The learner's own work inside its updates (s).
    pub learner_s: f64,
    /// The reference check (s).
    pub verification_s: f64,
    /// Writing the checkpoints after each update (s).
    pub checkpoint_s: f64,
}

impl TimeSplit {
    /// The parts' sum (s).
    pub fn total_s(&self) -> f64 {
        self.simulation_s + self.learner_s + self.verification_s + self.checkpoint_s
    }

    /// The learner's share of the total (0 for none).
    pub fn learner_share(&self) -> f64 {
        let t = self.total_s();
        if t > 0.0 { self.learner_s / t } else { 0.0 }
    }
}

impl std::ops::Add for TimeSplit {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self {
            simulation_s: self.simulation_s + o.simulation_s,
            learner_s: self.learner_s + o.learner_s,
            verification_s: self.verification_s + o.verification_s,
            checkpoint_s: self.checkpoint_s + o.checkpoint_s,
        }
    }
}

impl std::iter::Sum for TimeSplit {
    fn sum<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::default(), |a, b| a + b)
    }
}

/// A stopwatch that adds up the time of the closures it runs.
#[derive(Debug, Default)]
pub(super) struct Stopwatch(Cell<Duration>);

impl Stopwatch {
    /// Runs `f`, adding its time.
    pub(super) fn time<T>(&self, f: impl FnOnce() -> T) -> T {
        let started = Instant::now();
        let out = f();
        self.0.set(self.0.get() + started.elapsed());
        out
    }

    /// The time so far (s).
    pub(super) fn seconds(&self) -> f64 {
        self.0.get().as_secs_f64()
    }
}

/// An environment whose resets and steps are timed.
pub(super) struct Timed<'a, E> {
    pub(super) env: E,
    pub(super) watch: &'a Stopwatch,
}

impl<E: Environment> Environment for Timed<'_, E> {
    type Info = E::Info;
    type Error = E::Error;

    fn observation_dim(&self) -> usize {
        self.env.observation_dim()
    }
    fn action_dim(&self) -> usize {
        self.env.action_dim()
    }
    fn reset(&mut self, seed: u64) -> Result<DVector<f64>, E::Error> {
        self.watch.time(|| self.env.reset(seed))
    }
    fn step(&mut self, action: &DVector<f64>) -> Result<Transition<E::Info>, E::Error> {
        self.watch.time(|| self.env.step(action))
    }
    fn constraint(&self) -> Option<f64> {
        self.env.constraint()
    }
    fn unpenalized_average_reward(&self) -> Option<f64> {
        self.env.unpenalized_average_reward()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_split_adds_up_and_shares() {
        let a = TimeSplit {
            simulation_s: 3.0,
            learner_s: 1.0,
            verification_s: 0.0,
            checkpoint_s: 0.0,
        };
        let b = TimeSplit {
            simulation_s: 1.0,
            learner_s: 1.0,
            verification_s: 1.0,
            checkpoint_s: 1.0,
        };
        let s: TimeSplit = [a, b].into_iter().sum();
        assert_eq!(s.total_s(), 8.0);
        assert_eq!(s.learner_share(), 0.25);
        assert_eq!(TimeSplit::default().learner_share(), 0.0);
    }

    #[test]
    fn the_stopwatch_adds_the_closures_time() {
        let w = Stopwatch::default();
        assert_eq!(w.time(|| 7), 7);
        w.time(|| std::thread::sleep(Duration::from_millis(5)));
        assert!(w.seconds() >= 0.005);
    }
}
