//! The scalar the physics is generic over: `f64` to simulate, a dual number to get the exact
//! Jacobian of the dynamics by forward-mode automatic differentiation.
//!
//! Written once for both, the two cannot drift apart; instantiated with `f64` the generic code
//! is the plain floating-point code (constants enter through [`Real::c`], the identity for
//! `f64`), so simulation results do not depend on the Jacobian's existence.
//!
//! The trigonometric functions come from the `libm` crate (a Rust port of musl's), not from
//! the platform's C library: glibc on x86_64, glibc on aarch64 and MinGW's C runtime differ in
//! the last bit of `sin`/`cos`, and a limit cycle simulated for 20 s amplifies that past 1e-11.
//! With one implementation the FMUs give the same bits on every platform.

use nalgebra::{DMatrix, RealField};
pub use num_dual::Dual64;

/// A real scalar: `f64` or [`Dual64`].
pub trait Real: RealField + Copy {
    /// The value (the real part of a dual number), for branch decisions and messages.
    fn value(self) -> f64;
    /// A constant (zero derivative).
    fn c(v: f64) -> Self;
    /// `sin`, the same on every platform.
    fn sin_p(self) -> Self;
    /// `cos`, the same on every platform.
    fn cos_p(self) -> Self;
    /// `(sin, cos)` in one argument reduction, the same bits as [`Real::sin_p`] and
    /// [`Real::cos_p`].
    fn sin_cos_p(self) -> (Self, Self);
    /// `atan2(self, x)`, the same on every platform.
    fn atan2_p(self, x: Self) -> Self;
    /// `hypot(self, y)`, the same on every platform.
    fn hypot_p(self, y: Self) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn value(self) -> f64 {
        self
    }
    #[inline(always)]
    fn c(v: f64) -> Self {
        v
    }
    #[inline]
    fn sin_p(self) -> Self {
        libm::sin(self)
    }
    #[inline]
    fn cos_p(self) -> Self {
        libm::cos(self)
    }
    #[inline]
    fn sin_cos_p(self) -> (Self, Self) {
        libm::sincos(self)
    }
    #[inline]
    fn atan2_p(self, x: Self) -> Self {
        libm::atan2(self, x)
    }
    #[inline]
    fn hypot_p(self, y: Self) -> Self {
        libm::hypot(self, y)
    }
}

impl Real for Dual64 {
    #[inline]
    fn value(self) -> f64 {
        self.re
    }
    #[inline]
    fn c(v: f64) -> Self {
        Dual64::from_re(v)
    }
    #[inline]
    fn sin_p(self) -> Self {
        Dual64::new(libm::sin(self.re), self.eps * libm::cos(self.re))
    }
    #[inline]
    fn cos_p(self) -> Self {
        Dual64::new(libm::cos(self.re), -self.eps * libm::sin(self.re))
    }
    #[inline]
    fn sin_cos_p(self) -> (Self, Self) {
        let (s, c) = libm::sincos(self.re);
        (Dual64::new(s, self.eps * c), Dual64::new(c, -self.eps * s))
    }
    #[inline]
    fn atan2_p(self, x: Self) -> Self {
        let (y, x) = (self, x);
        let r2 = x.re * x.re + y.re * y.re;
        Dual64::new(libm::atan2(y.re, x.re), (x.re * y.eps - y.re * x.eps) / r2)
    }
    #[inline]
    fn hypot_p(self, y: Self) -> Self {
        let h = libm::hypot(self.re, y.re);
        Dual64::new(h, (self.re * self.eps + y.re * y.eps) / h)
    }
}

/// Jacobian of `f(x, u)` (`N` outputs) with respect to `x` (`N` states) and `u` (`M` inputs)
/// at the given point, one forward pass per direction, written into `dfdx` (N x N) and `dfdu`
/// (N x M). `f` returns `None` where it is undefined; the matrices are then filled with NaN.
pub fn jacobian<const N: usize, const M: usize>(
    f: impl Fn(&[Dual64; N], &[Dual64; M]) -> Option<[Dual64; N]>,
    x: &[f64],
    u: &[f64; M],
    dfdx: &mut DMatrix<f64>,
    dfdu: &mut DMatrix<f64>,
) {
    for dir in 0..N + M {
        let seed = |i: usize, v: f64| Dual64::new(v, if i == dir { 1.0 } else { 0.0 });
        let xd: [Dual64; N] = std::array::from_fn(|i| seed(i, x[i]));
        let ud: [Dual64; M] = std::array::from_fn(|i| seed(N + i, u[i]));
        let col = f(&xd, &ud);
        for i in 0..N {
            let d = col.map_or(f64::NAN, |c| c[i].eps);
            if dir < N {
                dfdx[(i, dir)] = d;
            } else {
                dfdu[(i, dir - N)] = d;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The portable functions agree with the platform's to the last bits, and the dual
    /// numbers carry their exact derivatives.
    #[test]
    fn portable_functions_match_the_platform_ones() {
        for &x in &[0.0, 1e-8, 0.3, -1.2, 2.9, 10.0, -50.5] {
            let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * b.abs().max(1e-300);
            assert!(close(x.sin_p(), x.sin()), "{x}");
            assert!(close(x.cos_p(), x.cos()), "{x}");
            assert!(close(x.atan2_p(0.7), x.atan2(0.7)), "{x}");
            assert!(close(x.hypot_p(0.7), x.hypot(0.7)), "{x}");
            let d = Dual64::new(x, 1.0);
            assert_eq!(d.sin_p().eps, libm::cos(x));
            assert_eq!(d.cos_p().eps, -libm::sin(x));
            assert_eq!(d.sin_p().re, x.sin_p());
        }
    }

    /// One argument reduction for both gives the bits of the separate functions, across the
    /// reduction's ranges (small, medium, large arguments).
    #[test]
    fn sin_cos_matches_sin_and_cos_bit_for_bit() {
        let mut x = 1e-9;
        while x < 1e7 {
            for v in [x, -x, x * 1.000_000_7] {
                let (s, c) = v.sin_cos_p();
                assert_eq!(s.to_bits(), v.sin_p().to_bits(), "sin {v}");
                assert_eq!(c.to_bits(), v.cos_p().to_bits(), "cos {v}");
            }
            x *= 1.01;
        }
        let (s, c) = Dual64::new(0.7, 2.0).sin_cos_p();
        assert_eq!((s.re, s.eps), (libm::sin(0.7), 2.0 * libm::cos(0.7)));
        assert_eq!((c.re, c.eps), (libm::cos(0.7), -2.0 * libm::sin(0.7)));
    }

    /// A function with every kind of operation the physics uses, against its hand derivative.
    #[test]
    fn jacobian_of_a_known_function() {
        fn g<T: Real>(x: &[T; 2], u: &[T; 1]) -> [T; 2] {
            [
                x[0].sin_p() * x[1] + u[0] * T::c(3.0),
                x[1].atan2_p(x[0]).hypot_p(u[0]) / x[0].sqrt(),
            ]
        }
        let f = |x: &[Dual64; 2], u: &[Dual64; 1]| Some(g(x, u));
        let (x, u) = ([0.7, -1.3], [0.4]);
        let mut jx = DMatrix::zeros(2, 2);
        let mut ju = DMatrix::zeros(2, 1);
        jacobian(f, &x, &u, &mut jx, &mut ju);
        assert_eq!(jx[(0, 0)], libm::cos(x[0]) * x[1]);
        assert_eq!(jx[(0, 1)], libm::sin(x[0]));
        assert_eq!(ju[(0, 0)], 3.0);
        // Second row: g = hypot(a, u) / sqrt(x0), a = atan2(x1, x0).
        let a = libm::atan2(x[1], x[0]);
        let h = libm::hypot(a, u[0]);
        let r2 = x[0] * x[0] + x[1] * x[1];
        let (da0, da1) = (-x[1] / r2, x[0] / r2);
        let s = x[0].sqrt();
        let g0 = (a / h) * da0 / s - h / (2.0 * s * x[0]);
        let g1 = (a / h) * da1 / s;
        let gu = (u[0] / h) / s;
        for (got, want) in [(jx[(1, 0)], g0), (jx[(1, 1)], g1), (ju[(1, 0)], gu)] {
            assert!(
                (got - want).abs() < 1e-14 * want.abs().max(1.0),
                "{got} vs {want}"
            );
        }
        let mut jx = DMatrix::zeros(2, 2);
        jacobian::<2, 1>(|_, _| None, &x, &u, &mut jx, &mut ju);
        assert!(jx.iter().chain(ju.iter()).all(|v| v.is_nan()));
    }
}
