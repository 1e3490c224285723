//! Charts: lines, bands, points and marked blocks on one or two axes, drawn with plotters
//! into SVG (and PNG), the font embedded so that no system font is needed.

use plotters::prelude::*;
use runs::RunFolder;

use crate::html::figures_html;

/// One line of a chart; without a colour it takes the next of the palette.
pub(crate) struct Series {
    pub(crate) name: String,
    pub(crate) points: Vec<(f64, f64)>,
    pub(crate) color: Option<RGBColor>,
}

pub(crate) const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(127, 127, 127),
    RGBColor(227, 119, 194),
    RGBColor(140, 86, 75),
];

pub(crate) fn range(points: impl Iterator<Item = f64>) -> (f64, f64) {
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
    // a constant (or nearly constant) series gets a range its labels can tell apart
    let scale = 0.5 * (lo.abs() + hi.abs());
    let pad = ((hi - lo) * 0.05).max(0.01 * scale).max(1e-9);
    (lo - pad, hi + pad)
}

/// The tick labels of an axis from `lo` to `hi`: as many decimals as its ticks (about ten)
/// resolve, at most six significant digits, never `-0`.
pub(crate) fn tick_format(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let step = (hi - lo).abs() / 10.0;
    let magnitude = lo.abs().max(hi.abs()).max(f64::MIN_POSITIVE);
    let decimals = (-step.log10().floor()).clamp(0.0, 12.0) as i32;
    // six significant digits at the axis's magnitude
    let decimals = decimals.min((5 - magnitude.log10().floor() as i32).max(0)) as usize;
    move |v: &f64| {
        let text = format!("{v:.decimals$}");
        match text
            .trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.')
        {
            true => text.trim_start_matches('-').to_string(),
            false => text,
        }
    }
}

/// A figure of a report: the file it is saved as (without `.svg`), its caption, and its
/// line chart: title, axis labels, lines, error bars `(x, low, mid, high)`, and whether a
/// legend tells the lines apart.
#[derive(Default)]
pub(crate) struct Figure {
    pub(crate) file: String,
    pub(crate) caption: String,
    pub(crate) title: String,
    pub(crate) x_label: String,
    pub(crate) y_label: String,
    pub(crate) series: Vec<Series>,
    pub(crate) bars: Vec<(f64, f64, f64, f64)>,
    /// Shaded bands `(x, low, high)` behind the lines, each in the colour of the line of
    /// the same index (a mean ± standard deviation).
    pub(crate) bands: Vec<Vec<(f64, f64, f64)>>,
    /// Points drawn as dots, each cloud with its name (none: not in the legend), colour and
    /// dot radius (px).
    pub(crate) clouds: Vec<Cloud>,
    /// Filled rectangles `(x0, y0, x1, y1)` in groups, each with its name (in the legend) and
    /// colour: a gait diagram's bars.
    pub(crate) blocks: Vec<Blocks>,
    pub(crate) legend: bool,
}

/// Rectangles of one kind in a chart.
pub(crate) struct Blocks {
    pub(crate) name: String,
    pub(crate) rects: Vec<(f64, f64, f64, f64)>,
    pub(crate) color: RGBColor,
}

/// Dots of a scatter plot.
pub(crate) struct Cloud {
    pub(crate) name: String,
    pub(crate) points: Vec<(f64, f64)>,
    pub(crate) color: RGBColor,
    pub(crate) radius: u32,
}

impl Figure {
    /// An empty chart to be saved as `file` with `caption`.
    pub(crate) fn new(file: &str, caption: &str) -> Self {
        Self::default().named(file, caption)
    }

    /// The same chart saved as `file` with `caption`.
    pub(crate) fn named(self, file: &str, caption: &str) -> Self {
        Self {
            file: file.trim_end_matches(".svg").into(),
            caption: caption.into(),
            ..self
        }
    }
}

/// DejaVu Sans (its licence is `assets/DejaVuSans-LICENSE.txt`), embedded so that text is laid
/// out and rasterized without system fonts.
pub(crate) static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

pub(crate) fn register_font() -> anyhow::Result<()> {
    static REGISTERED: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok()
    });
    anyhow::ensure!(ok, "the embedded font could not be loaded");
    Ok(())
}

pub(crate) const CHART_SIZE: (u32, u32) = (1000, 520);
/// A line of at most this many points has each point marked.
pub(crate) const MARKED_POINTS: usize = 60;

/// The ranges of a chart's data: every line, bar, band, dot and block, padded.
fn data_ranges(c: &Figure) -> ((f64, f64), (f64, f64)) {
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
    (xs, ys)
}

/// Draws a chart's data: the bands behind, the blocks, the dots, the lines (each marked
/// where it has few points) and the error bars.
fn draw_data<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    c: &Figure,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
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
    Ok(())
}

pub(crate) fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    c: &Figure,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (xs, ys) = data_ranges(c);
    let named =
        c.series.len() + c.clouds.iter().filter(|d| !d.name.is_empty()).count() + c.blocks.len();
    let legend = c.legend && named > 1 && named <= 8;
    // headroom above the data for the legend (about 22 px a row in a plot about 400 px
    // high), so that it covers none of it
    let ys = match legend {
        true => {
            let share = ((22 * named + 16) as f64 / 400.0).min(0.6);
            (ys.0, ys.1 + (ys.1 - ys.0) * share / (1.0 - share))
        }
        false => ys,
    };
    // an axis of whole numbers (updates, features) is labelled in whole numbers only, and
    // spans at least one
    let whole_x = c
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .all(|x| x.fract() == 0.0);
    let xs = match whole_x && xs.1 - xs.0 < 2.0 {
        true => (0.5 * (xs.0 + xs.1) - 1.0, 0.5 * (xs.0 + xs.1) + 1.0),
        false => xs,
    };
    let mut chart = ChartBuilder::on(&root)
        .caption(&c.title, ("sans-serif", 26))
        .margin(14)
        .x_label_area_size(52)
        .y_label_area_size(86)
        .build_cartesian_2d(xs.0..xs.1, ys.0..ys.1)?;
    let x_ticks = tick_format(xs.0, xs.1);
    let x_label = |x: &f64| match whole_x {
        false => x_ticks(x),
        true if (x - x.round()).abs() < 1e-9 => format!("{x:.0}"),
        true => String::new(),
    };
    let y_label = tick_format(ys.0, ys.1);
    chart
        .configure_mesh()
        .x_desc(&c.x_label)
        .y_desc(&c.y_label)
        .x_label_formatter(&x_label)
        .y_label_formatter(&y_label)
        .label_style(("sans-serif", 17))
        .axis_desc_style(("sans-serif", 19))
        .draw()?;
    draw_data(&mut chart, c)?;
    if legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(("sans-serif", 17))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

/// Draws every figure into the folder (`file.svg` and, with `png`, `file.png`) and returns
/// the HTML that shows them with their captions: the one place a report's figures are drawn.
pub(crate) fn draw_figures(
    folder: &RunFolder,
    figures: &[Figure],
    png: bool,
) -> anyhow::Result<String> {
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
