//! Continuous-time LQR: the algebraic Riccati equation
//! `AᵀX + XA − X B R⁻¹ Bᵀ X + Q = 0` solved by the matrix sign function of
//! the Hamiltonian (Roberts 1971, with Byers' determinant scaling).
//!
//! No well-kept Rust crate solves the continuous-time ARE on nalgebra
//! matrices, so this is a small module. The sign function was chosen over a
//! Schur method because nalgebra has no *ordered* Schur form; the Newton
//! iteration `Z ← (cZ + (cZ)⁻¹)/2` needs only inverses, converges
//! quadratically, and the stable invariant subspace of `H` is the null space
//! of `sign(H) + I`. On a long chain the sign function's rounding leaves a
//! residual near 1e-7, so up to three Newton (Kleinman) steps follow, each a
//! Lyapunov equation of the closed loop solved by the same sign iteration at
//! half the order. Tests check the Riccati residual and that `A − BK` is
//! Hurwitz.

use nalgebra::DMatrix;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LqrError {
    #[error("R is not invertible")]
    SingularR,
    #[error(
        "the Hamiltonian has eigenvalues on the imaginary axis (system not stabilizable/detectable)"
    )]
    NoConvergence,
    #[error("the Riccati solution is not accurate (residual {0:.2e})")]
    Inaccurate(f64),
    #[error("the inertia matrix 𝐌 of eqn (LEOM) is not positive definite in floating point")]
    NotPositiveDefinite,
    #[error("the LQR computation was cancelled")]
    Cancelled,
}

/// How far a Riccati solve has come, for a caller that shows it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// Newton iterations of the sign function done so far.
    pub iteration: usize,
    /// The last relative change of the iterate (quadratic convergence: it
    /// squares each iteration near the end).
    pub change: f64,
    /// Order of the Hamiltonian.
    pub order: usize,
}

/// Iterations of the sign function at most (quadratic convergence with
/// determinant scaling reaches rounding in 10–30 on every chain tried).
pub const MAX_ITERATIONS: usize = 100;

/// Solution of the CARE and the optimal gain `K = R⁻¹ Bᵀ X` (`δu = −K z`).
#[derive(Debug, Clone)]
pub struct Lqr {
    pub x: DMatrix<f64>,
    pub k: DMatrix<f64>,
}

/// Solves the CARE for `(A, B, Q, R)`.
pub fn care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<Lqr, LqrError> {
    care_with_progress(a, b, q, r, &mut |_| true)
}

/// [`care`], calling `progress` after every iteration; it returns `false`
/// to cancel ([`LqrError::Cancelled`]).
pub fn care_with_progress(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    progress: &mut dyn FnMut(Progress) -> bool,
) -> Result<Lqr, LqrError> {
    let n = a.nrows();
    let r_inv = r.clone().try_inverse().ok_or(LqrError::SingularR)?;
    let g = b * &r_inv * b.transpose();
    let mut h = DMatrix::<f64>::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(a);
    h.view_mut((0, n), (n, n)).copy_from(&(-&g));
    h.view_mut((n, 0), (n, n)).copy_from(&(-q));
    h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));

    let mut z = h;
    let mut converged = false;
    let mut last_change = f64::INFINITY;
    for iteration in 1..=MAX_ITERATIONS {
        let lu = z.clone().lu();
        let log_det: f64 = lu.u().diagonal().iter().map(|d| d.abs().ln()).sum();
        if !log_det.is_finite() {
            return Err(LqrError::NoConvergence);
        }
        let c = (-log_det / (2 * n) as f64).exp();
        let z_inv = lu.try_inverse().ok_or(LqrError::NoConvergence)?;
        let next = (&z * c + z_inv / c) * 0.5;
        let change = (&next - &z).norm() / next.norm();
        z = next;
        if !progress(Progress {
            iteration,
            change,
            order: 2 * n,
        }) {
            return Err(LqrError::Cancelled);
        }
        // Close enough for the Newton steps below to finish (they square
        // the error), or at the rounding floor of a large Hamiltonian, where
        // the change stops shrinking; the residual check decides.
        if change < 1e-9 || (change < 1e-6 && change > 0.25 * last_change) {
            converged = true;
            break;
        }
        last_change = change;
    }
    if !converged || !z.iter().all(|v| v.is_finite()) {
        return Err(LqrError::NoConvergence);
    }
    // (W + I) [I; X] = 0  ⇒  [W12; W22 + I] X = −[W11 + I; W21].
    let eye = DMatrix::<f64>::identity(n, n);
    let mut lhs = DMatrix::<f64>::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n))
        .copy_from(&z.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n))
        .copy_from(&(z.view((n, n), (n, n)) + &eye));
    let mut rhs = DMatrix::<f64>::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n))
        .copy_from(&(-(z.view((0, 0), (n, n)) + &eye)));
    rhs.view_mut((n, 0), (n, n))
        .copy_from(&(-z.view((n, 0), (n, n))));
    // Least squares through QR (the stacked system has full column rank):
    // an order cheaper than an SVD of the 2n × n block at large n.
    let qr = lhs.qr();
    let qt_rhs = qr.q().transpose() * &rhs;
    let x = qr
        .r()
        .solve_upper_triangular(&qt_rhs)
        .ok_or(LqrError::NoConvergence)?;
    let mut x = (&x + x.transpose()) * 0.5;
    let scale = 1.0 + q.norm() + (a.transpose() * &x).norm();
    let mut rel = residual(a, &g, q, &x).norm() / scale;
    // Newton (Kleinman) steps from the sign function's solution: on a large
    // chain its rounding leaves a residual near 1e-7; each step solves the
    // Lyapunov equation of the closed loop and squares the error.
    for _ in 0..REFINEMENTS {
        if rel.is_nan() || rel <= 1e-13 {
            break;
        }
        let Some(next) = newton_step(a, &g, q, &x) else {
            break;
        };
        let next_rel = residual(a, &g, q, &next).norm() / scale;
        if next_rel.is_nan() || next_rel >= rel {
            break;
        }
        x = next;
        rel = next_rel;
    }
    if rel.is_nan() || rel >= 1e-8 {
        return Err(LqrError::Inaccurate(rel));
    }
    let k = &r_inv * b.transpose() * &x;
    Ok(Lqr { x, k })
}

/// Newton steps at most after the sign function.
const REFINEMENTS: usize = 3;

/// `AᵀX + XA − XGX + Q`.
fn residual(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> DMatrix<f64> {
    let ax = a.transpose() * x;
    &ax + ax.transpose() - x * g * x + q
}

/// One Newton step of the CARE at `x`: with `F = A − G X` (stable),
/// `Fᵀ Δ + Δ F = −Res(X)`, `X + Δ`.
fn newton_step(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> Option<DMatrix<f64>> {
    let f = a - g * x;
    let delta = lyapunov(&f, &residual(a, g, q, x))?;
    let next = x + delta;
    Some((&next + next.transpose()) * 0.5)
}

/// Solves `Fᵀ X + X F + C = 0` for a stable `F` by the sign function
/// (Roberts): `F ← (cF + (cF)⁻¹)/2`, `C ← (cC + F⁻ᵀ C F⁻¹ / c)/2`, which
/// keeps the solution and drives `F` to `−I`, where `X = C/2`.
pub fn lyapunov(f: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = f.nrows();
    let (mut f, mut c) = (f.clone(), c.clone());
    for _ in 0..MAX_ITERATIONS {
        let lu = f.clone().lu();
        let log_det: f64 = lu.u().diagonal().iter().map(|d| d.abs().ln()).sum();
        if !log_det.is_finite() {
            return None;
        }
        let s = (-log_det / n as f64).exp();
        let f_inv = lu.try_inverse()?;
        let next = (&f * s + &f_inv / s) * 0.5;
        c = (&c * s + f_inv.transpose() * &c * &f_inv / s) * 0.5;
        let change = (&next - &f).norm() / next.norm();
        f = next;
        if change < 1e-14 * (n as f64).sqrt() {
            break;
        }
        if !c.iter().all(|v| v.is_finite()) {
            return None;
        }
    }
    // sign(F) = −I, the converged F; X = C/2.
    Some(c * 0.5)
}

/// Largest real part of the eigenvalues of `m` (via nalgebra's Schur form).
pub fn spectral_abscissa(m: &DMatrix<f64>) -> f64 {
    m.complex_eigenvalues()
        .iter()
        .map(|c| c.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_care_matches_closed_form() {
        // ẋ = a x + b u: X = (a + sqrt(a² + b² q / r)) r / b².
        let (a, b, q, r) = (0.7, 2.0, 3.0, 0.5);
        let s = care(
            &DMatrix::from_element(1, 1, a),
            &DMatrix::from_element(1, 1, b),
            &DMatrix::from_element(1, 1, q),
            &DMatrix::from_element(1, 1, r),
        )
        .unwrap();
        let x = (a + (a * a + b * b * q / r).sqrt()) * r / (b * b);
        assert!((s.x[(0, 0)] - x).abs() < 1e-10);
    }

    #[test]
    fn double_integrator_is_stabilized() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let s = care(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap();
        // Known: K = [1, sqrt(3)].
        assert!((s.k[(0, 0)] - 1.0).abs() < 1e-10);
        assert!((s.k[(0, 1)] - 3f64.sqrt()).abs() < 1e-10);
        assert!(spectral_abscissa(&(&a - &b * &s.k)) < 0.0);
    }

    /// The sign-function Lyapunov solve against the dense Kronecker form
    /// `(I ⊗ Fᵀ + Fᵀ ⊗ I) vec X = −vec C` (an independent solve).
    #[test]
    fn lyapunov_matches_the_kronecker_solve() {
        let n = 6;
        // A stable, non-normal F: −2 I plus a strictly upper part.
        let f = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                -2.0 - 0.3 * i as f64
            } else if j > i {
                ((i * 7 + j * 3) % 5) as f64 * 0.4 - 0.6
            } else {
                0.1 * (i + j) as f64 / n as f64
            }
        });
        let c0 = DMatrix::from_fn(n, n, |i, j| ((i + 2 * j) % 4) as f64 - 1.0);
        let c = &c0 + c0.transpose();
        let x = lyapunov(&f, &c).unwrap();
        let eye = DMatrix::<f64>::identity(n, n);
        let ft = f.transpose();
        let big = eye.kronecker(&ft) + ft.kronecker(&eye);
        let vec_c = DMatrix::from_column_slice(n * n, 1, c.as_slice());
        let vec_x = big.lu().solve(&(-vec_c)).unwrap();
        let dense = DMatrix::from_column_slice(n, n, vec_x.as_slice());
        assert!((&x - &dense).norm() < 1e-10 * dense.norm(), "{x}\n{dense}");
    }

    /// A 100-link chain's axis problem (a Hamiltonian of order 400): the
    /// Newton steps bring the residual from the sign function's ~1e-9 to
    /// rounding, and the closed loop is stable.
    #[test]
    fn a_long_chains_riccati_solution_is_accurate() {
        use crate::physics::linearization::axis_state_space;
        use crate::physics::model::Model;
        let model = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], 100, 0.3, 5.0).unwrap();
        let (a, b) = axis_state_space(&model).unwrap();
        let nz = a.nrows();
        let q = DMatrix::identity(nz, nz);
        let r = DMatrix::from_element(1, 1, 1.0);
        let mut iterations = 0;
        let s = care_with_progress(&a, &b, &q, &r, &mut |p| {
            iterations = p.iteration;
            true
        })
        .unwrap();
        let g = &b * b.transpose();
        let rel =
            residual(&a, &g, &q, &s.x).norm() / (1.0 + q.norm() + (a.transpose() * &s.x).norm());
        assert!(rel < 1e-13, "relative residual {rel:e}");
        assert!(iterations < 40, "{iterations} iterations");
        assert!(spectral_abscissa(&(&a - &b * &s.k)) < 0.0);
    }

    /// The progress reported is the scaled Newton iteration itself: for a
    /// scalar CARE its iterates are 2 × 2 and are recomputed here by hand
    /// (Byers' scale |det Z|^(−1/2), the relative Frobenius change), and
    /// the stopping rule ends the same iteration.
    #[test]
    fn the_progress_is_the_scaled_sign_iteration() {
        let (a, b, q, r) = (0.7, 2.0, 3.0, 0.5);
        let mut seen = Vec::new();
        care_with_progress(
            &DMatrix::from_element(1, 1, a),
            &DMatrix::from_element(1, 1, b),
            &DMatrix::from_element(1, 1, q),
            &DMatrix::from_element(1, 1, r),
            &mut |p| {
                assert_eq!(p.order, 2);
                seen.push((p.iteration, p.change));
                true
            },
        )
        .unwrap();
        // Z = [[a, −g], [−q, −a]], g = b² / r.
        let g = b * b / r;
        let mut z = [a, -g, -q, -a];
        let mut want = Vec::new();
        let mut last = f64::INFINITY;
        for k in 1..=100 {
            let det = z[0] * z[3] - z[1] * z[2];
            let c = det.abs().powf(-0.5);
            let inv = [z[3] / det, -z[1] / det, -z[2] / det, z[0] / det];
            let next: Vec<f64> = (0..4).map(|i| 0.5 * (c * z[i] + inv[i] / c)).collect();
            let d: f64 = (0..4).map(|i| (next[i] - z[i]).powi(2)).sum::<f64>().sqrt();
            let change = d / next.iter().map(|v| v * v).sum::<f64>().sqrt();
            want.push((k, change));
            z = [next[0], next[1], next[2], next[3]];
            if change < 1e-9 || (change < 1e-6 && change > 0.25 * last) {
                break;
            }
            last = change;
        }
        assert_eq!(seen.len(), want.len(), "{seen:?} against {want:?}");
        for ((k, c), (kw, cw)) in seen.iter().zip(&want) {
            assert_eq!(k, kw);
            assert!(
                (c - cw).abs() <= 1e-12 * cw.max(1e-300) + 1e-15,
                "iteration {k}: {c:e} against {cw:e}"
            );
        }
    }

    /// Byers' scaling keeps the iteration count of a long chain low (the
    /// count is the bound: a worse scale or stopping rule takes more).
    #[test]
    fn the_long_chain_takes_the_iterations_measured() {
        use crate::physics::linearization::axis_state_space;
        use crate::physics::model::Model;
        let model = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], 60, 0.3, 5.0).unwrap();
        let (a, b) = axis_state_space(&model).unwrap();
        let nz = a.nrows();
        let mut iterations = 0;
        care_with_progress(
            &a,
            &b,
            &DMatrix::identity(nz, nz),
            &DMatrix::from_element(1, 1, 1.0),
            &mut |p| {
                iterations = p.iteration;
                true
            },
        )
        .unwrap();
        eprintln!("60 links: {iterations} iterations");
        assert!(iterations <= ITERATIONS_60, "{iterations} iterations");
    }

    /// Measured for the 60-link axis problem (Byers' scaling).
    const ITERATIONS_60: usize = 15;
}
