//! How `plot` strokes its curves (solid, dashed, dotted) and draws their
//! legend swatches, so that a reference and the third component of a panel
//! are told apart in the plot and in its legend.

/// How a curve is stroked: a signal solid, its reference dashed, a third
/// component dotted (the links panel's x, y, z).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dash {
    Solid,
    Dashed,
    Dotted,
}

impl Dash {
    /// The dash and gap lengths, pixels (`None`: solid).
    pub fn pattern(self) -> Option<(u32, u32)> {
        match self {
            Dash::Solid => None,
            Dash::Dashed => Some((6, 4)),
            Dash::Dotted => Some((2, 3)),
        }
    }

    /// The legend's swatch, 18 px long, as four segments relative to its
    /// left end (repeated where the pattern has fewer): the curve's own
    /// dash pattern, so T (solid) and T_d (dashed) are told apart there.
    pub fn swatch(self) -> [[(i32, i32); 2]; 4] {
        match self {
            Dash::Solid => [
                [(0, 0), (5, 0)],
                [(5, 0), (10, 0)],
                [(10, 0), (14, 0)],
                [(14, 0), (18, 0)],
            ],
            Dash::Dashed => [
                [(0, 0), (6, 0)],
                [(11, 0), (18, 0)],
                [(0, 0), (6, 0)],
                [(11, 0), (18, 0)],
            ],
            Dash::Dotted => [
                [(0, 0), (2, 0)],
                [(5, 0), (7, 0)],
                [(10, 0), (12, 0)],
                [(15, 0), (17, 0)],
            ],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::plot::{PlotPanel, Series, curves};

    /// The links panel strokes x, y, z three ways, the tension panel T and
    /// T_d two ways, and a swatch shows its curve's pattern.
    #[test]
    fn each_curve_of_a_panel_has_its_own_style_and_swatch() {
        let n = 5;
        let s = Series {
            label: "run".into(),
            t: vec![0.0, 1.0],
            x: vec![[0.0; 3]; 2],
            x_d: vec![[0.0; 3]; 2],
            e_q: vec![0.0; 2],
            e_r: vec![0.0; 2],
            tension: vec![1.0; 2],
            tension_d: vec![1.0; 2],
            links: vec![vec![[0.0; 3]; n]; 2],
            anchor: vec![],
            wind: vec![],
            drag_power: vec![],
            winch: vec![],
            scenario: None,
        };
        let (links, _) = curves(PlotPanel::Links, std::slice::from_ref(&s));
        assert!(!links.is_empty());
        for three in links.chunks(3) {
            let styles: Vec<Dash> = three.iter().map(|c| c.dash).collect();
            assert_eq!(styles, [Dash::Solid, Dash::Dashed, Dash::Dotted]);
            assert!(three.iter().all(|c| c.color == three[0].color));
        }
        let (t, _) = curves(PlotPanel::Tension, std::slice::from_ref(&s));
        assert_eq!(t.len(), 2);
        assert_ne!(t[0].dash, t[1].dash);
        // Ink along the 18 px: solid covers it, dashed leaves gaps, dotted more.
        let ink = |d: Dash| {
            let mut covered = [false; 19];
            for [(a, _), (b, _)] in d.swatch() {
                for x in a..=b {
                    covered[x as usize] = true;
                }
            }
            covered.iter().filter(|c| **c).count()
        };
        assert_eq!(ink(Dash::Solid), 19);
        assert!(ink(Dash::Dashed) < 19 && ink(Dash::Dashed) > ink(Dash::Dotted));
    }
}
