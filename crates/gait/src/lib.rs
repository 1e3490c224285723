//! The Switching Max-Plus-linear gait scheduler (thesis Section 2-2-2, after Lopes et al.
//! 2009, 2010).
//!
//! - [`Gait`]: a sequence of leg sets `{L_1} ≺ … ≺ {L_m}` (Eq. 2-51, 2-52), parsed from the
//!   thesis's notation (`{1,4,5} < {2,3,6}`), and a library of named hexapod gaits.
//! - [`GaitModel`]: the timing parameters (flight time `τ_f`, double stance time `τ_Δ`, the
//!   ground time `τ_g` of Eq. 2-56), the synchronisation matrices `P` and `Q` (Eq. 2-65..2-67),
//!   the implicit system `x(k) = A0 ⊗ x(k) ⊕ A1 ⊗ x(k-1)` (Eq. 2-61, 2-62), the gait matrix
//!   `A_g = A0* ⊗ A1` (Eq. 2-63), the cycle time as its eigenvalue and the steady-state event
//!   times as its eigenvector (Eq. 2-48, 2-69, 2-70).
//! - [`Scheduler`]: the event recursion `x(k) = A_g ⊗ x(k-1)` over any number of cycles, with
//!   gait switching and event feedback (Figure 2-5), the leg phases and the gait phase
//!   (Eq. 2-71).
//! - [`ReferenceGenerator`]: the continuous-time scheduler turning events into leg reference
//!   angles; [`LinearReference`] is the thesis's (Eq. 2-72), [`LatchedReference`] and
//!   [`MonotoneReference`] the two its Chapter 6 asks for, chosen by [`ReferenceKind`].
//!
//! Legs are numbered from 1 in text and from 0 in code. The event state vector is
//! `x = [t_1 … t_n, l_1 … l_n]` (touchdowns, then lift-offs, Eq. 2-59).

mod gait;
mod model;
mod reference;
mod schedule;

pub use gait::{Gait, GaitError, NAMED_GAITS};
pub use model::{EventTimes, GaitModel, MAX_TIME_S, ModelError, Timing};
pub use reference::{
    AnyReference, EventAngles, LatchedReference, LinearReference, MonotoneReference, Reference,
    ReferenceError, ReferenceGenerator, ReferenceKind,
};
pub use schedule::{EventKind, LegPhase, PhaseKind, ScheduleError, Scheduler};
