//! The report of a `gaitlab compare` folder: the learners' table and their learning curves
//! (mean ± standard deviation over the runs, one colour per learner) against learner
//! episodes and against simulated hours, and the median and the worst run's share of the
//! landscape's optimum against episodes, drawn from compare.json.

use crate::chart::{COLORS, Figure, Series, draw_figures};
use crate::html::{html_escape, page};

use std::fmt::Write as _;

use runs::compare::{Comparison, Curve};
use runs::{Layout, RunFolder};

/// The figure of every learner's `curve` (chosen by `pick`) against `x_label`.
fn curves_figure(
    c: &Comparison,
    (file, caption, x_label): (&str, &str, &str),
    pick: fn(&runs::compare::LearnerOutcome) -> &Curve,
) -> Figure {
    let mut f = Figure::new(file, caption);
    f.title = format!(
        "{}: deterministic return, mean ± std over the runs",
        c.experiment
    );
    f.x_label = x_label.into();
    f.y_label = "average reward per sample".into();
    f.legend = true;
    for (i, l) in c.learners.iter().enumerate() {
        let curve = pick(l);
        let known: Vec<(f64, f64, f64)> = curve
            .x
            .iter()
            .zip(&curve.mean_std)
            .filter_map(|(&x, v)| v.map(|(m, s)| (x, m, s)))
            .collect();
        f.series.push(Series {
            name: l.kind.clone(),
            points: known.iter().map(|&(x, m, _)| (x, m)).collect(),
            color: Some(COLORS[i % COLORS.len()]),
        });
        f.bands
            .push(known.iter().map(|&(x, m, s)| (x, m - s, m + s)).collect());
    }
    if let Some(best) = c.landscape_best_return {
        let end = f
            .series
            .iter()
            .flat_map(|s| s.points.last().map(|p| p.0))
            .fold(0.0, f64::max);
        f.series.push(Series {
            name: "landscape optimum".into(),
            points: vec![(0.0, best), (end, best)],
            color: Some(plotters::style::RGBColor(0, 0, 0)),
        });
    }
    f
}

/// The figure of every learner's median or worst run (`pick`) as a share of the landscape's
/// optimum `best` against learner episodes.
fn share_figure(
    c: &Comparison,
    best: f64,
    (file, caption, which): (&str, &str, &str),
    pick: fn(&Curve) -> &[Option<f64>],
) -> Figure {
    let mut f = Figure::new(file, caption);
    f.title = format!("{}: the {which} run's share of the optimum", c.experiment);
    f.x_label = "learner episodes".into();
    f.y_label = "share of the landscape's optimum (%)".into();
    f.legend = true;
    for (i, l) in c.learners.iter().enumerate() {
        let curve = &l.by_episodes;
        f.series.push(Series {
            name: l.kind.clone(),
            points: curve
                .x
                .iter()
                .zip(pick(curve))
                .filter_map(|(&x, v)| v.map(|v| (x, 100.0 * v / best)))
                .collect(),
            color: Some(COLORS[i % COLORS.len()]),
        });
    }
    f
}

/// The table rows, a learner each.
fn rows(c: &Comparison) -> anyhow::Result<String> {
    let mut rows = String::new();
    for l in &c.learners {
        let cells: String = l
            .cells()
            .iter()
            .take(6)
            .map(|c| format!("<td>{c}</td>"))
            .collect();
        writeln!(
            rows,
            "<tr><td><a href=\"{kind}/report.html\">{kind}</a></td>{cells}<td>{} of {}</td><td>{:.0}</td><td>{:.2}</td><td>{:.0}</td><td>{}</td></tr>",
            l.discarded + l.failed,
            l.runs,
            l.episodes_per_run,
            l.simulated_hours_per_run,
            l.wall_s,
            l.cells()[6],
            kind = html_escape(&l.kind),
        )?;
    }
    Ok(rows)
}

/// Draws report.html of a compare folder.
pub(super) fn compare_report(folder: &RunFolder, png: bool) -> anyhow::Result<()> {
    let text = std::fs::read_to_string(folder.path().join(Layout::COMPARE))?;
    let c: Comparison = serde_json::from_str(&text)?;
    let mut figures = vec![
        curves_figure(
            &c,
            (
                "compare-episodes",
                "The deterministic return after each update against the learner episodes used (the deterministic evaluations apart); the band is one standard deviation over the valid runs.",
                "learner episodes",
            ),
            |l| &l.by_episodes,
        ),
        curves_figure(
            &c,
            (
                "compare-hours",
                "The same against simulated time, the deterministic evaluations and the safeguard's trials included.",
                "simulated hours",
            ),
            |l| &l.by_hours,
        ),
    ];
    if let Some(best) = c.landscape_best_return {
        figures.push(share_figure(
            &c,
            best,
            (
                "compare-median",
                "The median run's deterministic return against the learner episodes used, as a share of the landscape's best feasible constant policy: half the runs did at least this well.",
                "median",
            ),
            |c| &c.median,
        ));
        figures.push(share_figure(
            &c,
            best,
            (
                "compare-worst",
                "The worst run's deterministic return against the learner episodes used, as a share of the landscape's optimum: every run did at least this well.",
                "worst",
            ),
            |c| &c.worst,
        ));
    }
    let settings: String = c
        .learners
        .iter()
        .map(|l| {
            format!(
                "<h3>{}</h3><pre>{}</pre>",
                html_escape(&l.kind),
                html_escape(&toml::to_string_pretty(&l.learner).unwrap_or_default())
            )
        })
        .collect();
    let body = format!(
        "<p>Experiment <b>{name}</b>: every learner ran the same runs with the same seeds, {budget} learner episodes per run. Each learner's folder (linked) is a full experiment with its own report. Drawn from <a href=\"compare.json\">compare.json</a> and <a href=\"config.toml\">config.toml</a>.{best}</p>\n<h2>Learners</h2><table><tr><th>learner</th><th>final return (mean ± std)</th><th>of the optimum</th><th>episodes to 50% (median; runs reaching it)</th><th>to 90%</th><th>to 95%</th><th>to 99%</th><th>runs lost</th><th>episodes per run</th><th>simulated h per run</th><th>wall s</th><th>the learner's own thread s (share of the runs' time)</th></tr>{rows}</table>\n<h2>Figures</h2>\n{figs}<h2>Settings</h2>{settings}",
        name = html_escape(&c.experiment),
        budget = c.budget,
        best = c.landscape_best_return.map_or(String::new(), |b| format!(
            " The landscape's best feasible constant policy returns {b:.4}."
        )),
        rows = rows(&c)?,
        figs = draw_figures(folder, &figures, png)?,
    );
    folder.write(
        Layout::REPORT,
        page(&format!("gaitlab compare: {}", c.experiment), &body).as_bytes(),
    )?;
    Ok(())
}
