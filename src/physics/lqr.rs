//! Continuous-time LQR: the algebraic Riccati equation
//! `AᵀX + XA − X B R⁻¹ Bᵀ X + Q = 0` solved by the matrix sign function of
//! the Hamiltonian (Roberts 1971, with Byers' determinant scaling).
//!
//! No well-kept Rust crate solves the continuous-time ARE on nalgebra
//! matrices, so this is a small module. The sign function was chosen over a
//! Schur method because nalgebra has no *ordered* Schur form; the Newton
//! iteration `Z ← (cZ + (cZ)⁻¹)/2` needs only inverses, converges
//! quadratically, and the stable invariant subspace of `H` is the null space
//! of `sign(H) + I`. Tests check the Riccati residual and that `A − BK` is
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
}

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
    for _ in 0..100 {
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
        if change < 1e-13 {
            converged = true;
            break;
        }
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
    let svd = lhs.svd(true, true);
    let x = svd
        .solve(&rhs, 1e-12)
        .map_err(|_| LqrError::NoConvergence)?;
    let x = (&x + x.transpose()) * 0.5;
    let resid = a.transpose() * &x + &x * a - &x * &g * &x + q;
    let scale = 1.0 + q.norm() + (a.transpose() * &x).norm();
    let rel = resid.norm() / scale;
    if rel.is_nan() || rel >= 1e-8 {
        return Err(LqrError::Inaccurate(rel));
    }
    let k = &r_inv * b.transpose() * &x;
    Ok(Lqr { x, k })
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
}
