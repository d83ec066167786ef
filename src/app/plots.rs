//! Live plots (egui_plot) over a rolling window, from a bounded history.

use super::physics_thread::{PLOT_INTERVAL, PlotPoint};
use crate::ring::Ring;
use egui_plot::{Legend, Line, Plot, PlotPoints};

/// The most history kept: 60 s at the plot interval. A ring buffer, so a
/// long run's memory stays flat.
pub const HISTORY: usize = (60.0 / PLOT_INTERVAL) as usize + 1;

/// Points drawn per curve per pixel of plot width, at most. Two (the
/// minimum and the maximum of each one-pixel bucket) are all a line can show,
/// and every segment is triangles that a software rasterizer pays for.
pub const POINTS_PER_PIXEL: f64 = 2.0;

/// The plotted points of one run: those of the newest generation seen.
pub struct History {
    points: Ring<PlotPoint>,
    generation: u64,
}

impl Default for History {
    fn default() -> Self {
        Self {
            points: Ring::new(HISTORY),
            generation: 0,
        }
    }
}

impl History {
    /// Takes a point of run `p.generation`: a newer run starts the history
    /// over, a point of an older one (still queued after a reset) is dropped.
    pub fn push(&mut self, p: PlotPoint) {
        self.start_branch(p.generation, p.branched_from);
        if p.generation == self.generation {
            self.points.push(p);
        }
    }

    /// A snapshot of run `generation` arrived: a newer run clears the history.
    pub fn start_run(&mut self, generation: u64) {
        if generation > self.generation {
            self.points.clear();
            self.generation = generation;
        }
    }

    /// A snapshot or a point of run `generation` arrived, which branched
    /// off the run before at `from` (or is a new run: `None`): a newer run
    /// keeps the points up to `from` and drops the later ones.
    pub fn start_branch(&mut self, generation: u64, from: Option<f64>) {
        if generation <= self.generation {
            return;
        }
        match from {
            Some(t) => {
                let kept: Vec<PlotPoint> = self
                    .points
                    .items()
                    .iter()
                    .filter(|p| p.t <= t + 1e-9)
                    .copied()
                    .collect();
                self.points.clear();
                for mut p in kept {
                    p.generation = generation;
                    self.points.push(p);
                }
                self.generation = generation;
            }
            None => self.start_run(generation),
        }
    }

    /// The run whose points are kept.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    pub fn clear(&mut self) {
        self.points.clear();
    }

    /// Every point kept, oldest first.
    pub fn points(&self) -> impl ExactSizeIterator<Item = &PlotPoint> + '_ {
        self.points.items().iter()
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The points of the last `window` seconds, oldest first, borrowed (a
    /// 60 s window is 6000 points: not copied every frame).
    pub fn recent(&self, window: f64) -> std::collections::vec_deque::Iter<'_, PlotPoint> {
        let points = self.points.items();
        let t0 = points.back().map_or(0.0, |last| last.t - window);
        let start = points.partition_point(|p| p.t < t0);
        points.range(start..)
    }
}

/// Min/max decimation of one curve to `buckets` buckets: each bucket keeps
/// its lowest and its highest sample, in time order, so that a spike of a
/// single sample is still drawn (plain striding would drop it). Non-finite
/// values are left out.
pub fn envelope<'a>(
    pts: impl ExactSizeIterator<Item = &'a PlotPoint>,
    buckets: usize,
    f: impl Fn(&PlotPoint) -> f64,
) -> Vec<[f64; 2]> {
    let finite = |p: &PlotPoint| {
        let y = f(p);
        y.is_finite().then_some([p.t, y])
    };
    let buckets = buckets.max(1);
    if pts.len() <= 2 * buckets {
        return pts.filter_map(finite).collect();
    }
    let size = pts.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets);
    // The lowest and the highest sample of the current bucket, with their
    // indices so that they are emitted in time order.
    type Extreme = Option<(usize, [f64; 2])>;
    let flush = |out: &mut Vec<[f64; 2]>, lo: Extreme, hi: Extreme| match (lo, hi) {
        (Some((a, l)), Some((b, h))) if a < b => out.extend([l, h]),
        (Some((a, l)), Some((b, h))) if a > b => out.extend([h, l]),
        (Some((_, l)), _) => out.push(l),
        _ => {}
    };
    let (mut lo, mut hi): (Extreme, Extreme) = (None, None);
    for (k, p) in pts.enumerate() {
        if k % size == 0 {
            flush(&mut out, lo.take(), hi.take());
        }
        let Some(xy) = finite(p) else { continue };
        if lo.is_none_or(|(_, l)| xy[1] < l[1]) {
            lo = Some((k, xy));
        }
        if hi.is_none_or(|(_, h)| xy[1] > h[1]) {
            hi = Some((k, xy));
        }
    }
    flush(&mut out, lo, hi);
    out
}

/// How a panel's vertical axis shows its values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum YAxis {
    /// Powers of ten: the errors, which fall from about 1 to 1e-7 in
    /// Fig. 2 (on a linear axis nothing after 5 s would show).
    Log,
    /// The values, over at least [`MIN_RELATIVE_SPAN`] of their magnitude:
    /// autoscale would blow steady-state rounding noise (1e-8 N on 10 N) up
    /// to the panel's height and read as oscillation.
    Linear,
}

/// The panels, top to bottom: id and vertical axis.
pub const PANELS: [(&str, YAxis); 5] = [
    ("errors_link", YAxis::Log),
    ("errors_attitude", YAxis::Log),
    ("tension", YAxis::Linear),
    ("position", YAxis::Linear),
    ("thrust", YAxis::Linear),
];

/// The smallest span of a linear panel, relative to the largest magnitude
/// it shows.
pub const MIN_RELATIVE_SPAN: f64 = 0.1;

/// The smallest span of a linear panel whose values are all near 0 (N, m).
pub const MIN_ABSOLUTE_SPAN: f64 = 1e-3;

/// Values at or below it (an exact 0, as `e_R` of the simplified model) are
/// drawn at it on a log axis.
pub const LOG_FLOOR: f64 = 1e-16;

/// The vertical coordinate of `y` on `axis` (log10 on a log axis).
pub fn y_on(axis: YAxis, y: f64) -> f64 {
    match axis {
        // An exact zero (e_ω at a start from rest) has no logarithm: it is
        // left out, not drawn at a floor that would stretch the axis.
        YAxis::Log if y.is_finite() && y > 0.0 => y.max(LOG_FLOOR).log10(),
        YAxis::Log => f64::NAN,
        YAxis::Linear => y,
    }
}

/// The range a linear panel must show for `values`: theirs, widened about
/// its middle to [`MIN_RELATIVE_SPAN`] of their magnitude (and
/// [`MIN_ABSOLUTE_SPAN`]) where it is narrower. `None` without finite values.
pub fn linear_y_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .into_iter()
        .filter(|y| y.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| {
            (lo.min(y), hi.max(y))
        });
    if lo > hi {
        return None;
    }
    let span = (MIN_RELATIVE_SPAN * lo.abs().max(hi.abs())).max(MIN_ABSOLUTE_SPAN);
    if hi - lo >= span {
        return Some((lo, hi));
    }
    let mid = 0.5 * (lo + hi);
    Some((mid - 0.5 * span, mid + 0.5 * span))
}

/// The tick label of a log axis at exponent `k`: "1", "10", "1e-7"; none
/// between powers of ten.
pub fn log_tick_label(k: f64) -> String {
    if (k - k.round()).abs() > 1e-9 {
        return String::new();
    }
    match k.round() as i64 {
        0 => "1".into(),
        1 => "10".into(),
        e => format!("1e{e}"),
    }
}

/// Grid marks of a log axis: at powers of ten, every `step` decades with
/// `step` in 1, 2, 5, 10, … so that at most [`LOG_MARKS`] fit (egui_plot
/// leaves the labels out where the marks come closer than a line of text).
fn log_grid(input: egui_plot::GridInput) -> Vec<egui_plot::GridMark> {
    let (lo, hi) = input.bounds;
    let want = ((hi - lo) / LOG_MARKS as f64).max(input.base_step_size);
    let step = [1.0, 2.0, 5.0, 10.0, 20.0, 50.0]
        .into_iter()
        .find(|s| *s >= want)
        .unwrap_or(100.0);
    // Only marks inside the bounds: egui_plot paints the label of any mark
    // it gets, over the neighbouring panel if need be.
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last)
        .map(|k| egui_plot::GridMark {
            value: k as f64 * step,
            step_size: step,
        })
        .collect()
}

/// The most labelled marks on a log axis.
pub const LOG_MARKS: usize = 5;

fn line<'a>(
    name: &str,
    pts: &std::collections::vec_deque::Iter<'_, PlotPoint>,
    buckets: usize,
    axis: YAxis,
    f: impl Fn(&PlotPoint) -> f64,
) -> Line<'a> {
    Line::new(
        name.to_string(),
        PlotPoints::new(envelope(pts.clone(), buckets, |p| y_on(axis, f(p)))),
    )
}

/// The colours of the live plots: Okabe and Ito's palette, told apart with
/// the common colour-vision deficiencies. A reference is drawn in its
/// signal's colour, dashed (x solid, x_d dashed).
pub const VERMILLION: egui::Color32 = egui::Color32::from_rgb(213, 94, 0);
pub const SKY_BLUE: egui::Color32 = egui::Color32::from_rgb(86, 180, 233);
pub const GREEN: egui::Color32 = egui::Color32::from_rgb(0, 158, 115);
pub const ORANGE: egui::Color32 = egui::Color32::from_rgb(230, 159, 0);
pub const BLUE: egui::Color32 = egui::Color32::from_rgb(90, 150, 230);
pub const PURPLE: egui::Color32 = egui::Color32::from_rgb(204, 121, 167);

/// The ghost run's curves: its signal's colour, faint and dotted, one
/// legend entry for all of them.
pub const GHOST_NAME: &str = "ghost (new gains)";

/// One curve of a live plot.
pub struct Series {
    pub name: &'static str,
    /// The unit shown with a value at the scrub cursor ("" for none).
    pub unit: &'static str,
    pub color: egui::Color32,
    /// A reference (dashed, no ghost).
    pub reference: bool,
    pub value: fn(&PlotPoint) -> f64,
}

/// One live plot: its id and axis (from [`PANELS`]), its y axis label with
/// the unit, and its curves.
pub struct PanelSpec {
    pub id: &'static str,
    pub axis: YAxis,
    pub y_label: &'static str,
    pub series: Vec<Series>,
}

const fn series(
    name: &'static str,
    unit: &'static str,
    color: egui::Color32,
    reference: bool,
    value: fn(&PlotPoint) -> f64,
) -> Series {
    Series {
        name,
        unit,
        color,
        reference,
        value,
    }
}

/// The five live plots, top to bottom.
pub fn panel_specs() -> [PanelSpec; 5] {
    [
        PanelSpec {
            id: PANELS[0].0,
            axis: PANELS[0].1,
            y_label: "e_q (–), e_ω (rad/s)",
            series: vec![
                series("e_q", "", VERMILLION, false, |p| p.e_q),
                series("e_ω", "rad/s", SKY_BLUE, false, |p| p.e_w),
            ],
        },
        PanelSpec {
            id: PANELS[1].0,
            axis: PANELS[1].1,
            y_label: "e_R (–), e_Ω (rad/s)",
            series: vec![
                series("e_R", "", VERMILLION, false, |p| p.e_r),
                series("e_Ω", "rad/s", SKY_BLUE, false, |p| p.e_big_omega),
            ],
        },
        PanelSpec {
            id: PANELS[2].0,
            axis: PANELS[2].1,
            y_label: "tension, N",
            series: vec![
                series("T", "N", ORANGE, false, |p| p.tension),
                series("T_d", "N", ORANGE, true, |p| p.tension_d),
            ],
        },
        PanelSpec {
            id: PANELS[3].0,
            axis: PANELS[3].1,
            y_label: "position, m",
            series: vec![
                series("x", "m", VERMILLION, false, |p| p.x[0]),
                series("x_d", "m", VERMILLION, true, |p| p.x_d[0]),
                series("y", "m", GREEN, false, |p| p.x[1]),
                series("y_d", "m", GREEN, true, |p| p.x_d[1]),
                series("z", "m", BLUE, false, |p| p.x[2]),
                series("z_d", "m", BLUE, true, |p| p.x_d[2]),
            ],
        },
        PanelSpec {
            id: PANELS[4].0,
            axis: PANELS[4].1,
            y_label: "thrust f, N",
            series: vec![series("f", "N", PURPLE, false, |p| p.f)],
        },
    ]
}

/// A legend entry: the name, and at the scrub cursor its value there.
pub fn entry_name(s: &Series, axis: YAxis, at: Option<&PlotPoint>) -> String {
    match at.map(|p| (s.value)(p)) {
        Some(v) if v.is_finite() => {
            let v = match axis {
                YAxis::Log => format!("{v:.2e}"),
                YAxis::Linear => super::widgets::bounded(v, 3),
            };
            match s.unit {
                "" => format!("{} = {v}", s.name),
                u => format!("{} = {v} {u}", s.name),
            }
        }
        _ => s.name.to_string(),
    }
}

/// The live plots of the recent `window` seconds, the ghost run's beside
/// them, and (while scrubbing) a cursor at the instant `shown` with every
/// value there in the legends. The y axes follow the data (only the time
/// axis can be dragged or zoomed), log axes leave out exact zeros, and the
/// legends sit at the left, away from the newest data. Returns each plot's
/// bounds (x: time, y: on the plot's axis), for the tests.
pub fn plots_ui(
    ui: &mut egui::Ui,
    history: &History,
    ghost: Option<&History>,
    shown: Option<f64>,
    window: f64,
) -> Vec<egui_plot::PlotBounds> {
    let pts = history.recent(window);
    let t_end = history.points().last().map_or(0.0, |p| p.t);
    // The ghost over the same span: up to the live run's time.
    let ghost_pts = ghost.map(|g| {
        let points = g.points.items();
        let a = points.partition_point(|p| p.t < t_end - window);
        let b = points.partition_point(|p| p.t <= t_end + 1e-9);
        points.range(a..b)
    });
    let at = shown.and_then(|t| {
        history
            .points()
            .min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs()))
    });
    // Two points (lowest and highest) per bucket, POINTS_PER_PIXEL per
    // physical pixel of width.
    let buckets = (ui.available_width() as f64 * ui.pixels_per_point() as f64 * POINTS_PER_PIXEL
        / 2.0)
        .ceil()
        .max(16.0) as usize;
    let group = egui::Id::unique("tetherquad-time");
    let specs = panel_specs();
    let h = ((ui.available_height() - 40.0) / specs.len() as f32).max(60.0);
    let mut bounds = Vec::with_capacity(specs.len());
    for (k, spec) in specs.iter().enumerate() {
        let axis = spec.axis;
        let corner = match axis {
            // Errors start high and decay: the bottom left is free.
            YAxis::Log => egui_plot::Corner::LeftBottom,
            YAxis::Linear => egui_plot::Corner::LeftTop,
        };
        let mut p = Plot::new(spec.id)
            .height(h)
            .legend(Legend::default().position(corner))
            .link_axis(group, [true, false])
            .link_cursor(group, [true, false])
            .allow_scroll(false)
            .allow_drag([true, false])
            .allow_zoom([true, false])
            .auto_bounds([true, true])
            .y_axis_label(spec.y_label);
        if k + 1 == specs.len() {
            p = p.x_axis_label("t, s");
        }
        p = match axis {
            YAxis::Log => p
                .y_grid_spacer(log_grid)
                .y_axis_formatter(|mark, _| log_tick_label(mark.value))
                .label_formatter(|pos| match pos {
                    egui_plot::HoverPosition::NearDataPoint {
                        plot_name,
                        position,
                        ..
                    } => Some(format!(
                        "{plot_name}: {:.3e} at t = {:.2} s",
                        10f64.powf(position.y),
                        position.x
                    )),
                    _ => None,
                }),
            YAxis::Linear => {
                let range = linear_y_range(
                    pts.clone()
                        .flat_map(|q| spec.series.iter().map(move |s| (s.value)(q))),
                );
                match range {
                    Some((lo, hi)) => p.include_y(lo).include_y(hi),
                    None => p,
                }
            }
        };
        let r = p.show(ui, |p| {
            if let Some(t) = shown {
                p.vline(egui_plot::VLine::new("shown", t).color(egui::Color32::YELLOW));
            }
            for s in &spec.series {
                let mut l =
                    line(&entry_name(s, axis, at), &pts, buckets, axis, s.value).color(s.color);
                if s.reference {
                    l = l.style(egui_plot::LineStyle::dashed_dense());
                }
                p.line(l);
            }
            if let Some(g) = &ghost_pts {
                for s in spec.series.iter().filter(|s| !s.reference) {
                    p.line(
                        line(GHOST_NAME, g, 256, axis, s.value)
                            .color(s.color.gamma_multiply(0.45))
                            .style(egui_plot::LineStyle::dotted_dense())
                            .width(2.0),
                    );
                }
            }
        });
        bounds.push(*r.transform.bounds());
    }
    bounds
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn history_is_bounded_and_decimated() {
        let mut h = History::default();
        for k in 0..(3 * HISTORY) {
            h.push(PlotPoint {
                t: k as f64 * PLOT_INTERVAL,
                ..Default::default()
            });
        }
        assert_eq!(h.len(), HISTORY);
        let r = h.recent(60.0);
        assert!(r.len() >= HISTORY - 2);
        let mut r10 = h.recent(10.0);
        assert!(r10.next().unwrap().t >= h.points.items().back().unwrap().t - 10.0 - 1e-9);
        assert!(
            (999..=1001).contains(&r10.len()),
            "10 s at the plot interval"
        );
        let drawn = envelope(r, 300, |p| p.t.sin());
        assert!(drawn.len() <= 600 && drawn.len() > 300, "{}", drawn.len());
    }

    #[test]
    fn errors_are_on_log_axes_and_linear_panels_keep_a_span() {
        for (id, axis) in PANELS {
            let want = if id.starts_with("errors") {
                YAxis::Log
            } else {
                YAxis::Linear
            };
            assert_eq!(axis, want, "{id}");
        }
        // Fig. 2's e_q from 1 to 1e-7: seven decades, evenly spaced.
        assert_eq!(y_on(YAxis::Log, 1e-7), -7.0);
        assert!(y_on(YAxis::Log, 0.0).is_nan(), "an exact zero is left out");
        assert_eq!(y_on(YAxis::Log, 1e-300), -16.0);
        assert!(y_on(YAxis::Log, f64::NAN).is_nan());
        assert_eq!(log_tick_label(-7.0), "1e-7");
        assert_eq!(log_tick_label(0.0), "1");
        assert_eq!(log_tick_label(-6.5), "");
        let marks = log_grid(egui_plot::GridInput {
            bounds: (-7.3, 0.2),
            base_step_size: 0.01,
        });
        let values: Vec<f64> = marks.iter().map(|m| m.value).collect();
        assert_eq!(values, [-6.0, -4.0, -2.0, 0.0]);
        // Sixteen decades (an exact zero drawn at 1e-16): every fifth.
        let marks = log_grid(egui_plot::GridInput {
            bounds: (-16.5, 0.5),
            base_step_size: 0.01,
        });
        let values: Vec<f64> = marks.iter().map(|m| m.value).collect();
        assert_eq!(values, [-15.0, -10.0, -5.0, 0.0]);
        // T = 10 N ± 1e-8 at steady state: at least 1 N shown, about 10 N.
        let (lo, hi) = linear_y_range([10.0 - 1e-8, 10.0, 10.0 + 1e-8]).unwrap();
        assert!(
            hi - lo >= 1.0 - 1e-12 && lo < 10.0 && hi > 10.0,
            "{lo} {hi}"
        );
        assert!((0.5 * (lo + hi) - 10.0).abs() < 1e-9);
        // A real swing is shown as it is.
        assert_eq!(linear_y_range([5.0, 21.0, f64::NAN]), Some((5.0, 21.0)));
        // Near zero: the absolute floor.
        let (lo, hi) = linear_y_range([1e-12, -1e-12]).unwrap();
        assert!((hi - lo - MIN_ABSOLUTE_SPAN).abs() < 1e-15);
        assert_eq!(linear_y_range([f64::NAN]), None);
    }

    #[test]
    fn points_of_an_older_run_are_dropped() {
        let at = |generation, t| PlotPoint {
            generation,
            t,
            ..Default::default()
        };
        let mut h = History::default();
        h.push(at(0, 0.0));
        h.push(at(0, 7.0));
        // A reset: the new run's first point clears the old run.
        h.push(at(1, 0.0));
        // Old points still queued behind it are dropped.
        h.push(at(0, 7.01));
        h.push(at(1, 0.01));
        let ts: Vec<_> = h.points().map(|p| (p.generation, p.t)).collect();
        assert_eq!(ts, [(1, 0.0), (1, 0.01)]);
        // A snapshot of a newer run clears before any of its points.
        h.start_run(2);
        assert!(h.is_empty());
        h.push(at(1, 0.02));
        assert!(h.is_empty());
    }

    #[test]
    fn envelope_keeps_a_one_sample_spike_and_time_order() {
        let pts: Vec<PlotPoint> = (0..6000)
            .map(|k| PlotPoint {
                t: k as f64 * PLOT_INTERVAL,
                tension: if k == 4321 {
                    50.0
                } else if k == 1234 {
                    f64::NAN
                } else {
                    5.0
                },
                ..Default::default()
            })
            .collect();
        let drawn = envelope(pts.iter(), 200, |p| p.tension);
        assert!(drawn.len() <= 400);
        let peak = drawn
            .iter()
            .find(|p| p[1] == 50.0)
            .expect("the spike is drawn");
        assert!((peak[0] - 43.21).abs() < 1e-9);
        assert!(drawn.windows(2).all(|w| w[0][0] < w[1][0]), "time order");
        assert!(drawn.iter().all(|p| p[1].is_finite()));
        // Few points: drawn as they are.
        assert_eq!(envelope(pts[..100].iter(), 200, |p| p.tension).len(), 100);
        // The last, partial bucket is drawn too.
        let tail = envelope(pts[..601].iter(), 200, |p| p.t);
        assert_eq!(tail.last().unwrap()[0], pts[600].t);
    }
}
