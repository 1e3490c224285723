//! Reports: figures (SVG) and a self-contained `report.html` drawn from the files a run
//! folder holds, never from live state, so that `gaitlab report DIR` can redraw them at any
//! time (docs/architecture.md).
//!
//! - A `gaitlab simulate --out` folder: the body states, velocity, power, the reference and
//!   actual angle of leg 1 (Figure 4-6), its voltage (Figure 5-12f), the path of its tip over
//!   the ground (Figure 5-12e), and an animation of the robot (play, pause, scrub).
//! - A `gaitlab experiment` folder: mean and standard deviation of the returns per update
//!   (Figure 5-3), every run's returns (Figure 5-4), the best run's policy parameters labelled
//!   by feature (Figure 5-8), and the summary next to the thesis's figures.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, bail};
use hexsim::LegKinematics;
use hexsim::{Model, N_LEGS, Vec9};
use plotters::prelude::*;

use crate::output::{Layout, RunFolder};
use gait::ReferenceKind;
use gaittask::EpisodeSummary;
use gaittask::config::SimulateConfig;
use gaittask::episode::Q_COLUMNS;
use gaittask::experiment::{ExperimentConfig, Results, RunRecord, RunStatus, STATE_FEATURES};
use gaittask::task::STATE_UNITS;

mod compare;
pub mod landscape;
mod pareto;

/// One line of a chart; without a colour it takes the next of the palette.
struct Series {
    name: String,
    points: Vec<(f64, f64)>,
    color: Option<RGBColor>,
}

const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(127, 127, 127),
    RGBColor(227, 119, 194),
    RGBColor(140, 86, 75),
];

fn range(points: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = points.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        if v.is_finite() {
            (l.min(v), h.max(v))
        } else {
            (l, h)
        }
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-9);
    (lo - pad, hi + pad)
}

/// A figure of a report: the file it is saved as (without `.svg`), its caption, and its
/// line chart: title, axis labels, lines, error bars `(x, low, mid, high)`, and whether a
/// legend tells the lines apart.
#[derive(Default)]
struct Figure {
    file: String,
    caption: String,
    title: String,
    x_label: String,
    y_label: String,
    series: Vec<Series>,
    bars: Vec<(f64, f64, f64, f64)>,
    /// Shaded bands `(x, low, high)` behind the lines, each in the colour of the line of
    /// the same index (a mean ± standard deviation).
    bands: Vec<Vec<(f64, f64, f64)>>,
    /// Points drawn as dots, each cloud with its name (none: not in the legend), colour and
    /// dot radius (px).
    clouds: Vec<Cloud>,
    /// Filled rectangles `(x0, y0, x1, y1)` in groups, each with its name (in the legend) and
    /// colour: a gait diagram's bars.
    blocks: Vec<Blocks>,
    legend: bool,
}

/// Rectangles of one kind in a chart.
struct Blocks {
    name: String,
    rects: Vec<(f64, f64, f64, f64)>,
    color: RGBColor,
}

/// Dots of a scatter plot.
struct Cloud {
    name: String,
    points: Vec<(f64, f64)>,
    color: RGBColor,
    radius: u32,
}

impl Figure {
    /// An empty chart to be saved as `file` with `caption`.
    fn new(file: &str, caption: &str) -> Self {
        Self::default().named(file, caption)
    }

    /// The same chart saved as `file` with `caption`.
    fn named(self, file: &str, caption: &str) -> Self {
        Self {
            file: file.trim_end_matches(".svg").into(),
            caption: caption.into(),
            ..self
        }
    }
}

/// DejaVu Sans (its licence is `assets/DejaVuSans-LICENSE.txt`), embedded so that text is laid
/// out and rasterized without system fonts.
static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

fn register_font() -> anyhow::Result<()> {
    static REGISTERED: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok()
    });
    anyhow::ensure!(ok, "the embedded font could not be loaded");
    Ok(())
}

const CHART_SIZE: (u32, u32) = (1000, 520);
/// A line of at most this many points has each point marked.
const MARKED_POINTS: usize = 60;

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    c: &Figure,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let xs = range(
        c.series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0))
            .chain(c.clouds.iter().flat_map(|d| d.points.iter().map(|p| p.0)))
            .chain(
                c.blocks
                    .iter()
                    .flat_map(|b| b.rects.iter().flat_map(|r| [r.0, r.2])),
            ),
    );
    let ys = range(
        c.series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.1))
            .chain(c.bars.iter().flat_map(|b| [b.1, b.3]))
            .chain(c.bands.iter().flatten().flat_map(|b| [b.1, b.2]))
            .chain(c.clouds.iter().flat_map(|d| d.points.iter().map(|p| p.1)))
            .chain(
                c.blocks
                    .iter()
                    .flat_map(|b| b.rects.iter().flat_map(|r| [r.1, r.3])),
            ),
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(&c.title, ("sans-serif", 26))
        .margin(14)
        .x_label_area_size(52)
        .y_label_area_size(86)
        .build_cartesian_2d(xs.0..xs.1, ys.0..ys.1)?;
    // an axis of whole numbers (updates, features) is labelled in whole numbers only
    let whole_x = c
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .all(|x| x.fract() == 0.0);
    let x_label = |x: &f64| {
        if !whole_x {
            format!("{x}")
        } else if (x - x.round()).abs() < 1e-9 {
            format!("{x:.0}")
        } else {
            String::new()
        }
    };
    chart
        .configure_mesh()
        .x_desc(&c.x_label)
        .y_desc(&c.y_label)
        .x_label_formatter(&x_label)
        .label_style(("sans-serif", 17))
        .axis_desc_style(("sans-serif", 19))
        .draw()?;
    for (i, band) in c.bands.iter().enumerate() {
        let color = c
            .series
            .get(i)
            .and_then(|s| s.color)
            .unwrap_or(COLORS[i % COLORS.len()]);
        let outline: Vec<(f64, f64)> = band
            .iter()
            .map(|b| (b.0, b.2))
            .chain(band.iter().rev().map(|b| (b.0, b.1)))
            .collect();
        chart.draw_series(std::iter::once(Polygon::new(
            outline,
            color.mix(0.18).filled(),
        )))?;
    }
    for b in &c.blocks {
        let style = b.color.filled();
        chart
            .draw_series(
                b.rects
                    .iter()
                    .map(|&(x0, y0, x1, y1)| Rectangle::new([(x0, y0), (x1, y1)], style)),
            )?
            .label(b.name.clone())
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], style));
    }
    for d in &c.clouds {
        let style = d.color.filled();
        let radius = d.radius as i32;
        let drawn = chart.draw_series(d.points.iter().map(|&p| Circle::new(p, d.radius, style)))?;
        if !d.name.is_empty() {
            drawn
                .label(d.name.clone())
                .legend(move |(x, y)| Circle::new((x + 10, y), radius, style));
        }
    }
    // two lines (before / after) that would hide each other: the first wide and pale below
    let pair = c.series.len() == 2 && c.bands.is_empty();
    for (i, s) in c.series.iter().enumerate() {
        let color = s.color.unwrap_or(COLORS[i % COLORS.len()]);
        let style = if pair && i == 0 {
            color.mix(0.55).stroke_width(5)
        } else {
            color.stroke_width(2)
        };
        chart
            .draw_series(LineSeries::new(s.points.iter().copied(), style))?
            .label(s.name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        // a few samples (a policy's actions, rewards): each one marked
        if s.points.len() <= MARKED_POINTS {
            chart.draw_series(s.points.iter().map(|&p| Circle::new(p, 4, color.filled())))?;
        }
    }
    if !c.bars.is_empty() {
        chart.draw_series(
            c.bars
                .iter()
                .map(|&(x, lo, mid, hi)| ErrorBar::new_vertical(x, lo, mid, hi, BLACK.filled(), 8)),
        )?;
    }
    let named =
        c.series.len() + c.clouds.iter().filter(|d| !d.name.is_empty()).count() + c.blocks.len();
    if c.legend && named > 1 && named <= 8 {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

/// Draws every figure into the folder (`file.svg` and, with `png`, `file.png`) and returns
/// the HTML that shows them with their captions: the one place a report's figures are drawn.
fn draw_figures(folder: &RunFolder, figures: &[Figure], png: bool) -> anyhow::Result<String> {
    register_font()?;
    let mut html = String::new();
    for f in figures {
        let mut svg = String::new();
        draw(
            SVGBackend::with_string(&mut svg, CHART_SIZE).into_drawing_area(),
            f,
        )?;
        folder.write(&format!("{}.svg", f.file), svg.as_bytes())?;
        if png {
            let tmp = folder.path().join(format!("{}.png.tmp.png", f.file));
            draw(BitMapBackend::new(&tmp, CHART_SIZE).into_drawing_area(), f)?;
            std::fs::rename(&tmp, folder.path().join(format!("{}.png", f.file)))?;
        }
        html.push_str(&figures_html(&[(&format!("{}.svg", f.file), &f.caption)]));
    }
    Ok(html)
}

/// The paths of leg 1's tip (x, z) over trajectory tables, one series each under its label,
/// and the ground under them (Figure 5-12e).
fn tip_paths(
    tables: &[(&str, &Table)],
    model: &Model,
    terrain: &hexsim::Terrain,
) -> anyhow::Result<Vec<Series>> {
    let mut series = Vec::new();
    for (label, t) in tables {
        let q_cols: Vec<usize> = Q_COLUMNS
            .iter()
            .map(|c| t.col(c))
            .collect::<anyhow::Result<_>>()?;
        let points = t
            .rows
            .iter()
            .map(|r| {
                let q = Vec9::from_fn(|k, _| r[q_cols[k]]);
                let k = LegKinematics::new(model, &q, &Vec9::zeros(), 0);
                (k.tip.x, k.tip.y)
            })
            .collect();
        series.push(Series {
            color: None,
            name: label.to_string(),
            points,
        });
    }
    let (x0, x1) = range(series.iter().flat_map(|s| s.points.iter().map(|p| p.0)));
    let ground = (0..=200)
        .map(|i| x0 + (x1 - x0) * f64::from(i) / 200.0)
        .map(|x| (x, terrain.height(x)))
        .collect();
    series.push(Series {
        color: Some(RGBColor(139, 107, 61)),
        name: "ground".into(),
        points: ground,
    });
    Ok(series)
}

/// A run's colour by its final mean return against the mean ± standard deviation over runs.
fn outcome_color(run: &RunRecord, mean: Option<f64>, std: Option<f64>) -> RGBColor {
    let last = run.updates.last().map(|u| u.mean_return);
    match (last, mean, std) {
        (Some(x), Some(m), Some(s)) if x > m + s => RGBColor(44, 160, 44),
        (Some(x), Some(m), Some(s)) if x < m - s => RGBColor(214, 39, 40),
        _ => BLACK,
    }
}

/// How a figure of the summary table is written.
#[derive(Clone, Copy)]
enum Shown {
    /// A whole number (runs, episodes).
    Count,
    /// A value to four decimals (returns, velocities).
    Number,
    /// A change, as a signed percentage (improvements).
    Percent,
    /// A share, as a percentage.
    Share,
}

impl Shown {
    fn format(self, value: Option<f64>) -> String {
        match (self, value) {
            (_, None) => "-".into(),
            (Self::Count, Some(x)) => format!("{x:.0}"),
            (Self::Number, Some(x)) => format!("{x:.4}"),
            (Self::Percent, Some(x)) => format!("{:+.1}%", 100.0 * x),
            (Self::Share, Some(x)) => format!("{:.1}%", 100.0 * x),
        }
    }
}

/// Columns of a CSV file by header name.
struct Table {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Table {
    fn read(path: &Path) -> anyhow::Result<Self> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .context("empty CSV")?
            .split(',')
            .map(str::to_string)
            .collect();
        let rows = lines
            .enumerate()
            .map(|(n, l)| {
                l.split(',')
                    .map(|f| {
                        // an empty field is a value that is not there
                        if f.is_empty() {
                            return Ok(f64::NAN);
                        }
                        f.parse::<f64>()
                            .with_context(|| format!("{} line {}: {f:?}", path.display(), n + 2))
                    })
                    .collect::<anyhow::Result<Vec<f64>>>()
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        Ok(Self { header, rows })
    }

    fn col(&self, name: &str) -> anyhow::Result<usize> {
        self.header
            .iter()
            .position(|h| h == name)
            .with_context(|| format!("the table has no column {name}"))
    }

    fn series(&self, x: &str, y: &str, label: &str) -> anyhow::Result<Series> {
        let (i, j) = (self.col(x)?, self.col(y)?);
        Ok(Series {
            color: None,
            name: label.to_string(),
            points: self.rows.iter().map(|r| (r[i], r[j])).collect(),
        })
    }
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The robot player every report page carries (`gaitlabPlayer`).
const PLAYER_JS: &str = include_str!("player.js");

fn page(title: &str, body: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{t}</title>\n<style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}}table{{border-collapse:collapse}}td,th{{border:1px solid #bbb;padding:3px 8px;text-align:right}}th{{background:#eee}}img{{width:100%}}pre{{background:#f6f6f6;padding:8px;overflow:auto;max-height:300px}}</style>\n<script>{PLAYER_JS}</script></head>\n<body><h1>{t}</h1>\n{body}\n</body></html>\n",
        t = html_escape(title)
    )
}

fn figures_html(figures: &[(&str, &str)]) -> String {
    figures
        .iter()
        .map(|(file, caption)| {
            format!(
                "<figure><img src=\"{file}\" alt=\"{c}\"><figcaption>{c}</figcaption></figure>\n",
                c = html_escape(caption)
            )
        })
        .collect()
}

/// The figures of an episode's trajectory `t`: body, velocity, power, leg 1's tracking,
/// voltage and tip path.
fn episode_figures(
    t: &Table,
    model: &Model,
    terrain: &hexsim::Terrain,
) -> anyhow::Result<Vec<Figure>> {
    let mut figures = Vec::new();
    let mut put = |file: &str, caption: &str, figure: Figure| -> anyhow::Result<()> {
        figures.push(figure.named(file, caption));
        Ok(())
    };
    put(
        "body.svg",
        "Body height z (m) and pitch beta (rad) over time",
        Figure {
            title: "Body".into(),
            x_label: "t (s)".into(),
            y_label: "z (m), beta (rad)".into(),
            series: vec![
                t.series("t", "z", "z (m)")?,
                t.series("t", "beta", "beta (rad)")?,
            ],
            legend: true,
            ..Figure::default()
        },
    )?;
    put(
        "velocity.svg",
        "Forward velocity x_dot (m/s)",
        Figure {
            title: "Forward velocity".into(),
            x_label: "t (s)".into(),
            y_label: "x_dot (m/s)".into(),
            series: vec![t.series("t", "x_dot", "x_dot")?],
            legend: true,
            ..Figure::default()
        },
    )?;
    put(
        "power.svg",
        "Electrical power: electronics and six motors (W)",
        Figure {
            title: "Power".into(),
            x_label: "t (s)".into(),
            y_label: "P (W)".into(),
            series: vec![t.series("t", "power", "P")?],
            legend: true,
            ..Figure::default()
        },
    )?;
    put(
        "tracking.svg",
        "Leg 1: reference and actual angle (rad), cf. thesis Figure 4-6. From Table 5-3's start (episode.start = \"rest\") legs 1, 4 and 5 stall against the other tripod and slip a whole turn (2π) in the first 0.5 s; the PD's sin term then tracks one turn behind, which is the same angle on the circle (docs/simulator.md, \"The start transient\"; episode.start = \"on_reference\" has no slip)",
        Figure {
            title: "Leg 1 angle".into(),
            x_label: "t (s)".into(),
            y_label: "phi (rad)".into(),
            series: vec![
                t.series("t", "phi_ref1", "reference")?,
                t.series("t", "phi1", "actual")?,
            ],
            legend: true,
            ..Figure::default()
        },
    )?;
    put(
        "voltage.svg",
        "Leg 1 motor voltage (V), cf. thesis Figure 5-12f",
        Figure {
            title: "Leg 1 voltage".into(),
            x_label: "t (s)".into(),
            y_label: "U (V)".into(),
            series: vec![t.series("t", "u1", "U")?],
            legend: true,
            ..Figure::default()
        },
    )?;
    // Leg 1's tip path over the ground (Figure 5-12e).
    put(
        "tip-path.svg",
        "Path of leg 1's tip (x against z) and the ground, cf. thesis Figure 5-12e",
        Figure {
            title: "Leg 1 tip path".into(),
            x_label: "x (m)".into(),
            y_label: "z (m)".into(),
            series: tip_paths(&[("tip", t)], model, terrain)?,
            legend: true,
            ..Figure::default()
        },
    )?;

    Ok(figures)
}

/// The gait diagram of `events.csv` (`gaittask::episode::event_table`): per leg, the
/// flights of the open-loop plan (a thin bar above), the flights as the schedule commanded
/// them (with feedback, later than planned), and the time its tip was in fact off the ground.
fn gait_diagram(events: &Table) -> anyhow::Result<Figure> {
    let col = |name| events.col(name);
    let (leg, lo, td) = (col("leg")?, col("liftoff_s")?, col("touchdown_s")?);
    let (plo, ptd) = (col("planned_liftoff_s")?, col("planned_touchdown_s")?);
    let (alo, atd) = (col("actual_liftoff_s")?, col("actual_touchdown_s")?);
    let mut planned = Vec::new();
    let mut scheduled = Vec::new();
    let mut in_air = Vec::new();
    for r in &events.rows {
        let y = r[leg];
        planned.push((r[plo], y + 0.28, r[ptd], y + 0.4));
        scheduled.push((r[lo], y - 0.3, r[td], y + 0.22));
        if r[alo].is_finite() && r[atd].is_finite() {
            in_air.push((r[alo], y - 0.15, r[atd], y + 0.07));
        }
    }
    Ok(Figure {
        title: "Gait diagram".into(),
        x_label: "t (s)".into(),
        y_label: "leg".into(),
        blocks: vec![
            Blocks {
                name: "planned flight (open loop)".into(),
                rects: planned,
                color: COLORS[5],
            },
            Blocks {
                name: "scheduled flight".into(),
                rects: scheduled,
                color: RGBColor(190, 210, 235),
            },
            Blocks {
                name: "tip off the ground".into(),
                rects: in_air,
                color: COLORS[0],
            },
        ],
        legend: true,
        ..Figure::default()
    })
}

/// Leg 1's reference under each generator for the episode's policy changes.
fn reference_figure(config: &SimulateConfig) -> anyhow::Result<Figure> {
    let mut series = Vec::new();
    for kind in [
        ReferenceKind::Linear,
        ReferenceKind::Latched,
        ReferenceKind::Monotone,
    ] {
        series.push(Series {
            name: format!("{kind:?}").to_lowercase(),
            points: gaittask::episode::reference_path(config, kind, 0, 0.002)?,
            color: None,
        });
    }
    let times: Vec<String> = config
        .policy_changes
        .iter()
        .map(|c| format!("{}", c.at_s))
        .collect();
    Ok(Figure {
        title: "Leg 1 reference by generator".into(),
        x_label: "t (s)".into(),
        y_label: "phi_ref (rad)".into(),
        series,
        legend: true,
        ..Figure::default()
    }
    .named(
        "references.svg",
        &format!(
            "Leg 1's reference angle for the same policy changes (at {} s) from each generator ([reference] kind), on the open-loop schedule: linear moves both ends of the current phase (a step), latched only its end, monotone re-plans the rest of the phase from the current angle and rate (no step, never backwards); this episode ran with {:?}",
            times.join(", "),
            config.scenario.reference.kind
        ),
    ))
}

/// The rows of an episode's summary table, with units.
fn episode_summary_rows(summary: &EpisodeSummary) -> anyhow::Result<String> {
    let m = &summary.measures;
    let opt = |v: Option<f64>, unit: &str| v.map_or("-".into(), |x| format!("{x:.3}{unit}"));
    let body_contact = match m.body_contact_spans_s.first() {
        None => format!("no (least clearance {:.1} mm)", 1e3 * m.min_body_clearance),
        Some([t, _]) => format!("yes, {} times, first at {t:.3} s", m.body_contacts),
    };
    let lines = [
        ("mean velocity", format!("{:.4} m/s", m.mean_velocity)),
        (
            "mean power",
            format!(
                "{:.1} W over the episode, {} after the first cycle",
                m.mean_power,
                opt(m.steady_power, " W")
            ),
        ),
        (
            "cost of transport (after the first cycle)",
            opt(m.cost_of_transport, ""),
        ),
        (
            "specific resistance (the thesis's time average; thesis 3.63)",
            opt(m.specific_resistance, ""),
        ),
        (
            "peak power after the first cycle",
            format!(
                "{:.1} W; a motor's within 50 ms of its touchdown {:.1} W",
                m.peak_power, summary.touchdown_peak_power_w
            ),
        ),
        (
            "largest tracking error after the first cycle",
            format!("{:.3} rad", m.settled_max_tracking_error),
        ),
        ("body touched the ground", body_contact),
        (
            "integrator steps",
            format!("{} ({} attempts)", m.steps, m.substeps),
        ),
        (
            "wall time",
            format!(
                "{:.1} ms ({:.0}× real time)",
                1e3 * summary.wall_time_s,
                summary.real_time_factor
            ),
        ),
    ];
    let mut rows = String::new();
    for (label, value) in lines {
        writeln!(
            rows,
            "<tr><th>{label}</th><td>{}</td></tr>",
            html_escape(&value)
        )?;
    }
    Ok(rows)
}

/// Draws the report of a `gaitlab simulate --out` folder.
fn simulate_report(folder: &RunFolder, png: bool) -> anyhow::Result<()> {
    let dir = folder.path();
    let config = SimulateConfig::load(&dir.join(Layout::CONFIG))?;
    let summary: EpisodeSummary =
        serde_json::from_str(&std::fs::read_to_string(dir.join(Layout::SUMMARY_JSON))?)
            .context(Layout::SUMMARY_JSON)?;
    let t = Table::read(&dir.join(Layout::TRAJECTORY))?;
    let model = Model::new(config.scenario.robot)?;
    let terrain = config.scenario.terrain.build()?;
    let mut figures = episode_figures(&t, &model, &terrain)?;
    // folders written before events.csv existed have none
    let events = dir.join(Layout::EVENTS);
    if events.exists() {
        figures.push(gait_diagram(&Table::read(&events)?)?.named(
            "gait.svg",
            "Gait diagram (events.csv): each leg's flights as the open-loop plan had them (grey, above), as the schedule commanded them (pale blue; with [gait] feedback, later than planned by the late touchdowns it waited for) and the time its tip was in fact off the ground (dark, from contact)",
        ));
    }
    if !config.policy_changes.is_empty() {
        figures.push(reference_figure(&config)?);
    }
    let every = ((0.02 / config.scenario.episode.record_interval_s).round() as usize).max(1);
    let animation = animation_html("anim", "", &t, &model, &terrain, every)?;
    let rows = episode_summary_rows(&summary)?;
    let body = format!(
        "{ERRORS_HTML}<p>One episode of <code>gaitlab simulate</code>. Drawn from the files beside this page: <a href=\"trajectory.csv\">trajectory.csv</a>, <a href=\"events.csv\">events.csv</a>, <a href=\"summary.json\">summary.json</a>, <a href=\"config.toml\">config.toml</a>, <a href=\"meta.json\">meta.json</a>.</p>\n<h2>Summary</h2><table>{rows}</table>\n<h2>Animation</h2>\n{anim}\n<h2>Figures</h2>\n{figs}<h2>Settings</h2><pre>{cfg}</pre>",
        anim = animation,
        figs = draw_figures(folder, &figures, png)?,
        cfg = html_escape(&toml::to_string_pretty(&config)?),
    );
    folder.write(
        Layout::REPORT,
        page("gaitlab: one episode", &body).as_bytes(),
    )?;
    Ok(())
}

/// A canvas animation of the robot (element ids prefixed `id`) with play, pause and a scrub
/// bar, from a trajectory table, a frame every `every` rows; no network, no library.
fn animation_html(
    id: &str,
    title: &str,
    t: &Table,
    model: &Model,
    terrain: &hexsim::Terrain,
    every: usize,
) -> anyhow::Result<String> {
    let q_cols: Vec<usize> = Q_COLUMNS
        .iter()
        .map(|c| t.col(c))
        .collect::<anyhow::Result<_>>()?;
    let contact_cols: Vec<usize> = (1..=N_LEGS)
        .map(|i| t.col(&format!("contact{i}")))
        .collect::<anyhow::Result<_>>()?;
    let vel = t.col("x_dot")?;
    let force_cols: Vec<usize> = (1..=N_LEGS)
        .map(|i| t.col(&format!("fx{i}")))
        .chain((1..=N_LEGS).map(|i| t.col(&format!("fz{i}"))))
        .collect::<anyhow::Result<_>>()?;
    let mut frames = Vec::new();
    for r in t.rows.iter().step_by(every) {
        let q: Vec<String> = q_cols.iter().map(|&c| format!("{:.5}", r[c])).collect();
        let c: Vec<String> = contact_cols
            .iter()
            .map(|&k| format!("{}", r[k] as u8))
            .collect();
        let f: Vec<String> = force_cols.iter().map(|&k| format!("{:.1}", r[k])).collect();
        frames.push(format!(
            "[{:.3},[{}],[{}],{:.4},[{}]]",
            r[0],
            q.join(","),
            c.join(","),
            r[vel],
            f.join(",")
        ));
    }
    let p = model.params();
    let hinges: Vec<String> = p
        .legs
        .hinge_offsets_m
        .iter()
        .map(|h| h.to_string())
        .collect();
    let (gx0, gx1) = range(t.rows.iter().map(|r| r[q_cols[0]]));
    let ground: Vec<String> = (0..=400)
        .map(|i| gx0 - 0.5 + (gx1 - gx0 + 1.0) * f64::from(i) / 400.0)
        .map(|x| format!("[{x:.4},{:.5}]", terrain.height(x)))
        .collect();
    Ok(format!(
        r##"<div style="display:inline-block;width:100%"><b>{title}</b><br><canvas id="{id}" width="1000" height="320" style="border:1px solid #ccc;width:100%"></canvas><br>
<button id="{id}-play">pause</button> <input id="{id}-scrub" type="range" min="0" value="0" style="width:60%"> <span id="{id}-readout" style="white-space:nowrap;font-family:monospace"></span>
<br><small>Legs: <span style="color:#1f4e79">&#9632; left (1, 3, 5), dark</span>, <span style="color:#5a9bd5">&#9632; right (2, 4, 6), light</span>; <span style="color:#d62728">&#9679; a tip on the ground</span>, <span style="color:#2ca02c">&#9472; the ground's force on it (1 px per 0.5 N)</span>; the body box in grey.</small></div>
<script>gaitlabPlayer('{id}', [{frames}], {{ body: [{bl}, {bh}], leg: {ll}, hinges: [{hinges}] }}, [{ground}]);</script>"##,
        frames = frames.join(","),
        bl = p.body.length_m,
        bh = p.body.height_m,
        ll = p.legs.length_m,
        hinges = hinges.join(","),
        ground = ground.join(","),
    ))
}

/// The error display of a page: script errors are written into it (tests read it).
const ERRORS_HTML: &str = "<div id=\"errors\" style=\"color:#b00\"></div><script>window.onerror = function (m) { document.getElementById('errors').textContent += 'script error: ' + m + ' '; };</script>\n";

/// Draws the report of a `gaitlab experiment` folder.
/// The figures of an experiment: its returns (Figures 5-3, 5-4) and the best runs'
/// parameters (Figure 5-8), with the list of the features' names.
fn experiment_figures(
    results: &Results,
    config: &ExperimentConfig,
) -> anyhow::Result<(Vec<Figure>, String)> {
    let s = &results.summary;
    let (mean, std) = (&s.mean_return, &s.std_return);
    let valid = || {
        results
            .runs
            .iter()
            .filter(|r| matches!(r.status, RunStatus::Valid))
    };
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
    let series: Vec<Series> = valid()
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
        let top: Vec<Series> = valid()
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
    Ok((figures, names))
}

/// The landscape of constant policies with the valid runs' paths over it, if the folder
/// has one (else nothing).
fn landscape_html(
    folder: &RunFolder,
    results: &Results,
    config: &ExperimentConfig,
    png: bool,
) -> anyhow::Result<String> {
    let dir = folder.path();
    let mut landscape_figure: Option<(String, String)> = None;
    let valid = || {
        results
            .runs
            .iter()
            .filter(|r| matches!(r.status, RunStatus::Valid))
    };
    if dir.join(Layout::LANDSCAPE).exists() {
        let land = gaittask::landscape::Landscape::load(&dir.join(Layout::LANDSCAPE))?;
        let paths: Vec<landscape::Path> = valid()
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

/// The rows of the summary table: gaitlab's figures, the thesis's, their difference.
fn summary_rows(results: &Results, config: &ExperimentConfig) -> anyhow::Result<String> {
    let s = &results.summary;
    let mean = &s.mean_return;
    let mut rows = String::new();
    let count = |n: usize| Some(n as f64);
    let (first, last) = (mean.first().copied(), mean.last().copied());
    use Shown::{Count, Number, Percent, Share};
    let lines: [(&str, Option<f64>, &str, Shown); 17] = [
        ("runs in all", count(s.runs), "runs", Count),
        ("valid runs", count(s.valid), "valid_runs", Count),
        (
            "runs discarded (φ_t ≥ φ_l)",
            count(s.discarded),
            "discarded_runs",
            Count,
        ),
        (
            "runs failed (the simulation)",
            count(s.failed),
            "failed_runs",
            Count,
        ),
        (
            "initial return (deterministic)",
            s.initial_return,
            "initial_return",
            Number,
        ),
        (
            "initial velocity (m/s)",
            s.initial_velocity,
            "initial_velocity",
            Number,
        ),
        (
            "initial specific resistance",
            s.initial_specific_resistance,
            "initial_specific_resistance",
            Number,
        ),
        (
            "mean return after update 1",
            first,
            "first_mean_return",
            Number,
        ),
        (
            "mean return after the last update",
            last,
            "final_mean_return",
            Number,
        ),
        (
            "mean improvement",
            s.mean_improvement,
            "mean_improvement",
            Percent,
        ),
        (
            "best run's improvement",
            s.best_improvement,
            "best_improvement",
            Percent,
        ),
        (
            "episodes per run",
            Some(s.episodes_per_run),
            "episodes_per_run",
            Count,
        ),
        (
            "deterministic return after the last update",
            s.final_deterministic_return,
            "final_deterministic_return",
            Number,
        ),
        (
            "share of the landscape's best feasible return",
            s.fraction_of_optimum,
            "fraction_of_optimum",
            Share,
        ),
        (
            "the median run's share of it",
            s.median_fraction_of_optimum,
            "median_fraction_of_optimum",
            Share,
        ),
        (
            "the worst run's share of it",
            s.worst_fraction_of_optimum,
            "worst_fraction_of_optimum",
            Share,
        ),
        (
            "episodes until the thesis's final mean return",
            s.episodes_to_thesis_final,
            "episodes_to_thesis_final",
            Count,
        ),
    ];
    for (label, value, key, shown) in lines.into_iter().chain([
        (
            "final policies holding at RK4 10 µs",
            count(s.reference_agreeing),
            "reference_agreeing",
            Count,
        ),
        (
            "... and from every random start",
            count(s.reference_robust),
            "reference_robust",
            Count,
        ),
        (
            "steps the safeguard rejected",
            count(s.rejected_steps),
            "rejected_steps",
            Count,
        ),
    ]) {
        let thesis = config.thesis.get(key).copied();
        let diff = match (value, thesis) {
            (Some(a), Some(b)) if b != 0.0 => format!("{:+.1}%", 100.0 * (a - b) / b.abs()),
            _ => "-".into(),
        };
        writeln!(
            rows,
            "<tr><th>{label}</th><td>{}</td><td>{}</td><td>{diff}</td></tr>",
            shown.format(value),
            shown.format(thesis)
        )?;
    }
    Ok(rows)
}

/// Draws the report of a `gaitlab experiment` folder.
fn experiment_report(folder: &RunFolder, png: bool) -> anyhow::Result<()> {
    let dir = folder.path();
    let config = ExperimentConfig::load(&dir.join(Layout::CONFIG))?;
    let path = dir.join(Layout::RESULTS);
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let results: Results =
        serde_json::from_str(&text).with_context(|| format!("in {}", path.display()))?;
    let (figures, names) = experiment_figures(&results, &config)?;
    let landscape_html = landscape_html(folder, &results, &config, png)?;
    let rows = summary_rows(&results, &config)?;
    let before_after = before_after_html(folder, &config, &results, png)?;
    let rejected = rejected_steps_html(&results.runs)?;
    let body = format!(
        "{ERRORS_HTML}<p>Experiment <b>{name}</b>: {runs} runs of {updates} updates. Drawn from the files beside this page: <a href=\"results.json\">results.json</a>, <a href=\"returns.csv\">returns.csv</a>, <a href=\"summary.csv\">summary.csv</a>, <a href=\"config.toml\">config.toml</a>, <a href=\"meta.json\">meta.json</a>.</p>\n<h2>Summary next to the thesis</h2><table><tr><th></th><th>gaitlab</th><th>thesis</th><th>difference</th></tr>{rows}</table>\n<h2>Figures</h2>\n{landscape_html}{figs}<p>Features: {names}</p>\n{rejected}{before_after}<h2>Settings</h2><pre>{cfg}</pre>",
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
fn rejected_steps_html(runs: &[RunRecord]) -> anyhow::Result<String> {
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

/// The figures of run `r` before and after optimisation, from the samples `(before,
/// after)` and the trajectories: actions (Figure 5-5), the eight states (5-6), power, the
/// reference of leg 1 and the sampled rewards (5-7), specific resistance, voltage and the
/// tip path (5-12).
fn run_figures(
    r: usize,
    (sb, sa): (&Table, &Table),
    (tb, ta): (&Table, &Table),
    model: &Model,
    terrain: &hexsim::Terrain,
) -> anyhow::Result<Vec<Figure>> {
    let stem = Layout::run(r);
    let mut figs = Vec::new();
    let mut put = |name: String, title: String, figure: Figure| -> anyhow::Result<()> {
        figs.push(figure.named(&name, &title));
        Ok(())
    };
    let pair =
        |a: &Table, b: &Table, x: &str, y: &str, label: &str| -> anyhow::Result<Vec<Series>> {
            Ok(vec![
                a.series(x, y, &format!("{label} before"))?,
                b.series(x, y, &format!("{label} after"))?,
            ])
        };
    let mut actions = pair(sb, sa, "t", "phi_l", "phi_l")?;
    actions.extend(pair(sb, sa, "t", "phi_t", "phi_t")?);
    put(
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
            format!("{stem}-state-{state}.svg"),
            format!("Run {r}: state {state} ({unit}) at each sample before and after (Figure 5-6)"),
            Figure {
                title: state.into(),
                x_label: "t (s)".into(),
                y_label: format!("{state} ({unit})"),
                series: pair(sb, sa, "t", state, state)?,
                legend: true,
                ..Figure::default()
            },
        )?;
    }
    put(
        format!("{stem}-power.svg"),
        format!("Run {r}: power before and after (Figure 5-7)"),
        Figure {
            title: "Power".into(),
            x_label: "t (s)".into(),
            y_label: "P (W)".into(),
            series: pair(tb, ta, "t", "power", "P")?,
            legend: true,
            ..Figure::default()
        },
    )?;
    put(
        format!("{stem}-reference.svg"),
        format!("Run {r}: reference of leg 1 before and after (Figure 5-7)"),
        Figure {
            title: "Leg 1 reference".into(),
            x_label: "t (s)".into(),
            y_label: "phi_ref (rad)".into(),
            series: pair(tb, ta, "t", "phi_ref1", "phi_ref1")?,
            legend: true,
            ..Figure::default()
        },
    )?;
    put(
        format!("{stem}-rewards.svg"),
        format!("Run {r}: sampled rewards before and after (Figure 5-7)"),
        Figure {
            title: "Rewards".into(),
            x_label: "t (s)".into(),
            y_label: "r".into(),
            series: pair(sb, sa, "t", "reward", "r")?,
            legend: true,
            ..Figure::default()
        },
    )?;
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
        format!("{stem}-voltage.svg"),
        format!("Run {r}: voltage of leg 1 before and after (Figure 5-12f)"),
        Figure {
            title: "Leg 1 voltage".into(),
            x_label: "t (s)".into(),
            y_label: "U (V)".into(),
            series: pair(tb, ta, "t", "u1", "U")?,
            legend: true,
            ..Figure::default()
        },
    )?;
    put(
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
fn influence_figures(
    config: &ExperimentConfig,
    run: &RunRecord,
    sa: &Table,
) -> anyhow::Result<Vec<Figure>> {
    let r = run.run;
    let stem = Layout::run(r);
    let mut figs = Vec::new();
    let mut put = |name: String, title: String, figure: Figure| -> anyhow::Result<()> {
        figs.push(figure.named(&name, &title));
        Ok(())
    };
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
fn before_after_html(
    folder: &RunFolder,
    config: &ExperimentConfig,
    results: &Results,
    png: bool,
) -> anyhow::Result<String> {
    let dir = folder.path();
    let model = Model::new(config.scenario.robot)?;
    let terrain = config.scenario.terrain.build()?;
    let mut html = String::new();
    for run in &results.runs {
        let r = run.run;
        let file = |when: &str, what: &str| dir.join(Layout::episode(r, when, what));
        if !file("after", "samples").exists() {
            continue;
        }
        let (sb, sa) = (
            Table::read(&file("before", "samples"))?,
            Table::read(&file("after", "samples"))?,
        );
        let (tb, ta) = (
            Table::read(&file("before", "trajectory"))?,
            Table::read(&file("after", "trajectory"))?,
        );
        let mut figs = run_figures(r, (&sb, &sa), (&tb, &ta), &model, &terrain)?;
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
            before = Layout::episode(r, "before", "trajectory"),
            after = Layout::episode(r, "after", "trajectory"),
            why = why_chosen(results, r),
        )?;
    }
    Ok(html)
}

/// Draws (or redraws) the report of a run folder: an experiment's if it holds
/// `results.json`, an episode's if it holds `trajectory.csv`. Figures are SVG, and also PNG
/// with `png`.
pub fn write_report(dir: &Path, png: bool) -> anyhow::Result<()> {
    let folder = RunFolder::open(dir, Layout::CONFIG)?;
    if dir.join(Layout::COMPARE).exists() {
        compare::compare_report(&folder, png)
    } else if dir.join(Layout::PARETO).exists() {
        pareto::pareto_report(&folder, png)
    } else if dir.join(Layout::RESULTS).exists() {
        experiment_report(&folder, png)
    } else if dir.join(Layout::TRAJECTORY).exists() {
        simulate_report(&folder, png)
    } else {
        bail!(
            "{} holds neither compare.json (gaitlab compare), pareto.json (gaitlab pareto), results.json (an experiment) nor trajectory.csv (gaitlab simulate --out)",
            dir.display()
        )
    }
}
