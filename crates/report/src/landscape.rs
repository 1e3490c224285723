//! The landscape figure: a heatmap of one measure of every constant policy of a
//! [`Landscape`], the body-contact region and φ_t ≥ φ_l marked, the best feasible point
//! circled, and the paths that learning runs took over it.

use crate::chart::{COLORS, register_font, tick_format};
use crate::html::{figures_html, html_escape, page};

use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;

use gaittask::landscape::{Landscape, Point};
use runs::{Layout, RunFolder};

/// A path of constants `(φ_l, φ_t)`, update by update, under a label.
pub struct Path {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// Which measure a heatmap shows.
pub struct Measure {
    pub name: &'static str,
    pub file: &'static str,
    pub value: fn(&Point) -> Option<f64>,
}

/// The measures drawn by `gaitlab landscape`.
pub const MEASURES: [Measure; 3] = [
    Measure {
        name: "average return",
        file: "landscape-return",
        value: |p| p.average_return,
    },
    Measure {
        name: "mean velocity (m/s)",
        file: "landscape-velocity",
        value: |p| p.mean_velocity,
    },
    Measure {
        name: "steady cost of transport",
        file: "landscape-cot",
        value: |p| p.cost_of_transport,
    },
];

const SIZE: (u32, u32) = (860, 620);
/// The width of the colour bar's strip (px).
const BAR_WIDTH: u32 = 110;
/// The colour of a cell where the body touched the ground (the reward's penalty).
const PENALISED: RGBColor = RGBColor(244, 190, 190);
/// The colour of a cell with φ_t ≥ φ_l (not allowed).
const FORBIDDEN: RGBColor = RGBColor(215, 215, 215);

/// The colour bar of the scale `lo..hi`: the gradient with five labels, and what it shows.
fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    (lo, hi): (f64, f64),
    name: &str,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        (lo - 0.5, lo + 0.5)
    };
    let mut bar = ChartBuilder::on(area)
        .margin_top(60)
        .margin_bottom(60)
        .margin_right(8)
        .y_label_area_size(58)
        .caption(format!("scale: {name}"), ("sans-serif", 13))
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    let step = (hi - lo) / 100.0;
    bar.draw_series((0..100).map(|k| {
        let v = lo + step * k as f64;
        Rectangle::new(
            [(0.0, v), (1.0, v + step)],
            ViridisRGB::get_color_normalized(v, lo, hi).filled(),
        )
    }))?;
    let format = tick_format(lo, hi);
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(5)
        .y_label_formatter(&format)
        .label_style(("sans-serif", 14))
        .draw()?;
    Ok(())
}

/// The grid's cells in the colour of their measure (forbidden and penalised cells apart), a
/// cross where the body touched the ground, a red one where the simulation failed.
fn draw_cells<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    l: &Landscape,
    m: &Measure,
    (lo, hi): (f64, f64),
    (dl, dt): (f64, f64),
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    chart.draw_series(l.points.iter().map(|p| {
        let cell = [(p.phi_l - dl, p.phi_t - dt), (p.phi_l + dl, p.phi_t + dt)];
        let color = match (m.value)(p) {
            _ if p.phi_t >= p.phi_l => FORBIDDEN,
            _ if p.body_touched => PENALISED,
            Some(v) if v.is_finite() && hi > lo => {
                ViridisRGB::get_color_normalized(v.clamp(lo, hi), lo, hi)
            }
            Some(_) => ViridisRGB::get_color(0.5),
            None => WHITE,
        };
        Rectangle::new(cell, color.filled())
    }))?;
    // body contact: a cross; a failed simulation: a red cross
    chart.draw_series(
        l.points
            .iter()
            .filter(|p| p.body_touched || p.error.is_some())
            .map(|p| {
                let color = if p.error.is_some() { RED } else { BLACK };
                Cross::new((p.phi_l, p.phi_t), 3, color.stroke_width(1))
            }),
    )?;
    Ok(())
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    l: &Landscape,
    m: &Measure,
    paths: &[Path],
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (root, strip) = root.split_horizontally(SIZE.0 - BAR_WIDTH);
    // the colour scale spans the allowed policies that keep the body off the ground
    let values: Vec<f64> = l
        .points
        .iter()
        .filter(|p| !p.body_touched && p.phi_t < p.phi_l)
        .filter_map(m.value)
        .filter(|v| v.is_finite())
        .collect();
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (dl, dt) = (0.5 * l.phi_l.step(), 0.5 * l.phi_t.step());
    let caption = format!("{} of constant policies", m.name);
    colour_bar(&strip, (lo, hi), m.name)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(60)
        .build_cartesian_2d(
            (l.phi_l.start - dl)..(l.phi_l.end + dl),
            (l.phi_t.start - dt)..(l.phi_t.end + dt),
        )?;
    let x_ticks = tick_format(l.phi_l.start - dl, l.phi_l.end + dl);
    let y_ticks = tick_format(l.phi_t.start - dt, l.phi_t.end + dt);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("lift-off angle phi_l (rad)")
        .y_desc("touchdown angle phi_t (rad)")
        .x_label_formatter(&x_ticks)
        .y_label_formatter(&y_ticks)
        .label_style(("sans-serif", 14))
        .draw()?;
    draw_cells(&mut chart, l, m, (lo, hi), (dl, dt))?;
    if let Some(b) = &l.best {
        chart
            .draw_series(std::iter::once(Circle::new(
                (b.phi_l, b.phi_t),
                7,
                RED.stroke_width(3),
            )))?
            .label(format!(
                "best feasible ({:.2}, {:.2}): return {:.3}",
                b.phi_l,
                b.phi_t,
                b.average_return.unwrap_or(f64::NAN)
            ))
            .legend(|(x, y)| Circle::new((x + 10, y), 5, RED.stroke_width(3)));
    }
    for (i, path) in paths.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        chart
            .draw_series(LineSeries::new(
                path.points.iter().copied(),
                color.stroke_width(2),
            ))?
            .label(path.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        chart.draw_series(
            path.points
                .iter()
                .map(|&p| Circle::new(p, 3, color.filled())),
        )?;
    }
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()?;
    root.present()?;
    Ok(())
}

/// Writes `<measure file>.svg` (and `.png` with `png`) into the folder.
pub fn save(
    folder: &RunFolder,
    l: &Landscape,
    m: &Measure,
    paths: &[Path],
    png: bool,
) -> anyhow::Result<String> {
    register_font()?;
    let mut svg = String::new();
    draw(
        SVGBackend::with_string(&mut svg, SIZE).into_drawing_area(),
        l,
        m,
        paths,
    )?;
    let name = format!("{}.svg", m.file);
    folder.write(&name, svg.as_bytes())?;
    if png {
        let tmp = folder.path().join(format!("{}.png.tmp.png", m.file));
        draw(
            BitMapBackend::new(&tmp, SIZE).into_drawing_area(),
            l,
            m,
            paths,
        )?;
        std::fs::rename(&tmp, folder.path().join(format!("{}.png", m.file)))?;
    }
    Ok(name)
}

/// The report of a `gaitlab landscape` folder: a heatmap of each of [`MEASURES`] and
/// report.html with them.
pub fn landscape_report(folder: &RunFolder, png: bool) -> anyhow::Result<()> {
    let land = Landscape::load(&folder.path().join(Layout::LANDSCAPE))?;
    let mut figures = Vec::new();
    for m in &MEASURES {
        figures.push((save(folder, &land, m, &[], png)?, caption(m)));
    }
    let shown: Vec<(&str, &str)> = figures
        .iter()
        .map(|(name, caption)| (name.as_str(), caption.as_str()))
        .collect();
    let best = land.best.as_ref().map_or(
        "no feasible policy: every one touched the ground or failed".to_string(),
        |b| {
            format!(
                "best feasible policy: φ_l {:.3}, φ_t {:.3} rad, return {:.4}",
                b.phi_l,
                b.phi_t,
                b.average_return.unwrap_or(f64::NAN)
            )
        },
    );
    let body = format!("<p>{}</p>\n{}", html_escape(&best), figures_html(&shown));
    let title = format!("Landscape of {} constant policies", land.points.len());
    folder.write(Layout::REPORT, page(&title, &body).as_bytes())?;
    Ok(())
}

/// The caption of a landscape figure.
pub fn caption(m: &Measure) -> String {
    format!(
        "The {} of every constant policy (φ_l, φ_t) of the grid, one deterministic episode each from the nominal start, on the colour bar's scale; grey: φ_t ≥ φ_l (not allowed), pink with a cross: the body touched the ground (the reward's penalty), red cross: a failed simulation, red circle: the best feasible policy, lines: the runs' constants update by update",
        m.name
    )
}
