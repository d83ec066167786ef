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
        self.start_run(p.generation);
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

fn line<'a>(
    name: &str,
    pts: &std::collections::vec_deque::Iter<'_, PlotPoint>,
    buckets: usize,
    f: impl Fn(&PlotPoint) -> f64,
) -> Line<'a> {
    Line::new(
        name.to_string(),
        PlotPoints::new(envelope(pts.clone(), buckets, f)),
    )
}

/// Five stacked plots with a linked time axis.
pub fn plots_ui(ui: &mut egui::Ui, history: &History, window: f64) {
    let pts = history.recent(window);
    // One min/max pair per pixel column of the plot.
    let buckets = (ui.available_width() as f64 * ui.pixels_per_point() as f64 * POINTS_PER_PIXEL
        / 2.0)
        .ceil()
        .max(16.0) as usize;
    let group = egui::Id::unique("tetherquad-time");
    let h = ((ui.available_height() - 20.0) / 5.0).max(60.0);
    let plot = |id: &str| {
        Plot::new(id)
            .height(h)
            .legend(Legend::default())
            .link_axis(group, [true, false])
            .link_cursor(group, [true, false])
            .allow_scroll(false)
    };
    plot("errors_link").show(ui, |p| {
        p.line(line("e_q", &pts, buckets, |p| p.e_q));
        p.line(line("e_ω", &pts, buckets, |p| p.e_w));
    });
    plot("errors_attitude").show(ui, |p| {
        p.line(line("e_R", &pts, buckets, |p| p.e_r));
        p.line(line("e_Ω", &pts, buckets, |p| p.e_big_omega));
    });
    plot("tension").show(ui, |p| {
        p.line(line("T, N", &pts, buckets, |p| p.tension));
        p.line(line("T_d, N", &pts, buckets, |p| p.tension_d));
    });
    plot("position").show(ui, |p| {
        for (k, name) in ["x", "y", "z"].iter().enumerate() {
            p.line(line(name, &pts, buckets, |q| q.x[k]));
            p.line(
                line(&format!("{name}_d"), &pts, buckets, |q| q.x_d[k])
                    .style(egui_plot::LineStyle::dashed_dense()),
            );
        }
    });
    plot("thrust").show(ui, |p| {
        p.line(line("f, N", &pts, buckets, |p| p.f));
    });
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
