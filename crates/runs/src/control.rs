//! The controller's options of the thesis's future work (Section 6-2) as a request's fields
//! over a configuration: the reference generator, impact-aware tracking, event feedback.

use gait::ReferenceKind;
use gaittask::config::Scenario;

/// What a request changes in the controller; `simulate` and `experiment` share it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Control {
    /// The reference generator [reference.kind].
    pub reference: Option<ReferenceKind>,
    /// Impact-aware tracking on, with the configuration's settings [impact.enabled].
    pub impact: bool,
    /// The legs' actual touchdowns and lift-offs fed back to the scheduler [gait.feedback].
    pub feedback: bool,
}

impl Control {
    /// Sets the options' fields of `scenario`.
    pub fn apply(&self, scenario: &mut Scenario) {
        if let Some(kind) = self.reference {
            scenario.reference.kind = kind;
        }
        scenario.impact.enabled |= self.impact;
        scenario.gait.feedback |= self.feedback;
    }

    /// What the options change, for a run's name: `-monotone`, `-impact`, `-feedback`.
    pub fn suffix(&self) -> String {
        let reference = self.reference.map(|k| format!("-{}", k.name()));
        let flags = [(self.impact, "-impact"), (self.feedback, "-feedback")]
            .into_iter()
            .filter(|(on, _)| *on)
            .map(|(_, name)| name.to_string());
        reference.into_iter().chain(flags).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_suffix_names_each_option_set() {
        assert_eq!(Control::default().suffix(), "");
        let c = Control {
            reference: Some(ReferenceKind::Monotone),
            impact: true,
            feedback: true,
        };
        assert_eq!(c.suffix(), "-monotone-impact-feedback");
    }
}
