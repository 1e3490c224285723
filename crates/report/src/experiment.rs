//! The report of an experiment (`gaitlab experiment`): mean and spread of the returns per
//! update (thesis Figure 5-3), every run's returns (Figure 5-4), the landscape with the runs'
//! paths, and the summary next to the thesis's figures.

use std::fmt::Write as _;

use anyhow::Context;
use gaittask::experiment::{ExperimentConfig, Results, RunRecord, RunStatus, STATE_FEATURES};
use plotters::style::{BLACK, RGBColor};
use runs::{Layout, RunFolder};

use crate::chart::{Figure, Series, draw_figures};
use crate::chosen::before_after_html;
use crate::html::{ERRORS_HTML, figures_html, html_escape, page};
use crate::landscape;

/// A run's colour by its final mean return against the mean ± standard deviation over runs.
pub(crate) fn outcome_color(run: &RunRecord, mean: Option<f64>, std: Option<f64>) -> RGBColor {
    let last = run.updates.last().map(|u| u.mean_return);
    match (last, mean, std) {
        (Some(x), Some(m), Some(s)) if x > m + s => RGBColor(44, 160, 44),
        (Some(x), Some(m), Some(s)) if x < m - s => RGBColor(214, 39, 40),
        _ => BLACK,
    }
}

/// The runs that ended valid.
fn valid_runs(results: &Results) -> impl Iterator<Item = &RunRecord> {
    results
        .runs
        .iter()
        .filter(|r| matches!(r.status, RunStatus::Valid))
}

/// Draws the report of a `gaitlab experiment` folder.
/// The figures of an experiment: its returns (Figures 5-3, 5-4) and the best runs'
/// parameters (Figure 5-8), with the list of the features' names.
pub(crate) fn experiment_figures(
    results: &Results,
    config: &ExperimentConfig,
) -> anyhow::Result<(Vec<Figure>, String)> {
    let s = &results.summary;
    let (mean, std) = (&s.mean_return, &s.std_return);
    let mut figures = Vec::new();
    let bars: Vec<(f64, f64, f64, f64)> = mean
        .iter()
        .zip(std)
        .enumerate()
        .map(|(u, (m, d))| ((u + 1) as f64, m - d, *m, m + d))
        .collect();
    let svg = Figure {
        title: "Mean and standard deviation of the returns (valid runs)".into(),
        x_label: "parameter update".into(),
        y_label: "average return".into(),
        series: vec![Series {
            color: None,
            name: "mean".into(),
            points: bars.iter().map(|b| (b.0, b.2)).collect(),
        }],
        bars: bars.clone(),
        legend: true,
        ..Figure::new(
            "returns",
            "Mean and standard deviation of the return after each update over the valid runs (thesis Figure 5-3)",
        )
    };
    figures.push(svg);
    let series: Vec<Series> = valid_runs(results)
        .map(|r| Series {
            // Figure 5-4's colours: the final return above μ + σ green, below μ − σ red.
            color: Some(outcome_color(r, mean.last().copied(), std.last().copied())),
            name: format!("run {}", r.run),
            points: r
                .updates
                .iter()
                .map(|u| ((u.update + 1) as f64, u.mean_return))
                .collect(),
        })
        .collect();
    let caption = "Mean episode return of every valid run after each update; green: final return above the mean plus one standard deviation, red: below the mean minus one, black: within (thesis Figure 5-4)";
    figures.push(Figure {
        title: "Returns of every valid run".into(),
        x_label: "parameter update".into(),
        y_label: "average return".into(),
        series,
        legend: false,
        ..Figure::new("runs", caption)
    });
    let names = parameter_figures(results, config, &mut figures)?;
    Ok((figures, names))
}

/// The best run's policy weights by feature (thesis Figure 5-8b) and every run's above the
/// mean plus one standard deviation (5-8a), pushed onto `figures`; the features' names as
/// the page lists them.
fn parameter_figures(
    results: &Results,
    config: &ExperimentConfig,
    figures: &mut Vec<Figure>,
) -> anyhow::Result<String> {
    let s = &results.summary;
    let (mean, std) = (&s.mean_return, &s.std_return);
    let mut names = String::new();
    if let Some(best) = s
        .best_run
        .and_then(|b| results.runs.iter().find(|r| r.run == b))
        && let Some(last) = best.updates.last()
    {
        let w = &last.weights;
        let half = w.len() / 2;
        let points = |from: usize| (0..half).map(|k| ((k + 1) as f64, w[from + k])).collect();
        let caption = "Policy weights of the best run by feature (thesis Figure 5-8b); the numbers are listed below";
        figures.push(Figure {
            title: "Policy parameters of the best run after the last update".into(),
            x_label: "feature number".into(),
            y_label: "weight".into(),
            series: vec![
                Series {
                    color: None,
                    name: "phi_l".into(),
                    points: points(0),
                },
                Series {
                    color: None,
                    name: "phi_t".into(),
                    points: points(half),
                },
            ],
            legend: true,
            ..Figure::new("parameters", caption)
        });
        // Figure 5-8a: every run whose final return is above the mean plus one standard deviation
        let top: Vec<Series> = valid_runs(results)
            .filter(|r| {
                outcome_color(r, mean.last().copied(), std.last().copied()) == RGBColor(44, 160, 44)
            })
            .filter_map(|r| {
                let w = &r.updates.last()?.weights;
                Some(Series {
                    color: None,
                    name: format!("run {}", r.run),
                    points: w
                        .iter()
                        .enumerate()
                        .map(|(k, v)| ((k + 1) as f64, *v))
                        .collect(),
                })
            })
            .collect();
        if !top.is_empty() {
            let caption = "Final policy weights of every run whose final return is above the mean plus one standard deviation (thesis Figure 5-8a)";
            figures.push(Figure {
                title: "Policy parameters of the runs above the mean plus one standard deviation"
                    .into(),
                x_label: "parameter number (phi_l's features, then phi_t's)".into(),
                y_label: "weight".into(),
                series: top,
                legend: true,
                ..Figure::new("parameters-top", caption)
            });
        }
        let feature_names =
            enac::FeatureMap::new(config.policy.features, &STATE_FEATURES.0, &STATE_FEATURES.1);
        for (k, n) in feature_names.names().iter().enumerate() {
            write!(names, "{}: {}; ", k + 1, html_escape(n))?;
        }
    }
    Ok(names)
}

/// The landscape of constant policies with the valid runs' paths over it, if the folder
/// has one (else nothing).
pub(crate) fn landscape_html(
    folder: &RunFolder,
    results: &Results,
    config: &ExperimentConfig,
    png: bool,
) -> anyhow::Result<String> {
    let dir = folder.path();
    let mut landscape_figure: Option<(String, String)> = None;
    if dir.join(Layout::LANDSCAPE).exists() {
        let land = gaittask::landscape::Landscape::load(&dir.join(Layout::LANDSCAPE))?;
        let paths: Vec<landscape::Path> = valid_runs(results)
            .map(|r| {
                let mut points = vec![(config.policy.initial.phi_l, config.policy.initial.phi_t)];
                // the constant feature of each action comes first in its weights
                points.extend(r.updates.iter().map(|u| {
                    let w = &u.weights;
                    (w[0], w[w.len() / 2])
                }));
                landscape::Path {
                    label: format!("run {}", r.run),
                    points,
                }
            })
            .collect();
        let shown = &paths[..paths.len().min(6)];
        let name = landscape::save(folder, &land, &landscape::MEASURES[0], shown, png)?;
        let caption = format!(
            "{} ({} of the {} valid runs drawn)",
            landscape::caption(&landscape::MEASURES[0]),
            shown.len(),
            paths.len()
        );
        landscape_figure = Some((name, caption));
    }
    Ok(landscape_figure.map_or(String::new(), |(name, caption)| {
        figures_html(&[(name.as_str(), caption.as_str())])
    }))
}

/// The rows of the summary table: gaitlab's figures, the thesis's, their difference
/// ([`gaittask::thesis::rows`], the table the printed summary follows too).
pub(crate) fn summary_rows(results: &Results) -> anyhow::Result<String> {
    let mut rows = String::new();
    for row in gaittask::thesis::rows(&results.summary, &results.thesis) {
        writeln!(
            rows,
            "<tr><th>{}</th><td>{}</td><td>{}</td><td>{}</td></tr>",
            row.label,
            row.shown.format(row.ours),
            row.shown.format(row.thesis),
            row.difference()
        )?;
    }
    Ok(rows)
}

/// Draws the report of a `gaitlab experiment` folder.
pub(crate) fn experiment_report(folder: &RunFolder, png: bool) -> anyhow::Result<()> {
    let dir = folder.path();
    let config = ExperimentConfig::load(&dir.join(Layout::CONFIG))?;
    let path = dir.join(Layout::RESULTS);
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let results: Results =
        serde_json::from_str(&text).with_context(|| format!("in {}", path.display()))?;
    let (figures, names) = experiment_figures(&results, &config)?;
    let landscape_html = landscape_html(folder, &results, &config, png)?;
    let rows = summary_rows(&results)?;
    let warning = gaittask::thesis::scale_warning(&results.summary, &results.thesis)
        .map_or(String::new(), |w| {
            format!("<p><b>Note:</b> {}.</p>", html_escape(&w))
        });
    let before_after = before_after_html(folder, &config, &results, png)?;
    let rejected = rejected_steps_html(&results.runs)?;
    let body = format!(
        "{ERRORS_HTML}<p>Experiment <b>{name}</b>: {runs} runs of {updates} updates. Drawn from the files beside this page: <a href=\"results.json\">results.json</a>, <a href=\"returns.csv\">returns.csv</a>, <a href=\"summary.csv\">summary.csv</a>, <a href=\"config.toml\">config.toml</a>, <a href=\"meta.json\">meta.json</a>.</p>\n<h2>Summary next to the thesis</h2>{warning}<table><tr><th></th><th>gaitlab</th><th>thesis</th><th>difference</th></tr>{rows}</table>\n<h2>Figures</h2>\n{landscape_html}{figs}<p>Features: {names}</p>\n{rejected}{before_after}<h2>Settings</h2><pre>{cfg}</pre>",
        name = html_escape(&config.experiment.name),
        runs = config.experiment.runs,
        updates = config.experiment.updates,
        figs = draw_figures(folder, &figures, png)?,
        cfg = html_escape(&toml::to_string_pretty(&config)?),
    );
    folder.write(
        Layout::REPORT,
        page(&format!("gaitlab: {}", config.experiment.name), &body).as_bytes(),
    )?;
    Ok(())
}

/// The steps the safeguard rejected, a row per update that had any (empty without any).
pub(crate) fn rejected_steps_html(runs: &[RunRecord]) -> anyhow::Result<String> {
    let mut rows = String::new();
    for r in runs {
        for (u, l) in r.learner.iter().enumerate() {
            for x in l.rejected() {
                writeln!(
                    rows,
                    "<tr><td>{}</td><td>{}</td><td>{:.3}</td><td>{}</td></tr>",
                    r.run,
                    u + 1,
                    x.step_size,
                    html_escape(&x.reason)
                )?;
            }
        }
    }
    if rows.is_empty() {
        return Ok(String::new());
    }
    Ok(format!(
        "<h2>Steps the safeguard rejected</h2><p>Each was halved and tried again (the update is undone after the last halving); the step size multiplies the learner's gradient.</p><table><tr><th>run</th><th>update</th><th>step size</th><th>why</th></tr>{rows}</table>\n"
    ))
}
