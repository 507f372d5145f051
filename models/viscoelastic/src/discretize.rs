//! Exact zero-order-hold discretisation of `x' = A x + B u` by the matrix exponential.

use nalgebra::{DMatrix, DVector};

/// `(Ad, Bd)` with `x(t + h) = Ad x(t) + Bd u` for `u` held constant over `[t, t + h]`:
/// the top blocks of `exp([[A, B], [0, 0]] h)`.
pub fn zoh(a: &DMatrix<f64>, b: &DVector<f64>, h: f64) -> (DMatrix<f64>, DVector<f64>) {
    let n = a.nrows();
    let mut aug = DMatrix::zeros(n + 1, n + 1);
    aug.view_mut((0, 0), (n, n)).copy_from(&(a * h));
    aug.view_mut((0, n), (n, 1)).copy_from(&(b * h));
    let e = aug.exp();
    let ad = e.view((0, 0), (n, n)).into_owned();
    let bd = e.view((0, n), (n, 1)).column(0).into_owned();
    (ad, bd)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn double_integrator_is_exact() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DVector::from_row_slice(&[0.0, 1.0]);
        let (ad, bd) = zoh(&a, &b, 0.5);
        assert!((ad[(0, 1)] - 0.5).abs() < 1e-15);
        assert!((bd[0] - 0.125).abs() < 1e-15);
        assert!((bd[1] - 0.5).abs() < 1e-15);
    }

    #[test]
    fn oscillator_step_response() {
        // x'' = -w^2 x + u: x(h) = u (1 - cos(w h))/w^2 from rest.
        let w: f64 = 10.0;
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, 0.0]);
        let b = DVector::from_row_slice(&[0.0, 1.0]);
        let h = 0.731;
        let (ad, bd) = zoh(&a, &b, h);
        assert!((bd[0] - (1.0 - (w * h).cos()) / (w * w)).abs() < 1e-15);
        assert!((bd[1] - (w * h).sin() / w).abs() < 1e-15);
        assert!((ad[(0, 0)] - (w * h).cos()).abs() < 1e-14);
    }
}
