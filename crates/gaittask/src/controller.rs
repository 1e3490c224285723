//! The gait controller of Figure 4-1: the max-plus gait scheduler, the continuous-time
//! scheduler (reference trajectories) and the hand-over of references to the PD trackers that
//! live inside the simulator.

use gait::{GaitModel, LegPhase, LinearReference, ReferenceGenerator, Scheduler};
use hexsim::{LegRef, N_LEGS};

/// Scheduler plus reference generator, driven by time.
#[derive(Debug, Clone)]
pub struct Controller {
    scheduler: Scheduler,
    reference: LinearReference,
    /// The earliest lift-off of the last scheduled cycle: times before it need no extension.
    scheduled_until_s: f64,
    /// Each leg's last phase, reused while the time stays inside it (the simulator asks
    /// many times per phase).
    phases: [Option<LegPhase>; N_LEGS],
}

impl Controller {
    /// A controller in the steady state of `gait` (legs of the first set lift off at t = 0)
    /// with the lift-off / touchdown angles of `reference`.
    pub fn new(gait: GaitModel, reference: LinearReference) -> Self {
        let scheduler = Scheduler::new(gait);
        let scheduled_until_s = scheduler
            .cycle(scheduler.last_cycle())
            .expect("the last cycle is scheduled")
            .first_liftoff();
        Self {
            scheduler,
            reference,
            scheduled_until_s,
            phases: [None; N_LEGS],
        }
    }

    /// Sets new lift-off and touchdown angles for every leg, as the thesis's policy does at
    /// each sample (Section 5-4).
    pub fn set_reference(&mut self, reference: LinearReference) {
        self.reference = reference;
    }

    /// The schedule.
    pub fn scheduler(&self) -> &Scheduler {
        &self.scheduler
    }

    /// The gait phase at `t_s` in [0, 1) (Eq. 2-71).
    pub fn phase(&mut self, t_s: f64) -> f64 {
        self.extend(t_s);
        self.scheduler.phase(t_s).expect("schedule extended past t")
    }

    fn extend(&mut self, t_s: f64) {
        if t_s < self.scheduled_until_s {
            return;
        }
        // Simulation times are finite (the simulator reports a blow-up otherwise) and the gait
        // model is valid, so extending cannot fail.
        self.scheduler
            .extend_until(t_s)
            .expect("finite time and a valid gait model");
        self.scheduled_until_s = self
            .scheduler
            .cycle(self.scheduler.last_cycle())
            .expect("the last cycle is scheduled")
            .first_liftoff();
    }

    /// The references of the six legs at `t_s` (Eq. 2-72).
    pub fn references(&mut self, t_s: f64) -> [LegRef; N_LEGS] {
        self.extend(t_s);
        std::array::from_fn(|leg| {
            let phase = match self.phases[leg] {
                Some(p) if p.start_s <= t_s && t_s < p.end_s => p,
                _ => {
                    let p = self
                        .scheduler
                        .leg_phase(leg, t_s)
                        .expect("schedule extended past t");
                    self.phases[leg] = Some(p);
                    p
                }
            };
            let r = self.reference.reference(&phase, t_s);
            LegRef {
                angle_rad: r.angle_rad,
                rate_rad_s: r.rate_rad_s,
            }
        })
    }
}
