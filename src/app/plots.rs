//! Live plots (egui_plot) over a rolling window, from a bounded history.

use super::physics_thread::{PLOT_INTERVAL, PlotPoint};
use crate::ring::Ring;
use egui_plot::{Legend, Line, Plot, PlotPoints};

/// The most history kept: 60 s at the plot interval. A ring buffer, so a
/// long run's memory stays flat.
pub const HISTORY: usize = (60.0 / PLOT_INTERVAL) as usize + 1;

/// At most this many points are drawn per curve (decimation).
pub const MAX_DRAWN: usize = 1000;

pub struct History {
    points: Ring<PlotPoint>,
}

impl Default for History {
    fn default() -> Self {
        Self {
            points: Ring::new(HISTORY),
        }
    }
}

impl History {
    pub fn push(&mut self, p: PlotPoint) {
        self.points.push(p);
    }

    pub fn clear(&mut self) {
        self.points.clear();
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The points of the last `window` seconds, decimated to ≤ [`MAX_DRAWN`].
    pub fn recent(&self, window: f64) -> Vec<PlotPoint> {
        let points = self.points.items();
        let Some(last) = points.back() else {
            return Vec::new();
        };
        let t0 = last.t - window;
        let start = points.partition_point(|p| p.t < t0);
        let n = points.len() - start;
        let stride = n.div_ceil(MAX_DRAWN).max(1);
        points.range(start..).step_by(stride).copied().collect()
    }
}

fn line<'a>(name: &str, pts: &[PlotPoint], f: impl Fn(&PlotPoint) -> f64) -> Line<'a> {
    Line::new(
        name.to_string(),
        PlotPoints::from_iter(pts.iter().map(|p| [p.t, f(p)]).filter(|p| p[1].is_finite())),
    )
}

/// Five stacked plots with a linked time axis.
pub fn plots_ui(ui: &mut egui::Ui, history: &History, window: f64) {
    let pts = history.recent(window);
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
        p.line(line("e_q", &pts, |p| p.e_q));
        p.line(line("e_ω", &pts, |p| p.e_w));
    });
    plot("errors_attitude").show(ui, |p| {
        p.line(line("e_R", &pts, |p| p.e_r));
        p.line(line("e_Ω", &pts, |p| p.e_big_omega));
    });
    plot("tension").show(ui, |p| {
        p.line(line("T, N", &pts, |p| p.tension));
        p.line(line("T_d, N", &pts, |p| p.tension_d));
    });
    plot("position").show(ui, |p| {
        for (k, name) in ["x", "y", "z"].iter().enumerate() {
            p.line(line(name, &pts, |q| q.x[k]));
            p.line(
                line(&format!("{name}_d"), &pts, |q| q.x_d[k])
                    .style(egui_plot::LineStyle::dashed_dense()),
            );
        }
    });
    plot("thrust").show(ui, |p| {
        p.line(line("f, N", &pts, |p| p.f));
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
        assert!(r.len() <= MAX_DRAWN && r.len() > MAX_DRAWN / 2);
        let r10 = h.recent(10.0);
        assert!(r10.first().unwrap().t >= h.points.items().back().unwrap().t - 10.0 - 1e-9);
    }
}
