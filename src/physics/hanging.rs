//! The `hanging` initial shape: the minimum-potential chain between the
//! pivot and the quadrotor held at a point (Section IV-C).
//!
//! Static balance of each uniform link: if `P_i` is the pull on link i's
//! upper end, `P_{i−1} = P_i + m_i g e3`, and moments about its lower end
//! give `q_i ∥ P_i + ½ m_i g e3` (the mean of its end forces). A stretched
//! (hanging, stable) chain has `q_i = (P_i + ½ m_i g e3)/‖·‖`. The unknown
//! pull of the holder `P_n ∈ R³` is found by damped Newton iteration on
//! `Σ l_i q_i(P_n) = x_h`.

use super::model::Model;
use super::so3::{E3, M3, V3};

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HangingError {
    #[error(
        "the point {0:?} is out of the tether's reach ({1} m): |x| must be < the tether length"
    )]
    OutOfReach([f64; 3], f64),
    #[error("the point {0:?} is at the pivot: no hanging shape")]
    AtPivot([f64; 3]),
    #[error("no hanging shape found for the point {0:?} (Newton did not converge)")]
    NoConvergence([f64; 3]),
}

fn shape(model: &Model, p_top: &V3, q: &mut [V3]) -> V3 {
    let n = model.n();
    let mut p = *p_top;
    let mut x = V3::zeros();
    for i in (0..n).rev() {
        let w = E3 * (model.link_mass[i] * model.g);
        let d = p + w * 0.5;
        q[i] = d / d.norm();
        x += q[i] * model.link_len[i];
        p += w;
    }
    x
}

/// Link directions of the hanging chain with its end held at `x_h`.
pub fn hanging_directions(model: &Model, x_h: &V3) -> Result<Vec<V3>, HangingError> {
    let arr = [x_h.x, x_h.y, x_h.z];
    let len = model.tether_length();
    let r = x_h.norm();
    if r.is_nan() || r >= len * (1.0 - 1e-9) {
        return Err(HangingError::OutOfReach(arr, len));
    }
    if r < 1e-9 * len {
        return Err(HangingError::AtPivot(arr));
    }
    let n = model.n();
    let weight = model.tether_mass() * model.g;
    let mut q = vec![V3::zeros(); n];
    let horiz = V3::new(x_h.x, x_h.y, 0.0);
    let dir_h = if horiz.norm() > 1e-9 {
        horiz / horiz.norm()
    } else {
        V3::x()
    };
    // Start from a few pulls of different size: a slack chain needs a small
    // horizontal pull, a nearly taut one a large pull along x_h.
    for scale in [1.0, 0.1, 10.0, 100.0, 0.01, 1000.0] {
        let mut p = (dir_h * 0.5 + x_h / r) * (weight * scale) - E3 * (0.5 * weight);
        for _ in 0..200 {
            let res = shape(model, &p, &mut q) - x_h;
            if res.norm() < 1e-13 * len {
                return Ok(q);
            }
            // Finite-difference Jacobian of the end point in the pull.
            let hstep = 1e-7 * (p.norm() + weight);
            let mut jac = M3::zeros();
            let mut qs = q.clone();
            for k in 0..3 {
                let mut dp = p;
                dp[k] += hstep;
                let col = (shape(model, &dp, &mut qs) - x_h - res) / hstep;
                jac.set_column(k, &col);
            }
            let Some(step) = jac.try_inverse().map(|ji| -(ji * res)) else {
                break;
            };
            // Backtracking line search on the residual.
            let mut alpha = 1.0;
            let mut improved = false;
            while alpha > 1e-6 {
                let cand = p + step * alpha;
                let r2 = (shape(model, &cand, &mut qs) - x_h).norm();
                if r2.is_finite() && r2 < res.norm() {
                    p = cand;
                    improved = true;
                    break;
                }
                alpha *= 0.5;
            }
            if !improved {
                break;
            }
        }
    }
    Err(HangingError::NoConvergence(arr))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fig5_hanging_shape_reaches_the_point_and_sags() {
        let model = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], 5, 0.3, 5.0).unwrap();
        let xh = V3::new(2.46, 0.0, -0.43);
        let q = hanging_directions(&model, &xh).unwrap();
        let mut x = V3::zeros();
        let mut lowest: f64 = 0.0;
        for (qi, li) in q.iter().zip(&model.link_len) {
            assert!((qi.norm() - 1.0).abs() < 1e-14);
            x += qi * *li;
            lowest = lowest.max(x.z);
        }
        assert!((x - xh).norm() < 1e-10);
        // SPEC §1: the Fig. 5 hanging tether sags 1.78 m below the pivot.
        assert!((lowest - 1.78).abs() < 0.01, "sag {lowest}");
        // Planar: the chain stays in the vertical plane through x_h.
        assert!(q.iter().all(|qi| qi.y.abs() < 1e-12));
    }

    #[test]
    fn hanging_is_lower_in_potential_than_nearby_shapes() {
        let model = Model::uniform(1.0, [1.0; 3], 4, 1.0, 4.0).unwrap();
        let xh = V3::new(2.0, 1.0, -1.0);
        let q = hanging_directions(&model, &xh).unwrap();
        let pot = |q: &[V3]| -> f64 {
            let mut x = V3::zeros();
            let mut u = 0.0;
            for (i, qi) in q.iter().enumerate() {
                u -= model.link_mass[i] * model.g * (x + qi * 0.5 * model.link_len[i]).z;
                x += qi * model.link_len[i];
            }
            u
        };
        let u0 = pot(&q);
        // Move joint 2 (between links 2 and 3) keeping lengths: rotate links
        // 2 and 3 about the axis x_1 → x_3 (the end stays fixed).
        let x1 = q[0] * model.link_len[0];
        let x3 = x1 + q[1] * model.link_len[1] + q[2] * model.link_len[2];
        let axis = (x3 - x1).normalize();
        for ang in [-0.05, 0.05] {
            let rot = crate::physics::so3::exp_so3(&(axis * ang));
            let mut q2 = q.clone();
            q2[1] = rot * q[1];
            q2[2] = rot * q[2];
            assert!(
                pot(&q2) > u0,
                "potential must rise away from the hanging shape"
            );
        }
    }

    #[test]
    fn out_of_reach_is_an_error() {
        let model = Model::uniform(1.0, [1.0; 3], 3, 0.3, 5.0).unwrap();
        assert!(matches!(
            hanging_directions(&model, &V3::new(5.0, 0.0, 0.0)),
            Err(HangingError::OutOfReach(..))
        ));
        assert!(matches!(
            hanging_directions(&model, &V3::zeros()),
            Err(HangingError::AtPivot(..))
        ));
    }
}
