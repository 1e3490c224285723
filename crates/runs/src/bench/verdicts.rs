//! `gaitlab bench --verdicts`: the robust verdict (thesis Section 5-1's start distribution)
//! on every case of the benchmark set, by the RK4 reference and by the adaptive scheme: from
//! the nominal start and from seeded random starts, does the body touch the ground, and how
//! far apart are the two's velocities? An experiment's reference check judges learned gaits
//! by the same verdict (docs/learning.md, "The reference check", has the measured band).

use std::fmt::Write as _;

use hexsim::{Integrator, Measures};
use rayon::prelude::*;
use serde::Serialize;

use gaittask::simulate;

use super::cases::{CORNER_REFERENCE, Case, cases_matching};

/// One episode's verdict.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Start {
    /// The random start's seed; none: the nominal start.
    pub seed: Option<u64>,
    /// Mean forward velocity (m/s).
    pub mean_velocity: f64,
    /// Whether the body touched the ground.
    pub body_touched: bool,
    /// The body's least clearance above the ground (m).
    pub min_body_clearance_m: f64,
}

impl From<(Option<u64>, &Measures)> for Start {
    fn from((seed, m): (Option<u64>, &Measures)) -> Self {
        Self {
            seed,
            mean_velocity: m.mean_velocity,
            body_touched: m.body_touched,
            min_body_clearance_m: m.min_body_clearance,
        }
    }
}

/// One case judged by both integrators.
#[derive(Debug, Serialize)]
pub struct CaseVerdicts {
    /// The case.
    pub case: Case,
    /// The reference's verdict from each start.
    pub reference: Vec<Start>,
    /// The scheme's verdict from each start.
    pub scheme: Vec<Start>,
    /// The starts (nominal first) where the two disagree on the body's touch.
    pub disagreeing_starts: usize,
    /// The robust verdicts (no touch from any start) agree.
    pub robust_verdicts_equal: bool,
    /// The largest |v − v_ref| / v_ref over the starts where neither touches.
    pub max_velocity_rel_error: f64,
    /// The largest |clearance − clearance_ref| over the starts where neither touches (m).
    pub max_clearance_difference_m: f64,
    /// The largest clearance − clearance_ref over the same starts, at least 0 (m): how much
    /// higher the scheme keeps the body than the reference does, the direction in which a
    /// start the scheme judges clear of a band can touch with the reference.
    pub max_clearance_excess_m: f64,
}

/// What `gaitlab bench --verdicts --json` prints.
#[derive(Debug, Serialize)]
pub struct VerdictReport {
    /// The scheme under test.
    pub integrator: Integrator,
    /// The reference integrator (a case judges with its step over the case's divisor).
    pub reference: Integrator,
    /// Random starts per case.
    pub starts: u64,
    /// Every case's verdicts.
    pub cases: Vec<CaseVerdicts>,
    /// Cases whose robust verdicts agree.
    pub agreeing_cases: usize,
    /// Starts, over all cases, where the two disagree on the body's touch.
    pub disagreeing_starts: usize,
    /// The largest |clearance − clearance_ref| of a start where neither touches (m).
    pub max_clearance_difference_m: f64,
    /// The largest clearance − clearance_ref of such a start, at least 0 (m): a band of
    /// `experiment.reference_band_m` above it leaves no measured start to a wrong verdict.
    pub max_clearance_excess_m: f64,
    /// The band of `experiment.reference_band_m` that this report judges (m), and the
    /// starts on which the scheme keeps the body that clear: the experiment's reference
    /// check leaves them to the scheme, so none may touch with the reference.
    pub band_m: f64,
    /// Starts the scheme keeps clear of the band.
    pub starts_clear_of_band: usize,
    /// Of those, the starts on which the body touches with the reference.
    pub band_misses: usize,
    /// The least clearance with the reference over the starts clear of the band (m).
    pub least_reference_clearance_in_band_m: Option<f64>,
}

/// The case from the nominal start (`None`) or the random start `seed`, with `integrator`.
fn episode(case: &Case, integrator: Integrator, seed: Option<u64>) -> anyhow::Result<Start> {
    let mut config = case.config(integrator)?;
    config.scenario.episode.seed = seed;
    Ok(Start::from((seed, &simulate(&config, false)?.0.measures)))
}

/// Both integrators' episodes of one case, compared.
fn judge(case: &Case, scheme: Vec<Start>, reference: Vec<Start>) -> CaseVerdicts {
    let touched = |v: &[Start]| v.iter().any(|s| s.body_touched);
    let clear = || {
        scheme
            .iter()
            .zip(&reference)
            .filter(|(a, b)| !a.body_touched && !b.body_touched)
    };
    let fold =
        |f: &dyn Fn(&Start, &Start) -> f64| clear().map(|(a, b)| f(a, b)).fold(0.0, f64::max);
    CaseVerdicts {
        case: case.clone(),
        disagreeing_starts: scheme
            .iter()
            .zip(&reference)
            .filter(|(a, b)| a.body_touched != b.body_touched)
            .count(),
        robust_verdicts_equal: touched(&scheme) == touched(&reference),
        max_velocity_rel_error: fold(&|a, b| {
            ((a.mean_velocity - b.mean_velocity) / b.mean_velocity).abs()
        }),
        max_clearance_difference_m: fold(&|a, b| {
            (a.min_body_clearance_m - b.min_body_clearance_m).abs()
        }),
        max_clearance_excess_m: fold(&|a, b| a.min_body_clearance_m - b.min_body_clearance_m),
        scheme,
        reference,
    }
}

/// Runs `gaitlab bench --verdicts` on the cases whose name contains `only` (none: all):
/// `scheme` against RK4 at `reference_dt_s`, from the nominal start and `starts` random ones.
pub(super) fn run_verdicts(
    scheme: Integrator,
    starts: u64,
    reference_dt_s: f64,
    only: Option<&str>,
) -> anyhow::Result<VerdictReport> {
    anyhow::ensure!(
        starts <= 100,
        "--starts {starts}: expected 0..=100 random starts"
    );
    scheme.validate()?;
    let reference = Integrator::Rk4 {
        dt_s: reference_dt_s,
    };
    let cases = cases_matching(only)?;
    for c in &cases {
        c.reference(reference_dt_s).validate()?;
    }
    let seeds: Vec<Option<u64>> = std::iter::once(None).chain((0..starts).map(Some)).collect();
    let jobs: Vec<(usize, Option<u64>)> = (0..cases.len())
        .flat_map(|c| seeds.iter().map(move |&s| (c, s)))
        .collect();
    let both: Vec<(Start, Start)> = jobs
        .par_iter()
        .map(|&(c, seed)| {
            Ok((
                episode(&cases[c], scheme, seed)?,
                episode(&cases[c], cases[c].reference(reference_dt_s), seed)?,
            ))
        })
        .collect::<anyhow::Result<_>>()?;
    let per_case = seeds.len();
    let cases: Vec<CaseVerdicts> = cases
        .iter()
        .zip(both.chunks(per_case))
        .map(|(case, chunk)| {
            let (s, r) = chunk.iter().copied().unzip();
            judge(case, s, r)
        })
        .collect();
    let band = gaittask::experiment::DEFAULT_REFERENCE_BAND_M;
    let pairs = || cases.iter().flat_map(|c| c.scheme.iter().zip(&c.reference));
    let in_band = || pairs().filter(|(s, _)| s.min_body_clearance_m >= band);
    let largest = |f: fn(&CaseVerdicts) -> f64| cases.iter().map(f).fold(0.0, f64::max);
    let report = VerdictReport {
        integrator: scheme,
        reference,
        starts,
        max_clearance_difference_m: largest(|c| c.max_clearance_difference_m),
        max_clearance_excess_m: largest(|c| c.max_clearance_excess_m),
        band_m: band,
        starts_clear_of_band: in_band().count(),
        band_misses: in_band().filter(|(_, r)| r.body_touched).count(),
        least_reference_clearance_in_band_m: in_band()
            .map(|(_, r)| r.min_body_clearance_m)
            .min_by(f64::total_cmp),
        agreeing_cases: cases.iter().filter(|c| c.robust_verdicts_equal).count(),
        disagreeing_starts: cases.iter().map(|c| c.disagreeing_starts).sum(),
        cases,
    };
    Ok(report)
}

/// The verdicts' report as text.
pub(super) fn table(report: &VerdictReport) -> anyhow::Result<String> {
    let mut out = String::new();
    writeln!(
        out,
        "robust verdicts: {:?} against {:?} ({CORNER_REFERENCE}), the nominal start and {} random starts per case, 16 s each",
        report.integrator, report.reference, report.starts
    )?;
    writeln!(
        out,
        "{:<24} {:>12} {:>9} {:>9} {:>7} {:>9} {:>9}",
        "case", "phi_l/phi_t", "touch", "ref", "agree", "dv max %", "dclr mm"
    )?;
    let n = report.starts + 1;
    for c in &report.cases {
        let touches = |v: &[Start]| v.iter().filter(|s| s.body_touched).count();
        writeln!(
            out,
            "{:<24} {:>5.2}/{:<6.3} {:>6}/{n} {:>6}/{n} {:>7} {:>9.3} {:>9.2}",
            c.case.name,
            c.case.phi_l,
            c.case.phi_t,
            touches(&c.scheme),
            touches(&c.reference),
            if c.robust_verdicts_equal { "yes" } else { "NO" },
            100.0 * c.max_velocity_rel_error,
            1e3 * c.max_clearance_difference_m
        )?;
    }
    writeln!(
        out,
        "robust verdicts agree on {} of {} cases; the body-touch verdicts of single starts differ in {} of {}",
        report.agreeing_cases,
        report.cases.len(),
        report.disagreeing_starts,
        report.cases.len() as u64 * n
    )?;
    writeln!(
        out,
        "clearances differ by up to {:.2} mm where neither touches, the scheme's above the reference's by up to {:.2} mm; of the {} starts on which the scheme keeps the body {:.0} mm clear (experiment.reference_band_m), the body touches with the reference on {} (its least clearance there {})",
        1e3 * report.max_clearance_difference_m,
        1e3 * report.max_clearance_excess_m,
        report.starts_clear_of_band,
        1e3 * report.band_m,
        report.band_misses,
        report
            .least_reference_clearance_in_band_m
            .map_or("n/a".into(), |c| format!("{:.2} mm", 1e3 * c))
    )?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn start(seed: u64, clearance_m: f64) -> Start {
        Start {
            seed: Some(seed),
            mean_velocity: 0.4,
            body_touched: clearance_m < 0.0,
            min_body_clearance_m: clearance_m,
        }
    }

    #[test]
    fn the_excess_is_how_much_higher_the_scheme_keeps_the_body() {
        let case = cases_matching(Some("thesis walk")).unwrap().remove(0);
        // the scheme 10 mm above, then 20 mm below the reference; a touch by one of them counts in neither
        let scheme = vec![start(0, 0.030), start(1, 0.010), start(2, 0.050)];
        let reference = vec![start(0, 0.020), start(1, 0.030), start(2, -0.001)];
        let v = judge(&case, scheme, reference);
        assert!((v.max_clearance_difference_m - 0.020).abs() < 1e-12);
        assert!((v.max_clearance_excess_m - 0.010).abs() < 1e-12);
        assert_eq!(v.disagreeing_starts, 1);
        assert!(!v.robust_verdicts_equal);
        let below = judge(&case, vec![start(0, 0.010)], vec![start(0, 0.030)]);
        assert_eq!(below.max_clearance_excess_m, 0.0);
    }
}
