//! The window's live plots (egui_plot, headless): what their axes show is
//! checked against the data put in, computed here.

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use tetherquad::app::physics_thread::PlotPoint;
use tetherquad::app::plots::{GHOST_NAME, History, PANELS, YAxis, panel_specs, plots_ui};

mod common;

/// What the harness holds: the history, the ghost's and the last bounds.
type Drawn = (History, Option<History>, Vec<egui_plot::PlotBounds>);

/// The plots of `history` (and `ghost`), drawn headless; each plot's bounds.
fn draw(
    history: History,
    ghost: Option<History>,
    shown: Option<f64>,
) -> (Harness<'static, Drawn>, Vec<egui_plot::PlotBounds>) {
    let mut h = Harness::builder()
        .with_size(egui::vec2(400.0, 900.0))
        .build_ui_state(
            move |ui, s: &mut Drawn| {
                s.2 = plots_ui(ui, &s.0, s.1.as_ref(), shown, 20.0);
            },
            (history, ghost, Vec::new()),
        );
    h.run();
    h.run();
    let b = h.state().2.clone();
    (h, b)
}

fn point(t: f64, f: impl Fn(&mut PlotPoint)) -> PlotPoint {
    let mut p = PlotPoint {
        t,
        ..Default::default()
    };
    f(&mut p);
    p
}

/// Fig. 2 to its steady state: the error plots span the data's decades (the
/// exact zero of e_ω at t = 0 is left out, not drawn at 1e-16), and every
/// linear plot holds all its values.
#[test]
fn the_plots_draw_a_steady_run_on_log_and_linear_axes() {
    let sc = common::shipped(0);
    let mut history = History::default();
    tetherquad::physics::run::run::<anyhow::Error>(&sc, 10, |s| {
        let mut p = PlotPoint::of(s, 0);
        if s.t == 0.0 {
            // As a start from rest gives: an exact zero on a log axis.
            p.e_w = 0.0;
        }
        history.push(p);
        Ok(())
    })
    .unwrap();
    let pts: Vec<PlotPoint> = history.points().copied().collect();
    let (_, bounds) = draw(history, None, None);
    let specs = panel_specs();
    assert_eq!(bounds.len(), PANELS.len());
    for (spec, b) in specs.iter().zip(&bounds) {
        let values: Vec<f64> = pts
            .iter()
            .flat_map(|p| spec.series.iter().map(|s| (s.value)(p)))
            .filter(|v| v.is_finite())
            .collect();
        let (lo, hi) = match spec.axis {
            YAxis::Log => {
                let pos: Vec<f64> = values
                    .iter()
                    .filter(|v| **v > 0.0)
                    .map(|v| v.log10())
                    .collect();
                (
                    pos.iter().copied().fold(f64::INFINITY, f64::min),
                    pos.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                )
            }
            YAxis::Linear => (
                values.iter().copied().fold(f64::INFINITY, f64::min),
                values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            ),
        };
        let (min, max) = (b.min()[1], b.max()[1]);
        assert!(
            min <= lo && max >= hi,
            "{}: [{min}, {max}] does not hold [{lo}, {hi}]",
            spec.id
        );
        let span = (hi - lo).max(1e-3);
        assert!(
            max - min < 1.5 * span + 1.0,
            "{}: [{min}, {max}] is far wider than the data's [{lo}, {hi}]",
            spec.id
        );
        // The time axis is the run's.
        assert!(
            b.min()[0] <= 0.0 && b.max()[0] >= 10.0 - 1e-9,
            "{}",
            spec.id
        );
    }
}

/// A tension that leaves the top of its plot rescales it.
#[test]
fn a_plot_whose_data_leaves_its_top_rescales() {
    let mut history = History::default();
    for k in 0..500 {
        history.push(point(k as f64 * 0.01, |p| {
            p.tension = 10.0 + 0.1 * (k as f64 * 0.1).sin();
            p.tension_d = 10.0;
        }));
    }
    let (mut h, before) = draw(history, None, None);
    assert!(before[2].max()[1] < 12.0, "{:?}", before[2]);
    for k in 500..600 {
        h.state_mut().0.push(point(k as f64 * 0.01, |p| {
            p.tension = 35.0;
            p.tension_d = 10.0;
        }));
    }
    h.run();
    h.run();
    let after = h.state().2.clone();
    assert!(after[2].max()[1] >= 35.0, "{:?}", after[2]);
}

/// While scrubbing, every legend gives its value at the cursor, and the
/// ghost's curves have one legend entry.
#[test]
fn the_legends_give_the_values_at_the_scrub_cursor() {
    let mut history = History::default();
    let mut ghost = History::default();
    for k in 0..300 {
        let t = k as f64 * 0.01;
        history.push(point(t, |p| {
            p.tension = 10.0 + t;
            p.tension_d = 10.0;
            p.e_q = 0.5 * (-t).exp();
            p.x = [1.0, 2.0 * t, -5.0];
        }));
        ghost.push(point(t, |p| p.tension = 9.0));
    }
    let (h, _) = draw(history, Some(ghost), Some(1.5));
    for want in [
        "T = 11.500 N",
        "T_d = 10.000 N",
        "y = 3.000 m",
        "z = -5.000 m",
    ] {
        assert!(h.query_by_label(want).is_some(), "no legend entry {want:?}");
    }
    let e_q = format!("e_q = {:.2e}", 0.5 * (-1.5f64).exp());
    assert!(h.query_by_label(&e_q).is_some(), "no legend entry {e_q:?}");
    assert!(h.query_all_by_label(GHOST_NAME).count() >= 1);
}

/// A reference has its signal's colour, dashed; the signals of a plot have
/// colours well apart from each other.
#[test]
fn references_share_their_signals_colour_and_signals_differ() {
    for spec in panel_specs() {
        let signals: Vec<_> = spec.series.iter().filter(|s| !s.reference).collect();
        for r in spec.series.iter().filter(|s| s.reference) {
            let base = r.name.trim_end_matches("_d");
            let s = signals
                .iter()
                .find(|s| s.name == base)
                .unwrap_or_else(|| panic!("{}", r.name));
            assert_eq!(s.color, r.color, "{} and {}", s.name, r.name);
        }
        for (i, a) in signals.iter().enumerate() {
            for b in &signals[i + 1..] {
                let [ar, ag, ab, _] = a.color.to_array();
                let [br, bg, bb, _] = b.color.to_array();
                let d = (ar as f64 - br as f64).abs()
                    + (ag as f64 - bg as f64).abs()
                    + (ab as f64 - bb as f64).abs();
                assert!(d > 120.0, "{} and {} look alike", a.name, b.name);
            }
        }
    }
}
