//! Transcendental functions that give the same bits on every platform and thread.
//!
//! `f64::exp`, `sin`, ... call the platform's C math library: glibc on Linux, MinGW's and
//! msvcrt's on Windows, whose results differ in the last bits, and on Windows even between
//! threads (some of MinGW's functions run on the x87 unit, whose precision is a per-thread
//! setting the host chooses). The `libm` crate computes them in plain IEEE arithmetic, so an
//! FMU's results are bit-identical on x86_64 Linux, Windows and aarch64, whichever thread of
//! whichever host calls it. Models, solvers and closed forms use these (`x.exp_p()`).

/// The portable versions of `f64`'s transcendental methods (`libm`).
pub trait PortableMath: Copy {
    fn exp_p(self) -> Self;
    fn ln_p(self) -> Self;
    fn log2_p(self) -> Self;
    fn powf_p(self, e: Self) -> Self;
    fn cbrt_p(self) -> Self;
    fn hypot_p(self, y: Self) -> Self;
    fn sin_p(self) -> Self;
    fn cos_p(self) -> Self;
    fn sin_cos_p(self) -> (Self, Self);
    fn asin_p(self) -> Self;
    fn acos_p(self) -> Self;
    fn atan_p(self) -> Self;
    fn atan2_p(self, x: Self) -> Self;
    fn sinh_p(self) -> Self;
    fn cosh_p(self) -> Self;
}

/// Each method over the libm function of the same meaning.
macro_rules! through_libm {
    ($($method:ident => $libm:ident($($arg:ident),*) -> $out:ty;)*) => {
        $(
            fn $method(self $(, $arg: f64)*) -> $out {
                libm::$libm(self $(, $arg)*)
            }
        )*
    };
}

impl PortableMath for f64 {
    through_libm! {
        exp_p => exp() -> f64;
        ln_p => log() -> f64;
        log2_p => log2() -> f64;
        powf_p => pow(e) -> f64;
        cbrt_p => cbrt() -> f64;
        hypot_p => hypot(y) -> f64;
        sin_p => sin() -> f64;
        cos_p => cos() -> f64;
        sin_cos_p => sincos() -> (f64, f64);
        asin_p => asin() -> f64;
        acos_p => acos() -> f64;
        atan_p => atan() -> f64;
        atan2_p => atan2(x) -> f64;
        sinh_p => sinh() -> f64;
        cosh_p => cosh() -> f64;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agrees_with_the_platform_to_an_ulp_or_two() {
        let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * b.abs().max(1e-300);
        for &x in &[1e-9, 0.3, 0.7, 1.0, 2.5, 10.0, 700.0] {
            assert!(close(x.exp_p(), x.exp()), "exp {x}");
            assert!(close(x.ln_p(), x.ln()) || x == 1.0, "ln {x}");
            assert!(close(x.sin_p(), x.sin()), "sin {x}");
            assert!(close(x.cos_p(), x.cos()), "cos {x}");
            assert!(close(x.powf_p(1.5), x.powf(1.5)), "pow {x}");
            assert!(close(x.cbrt_p(), x.cbrt()), "cbrt {x}");
            let (s, c) = x.sin_cos_p();
            assert_eq!((s, c), (x.sin_p(), x.cos_p()), "sincos {x}");
        }
        assert!(close(0.4f64.atan2_p(-0.3), 0.4f64.atan2(-0.3)));
        assert!(close(0.5f64.acos_p(), 0.5f64.acos()));
        assert!(close(0.5f64.asin_p(), 0.5f64.asin()));
        assert!(close(3.0f64.hypot_p(4.0), 5.0));
        assert!(close(1.2f64.sinh_p(), 1.2f64.sinh()));
        assert!(close(1.2f64.cosh_p(), 1.2f64.cosh()));
        assert!(close(8.0f64.log2_p(), 3.0));
        assert!(close(0.5f64.atan_p(), 0.5f64.atan()));
    }
}
