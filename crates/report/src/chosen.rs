//! The experiment report's chosen runs: each one's episode before and after its learning
//! (states, angles, the policy's parameters labelled by feature, thesis Figure 5-8) with
//! the animations side by side.

use std::fmt::Write as _;

use gaittask::experiment::{ExperimentConfig, Results, RunRecord, STATE_FEATURES};
use gaittask::task::STATE_UNITS;
use hexsim::Model;
use runs::{Layout, Recorded, RunFolder, When};

use crate::chart::{Figure, Series, draw_figures};
use crate::episode::{animation_html, clip_start_transient, tip_paths};
use crate::table::Table;

/// Adds `figure`, saved as `name` with caption `title`, to `figs`.
fn put(figs: &mut Vec<Figure>, name: String, title: String, figure: Figure) -> anyhow::Result<()> {
    figs.push(figure.named(&name, &title));
    Ok(())
}

/// Column `y` against `x` of a run's episode before (`a`) and after (`b`) its learning.
fn before_after(
    a: &Table,
    b: &Table,
    x: &str,
    y: &str,
    label: &str,
) -> anyhow::Result<Vec<Series>> {
    Ok(vec![
        a.series(x, y, &format!("{label} before"))?,
        b.series(x, y, &format!("{label} after"))?,
    ])
}

/// The figures of run `r` before and after optimisation, from the samples `(before,
/// after)` and the trajectories: actions (Figure 5-5), the eight states (5-6), power, the
/// reference of leg 1 and the sampled rewards (5-7), specific resistance, voltage and the
/// tip path (5-12).
pub(crate) fn run_figures(
    r: usize,
    (sb, sa): (&Table, &Table),
    (tb, ta): (&Table, &Table),
    (model, terrain): (&Model, &hexsim::Terrain),
    settle_s: f64,
) -> anyhow::Result<Vec<Figure>> {
    let stem = Layout::run(r);
    let mut figs = Vec::new();
    let mut actions = before_after(sb, sa, "t", "phi_l", "phi_l")?;
    actions.extend(before_after(sb, sa, "t", "phi_t", "phi_t")?);
    put(
        &mut figs,
        format!("{stem}-actions.svg"),
        format!("Run {r}: actions before and after optimisation (Figure 5-5)"),
        Figure {
            title: "Actions".into(),
            x_label: "t (s)".into(),
            y_label: "angle (rad)".into(),
            series: actions,
            legend: true,
            ..Figure::default()
        },
    )?;
    for (state, unit) in STATE_FEATURES.0.into_iter().zip(STATE_UNITS) {
        put(
            &mut figs,
            format!("{stem}-state-{state}.svg"),
            format!("Run {r}: state {state} ({unit}) at each sample before and after (Figure 5-6)"),
            Figure {
                title: state.into(),
                x_label: "t (s)".into(),
                y_label: format!("{state} ({unit})"),
                series: before_after(sb, sa, "t", state, state)?,
                legend: true,
                ..Figure::default()
            },
        )?;
    }
    let mut power = before_after(tb, ta, "t", "power", "P")?;
    let note = clip_start_transient(&mut power, settle_s).unwrap_or_default();
    put(
        &mut figs,
        format!("{stem}-power.svg"),
        format!("Run {r}: power before and after (Figure 5-7){note}"),
        Figure {
            title: "Power".into(),
            x_label: "t (s)".into(),
            y_label: "P (W)".into(),
            series: power,
            legend: true,
            ..Figure::default()
        },
    )?;
    put(
        &mut figs,
        format!("{stem}-reference.svg"),
        format!("Run {r}: reference of leg 1 before and after (Figure 5-7)"),
        Figure {
            title: "Leg 1 reference".into(),
            x_label: "t (s)".into(),
            y_label: "phi_ref (rad)".into(),
            series: before_after(tb, ta, "t", "phi_ref1", "phi_ref1")?,
            legend: true,
            ..Figure::default()
        },
    )?;
    put(
        &mut figs,
        format!("{stem}-rewards.svg"),
        format!("Run {r}: sampled rewards before and after (Figure 5-7)"),
        Figure {
            title: "Rewards".into(),
            x_label: "t (s)".into(),
            y_label: "r".into(),
            series: before_after(sb, sa, "t", "reward", "r")?,
            legend: true,
            ..Figure::default()
        },
    )?;
    figs.extend(motion_figures(r, (tb, ta), (model, terrain))?);
    Ok(figs)
}

/// The figures of a run's recorded trajectories before and after (`tb`, `ta`): specific
/// resistance, leg 1's voltage and its tip's path (Figures 5-7, 5-12e, 5-12f).
fn motion_figures(
    r: usize,
    (tb, ta): (&Table, &Table),
    (model, terrain): (&Model, &hexsim::Terrain),
) -> anyhow::Result<Vec<Figure>> {
    let stem = Layout::run(r);
    let mut figs = Vec::new();
    // specific resistance P / (m g ẋ), zoomed to [0, 20] as the thesis's plots are
    let weight = model.weight_n();
    let sr = |t: &Table, label: &str| -> anyhow::Result<Series> {
        let (p, v) = (t.col("power")?, t.col("x_dot")?);
        Ok(Series {
            color: None,
            name: label.into(),
            points: t
                .rows
                .iter()
                .map(|r| {
                    let sr = hexsim::specific_resistance(r[p], weight, r[v]);
                    (r[0], sr.clamp(0.0, 20.0))
                })
                .collect(),
        })
    };
    put(
        &mut figs,
        format!("{stem}-specific-resistance.svg"),
        format!(
            "Run {r}: specific resistance P/(m g x_dot) before and after, clipped to [0, 20] (Figure 5-7)"
        ),
        Figure {
            title: "Specific resistance".into(),
            x_label: "t (s)".into(),
            y_label: "P / (m g x_dot)".into(),
            series: vec![sr(tb, "before")?, sr(ta, "after")?],
            legend: true,
            ..Figure::default()
        },
    )?;
    put(
        &mut figs,
        format!("{stem}-voltage.svg"),
        format!("Run {r}: voltage of leg 1 before and after (Figure 5-12f)"),
        Figure {
            title: "Leg 1 voltage".into(),
            x_label: "t (s)".into(),
            y_label: "U (V)".into(),
            series: before_after(tb, ta, "t", "u1", "U")?,
            legend: true,
            ..Figure::default()
        },
    )?;
    put(
        &mut figs,
        format!("{stem}-tip-path.svg"),
        format!("Run {r}: path of leg 1's tip over the ground before and after (Figure 5-12e)"),
        Figure {
            title: "Leg 1 tip path".into(),
            x_label: "x (m)".into(),
            y_label: "z (m)".into(),
            series: tip_paths(&[("before", tb), ("after", ta)], model, terrain)?,
            legend: true,
            ..Figure::default()
        },
    )?;
    Ok(figs)
}

/// Figure 5-9 for run `run`: each state swept over its observed range after optimisation
/// (the samples `sa`), the others at their means, and the policy's actions.
pub(crate) fn influence_figures(
    config: &ExperimentConfig,
    run: &RunRecord,
    sa: &Table,
) -> anyhow::Result<Vec<Figure>> {
    let f = config.policy.features;
    if f.polynomial_order == 0 && f.fourier_order == 0 && !f.bilinear {
        // constant features: no state moves the actions, the figure would be empty
        return Ok(Vec::new());
    }
    let r = run.run;
    let stem = Layout::run(r);
    let mut figs = Vec::new();
    // Figure 5-9: each state over its observed range (after), the others at their means.
    let mut policy = config.initial_policy()?;
    policy
        .set_params(&run.policy)
        .map_err(|e| anyhow::anyhow!("run {r} in {}: {e}", Layout::RESULTS))?;
    let cols: Vec<usize> = STATE_FEATURES
        .0
        .iter()
        .map(|n| sa.col(n))
        .collect::<anyhow::Result<_>>()?;
    let mean: Vec<f64> = cols
        .iter()
        .map(|&c| sa.rows.iter().map(|row| row[c]).sum::<f64>() / sa.rows.len().max(1) as f64)
        .collect();
    for (a, action) in ["phi_l", "phi_t"].into_iter().enumerate() {
        let series: Vec<Series> = cols
            .iter()
            .enumerate()
            .map(|(i, &c)| {
                let (lo, hi) = sa
                    .rows
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), row| {
                        (l.min(row[c]), h.max(row[c]))
                    });
                Series {
                    color: None,
                    name: STATE_FEATURES.0[i].to_string(),
                    points: (0..=20)
                        .map(|k| {
                            let f = f64::from(k) / 20.0;
                            let mut s = mean.clone();
                            s[i] = lo + (hi - lo) * f;
                            (f, policy.mean(&s)[a])
                        })
                        .collect(),
                }
            })
            .collect();
        put(
            &mut figs,
            format!("{stem}-influence-{action}.svg"),
            format!(
                "Run {r}: {action} as each state sweeps its observed range, the others at their means (Figure 5-9)"
            ),
            Figure {
                title: format!("Influence of the states on {action}"),
                x_label: "fraction of the observed range".into(),
                y_label: action.into(),
                series,
                legend: true,
                ..Figure::default()
            },
        )?;
    }
    Ok(figs)
}

/// The before / after section for each run `gaitlab experiment` recorded in `episodes/`:
/// actions (Figure 5-5), the eight states (5-6), power, the reference of leg 1 and the sampled
/// rewards (5-7), the influence of each state on the actions (5-9), and the two animations.
pub(crate) fn before_after_html(
    folder: &RunFolder,
    config: &ExperimentConfig,
    results: &Results,
    png: bool,
) -> anyhow::Result<String> {
    let dir = folder.path();
    let model = Model::new(config.scenario.robot)?;
    let terrain = config.scenario.terrain.build()?;
    // the first cycle is the start transient
    let settle_s = config.task()?.gait.initial.cycle_time_s();
    let mut html = String::new();
    for run in &results.runs {
        let r = run.run;
        let file = |when, what| dir.join(Layout::episode(r, when, what));
        if !file(When::After, Recorded::Samples).exists() {
            continue;
        }
        let (sb, sa) = (
            Table::read(&file(When::Before, Recorded::Samples))?,
            Table::read(&file(When::After, Recorded::Samples))?,
        );
        let (tb, ta) = (
            Table::read(&file(When::Before, Recorded::Trajectory))?,
            Table::read(&file(When::After, Recorded::Trajectory))?,
        );
        let mut figs = run_figures(r, (&sb, &sa), (&tb, &ta), (&model, &terrain), settle_s)?;
        figs.extend(influence_figures(config, run, &sa)?);
        let every = 1;
        let animations = format!(
            "<table style=\"width:100%\"><tr><td style=\"width:50%\">{}</td><td style=\"width:50%\">{}</td></tr></table>",
            animation_html(
                &format!("anim-{r}-before"),
                "before optimisation",
                &tb,
                &model,
                &terrain,
                every
            )?,
            animation_html(
                &format!("anim-{r}-after"),
                "after optimisation",
                &ta,
                &model,
                &terrain,
                every
            )?
        );
        let figs = draw_figures(folder, &figs, png)?;
        write!(
            html,
            "<h2>Run {r}: before and after optimisation</h2><p>{why} Episodes of the deterministic policies from the nominal start: <a href=\"{before}\">before</a>, <a href=\"{after}\">after</a>.</p>\n{animations}\n{}",
            figs,
            before = Layout::episode(r, When::Before, Recorded::Trajectory),
            after = Layout::episode(r, When::After, Recorded::Trajectory),
            why = why_chosen(results, r),
        )?;
    }
    Ok(html)
}

/// Why run `r` is shown before and after (Section 5-2-2's choice).
fn why_chosen(results: &Results, r: usize) -> String {
    let best = results.summary.best_run == Some(r);
    let closest = gaittask::experiment::chosen_runs(&results.runs, &results.summary)
        .first()
        .is_some_and(|&c| c == r);
    match (closest, best) {
        (true, true) => "The run closest to the mean over runs, and the best run.".into(),
        (true, false) => {
            "The valid run whose final mean return is closest to the mean over the runs.".into()
        }
        (false, true) => "The best run: the largest improvement of its mean return.".into(),
        (false, false) => "A run recorded before and after.".into(),
    }
}
