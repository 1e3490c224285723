//! The episodic environment interface (thesis Figure 3-1).

use nalgebra::DVector;

/// What one step returns.
#[derive(Debug, Clone, PartialEq)]
pub struct Transition<I> {
    /// The next observation s_{k+1}.
    pub observation: DVector<f64>,
    /// The reward r_{k+1}.
    pub reward: f64,
    /// The task ended (a terminal state).
    pub terminated: bool,
    /// The episode was cut off by a time limit.
    pub truncated: bool,
    /// Typed details of the step (reward terms, measures).
    pub info: I,
}

/// An episodic environment: `reset` draws a start state from `p(s_0)` with a seed; `step`
/// applies an action. The same seed and actions give the same transitions.
pub trait Environment {
    /// Typed details of a step.
    type Info;
    /// Why a step could not be taken (a simulation that blew up, say).
    type Error: std::error::Error + Send + Sync + 'static;

    /// Dimension of observations.
    fn observation_dim(&self) -> usize;
    /// Dimension of actions.
    fn action_dim(&self) -> usize;
    /// Starts an episode; returns s_0.
    fn reset(&mut self, seed: u64) -> Result<DVector<f64>, Self::Error>;
    /// Applies `action` in the current state.
    fn step(&mut self, action: &DVector<f64>) -> Result<Transition<Self::Info>, Self::Error>;
    /// The episode's constraint value so far: at least 0 where the episode kept the
    /// environment's constraint (for the hexapod: the body's least clearance above the
    /// learner's margin, m), for learners that model it ([`crate::Bayes`]); none for an
    /// environment without one.
    fn constraint(&self) -> Option<f64> {
        None
    }
    /// The episode's average reward so far as if it had kept the environment's constraint
    /// (for the hexapod: each interval's reward without the body-contact penalty), for
    /// learners that model the return beyond the constraint ([`crate::Bayes`] with
    /// `unpenalized_returns`); none for an environment without one.
    fn unpenalized_average_reward(&self) -> Option<f64> {
        None
    }
}
