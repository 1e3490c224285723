//! Gait schedules (`gaitlab gait`): the Switching Max-Plus-linear schedule of a gait
//! (thesis Section 2-2-2) as a document and as text.

use std::fmt::Write;

use anyhow::Context;
use gait::{Gait, GaitModel, Scheduler, Timing};
use serde::Serialize;

/// A gait to schedule.
#[derive(Debug, Clone, PartialEq)]
pub struct GaitRequest {
    /// A named gait (tripod, tetrapod, ripple, wave, pronk) or leg sets in the thesis's
    /// notation, legs from 1: "{1,4,5}<{2,3,6}".
    pub gait: String,
    /// Number of legs, 1..=100 (named gaits are for six; the simulator is a hexapod's).
    pub legs: usize,
    /// Flight time τ_f (s), Table 5-1.
    pub flight_time: f64,
    /// Double stance time τ_Δ (s), Table 5-1.
    pub double_stance: f64,
    /// Number of event cycles k = 0..N-1 to list, 1..=10000.
    pub cycles: usize,
}

/// The JSON document of `gaitlab gait --json`.
#[derive(Debug, Serialize)]
pub struct GaitReport {
    /// The gait in the thesis's notation.
    pub gait: String,
    /// Number of legs.
    pub legs: usize,
    /// τ_f (s).
    pub flight_time: f64,
    /// τ_Δ (s).
    pub double_stance: f64,
    /// tau_g (s), Eq. 2-56.
    pub ground_time: f64,
    /// lambda (s), the eigenvalue of A_g.
    pub cycle_time: f64,
    /// A_g, rows of numbers, `null` for epsilon; order t_1..t_n, l_1..l_n.
    pub gait_matrix: Vec<Vec<Option<f64>>>,
    /// Touchdown times of legs 1..n, then lift-off times of legs 1..n, earliest lift-off 0.
    pub eigenvector: Vec<f64>,
    /// Cycles k = 0..N-1: x(0) the eigenvector, x(k) = A_g x(k-1).
    pub events: Vec<CycleEvents>,
}

/// One cycle of events.
#[derive(Debug, Serialize)]
pub struct CycleEvents {
    /// Touchdown times of legs 1..n (s).
    pub touchdown: Vec<f64>,
    /// Lift-off times of legs 1..n (s).
    pub liftoff: Vec<f64>,
}

/// The most legs `gaitlab gait` builds a gait for.
const MAX_LEGS: usize = 100;
/// The most cycles it lists.
const MAX_CYCLES: usize = 10_000;

/// Builds the gait model and its report.
pub fn report(args: &GaitRequest) -> anyhow::Result<(GaitModel, GaitReport)> {
    anyhow::ensure!(
        (1..=MAX_LEGS).contains(&args.legs),
        "--legs {}: expected 1..={MAX_LEGS} legs",
        args.legs
    );
    anyhow::ensure!(
        (1..=MAX_CYCLES).contains(&args.cycles),
        "--cycles {}: expected 1..={MAX_CYCLES} cycles",
        args.cycles
    );
    let gait = Gait::from_name_or_notation(&args.gait, args.legs)
        .with_context(|| format!("--gait {:?}", args.gait))?;
    let timing = Timing {
        flight_time_s: args.flight_time,
        double_stance_s: args.double_stance,
    };
    let model = GaitModel::new(gait, timing).context("gait timing")?;
    let mut scheduler = Scheduler::new(model.clone());
    let last = args.cycles as i64 - 1;
    scheduler.extend_to_cycle(last)?;
    let events = (0..=last)
        .map(|k| {
            let c = scheduler.cycle(k).expect("scheduled");
            CycleEvents {
                touchdown: c.touchdown.clone(),
                liftoff: c.liftoff.clone(),
            }
        })
        .collect();
    let steady = model.steady_state();
    let report = GaitReport {
        gait: model.gait().to_string(),
        legs: model.n_legs(),
        flight_time: timing.flight_time_s,
        double_stance: timing.double_stance_s,
        ground_time: model.ground_time_s(),
        cycle_time: model.cycle_time_s(),
        gait_matrix: model.gait_matrix().to_option_rows(),
        eigenvector: steady
            .touchdown
            .iter()
            .chain(&steady.liftoff)
            .copied()
            .collect(),
        events,
    };
    Ok((model, report))
}

/// The schedule as `gaitlab gait` prints it.
pub fn text(model: &GaitModel, r: &GaitReport) -> anyhow::Result<String> {
    let n = r.legs;
    let mut out = String::new();
    writeln!(
        out,
        "gait           {}  ({} legs, {} leg sets)",
        r.gait,
        n,
        model.gait().n_sets()
    )?;
    writeln!(out, "flight time    {:.3} s   (tau_f)", r.flight_time)?;
    writeln!(out, "double stance  {:.3} s   (tau_Delta)", r.double_stance)?;
    writeln!(
        out,
        "ground time    {:.3} s   (tau_g = m (tau_f + tau_Delta) - tau_f, Eq. 2-56)",
        r.ground_time
    )?;
    writeln!(
        out,
        "cycle time     {:.3} s   (max-plus eigenvalue of A_g, Eq. 2-48)",
        r.cycle_time
    )?;
    writeln!(out)?;
    let labels: Vec<String> = (1..=n)
        .map(|i| format!("t{i}"))
        .chain((1..=n).map(|i| format!("l{i}")))
        .collect();
    writeln!(
        out,
        "gait matrix A_g = A0* (x) A1 (Eq. 2-63), rows and columns {}:",
        labels.join(" ")
    )?;
    write!(out, "{:.2}", model.gait_matrix())?;
    writeln!(out)?;
    writeln!(
        out,
        "steady state (eigenvector of A_g, earliest lift-off at 0 s):"
    )?;
    writeln!(out, "  leg  lift-off (s)  touchdown (s)")?;
    for i in 0..n {
        writeln!(
            out,
            "  {:>3}  {:>12.3}  {:>13.3}",
            i + 1,
            r.eigenvector[n + i],
            r.eigenvector[i]
        )?;
    }
    writeln!(out)?;
    writeln!(out, "events x(k) = A_g (x) x(k-1):")?;
    writeln!(out, "  cycle  leg  lift-off (s)  touchdown (s)")?;
    for (k, c) in r.events.iter().enumerate() {
        for i in 0..n {
            writeln!(
                out,
                "  {:>5}  {:>3}  {:>12.3}  {:>13.3}",
                k,
                i + 1,
                c.liftoff[i],
                c.touchdown[i]
            )?;
        }
    }
    Ok(out)
}
