//! `tetherquad plot INPUT... --out FILE.{png,svg} [--panels LIST]
//! [--snapshots T1,T2,…] [--size WxH]`: the paper's figures for any run,
//! drawn with plotters. Inputs are scenario files (run here) or CSV files
//! written by `simulate`; several inputs overlay in each panel with a legend.

use crate::physics::scenario::Scenario;
use anyhow::{Context, Result, bail};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

pub use super::plot_series::{Series, load_input, read_csv, run_scenario};

/// The panels, in the order they are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlotPanel {
    Snapshots,
    Position,
    Eq,
    Er,
    Tension,
    Links,
    Lateral,
    Wind,
    Winch,
}

impl PlotPanel {
    /// Parses one name of `--panels` (clap's value parser).
    pub fn parse(s: &str) -> Result<Self, String> {
        Ok(match s.trim() {
            "snapshots" => PlotPanel::Snapshots,
            "position" => PlotPanel::Position,
            "eq" => PlotPanel::Eq,
            "er" | "eR" => PlotPanel::Er,
            "tension" => PlotPanel::Tension,
            "links" => PlotPanel::Links,
            "lateral" => PlotPanel::Lateral,
            "wind" => PlotPanel::Wind,
            "winch" => PlotPanel::Winch,
            other => {
                return Err(format!(
                    "unknown panel {other:?} (choose from snapshots, position, eq, er, tension, links, lateral, wind, winch)"
                ));
            }
        })
    }

    fn caption(&self) -> &'static str {
        match self {
            PlotPanel::Snapshots => "Snapshots of the maneuver",
            PlotPanel::Position => "Quadrotor position x (solid) and x_d (dashed)",
            PlotPanel::Eq => "Tether direction error e_q",
            PlotPanel::Er => "Quadrotor attitude error e_R",
            PlotPanel::Tension => "Tension T (solid) and T_d (dashed)",
            PlotPanel::Links => "Position of selected links x_1, x_3, x_n",
            PlotPanel::Lateral => "Lateral deviation of x_1, x_3 from the line pivot - quadrotor",
            PlotPanel::Wind => {
                "Wind at the vehicle w_x, w_y, w_z (solid, m/s) and drag power (dashed, W)"
            }
            PlotPanel::Winch => {
                "Winch: length L (m), reel speed (m/s, dashed), winch tension and anchor force (N)"
            }
        }
    }
}

/// Where a panel's plotting area ended up, in pixels, and its data range:
/// what tests need to find a line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PanelLayout {
    pub panel: PlotPanel,
    /// Plotting area: left, top, right, bottom (pixels).
    pub area: (i32, i32, i32, i32),
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
}

pub const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
];
pub const COMPONENT: [RGBColor; 3] = [
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(31, 119, 180),
];

pub(crate) fn fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // Bundled font: no system font library needed.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
}

/// Which links the link panels show: 1, 3 and n (1-based, deduplicated).
fn selected_links(n: usize) -> Vec<usize> {
    let mut v: Vec<usize> = [1, 3, n]
        .into_iter()
        .filter(|&i| i >= 1 && i <= n)
        .collect();
    v.dedup();
    v
}

/// Distance of joint i from the line anchor → vehicle (relative positions).
fn lateral(links: &[[f64; 3]], x: &[f64; 3], anchor: &[f64; 3], i: usize) -> f64 {
    let x = [x[0] - anchor[0], x[1] - anchor[1], x[2] - anchor[2]];
    let nx = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt().max(1e-12);
    let d = [x[0] / nx, x[1] / nx, x[2] / nx];
    let l = links[i - 1];
    let p = [l[0] - anchor[0], l[1] - anchor[1], l[2] - anchor[2]];
    let a = p[0] * d[0] + p[1] * d[1] + p[2] * d[2];
    ((p[0] - a * d[0]).powi(2) + (p[1] - a * d[1]).powi(2) + (p[2] - a * d[2]).powi(2)).sqrt()
}

use super::plot_style::Dash;

/// A curve: label, colour, line style, points.
pub(crate) struct Curve {
    pub(crate) label: Option<String>,
    pub(crate) color: RGBColor,
    pub(crate) dash: Dash,
    pub(crate) points: Vec<(f64, f64)>,
}

pub(crate) fn curves(panel: PlotPanel, runs: &[Series]) -> (Vec<Curve>, &'static str) {
    let multi = runs.len() > 1;
    let mut out = Vec::new();
    let pts = |s: &Series, f: &dyn Fn(usize) -> f64| -> Vec<(f64, f64)> {
        (0..s.t.len())
            .map(|k| (s.t[k], f(k)))
            .filter(|p| p.1.is_finite())
            .collect()
    };
    for (r, s) in runs.iter().enumerate() {
        let pc = PALETTE[r % PALETTE.len()];
        let name = |what: &str| {
            if multi {
                format!("{}: {what}", s.label)
            } else {
                what.to_string()
            }
        };
        match panel {
            PlotPanel::Position => {
                for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                    let color = if multi { pc } else { COMPONENT[k] };
                    out.push(Curve {
                        label: Some(name(axis)),
                        color,
                        dash: Dash::Solid,
                        points: pts(s, &|j| s.x[j][k]),
                    });
                    out.push(Curve {
                        label: None,
                        color,
                        dash: Dash::Dashed,
                        points: pts(s, &|j| s.x_d[j][k]),
                    });
                }
            }
            PlotPanel::Eq => out.push(Curve {
                label: Some(name("e_q")),
                color: pc,
                dash: Dash::Solid,
                points: pts(s, &|j| s.e_q[j]),
            }),
            PlotPanel::Er => out.push(Curve {
                label: Some(name("e_R")),
                color: pc,
                dash: Dash::Solid,
                points: pts(s, &|j| s.e_r[j]),
            }),
            PlotPanel::Tension => {
                out.push(Curve {
                    label: Some(name("T")),
                    color: pc,
                    dash: Dash::Solid,
                    points: pts(s, &|j| s.tension[j]),
                });
                out.push(Curve {
                    label: Some(name("T_d")),
                    color: pc,
                    dash: Dash::Dashed,
                    points: pts(s, &|j| s.tension_d[j]),
                });
            }
            PlotPanel::Links => {
                let n = s.links.first().map_or(0, |l| l.len());
                for (m, i) in selected_links(n).into_iter().enumerate() {
                    let color = PALETTE[(r * 3 + m) % PALETTE.len()];
                    for k in 0..3 {
                        out.push(Curve {
                            label: (k == 0)
                                .then(|| name(&format!("x_{i} (x, y, z: solid, dashed, dotted)"))),
                            color,
                            dash: [Dash::Solid, Dash::Dashed, Dash::Dotted][k],
                            points: pts(s, &|j| s.links[j][i - 1][k]),
                        });
                    }
                }
            }
            PlotPanel::Lateral => {
                let n = s.links.first().map_or(0, |l| l.len());
                for (m, i) in [1usize, 3].into_iter().filter(|&i| i < n).enumerate() {
                    out.push(Curve {
                        label: Some(name(&format!("x_{i}"))),
                        color: PALETTE[(r * 2 + m) % PALETTE.len()],
                        dash: Dash::Solid,
                        points: pts(s, &|j| {
                            let a = s.anchor.get(j).copied().unwrap_or([0.0; 3]);
                            lateral(&s.links[j], &s.x[j], &a, i)
                        }),
                    });
                }
            }
            PlotPanel::Wind => {
                for (k, axis) in ["w_x", "w_y", "w_z"].iter().enumerate() {
                    out.push(Curve {
                        label: Some(name(axis)),
                        color: if multi { pc } else { COMPONENT[k] },
                        dash: Dash::Solid,
                        points: pts(s, &|j| s.wind.get(j).map_or(f64::NAN, |w| w[k])),
                    });
                }
                out.push(Curve {
                    label: Some(name("drag power")),
                    color: if multi { pc } else { RGBColor(60, 60, 60) },
                    dash: Dash::Dashed,
                    points: pts(s, &|j| s.drag_power.get(j).copied().unwrap_or(f64::NAN)),
                });
            }
            PlotPanel::Winch => {
                let what = [
                    ("L", Dash::Solid),
                    ("reel speed", Dash::Dashed),
                    ("winch tension", Dash::Solid),
                    ("|anchor force|", Dash::Dotted),
                ];
                for (k, (label, dash)) in what.into_iter().enumerate() {
                    out.push(Curve {
                        label: Some(name(label)),
                        color: if multi { pc } else { PALETTE[k] },
                        dash,
                        points: pts(s, &|j| s.winch.get(j).map_or(f64::NAN, |w| w[k])),
                    });
                }
            }
            PlotPanel::Snapshots => {}
        }
    }
    let unit = match panel {
        PlotPanel::Position | PlotPanel::Links | PlotPanel::Lateral => "m",
        PlotPanel::Tension => "N",
        PlotPanel::Wind => "m/s, W",
        PlotPanel::Winch => "m, m/s, N",
        _ => "",
    };
    (out, unit)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: PlotPanel,
    runs: &[Series],
) -> Result<PanelLayout>
where
    DB::ErrorType: 'static,
{
    let (curves, unit) = curves(panel, runs);
    let (mut t0, mut t1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for c in &curves {
        for &(t, y) in &c.points {
            t0 = t0.min(t);
            t1 = t1.max(t);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if !t0.is_finite() {
        (t0, t1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    // Errors and deviations are ≥ 0: show 0.
    if matches!(panel, PlotPanel::Eq | PlotPanel::Er | PlotPanel::Lateral) {
        y0 = 0.0;
    }
    let pad = ((y1 - y0) * 0.05).max(1e-9);
    let (y0, y1) = (if y0 == 0.0 { 0.0 } else { y0 - pad }, y1 + pad);
    if t1 <= t0 {
        t1 = t0 + 1.0;
    }
    let ylabel = match panel {
        PlotPanel::Eq => "e_q".to_string(),
        PlotPanel::Er => "e_R".to_string(),
        PlotPanel::Tension => "tension (N)".to_string(),
        PlotPanel::Lateral => "deviation (m)".to_string(),
        PlotPanel::Wind => "wind (m/s), drag power (W)".to_string(),
        PlotPanel::Winch => "m, m/s, N".to_string(),
        _ => format!("position ({unit})"),
    };
    let mut chart = ChartBuilder::on(area)
        .caption(panel.caption(), ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(38)
        .y_label_area_size(62)
        .build_cartesian_2d(t0..t1, y0..y1)
        .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(ylabel)
        .label_style(("sans-serif", 13))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
    let mut labelled = false;
    for c in &curves {
        let style = ShapeStyle::from(&c.color).stroke_width(2);
        let anno = match c.dash.pattern() {
            Some((on, off)) => chart.draw_series(DashedLineSeries::new(
                c.points.iter().copied(),
                on,
                off,
                style,
            )),
            // Segment by segment: plotters joins a wide polyline with
            // mitres, which shoot far past the data at the sharp corners of
            // a spiky signal (an elastic tether's tension).
            None => chart.draw_series(
                c.points
                    .windows(2)
                    .map(|w| PathElement::new(vec![w[0], w[1]], style)),
            ),
        }
        .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        if let Some(l) = &c.label {
            let (color, dash) = (c.color, c.dash);
            anno.label(l.clone()).legend(move |(x, y)| {
                let [a, b, c, d] = dash.swatch();
                let seg = |s: [(i32, i32); 2]| PathElement::new(s.to_vec(), color.stroke_width(2));
                EmptyElement::at((x, y)) + seg(a) + seg(b) + seg(c) + seg(d)
            });
            labelled = true;
        }
    }
    if labelled {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
    }
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    Ok(PanelLayout {
        panel,
        area: (xr.start, yr.start, xr.end, yr.end),
        x_range: (t0, t1),
        y_range: (y0, y1),
    })
}

/// Renders the snapshot strip (PNG only) into `area`.
fn draw_snapshots(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    runs: &[Series],
    times: &[f64],
) -> Result<()> {
    let Some(sc) = runs.iter().find_map(|r| r.scenario.as_ref()) else {
        bail!("the snapshots panel needs a scenario input (not only CSV files)");
    };
    let (w, h) = area.dim_in_pixel();
    let k = times.len().max(1) as u32;
    let cell_w = (w / k).max(16);
    let cell_h = h.saturating_sub(30).max(16);
    area.draw(&Text::new(
        PlotPanel::Snapshots.caption(),
        (10, 4),
        ("sans-serif", 18),
    ))
    .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
    if let Some(t) = times.iter().find(|t| **t > sc.duration + 1e-9) {
        bail!(
            "--snapshots: t = {t} s is past the end of the run ({} s)",
            sc.duration
        );
    }
    crate::physics::run::prepare_lqr_verbose(sc)?;
    let mut sim = crate::physics::sim::Simulation::from_scenario(sc)?;
    let view = crate::view::ScenarioView::new(sc);
    let mut r =
        crate::render::offscreen::Offscreen::new(crate::render::offscreen::OffscreenOptions {
            width: cell_w - 6,
            height: cell_h,
            prefer_software: false,
            msaa: crate::render::gpu::Msaa::Auto,
        })?;
    let mut playback = crate::view::Playback::new();
    let camera = view.default_camera_for((cell_w - 6) as f32 / cell_h as f32);
    let mut sorted: Vec<f64> = times.to_vec();
    sorted.sort_by(f64::total_cmp);
    for (j, &t) in sorted.iter().enumerate() {
        playback.advance(&mut sim, t)?;
        let s = sim.sample();
        playback.observe(&s);
        let opts = crate::view::ViewOptions::from_config(&sc.view);
        let scene = playback.scene(&view, &s, &opts, camera);
        let mut ov = view.overlay(&s, &opts, camera);
        ov.lines.truncate(1);
        let frame = r.render(&scene, Some(&ov))?;
        let rgb: Vec<u8> = frame
            .rgba
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect();
        let elem = BitMapElement::with_owned_buffer(
            (j as i32 * cell_w as i32 + 3, 28),
            (frame.width, frame.height),
            rgb,
        )
        .context("snapshot buffer")?;
        area.draw(&elem).map_err(|e| anyhow::anyhow!("plot: {e}"))?;
    }
    Ok(())
}

/// Parses one time of `--snapshots` (clap's value parser): a finite number ≥ 0.
pub fn parse_time(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a time"))?;
    if !(v.is_finite() && v >= 0.0) {
        return Err(format!("times must be ≥ 0, got {v}"));
    }
    Ok(v)
}

/// The panels drawn when `--panels` is not given: one-link runs have no
/// links to show; longer chains have no e_R worth a panel of its own.
pub fn default_panels(inputs: &[PathBuf], out: &Path) -> Vec<PlotPanel> {
    let scenarios: Vec<_> = inputs
        .iter()
        .filter(|p| p.extension().is_none_or(|e| e != "csv"))
        .filter_map(|p| Scenario::load(p).ok())
        .collect();
    let one_link = !scenarios.is_empty() && scenarios.iter().all(|s| s.model.n() == 1);
    let windy = scenarios
        .iter()
        .any(|s| s.environment.wind.blows() || s.environment.drags());
    let mut v = Vec::new();
    if !scenarios.is_empty() && out.extension().is_some_and(|e| e == "png") {
        v.push(PlotPanel::Snapshots);
    }
    if one_link {
        v.extend([
            PlotPanel::Position,
            PlotPanel::Eq,
            PlotPanel::Er,
            PlotPanel::Tension,
        ]);
    } else {
        v.extend([
            PlotPanel::Position,
            PlotPanel::Eq,
            PlotPanel::Tension,
            PlotPanel::Links,
            PlotPanel::Lateral,
            PlotPanel::Er,
        ]);
    }
    if windy {
        v.push(PlotPanel::Wind);
    }
    v
}

/// The snapshot times when `--snapshots` is not given: spread over the run
/// of the first scenario input.
pub fn default_snapshots(inputs: &[PathBuf]) -> Vec<f64> {
    let d = inputs
        .iter()
        .find_map(|p| Scenario::load(p).ok())
        .map(|s| s.duration)
        .unwrap_or(10.0);
    [0.0, 0.1, 0.25, 0.6, 1.0].iter().map(|f| f * d).collect()
}

/// What `plot` was asked to draw: the panels and snapshots of runs, or
/// the metrics of sweeps (each `None`: the default).
#[derive(Clone, Debug, Default)]
pub struct Choice {
    pub panels: Option<Vec<PlotPanel>>,
    pub snapshots: Option<Vec<f64>>,
    pub metrics: Option<Vec<String>>,
}

/// The `plot` command: fills in the defaults, draws.
pub fn plot_command(
    inputs: Vec<PathBuf>,
    out: PathBuf,
    choice: Choice,
    width: u32,
    panel_height: u32,
) -> Result<()> {
    let Choice {
        panels,
        snapshots,
        metrics,
    } = choice;
    let sweeps = inputs
        .iter()
        .filter(|p| super::sweep_plot::is_sweep_csv(p))
        .count();
    if sweeps > 0 {
        if sweeps < inputs.len() {
            bail!("plot: give either sweep CSVs or runs (scenarios, simulate CSVs), not both");
        }
        if panels.is_some() || snapshots.is_some() {
            bail!(
                "plot: --panels and --snapshots are for runs; a sweep's panels are chosen with --metrics"
            );
        }
        let metrics: Vec<String> = metrics.unwrap_or_else(|| {
            super::sweep_plot::PANELS
                .iter()
                .map(|(m, _)| m.to_string())
                .collect()
        });
        super::sweep_plot::plot_sweeps_of(&inputs, &out, width, panel_height, &metrics)?;
        eprintln!("tetherquad: wrote {}", out.display());
        return Ok(());
    }
    if metrics.is_some() {
        bail!("plot: --metrics is for sweep CSVs; the panels of runs are chosen with --panels");
    }
    let panels = panels.unwrap_or_else(|| default_panels(&inputs, &out));
    let snapshots = snapshots.unwrap_or_else(|| default_snapshots(&inputs));
    plot(&PlotArgs {
        inputs,
        out: out.clone(),
        panels,
        snapshots,
        width,
        panel_height,
    })?;
    eprintln!("tetherquad: wrote {}", out.display());
    Ok(())
}

/// Options of the `plot` command.
#[derive(Clone, Debug)]
pub struct PlotArgs {
    pub inputs: Vec<PathBuf>,
    pub out: PathBuf,
    pub panels: Vec<PlotPanel>,
    pub snapshots: Vec<f64>,
    /// Width of the figure; the height follows from the panel count.
    pub width: u32,
    pub panel_height: u32,
}

/// Draws the figure; returns where each panel went.
pub fn plot(a: &PlotArgs) -> Result<Vec<PanelLayout>> {
    fonts();
    if a.inputs.is_empty() {
        bail!("plot needs at least one scenario or CSV file");
    }
    let runs: Vec<Series> = a
        .inputs
        .iter()
        .map(|p| load_input(p))
        .collect::<Result<_>>()?;
    let svg = match a
        .out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("svg") => true,
        Some("png") => false,
        _ => bail!("--out must end in .png or .svg, got {}", a.out.display()),
    };
    let mut panels = a.panels.clone();
    if svg && panels.contains(&PlotPanel::Snapshots) {
        eprintln!("tetherquad: note: the snapshots panel is drawn in PNG figures only");
        panels.retain(|p| *p != PlotPanel::Snapshots);
    }
    let has_snap = panels.contains(&PlotPanel::Snapshots);
    let charts: Vec<PlotPanel> = panels
        .iter()
        .copied()
        .filter(|p| *p != PlotPanel::Snapshots)
        .collect();
    if charts.is_empty() && !has_snap {
        bail!(
            "nothing to draw: choose at least one panel (the snapshots panel is drawn in PNG figures only)"
        );
    }
    let rows = charts.len().div_ceil(2) as u32;
    let snap_h = if has_snap { a.panel_height } else { 0 };
    let (w, h) = (a.width, rows * a.panel_height + snap_h);
    if w < 200 || h < 100 || w > 10000 || h > 20000 {
        bail!("figure size {w}x{h} is out of range");
    }
    let tmp = crate::io::temp_name(&a.out);
    crate::io::temp::register_temp(&tmp);
    let result = (|| -> Result<Vec<PanelLayout>> {
        let mut layouts = Vec::new();
        if svg {
            let root = SVGBackend::new(&tmp, (w, h)).into_drawing_area();
            root.fill(&WHITE)
                .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
            let areas = root.split_evenly((rows as usize, 2));
            for (p, area) in charts.iter().zip(areas.iter()) {
                layouts.push(draw_panel(area, *p, &runs)?);
            }
            root.present().map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        } else {
            let mut buf = vec![255u8; (w * h * 3) as usize];
            {
                let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
                root.fill(&WHITE)
                    .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
                let (top, rest) = root.split_vertically(snap_h);
                if has_snap {
                    draw_snapshots(&top, &runs, &a.snapshots)?;
                }
                let areas = rest.split_evenly((rows as usize, 2));
                for (p, area) in charts.iter().zip(areas.iter()) {
                    layouts.push(draw_panel(area, *p, &runs)?);
                }
                root.present().map_err(|e| anyhow::anyhow!("plot: {e}"))?;
            }
            let img = image::RgbImage::from_raw(w, h, buf).context("figure buffer")?;
            img.save_with_format(&tmp, image::ImageFormat::Png)
                .with_context(|| format!("cannot write {}", a.out.display()))?;
        }
        Ok(layouts)
    })();
    match result {
        Ok(l) => {
            std::fs::rename(&tmp, &a.out)
                .with_context(|| format!("cannot write {}", a.out.display()))?;
            crate::io::temp::unregister_temp(&tmp);
            Ok(l)
        }
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            crate::io::temp::unregister_temp(&tmp);
            Err(e)
        }
    }
}
