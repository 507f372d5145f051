//! The generalized eigenproblem `K w = lambda M w` of the modal decoupling, and the time
//! derivatives of its solution.
//!
//! Conventions (the paper leaves them open): `W^T M W = I`, eigenvalues ascending (mode 1 is the
//! lowest), and signs fixed by `W[0, mode 1] > 0`, `W[1, mode 2] > 0`, which keeps `W` continuous
//! in `q` for the two-link arm. The first derivative follows Appendix A (eq. 46-49); the second
//! differentiates eq. 44-45 once more, solved the same way (one singular row replaced by the
//! differentiated normalization).

use crate::rigid::solve2;
use crate::scalar::Real;
use nalgebra::{Matrix2, Vector2};

/// Eigenvalues (ascending) and M-orthonormal eigenvectors (columns of `w`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModalBasis<T: Real = f64> {
    pub lambda: Vector2<T>,
    pub w: Matrix2<T>,
}

/// A time derivative (first or second) of a [`ModalBasis`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModalRate<T: Real = f64> {
    pub lambda: Vector2<T>,
    pub w: Matrix2<T>,
}

/// Smallest relative eigenvalue gap accepted: Appendix A needs simple eigenvalues.
const MIN_RELATIVE_GAP: f64 = 1e-9;

/// Solves `K w = lambda M w`, `W^T M W = I` for symmetric `K` and symmetric positive definite
/// `M`, with the conventions of this module. The branch decisions (sign rule, gap check) take
/// the values only: with dual numbers the result is the derivative of the same smooth branch.
pub fn modal_basis<T: Real>(k: &Matrix2<T>, m: &Matrix2<T>) -> Result<ModalBasis<T>, String> {
    let chol = m
        .cholesky()
        .ok_or_else(|| format!("inertia matrix {m} is not positive definite"))?;
    let l = chol.l();
    let l_inv = l
        .try_inverse()
        .ok_or_else(|| "singular Cholesky factor".to_string())?;
    // A = L^-1 K L^-T is symmetric; its eigenvectors V give W = L^-T V.
    let a = l_inv * k * l_inv.transpose();
    let half = T::c(0.5);
    let (p, b, c) = (a[(0, 0)], half * (a[(0, 1)] + a[(1, 0)]), a[(1, 1)]);
    let mean = half * (p + c);
    let radius = (half * (p - c)).hypot_p(b);
    let lambda = Vector2::new(mean - radius, mean + radius);
    if radius.value().is_nan() || radius.value() <= MIN_RELATIVE_GAP * lambda[1].value().abs() {
        return Err(format!(
            "eigenvalues {} and {} are not distinct: the modal derivatives are undefined",
            lambda[0].value(),
            lambda[1].value()
        ));
    }
    // Rotation angle of the eigenvector of the larger eigenvalue.
    let theta = half * (T::c(2.0) * b).atan2_p(p - c);
    let (s, co) = (theta.sin_p(), theta.cos_p());
    let v = Matrix2::new(-s, co, co, s);
    let mut w = l_inv.transpose() * v;
    if w[(0, 0)].value() < 0.0 {
        w.set_column(0, &(-w.column(0)));
    }
    if w[(1, 1)].value() < 0.0 {
        w.set_column(1, &(-w.column(1)));
    }
    Ok(ModalBasis { lambda, w })
}

/// Solves the singular system `(K - lambda M) x = rhs`, completed by `n^T x = c`, by replacing
/// the row of smaller norm (the other row is never parallel to `n = 2 M w`, since
/// `w^T (K - lambda M) = 0` and `w^T M w = 1`). Either row gives the same solution, so the
/// choice (made on the values) does not affect its derivative.
fn solve_replaced<T: Real>(a: &Matrix2<T>, rhs: &Vector2<T>, n: &Vector2<T>, c: T) -> Vector2<T> {
    let r = if a.row(0).norm().value() < a.row(1).norm().value() {
        0
    } else {
        1
    };
    let mut a = *a;
    let mut rhs = *rhs;
    a.set_row(r, &n.transpose());
    rhs[r] = c;
    solve2(&a, &rhs)
}

/// First time derivative (Appendix A, eq. 46-49) given `K' = dk`, `M' = dm`.
pub fn modal_rate<T: Real>(
    k: &Matrix2<T>,
    m: &Matrix2<T>,
    basis: &ModalBasis<T>,
    dk: &Matrix2<T>,
    dm: &Matrix2<T>,
) -> ModalRate<T> {
    let mut out = ModalRate {
        lambda: Vector2::zeros(),
        w: Matrix2::zeros(),
    };
    for i in 0..2 {
        let w: Vector2<T> = basis.w.column(i).into();
        let lam = basis.lambda[i];
        let a = k - m * lam;
        let da = dk - dm * lam;
        // eq. 47
        let dlam = w.dot(&(da * w));
        // eq. 48, with eq. 49 in place of one row
        let rhs = (m * w * w.transpose() - Matrix2::identity()) * (da * w);
        let dw = solve_replaced(&a, &rhs, &(m * T::c(2.0) * w), -w.dot(&(dm * w)));
        out.lambda[i] = dlam;
        out.w.set_column(i, &dw);
    }
    out
}

/// Second time derivative, from differentiating eq. 44-45 twice:
/// `A'' w + 2 A' w' + A w'' = 0` with `A = K - lambda M`, and
/// `2 w^T M w'' = -(2 w'^T M w' + 4 w^T M' w' + w^T M'' w)`.
#[allow(clippy::too_many_arguments)]
pub fn modal_second_rate<T: Real>(
    k: &Matrix2<T>,
    m: &Matrix2<T>,
    basis: &ModalBasis<T>,
    rate: &ModalRate<T>,
    dk: &Matrix2<T>,
    dm: &Matrix2<T>,
    ddk: &Matrix2<T>,
    ddm: &Matrix2<T>,
) -> ModalRate<T> {
    let mut out = ModalRate {
        lambda: Vector2::zeros(),
        w: Matrix2::zeros(),
    };
    for i in 0..2 {
        let w: Vector2<T> = basis.w.column(i).into();
        let dw: Vector2<T> = rate.w.column(i).into();
        let (lam, dlam) = (basis.lambda[i], rate.lambda[i]);
        let two = T::c(2.0);
        let a = k - m * lam;
        let da = dk - m * dlam - dm * lam;
        let ddlam = w.dot(&((ddk - ddm * lam) * w)) - two * dlam * w.dot(&(dm * w))
            + two * w.dot(&(da * dw));
        let dda = ddk - m * ddlam - dm * (two * dlam) - ddm * lam;
        let rhs = -(dda * w) - (da * dw) * two;
        let c = -(two * dw.dot(&(m * dw)) + T::c(4.0) * w.dot(&(dm * dw)) + w.dot(&(ddm * w)));
        let ddw = solve_replaced(&a, &rhs, &(m * two * w), c);
        out.lambda[i] = ddlam;
        out.w.set_column(i, &ddw);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigid::ArmParams;

    fn kd() -> Matrix2<f64> {
        Matrix2::new(20.0, 0.0, 0.0, 10.0)
    }

    /// Deterministic pseudo-random numbers in [-1, 1) (xorshift), so failures reproduce.
    pub(crate) fn rand_seq(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    #[test]
    fn orthonormality_and_diagonalization_at_random_configurations() {
        let p = ArmParams::default();
        let mut r = rand_seq(0x9e37_79b9_7f4a_7c15);
        for _ in 0..1000 {
            let q = Vector2::new(4.0 * r(), 4.0 * r());
            let m = p.mass_matrix(&q);
            let b = modal_basis(&kd(), &m).unwrap();
            let i_err = (b.w.transpose() * m * b.w - Matrix2::identity())
                .abs()
                .max();
            let k_err = (b.w.transpose() * kd() * b.w - Matrix2::from_diagonal(&b.lambda))
                .abs()
                .max();
            assert!(i_err < 1e-12, "W^T M W - I = {i_err} at {q}");
            assert!(k_err < 1e-12 * b.lambda[1], "W^T K W - L = {k_err} at {q}");
            assert!(b.lambda[0] < b.lambda[1] && b.lambda[0] > 0.0);
            assert!(b.w[(0, 0)] > 0.0 && b.w[(1, 1)] > 0.0);
        }
    }

    /// The sign rule keeps W continuous: along a fine sweep of q2 over a full turn, no column
    /// jumps (a flipped sign would jump by twice its norm).
    #[test]
    fn sign_rule_is_continuous_over_a_full_turn() {
        let p = ArmParams::default();
        let n = 20000;
        let mut prev: Option<Matrix2<f64>> = None;
        let mut min_w00 = f64::INFINITY;
        let mut min_w11 = f64::INFINITY;
        for i in 0..=n {
            let q = Vector2::new(
                0.0,
                -std::f64::consts::PI + 2.0 * std::f64::consts::PI * i as f64 / n as f64,
            );
            let b = modal_basis(&kd(), &p.mass_matrix(&q)).unwrap();
            min_w00 = min_w00.min(b.w[(0, 0)]);
            min_w11 = min_w11.min(b.w[(1, 1)]);
            if let Some(w) = prev {
                assert!((b.w - w).abs().max() < 1e-2, "jump at q2 = {}", q[1]);
            }
            prev = Some(b.w);
        }
        assert!(min_w00 > 0.1 && min_w11 > 0.1, "{min_w00} {min_w11}");
    }

    /// Eigenvalues at q = 0 from the characteristic polynomial det(K - lambda M) = 0.
    #[test]
    fn eigenvalues_match_characteristic_polynomial() {
        let p = ArmParams::default();
        let m = p.mass_matrix(&Vector2::<f64>::zeros());
        let (a2, a1, a0) = (
            m.determinant(),
            -(20.0 * m[(1, 1)] + 10.0 * m[(0, 0)]),
            200.0,
        );
        let disc = (a1 * a1 - 4.0 * a2 * a0).sqrt();
        let l1 = (-a1 - disc) / (2.0 * a2);
        let l2 = (-a1 + disc) / (2.0 * a2);
        let b = modal_basis(&kd(), &m).unwrap();
        assert!((b.lambda[0] - l1).abs() < 1e-10 * l1);
        assert!((b.lambda[1] - l2).abs() < 1e-10 * l2);
    }

    #[test]
    fn degenerate_eigenvalues_are_an_error() {
        let m = Matrix2::new(2.0, 0.0, 0.0, 1.0);
        assert!(modal_basis(&kd(), &m).is_err());
    }

    /// First and second time derivatives against central differences along a path
    /// q(t) = q0 + v t + a t^2 / 2, with M' and M'' from the chain rule.
    #[test]
    fn derivatives_match_finite_differences() {
        let p = ArmParams::default();
        let mut r = rand_seq(12345);
        let k = kd();
        let z = Matrix2::zeros();
        for _ in 0..200 {
            let q0 = Vector2::new(3.0 * r(), 3.0 * r());
            let v = Vector2::new(3.0 * r(), 3.0 * r());
            let acc = Vector2::new(10.0 * r(), 10.0 * r());
            let path = |t: f64| (q0 + v * t + acc * (0.5 * t * t), v + acc * t);
            let at = |t: f64| {
                let (q, dq) = path(t);
                let m = p.mass_matrix(&q);
                let mq = p.mass_matrix_partials(&q);
                let dm = mq[0] * dq[0] + mq[1] * dq[1];
                let b = modal_basis(&k, &m).unwrap();
                (m, dm, b, modal_rate(&k, &m, &b, &z, &dm))
            };
            let (q, dq) = path(0.0);
            let (m, dm, b, rate) = at(0.0);
            let mqq = p.mass_matrix_second_partials(&q);
            let mq = p.mass_matrix_partials(&q);
            let mut ddm = mq[0] * acc[0] + mq[1] * acc[1];
            for i in 0..2 {
                for j in 0..2 {
                    ddm += mqq[i][j] * (dq[i] * dq[j]);
                }
            }
            let rate2 = modal_second_rate(&k, &m, &b, &rate, &z, &dm, &z, &ddm);
            let h = 1e-5;
            let (_, _, bp, rp) = at(h);
            let (_, _, bm, rm) = at(-h);
            let fd_w = (bp.w - bm.w) / (2.0 * h);
            let fd_l = (bp.lambda - bm.lambda) / (2.0 * h);
            let fd_ww = (rp.w - rm.w) / (2.0 * h);
            let fd_ll = (rp.lambda - rm.lambda) / (2.0 * h);
            let scale = |x: f64| 1e-6 * x.max(1.0);
            assert!(
                (fd_w - rate.w).abs().max() < scale(rate.w.abs().max()),
                "W' at {q}"
            );
            assert!((fd_l - rate.lambda).abs().max() < scale(rate.lambda.abs().max()));
            assert!(
                (fd_ww - rate2.w).abs().max() < scale(rate2.w.abs().max()),
                "W'' at {q}"
            );
            assert!((fd_ll - rate2.lambda).abs().max() < scale(rate2.lambda.abs().max()));
        }
    }

    /// Appendix A against the modal-expansion form of the same derivative,
    /// `w_k' = -1/2 (w_k^T M' w_k) w_k + sum_{j != k} w_j^T (K' - lambda_k M') w_k / (lambda_k - lambda_j) w_j`.
    #[test]
    fn appendix_a_matches_modal_expansion() {
        let p = ArmParams::default();
        let k = kd();
        let q = Vector2::new(0.4, 1.3);
        let m = p.mass_matrix(&q);
        let dm = p.mass_matrix_partials(&q)[1] * 2.7;
        let b = modal_basis(&k, &m).unwrap();
        let rate = modal_rate(&k, &m, &b, &Matrix2::zeros(), &dm);
        for kk in 0..2 {
            let wk: Vector2<f64> = b.w.column(kk).into();
            let j = 1 - kk;
            let wj: Vector2<f64> = b.w.column(j).into();
            let expect = wk * (-0.5 * wk.dot(&(dm * wk)))
                + wj * (wj.dot(&(-dm * b.lambda[kk] * wk)) / (b.lambda[kk] - b.lambda[j]));
            let got: Vector2<f64> = rate.w.column(kk).into();
            assert!((expect - got).norm() < 1e-12 * expect.norm().max(1.0));
        }
    }
}
