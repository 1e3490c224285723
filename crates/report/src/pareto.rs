//! The report of a `gaitlab pareto` folder: the learned policies of every α (each run a dot,
//! the mean a large one) against the landscape's feasible constant policies (grey), in
//! velocity against steady power and against cost of transport, drawn from pareto.json.

use crate::chart::{COLORS, Cloud, Figure, draw_figures};
use crate::html::{html_escape, page};

use std::fmt::Write as _;

use plotters::style::RGBColor;

use runs::pareto::{GaitPoint, Pareto};
use runs::{Layout, RunFolder};

/// The front with `x` of each gait point on the horizontal axis.
fn front_figure(
    p: &Pareto,
    (file, caption, x_label): (&str, &str, &str),
    x: fn(&GaitPoint) -> f64,
) -> Figure {
    let mut f = Figure::new(file, caption);
    f.title = format!(
        "{}: learned gaits per alpha over the constant policies",
        p.experiment
    );
    f.x_label = x_label.into();
    f.y_label = "mean velocity (m/s)".into();
    f.legend = true;
    let dots = |v: &[GaitPoint]| v.iter().map(|g| (x(g), g.velocity)).collect();
    f.clouds.push(Cloud {
        name: "constant policies".into(),
        points: dots(&p.landscape),
        color: RGBColor(200, 200, 200),
        radius: 2,
    });
    if let Some(s) = p.start {
        f.clouds.push(Cloud {
            name: "start".into(),
            points: dots(&[s]),
            color: RGBColor(0, 0, 0),
            radius: 6,
        });
    }
    for (i, a) in p.alphas.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        f.clouds.push(Cloud {
            name: String::new(),
            points: dots(&a.points),
            color,
            radius: 3,
        });
        if let Some(m) = a.mean {
            f.clouds.push(Cloud {
                name: format!("alpha {}", a.alpha),
                points: dots(&[m]),
                color,
                radius: 8,
            });
        }
    }
    f
}

/// Draws report.html of a pareto folder.
pub(super) fn pareto_report(folder: &RunFolder, png: bool) -> anyhow::Result<()> {
    let text = std::fs::read_to_string(folder.path().join(Layout::PARETO))?;
    let p: Pareto = serde_json::from_str(&text)?;
    let figures = [
        front_figure(
            &p,
            (
                "pareto-power",
                "Mean velocity against mean power after the first cycle: each learned run a small dot, the mean per alpha a large one, the start black, the landscape's feasible constant policies grey.",
                "steady power (W)",
            ),
            |g| g.steady_power,
        ),
        front_figure(
            &p,
            (
                "pareto-cot",
                "The same against the cost of transport after the first cycle.",
                "cost of transport",
            ),
            |g| g.cost_of_transport,
        ),
    ];
    let mut rows = String::new();
    if let Some(s) = p.start {
        writeln!(
            rows,
            "<tr><td>start</td><td>{:.4}</td><td>{:.1}</td><td>{:.3}</td><td></td></tr>",
            s.velocity, s.steady_power, s.cost_of_transport
        )?;
    }
    for a in &p.alphas {
        match a.mean {
            Some(m) => writeln!(
                rows,
                "<tr><td><a href=\"alpha-{al}/report.html\">{al}</a></td><td>{:.4}</td><td>{:.1}</td><td>{:.3}</td><td>{} of {}</td></tr>",
                m.velocity,
                m.steady_power,
                m.cost_of_transport,
                a.lost,
                a.runs,
                al = a.alpha
            )?,
            None => writeln!(
                rows,
                "<tr><td>{}</td><td colspan=3>no valid run</td><td>{} of {}</td></tr>",
                a.alpha, a.lost, a.runs
            )?,
        }
    }
    let body = format!(
        "<p>Experiment <b>{}</b>: one policy learned per weight alpha of the weighted reward (velocity alpha, power 1 - alpha), each a full experiment (linked). Drawn from <a href=\"pareto.json\">pareto.json</a>.</p>\n<h2>Front</h2><table><tr><th>alpha</th><th>velocity (m/s)</th><th>steady power (W)</th><th>cost of transport</th><th>runs lost</th></tr>{rows}</table>\n<h2>Figures</h2>\n{}",
        html_escape(&p.experiment),
        draw_figures(folder, &figures, png)?
    );
    folder.write(
        Layout::REPORT,
        page(&format!("gaitlab pareto: {}", p.experiment), &body).as_bytes(),
    )?;
    Ok(())
}
