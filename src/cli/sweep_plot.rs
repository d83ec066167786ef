//! `tetherquad plot SWEEP.csv... --out FIG.png`: the figure of a study made
//! with `sweep`. A CSV with a `status` column is a sweep: its first column
//! (the first `--set` key) is the x axis, every other key column splits the
//! rows into curves, and three panels show `rms_lateral_x1`,
//! `rms_lateral_x3` and `tension_range` against it (runs that diverged are
//! left out of their curve).

use anyhow::{Context, Result, bail};
use plotters::prelude::*;
use std::path::Path;

/// Columns every sweep CSV has after its keys (the first is `final_eq`).
const FIRST_RESULT: &str = "final_eq";

/// The metrics drawn, with their panel captions and units.
pub const PANELS: [(&str, &str); 3] = [
    (
        "rms_lateral_x1",
        "RMS lateral deviation of x_1 after 5 s (m)",
    ),
    (
        "rms_lateral_x3",
        "RMS lateral deviation of x_3 after 5 s (m)",
    ),
    ("tension_range", "Tension range max T - min T after 5 s (N)"),
];

/// The captions of the other metrics a sweep writes, for `--metrics`
/// (a column not listed here is captioned by its name).
pub const CAPTIONS: [(&str, &str); 7] = [
    ("final_eq", "Final tether direction error e_q"),
    ("final_eR", "Final attitude error e_R"),
    ("final_tension_error", "Final |T - T_d| (N)"),
    ("max_tension", "Largest tension (N)"),
    (
        "max_lateral",
        "Largest lateral deviation of a joint after 5 s (m)",
    ),
    ("final_position_error", "Final position error |x - x_d| (m)"),
    ("max_moment", "Largest body moment |M| (N m)"),
];

fn caption_of(metric: &str) -> String {
    PANELS
        .iter()
        .chain(&CAPTIONS)
        .find(|(m, _)| *m == metric)
        .map_or_else(|| metric.to_string(), |(_, c)| c.to_string())
}

/// Whether `path` is a CSV written by `sweep` (its header has `status`).
pub fn is_sweep_csv(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
        && std::fs::read_to_string(path)
            .ok()
            .and_then(|t| {
                t.lines()
                    .next()
                    .map(|h| h.split(',').any(|c| c == "status"))
            })
            .unwrap_or(false)
}

/// One curve: its label and its (x, y) points per metric.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepCurve {
    pub label: String,
    pub points: Vec<Vec<(f64, f64)>>,
}

/// Splits a CSV line at the commas outside double quotes.
fn fields(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted) = (Vec::new(), String::new(), false);
    for ch in line.chars() {
        match ch {
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut cur)),
            c => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// Reads a sweep CSV into curves of [`PANELS`]' metrics (label prefix: the
/// file's stem); also returns the name of the x key.
pub fn read_sweep(path: &Path) -> Result<(String, Vec<SweepCurve>)> {
    let metrics: Vec<String> = PANELS.iter().map(|(m, _)| m.to_string()).collect();
    read_sweep_of(path, &metrics)
}

/// [`read_sweep`] for the columns `metrics`, one point list each.
pub fn read_sweep_of(path: &Path, metrics: &[String]) -> Result<(String, Vec<SweepCurve>)> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read", path.display()))?;
    let mut lines = text.lines();
    let header = fields(lines.next().context("empty CSV")?);
    let keys = header
        .iter()
        .position(|c| c == FIRST_RESULT)
        .filter(|&k| k >= 1)
        .with_context(|| {
            format!(
                "{}: not a sweep CSV (no key before {FIRST_RESULT})",
                path.display()
            )
        })?;
    let col = |name: &str| {
        header
            .iter()
            .position(|c| c == name)
            .with_context(|| format!("{}: no column {name:?}", path.display()))
    };
    let metric_cols = metrics
        .iter()
        .map(|m| {
            let c = col(m)?;
            if c < keys {
                bail!(
                    "{}: {m:?} is a key of the sweep, not a metric",
                    path.display()
                );
            }
            Ok(c)
        })
        .collect::<Result<Vec<_>>>()?;
    let status = col("status")?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut curves: Vec<SweepCurve> = Vec::new();
    for (k, line) in lines.enumerate() {
        let v = fields(line);
        if v.len() != header.len() {
            bail!(
                "{}: line {}: {} values for {} columns",
                path.display(),
                k + 2,
                v.len(),
                header.len()
            );
        }
        if v[status] != "ok" {
            continue;
        }
        let x: f64 = v[0].parse().with_context(|| {
            format!(
                "{}: line {}: {:?} is not a number",
                path.display(),
                k + 2,
                v[0]
            )
        })?;
        let rest: Vec<String> = (1..keys)
            .map(|c| format!("{} = {}", header[c], v[c]))
            .collect();
        let label = if rest.is_empty() {
            stem.clone()
        } else {
            format!("{stem}: {}", rest.join(", "))
        };
        let i = match curves.iter().position(|c| c.label == label) {
            Some(i) => i,
            None => {
                curves.push(SweepCurve {
                    label,
                    points: vec![Vec::new(); metrics.len()],
                });
                curves.len() - 1
            }
        };
        for (m, &c) in metric_cols.iter().enumerate() {
            let y: f64 = v[c].parse().unwrap_or(f64::NAN);
            if y.is_finite() {
                curves[i].points[m].push((x, y));
            }
        }
    }
    Ok((header[0].clone(), curves))
}

pub const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
];

/// Where a panel of the sweep figure drew: its plotting area (left, top,
/// right, bottom, pixels of the whole figure) and the value ranges mapped
/// onto it, for the tests.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepLayout {
    pub area: (i32, i32, i32, i32),
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
    /// The y axis is logarithmic (positive values over two decades).
    pub log_y: bool,
}

/// Width of the legend column right of each panel's plot, pixels: the
/// legend sits beside the points, never over them.
pub fn legend_width(figure_width: u32) -> u32 {
    (figure_width / 4).clamp(120, 240)
}

/// Draws the sweep figure (PNG) of `inputs` into `out`, atomically, with
/// [`PANELS`]' metrics; returns where each panel drew.
pub fn plot_sweeps(
    inputs: &[std::path::PathBuf],
    out: &Path,
    width: u32,
    panel_height: u32,
) -> Result<Vec<SweepLayout>> {
    let metrics: Vec<String> = PANELS.iter().map(|(m, _)| m.to_string()).collect();
    plot_sweeps_of(inputs, out, width, panel_height, &metrics)
}

/// [`plot_sweeps`] with one panel per column of `metrics`.
pub fn plot_sweeps_of(
    inputs: &[std::path::PathBuf],
    out: &Path,
    width: u32,
    panel_height: u32,
    metrics: &[String],
) -> Result<Vec<SweepLayout>> {
    if metrics.is_empty() {
        bail!("plot: --metrics names no column");
    }
    if !out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
    {
        bail!("a sweep figure is written as .png, got {}", out.display());
    }
    super::plot::fonts();
    let mut x_key = String::new();
    let mut curves = Vec::new();
    for p in inputs {
        let (k, c) = read_sweep_of(p, metrics)?;
        x_key = k;
        curves.extend(c);
    }
    let (w, h) = (width, panel_height * metrics.len() as u32);
    if w < 200 || h < 100 || w > 10000 || h > 20000 {
        bail!("figure size {w}x{h} is out of range");
    }
    let mut buf = vec![255u8; (w * h * 3) as usize];
    let mut layouts = Vec::new();
    let lw = legend_width(w);
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        for (m, area) in root.split_evenly((metrics.len(), 1)).iter().enumerate() {
            let pts = curves.iter().flat_map(|c| c.points[m].iter());
            let (mut x0, mut x1, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
            let mut y_min = f64::INFINITY;
            for &(x, y) in pts {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y1 = y1.max(y);
                y_min = y_min.min(y);
            }
            if !x0.is_finite() {
                (x0, x1) = (0.0, 1.0);
            } else if x1 <= x0 {
                x1 = x0 + 1.0;
            }
            // Positive values over more than two decades: a log axis, where
            // a linear one would flatten all but the largest to its floor.
            let log = y_min > 0.0 && y1 / y_min > 100.0;
            let (y0, y1) = if log {
                (y_min / 1.3, y1 * 1.3)
            } else {
                (0.0, if y1 > 0.0 { y1 * 1.08 } else { 1.0 })
            };
            let builder = || {
                let mut b = ChartBuilder::on(area);
                b.caption(caption_of(&metrics[m]), ("sans-serif", 18))
                    .margin(10)
                    .margin_right(lw + 10)
                    .x_label_area_size(38)
                    .y_label_area_size(62);
                b
            };
            // The same drawing on either y axis.
            macro_rules! draw {
                ($y:expr) => {{
                    let mut chart = builder()
                        .build_cartesian_2d(x0..x1, $y)
                        .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
                    chart
                        .configure_mesh()
                        .x_desc(x_key.as_str())
                        .label_style(("sans-serif", 13))
                        .light_line_style(RGBColor(235, 235, 235))
                        .draw()
                        .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
                    for (i, c) in curves.iter().enumerate() {
                        let color = PALETTE[i % PALETTE.len()];
                        let style = ShapeStyle::from(&color).stroke_width(2);
                        chart
                            .draw_series(LineSeries::new(c.points[m].iter().copied(), style))
                            .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
                        chart
                            .draw_series(
                                c.points[m]
                                    .iter()
                                    .map(|&p| Circle::new(p, 3, color.filled())),
                            )
                            .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
                    }
                    chart.plotting_area().get_pixel_range()
                }};
            }
            let (xr, yr) = if log {
                draw!((y0..y1).log_scale())
            } else {
                draw!(y0..y1)
            };
            // The legend in its own column at the right, beside the plot.
            let ay = area.get_base_pixel().1;
            layouts.push(SweepLayout {
                area: (xr.start, yr.start, xr.end, yr.end),
                x_range: (x0, x1),
                y_range: (y0, y1),
                log_y: log,
            });
            let left = area.dim_in_pixel().0 as i32 - lw as i32;
            for (i, c) in curves.iter().enumerate() {
                let color = PALETTE[i % PALETTE.len()];
                let y = yr.start - ay + 8 + 18 * i as i32;
                area.draw(&PathElement::new(
                    vec![(left, y), (left + 18, y)],
                    color.stroke_width(2),
                ))
                .and_then(|_| area.draw(&Circle::new((left + 9, y), 3, color.filled())))
                .and_then(|_| {
                    area.draw(&Text::new(
                        c.label.clone(),
                        (left + 24, y - 7),
                        ("sans-serif", 13).into_font().color(&BLACK),
                    ))
                })
                .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
            }
        }
        root.present().map_err(|e| anyhow::anyhow!("plot: {e}"))?;
    }
    let img = image::RgbImage::from_raw(w, h, buf).context("figure buffer")?;
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .context("encoding the figure")?;
    let mut f = crate::io::AtomicFile::create(out)?;
    std::io::Write::write_all(&mut f, &png)?;
    f.commit()
        .with_context(|| format!("cannot write {}", out.display()))?;
    Ok(layouts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoted_fields_keep_their_commas() {
        assert_eq!(
            fields("1,\"[0, 1, 0]\",ok"),
            vec!["1".to_string(), "[0, 1, 0]".into(), "ok".into()]
        );
    }
}
