//! The report of one episode (`gaitlab simulate --out`): the body states, velocity, power,
//! the reference and actual angle of leg 1 (thesis Figure 4-6), its voltage (Figure 5-12f),
//! the path of its tip (Figure 5-12e), the gait diagram, and the animation of the robot.

use std::fmt::Write as _;

use anyhow::Context;
use gait::ReferenceKind;
use gaittask::EpisodeSummary;
use gaittask::config::SimulateConfig;
use gaittask::episode::Q_COLUMNS;
use hexsim::{LegKinematics, Model, N_LEGS, Vec9};
use plotters::style::RGBColor;
use runs::{Layout, RunFolder};

use crate::chart::{Blocks, COLORS, Figure, Series, draw_figures, range};
use crate::html::{ERRORS_HTML, html_escape, page};
use crate::table::Table;

/// The paths of leg 1's tip (x, z) over trajectory tables, one series each under its label,
/// and the ground under them (Figure 5-12e).
pub(crate) fn tip_paths(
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

/// Clips the power `series` so that the steady gait is readable: where the first `settle_s`
/// (the first cycle, the start transient) peaks at more than twice what follows, values above
/// 1.15 times the steady peak are drawn at that bound. What the caption should add, if any.
pub(crate) fn clip_start_transient(series: &mut [Series], settle_s: f64) -> Option<String> {
    let peak = |series: &[Series], after: bool| {
        series
            .iter()
            .flat_map(|s| &s.points)
            .filter(|p| (p.0 >= settle_s) == after)
            .map(|p| p.1)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let (start, steady) = (peak(series, false), peak(series, true));
    if !(steady.is_finite() && steady > 0.0 && start > 2.0 * steady) {
        return None;
    }
    let top = 1.15 * steady;
    for p in series.iter_mut().flat_map(|s| &mut s.points) {
        p.1 = p.1.min(top);
    }
    Some(format!(
        "; the axis is clipped at {top:.0} W, above the steady gait's peak ({steady:.0} W after the first {settle_s:.1} s): the start transient peaks at {start:.0} W"
    ))
}

/// The power figure of trajectory `t` (the first `settle_s` the start transient).
fn power_figure(t: &Table, settle_s: f64) -> anyhow::Result<Figure> {
    let mut series = vec![t.series("t", "power", "P")?];
    let note = clip_start_transient(&mut series, settle_s).unwrap_or_default();
    let caption = format!("Electrical power: electronics and six motors (W){note}");
    Ok(Figure {
        title: "Power".into(),
        x_label: "t (s)".into(),
        y_label: "P (W)".into(),
        series,
        legend: true,
        ..Figure::default()
    }
    .named("power.svg", &caption))
}

/// Leg 1's actual angle shifted by whole turns to lie within half a turn of its reference at
/// every row: the PD's `sin` term (Eq. 4-44) tracks the angle on the circle, so a leg that
/// slipped a turn is shown where it is.
fn tracked_angle(t: &Table) -> anyhow::Result<Series> {
    let (reference, actual) = (t.col("phi_ref1")?, t.col("phi1")?);
    let time = t.col("t")?;
    let turn = std::f64::consts::TAU;
    Ok(Series {
        color: None,
        name: "actual (modulo turns)".into(),
        points: t
            .rows
            .iter()
            .map(|r| {
                let k = ((r[reference] - r[actual]) / turn).round();
                (r[time], r[actual] + k * turn)
            })
            .collect(),
    })
}

/// The figures of an episode's trajectory `t`: body, velocity, power (the first `settle_s`
/// the start transient), leg 1's tracking, voltage and tip path.
pub(crate) fn episode_figures(
    t: &Table,
    model: &Model,
    terrain: &hexsim::Terrain,
    settle_s: f64,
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
    let power = power_figure(t, settle_s)?;
    put(&power.file.clone(), &power.caption.clone(), power)?;
    put(
        "tracking.svg",
        "Leg 1: reference and actual angle (rad), cf. thesis Figure 4-6; the actual angle is drawn modulo whole turns, within half a turn of the reference. From Table 5-3's start (episode.start = \"rest\") legs 1, 4 and 5 stall against the other tripod and slip a whole turn (2π) in the first 0.5 s, and the PD's sin term then tracks the same angle on the circle a turn behind (docs/simulator.md, \"The start transient\"; episode.start = \"on_reference\" has no slip)",
        Figure {
            title: "Leg 1 angle".into(),
            x_label: "t (s)".into(),
            y_label: "phi (rad)".into(),
            series: vec![t.series("t", "phi_ref1", "reference")?, tracked_angle(t)?],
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
pub(crate) fn gait_diagram(events: &Table) -> anyhow::Result<Figure> {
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
pub(crate) fn reference_figure(config: &SimulateConfig) -> anyhow::Result<Figure> {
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
pub(crate) fn episode_summary_rows(summary: &EpisodeSummary) -> anyhow::Result<String> {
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
                "{} after the first cycle, {:.1} W over the whole episode",
                opt(m.steady_power, " W"),
                m.mean_power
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
pub(crate) fn simulate_report(folder: &RunFolder, png: bool) -> anyhow::Result<()> {
    let dir = folder.path();
    let config = SimulateConfig::load(&dir.join(Layout::CONFIG))?;
    let summary: EpisodeSummary =
        serde_json::from_str(&std::fs::read_to_string(dir.join(Layout::SUMMARY_JSON))?)
            .context(Layout::SUMMARY_JSON)?;
    let t = Table::read(&dir.join(Layout::TRAJECTORY))?;
    let model = Model::new(config.scenario.robot)?;
    let terrain = config.scenario.terrain.build()?;
    let mut figures = episode_figures(&t, &model, &terrain, summary.cycle_time)?;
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
pub(crate) fn animation_html(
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
