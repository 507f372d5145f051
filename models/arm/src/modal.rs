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

/// Zero: a placeholder to be written over (a memo's slot).
impl<T: Real> Default for ModalBasis<T> {
    fn default() -> Self {
        ModalBasis {
            lambda: Vector2::zeros(),
            w: Matrix2::zeros(),
        }
    }
}

/// A time derivative (first or second) of a [`ModalBasis`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModalRate<T: Real = f64> {
    pub lambda: Vector2<T>,
    pub w: Matrix2<T>,
}

/// Zero: a placeholder to be written over (a memo's slot).
impl<T: Real> Default for ModalRate<T> {
    fn default() -> Self {
        ModalRate {
            lambda: Vector2::zeros(),
            w: Matrix2::zeros(),
        }
    }
}

impl<T: Real> ModalRate<T> {
    /// The rate whose mode `i` has the eigenvalue rate and eigenvector rate `mode(i)`.
    fn from_modes(mut mode: impl FnMut(usize) -> (T, Vector2<T>)) -> Self {
        let mut out = ModalRate::default();
        for i in 0..2 {
            let (lambda, w) = mode(i);
            out.lambda[i] = lambda;
            out.w.set_column(i, &w);
        }
        out
    }
}

/// Smallest relative eigenvalue gap accepted: Appendix A needs simple eigenvalues.
const MIN_RELATIVE_GAP: f64 = 1e-9;

/// Solves `K w = lambda M w`, `W^T M W = I` for symmetric `K` and symmetric positive definite
/// `M`, with the conventions of this module, in closed form: the Cholesky factor `L` of `M`
/// written out, the symmetric `A = L^-1 K L^-T` solved by the quadratic formula, its eigenvector
/// of the larger eigenvalue taken from the row of `A - lambda_2 I` without cancellation, and
/// `W = L^-T V`. No trigonometric function, no general factorization. The branch decisions
/// (row choice, sign rule, gap check) take the values only: with dual numbers the result is the
/// derivative of the same smooth branch.
#[inline]
pub fn modal_basis<T: Real>(k: &Matrix2<T>, m: &Matrix2<T>) -> Result<ModalBasis<T>, String> {
    let not_definite = || format!("inertia matrix {m} is not positive definite");
    if m[(0, 0)].value().is_nan() || m[(0, 0)].value() <= 0.0 {
        return Err(not_definite());
    }
    let l00 = m[(0, 0)].sqrt();
    let l10 = m[(1, 0)] / l00;
    let d11 = m[(1, 1)] - l10 * l10;
    if d11.value().is_nan() || d11.value() <= 0.0 {
        return Err(not_definite());
    }
    let l11 = d11.sqrt();
    // L^-1 = [[i00, 0], [i10, i11]]
    let (i00, i11) = (T::one() / l00, T::one() / l11);
    let i10 = -l10 * i00 * i11;
    let half = T::c(0.5);
    let k01 = half * (k[(0, 1)] + k[(1, 0)]);
    // A = L^-1 K L^-T
    let p = i00 * i00 * k[(0, 0)];
    let b = i00 * (i10 * k[(0, 0)] + i11 * k01);
    let c = i10 * i10 * k[(0, 0)] + T::c(2.0) * i10 * i11 * k01 + i11 * i11 * k[(1, 1)];
    let mean = half * (p + c);
    let h = half * (p - c);
    let radius = h.hypot_p(b);
    let lambda = Vector2::new(mean - radius, mean + radius);
    if radius.value().is_nan() || radius.value() <= MIN_RELATIVE_GAP * lambda[1].value().abs() {
        return Err(format!(
            "eigenvalues {} and {} are not distinct: the modal derivatives are undefined",
            lambda[0].value(),
            lambda[1].value()
        ));
    }
    // (A - lambda_2 I) v = 0: v = (h + r, b) or (b, r - h), whichever adds two terms of one sign.
    let (v0, v1) = if h.value() >= 0.0 {
        (h + radius, b)
    } else {
        (b, radius - h)
    };
    let norm = (v0 * v0 + v1 * v1).sqrt();
    let (co, s) = (v0 / norm, v1 / norm);
    // V = [v_1 v_2] with v_1 = (-s, co) (a rotation), W = L^-T V.
    let mut w = Matrix2::new(-s * i00 + co * i10, co * i00 + s * i10, co * i11, s * i11);
    if w[(0, 0)].value() < 0.0 {
        w.set_column(0, &(-w.column(0)));
    }
    if w[(1, 1)].value() < 0.0 {
        w.set_column(1, &(-w.column(1)));
    }
    Ok(ModalBasis { lambda, w })
}

/// The first time derivative of a [`ModalBasis`] for constant `K`, in the closed form of the
/// modal expansion (exact for two simple modes), with what its second derivative needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModalExpansion<T: Real = f64> {
    pub rate: ModalRate<T>,
    /// `D = W^T M' W`.
    d: Matrix2<T>,
    /// `C` with `W' = W C`.
    c: Matrix2<T>,
}

impl<T: Real> ModalExpansion<T> {
    /// From `M'`: with `D = W^T M' W`, `lambda_i' = -lambda_i D_ii` and `W' = W C`,
    /// `C_ii = -D_ii / 2`, `C_ji = -lambda_i D_ji / (lambda_i - lambda_j)`. Equal to
    /// [`modal_rate`] with `K' = 0` up to rounding, in a few dozen flops.
    pub fn new(basis: &ModalBasis<T>, dm: &Matrix2<T>) -> Self {
        let w = &basis.w;
        let l = &basis.lambda;
        let d = w.transpose() * dm * w;
        let half = T::c(0.5);
        let gap = l[1] - l[0];
        let c = Matrix2::new(
            -half * d[(0, 0)],
            -l[1] * d[(0, 1)] / gap,
            l[0] * d[(1, 0)] / gap,
            -half * d[(1, 1)],
        );
        let dlambda = Vector2::new(-l[0] * d[(0, 0)], -l[1] * d[(1, 1)]);
        ModalExpansion {
            rate: ModalRate {
                lambda: dlambda,
                w: w * c,
            },
            d,
            c,
        }
    }

    /// The same for `M'` multiplied by `s` (the derivative is linear in `M'`): a partial
    /// derivative turned into a time derivative.
    pub fn scaled(&self, s: T) -> Self {
        ModalExpansion {
            rate: ModalRate {
                lambda: self.rate.lambda * s,
                w: self.rate.w * s,
            },
            d: self.d * s,
            c: self.c * s,
        }
    }

    /// The second time derivative given `M''`: `D' = C^T D + W^T M'' W + D C`,
    /// `lambda_i'' = -lambda_i' D_ii - lambda_i D'_ii`, and `W'' = W (C C + C')` with `C'` from
    /// differentiating the entries of `C`. Equal to [`modal_second_rate`] with `K' = K'' = 0` up
    /// to rounding.
    #[inline]
    pub fn second_rate(&self, basis: &ModalBasis<T>, ddm: &Matrix2<T>) -> ModalRate<T> {
        let w = &basis.w;
        let l = &basis.lambda;
        let dl = &self.rate.lambda;
        let (d, c) = (&self.d, &self.c);
        let dd = c.transpose() * d + w.transpose() * ddm * w + d * c;
        let half = T::c(0.5);
        let gap = l[1] - l[0];
        let dgap = dl[1] - dl[0];
        // C_01 = -lambda_1 D_01 / gap, C_10 = lambda_0 D_10 / gap
        let dc = Matrix2::new(
            -half * dd[(0, 0)],
            (-(dl[1] * d[(0, 1)] + l[1] * dd[(0, 1)]) - c[(0, 1)] * dgap) / gap,
            (dl[0] * d[(1, 0)] + l[0] * dd[(1, 0)] - c[(1, 0)] * dgap) / gap,
            -half * dd[(1, 1)],
        );
        ModalRate {
            lambda: Vector2::new(
                -dl[0] * d[(0, 0)] - l[0] * dd[(0, 0)],
                -dl[1] * d[(1, 1)] - l[1] * dd[(1, 1)],
            ),
            w: w * (c * c + dc),
        }
    }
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
    ModalRate::from_modes(|i| {
        let w: Vector2<T> = basis.w.column(i).into();
        let lam = basis.lambda[i];
        let a = k - m * lam;
        let da = dk - dm * lam;
        // eq. 47
        let dlam = w.dot(&(da * w));
        // eq. 48, with eq. 49 in place of one row
        let rhs = (m * w * w.transpose() - Matrix2::identity()) * (da * w);
        let dw = solve_replaced(&a, &rhs, &(m * T::c(2.0) * w), -w.dot(&(dm * w)));
        (dlam, dw)
    })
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
    ModalRate::from_modes(|i| {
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
        (ddlam, ddw)
    })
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

    /// The basis as it was computed with a general factorization and the rotation angle of the
    /// symmetric problem (nalgebra's Cholesky, `atan2`, `sin`, `cos`): an independent route.
    fn basis_by_rotation(k: &Matrix2<f64>, m: &Matrix2<f64>) -> ModalBasis<f64> {
        let l_inv = m.cholesky().unwrap().l().try_inverse().unwrap();
        let a = l_inv * k * l_inv.transpose();
        let (p, b, c) = (a[(0, 0)], a[(0, 1)], a[(1, 1)]);
        let radius = (0.5 * (p - c)).hypot(b);
        let lambda = Vector2::new(0.5 * (p + c) - radius, 0.5 * (p + c) + radius);
        let theta = 0.5 * (2.0 * b).atan2(p - c);
        let v = Matrix2::new(-theta.sin(), theta.cos(), theta.cos(), theta.sin());
        let mut w = l_inv.transpose() * v;
        for j in 0..2 {
            if w[(j, j)] < 0.0 {
                w.set_column(j, &(-w.column(j)));
            }
        }
        ModalBasis { lambda, w }
    }

    /// The closed forms against the numerics: the basis against the rotation-angle route, the
    /// first and second derivatives against Appendix A's row-replaced solves, at random
    /// configurations, rates and stiffnesses (also non-diagonal `K`).
    #[test]
    fn closed_forms_match_the_numerics() {
        let p = ArmParams::default();
        let mut r = rand_seq(0x2545_f491_4f6c_dd1d);
        let z = Matrix2::zeros();
        let mut worst = [0.0f64; 3];
        for i in 0..2000 {
            let q = Vector2::new(4.0 * r(), 4.0 * r());
            let k = if i % 2 == 0 {
                kd()
            } else {
                let off = 3.0 * r();
                Matrix2::new(20.0 + 10.0 * r(), off, off, 10.0 + 5.0 * r())
            };
            let inertia = p.inertia(&q);
            let m = inertia.m;
            let b = modal_basis(&k, &m).unwrap();
            let reference = basis_by_rotation(&k, &m);
            let rel = |a: f64, s: f64| a / s.max(1.0);
            worst[0] = worst[0].max(rel(
                (b.w - reference.w).abs().max() + (b.lambda - reference.lambda).abs().max(),
                reference.lambda[1],
            ));
            let (dq2, ddq2) = (5.0 * r(), 20.0 * r());
            let dm = inertia.m_q2 * dq2;
            let ddm = inertia.m_q2q2 * (dq2 * dq2) + inertia.m_q2 * ddq2;
            let closed = ModalExpansion::new(&b, &inertia.m_q2).scaled(dq2);
            let numeric = modal_rate(&k, &m, &b, &z, &dm);
            let scale = numeric.w.abs().max() + numeric.lambda.abs().max();
            worst[1] = worst[1].max(rel(
                (closed.rate.w - numeric.w).abs().max()
                    + (closed.rate.lambda - numeric.lambda).abs().max(),
                scale,
            ));
            let closed2 = closed.second_rate(&b, &ddm);
            let numeric2 = modal_second_rate(&k, &m, &b, &numeric, &z, &dm, &z, &ddm);
            let scale2 = numeric2.w.abs().max() + numeric2.lambda.abs().max();
            worst[2] = worst[2].max(rel(
                (closed2.w - numeric2.w).abs().max()
                    + (closed2.lambda - numeric2.lambda).abs().max(),
                scale2,
            ));
        }
        eprintln!(
            "closed forms vs numerics (basis, rate, second rate): {:.2e} {:.2e} {:.2e}",
            worst[0], worst[1], worst[2]
        );
        assert!(worst.iter().all(|&e| e < 1e-12), "{worst:?}");
    }

    /// A non-positive-definite inertia matrix is an error, not NaN.
    #[test]
    fn indefinite_inertia_is_an_error() {
        for m in [
            Matrix2::new(-1.0, 0.0, 0.0, 1.0),
            Matrix2::new(1.0, 2.0, 2.0, 1.0),
            Matrix2::new(f64::NAN, 0.0, 0.0, 1.0),
        ] {
            let e = modal_basis(&kd(), &m).unwrap_err();
            assert!(e.contains("not positive definite"), "{e}");
        }
    }
}
