//! The damped single-degree-of-freedom oscillator `y'' + 2 a y' + w2 y = f`, in closed form from
//! arbitrary initial conditions, for every damping ratio.
//!
//! Every phase of the thrower reduces to this equation (the relative motion of the two masses
//! under push, or the load on a spring-damper whose base is fixed or moves at constant speed).
//! The textbook forms (`sin(w_d t)/w_d`, `sinh`/`cosh`, `t e^{-a t}`) each lose accuracy near
//! `zeta = 1` or overflow for strong damping; the basis below is written in terms of
//! `q = w2 - a^2` (the square of the damped frequency, negative when overdamped) and switches to a
//! power series in `q t^2` where the trigonometric or hyperbolic forms would cancel, so it is
//! accurate to rounding for underdamped, critically damped and overdamped parameters alike.

use fmu::math::PortableMath as _;

/// `y'' + 2 a y' + w2 y = f` with `a >= 0` (decay rate `zeta w`) and `w2 > 0` (`w^2`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oscillator {
    /// Square of the undamped natural frequency, rad^2/s^2.
    pub w2: f64,
    /// Decay rate `zeta * w`, 1/s.
    pub a: f64,
}

/// The three fundamental functions of the homogeneous equation at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Basis {
    /// Response to `y(0) = 1, y'(0) = 0` (the paper's `A(t)`, eq. 15/24).
    pub g: f64,
    /// Response to `y(0) = 0, y'(0) = 1` (the impulse response, `e^{-zeta w t} sin(w_d t)/w_d`).
    pub s: f64,
    /// Time derivative of `s`.
    pub ds: f64,
}

/// `|q t^2|` below which the power series is used (it converges fast there and never cancels).
const SERIES_LIMIT: f64 = 1.0;

impl Oscillator {
    /// Damping ratio `a / w`.
    pub fn zeta(&self) -> f64 {
        self.a / self.w2.sqrt()
    }

    /// `q = w2 - a^2`: the squared damped frequency (negative when overdamped).
    pub fn q(&self) -> f64 {
        // Written as a product so that critically damped parameters give q = 0 to rounding.
        let w = self.w2.sqrt();
        (w - self.a) * (w + self.a)
    }

    /// The fundamental functions at time `t >= 0`.
    pub fn basis(&self, t: f64) -> Basis {
        let a = self.a;
        let q = self.q();
        let x = q * t * t;
        if x.abs() <= SERIES_LIMIT {
            // C = sum (-x)^n/(2n)!, S = t sum (-x)^n/(2n+1)!: cos/cosh and sin/sinh over the
            // frequency, as entire functions of q.
            let (mut c, mut s_over_t) = (0.0, 0.0);
            let mut term_c: f64 = 1.0; // (-x)^n/(2n)!
            let mut term_s: f64 = 1.0; // (-x)^n/(2n+1)!
            for n in 0..30 {
                c += term_c;
                s_over_t += term_s;
                if term_c.abs() < 1e-18 && term_s.abs() < 1e-18 {
                    break;
                }
                let n = f64::from(n);
                term_c *= -x / ((2.0 * n + 1.0) * (2.0 * n + 2.0));
                term_s *= -x / ((2.0 * n + 2.0) * (2.0 * n + 3.0));
            }
            let e = (-a * t).exp_p();
            let s = s_over_t * t;
            Basis {
                g: e * (c + a * s),
                s: e * s,
                ds: e * (c - a * s),
            }
        } else if q > 0.0 {
            let wd = q.sqrt();
            let e = (-a * t).exp_p();
            let (sn, cs) = (wd * t).sin_cos_p();
            let s = e * sn / wd;
            Basis {
                g: e * cs + a * s,
                s,
                ds: e * cs - a * s,
            }
        } else {
            // Two real decay rates p1 = a - r (slow) and p2 = a + r (fast), p1 p2 = w2. Writing
            // p1 = w2/(a + r) avoids the cancellation of a - r under strong damping, and using
            // the two exponentials separately avoids the overflow of e^{-a t} cosh(r t).
            let r = (-q).sqrt();
            let p2 = a + r;
            let p1 = self.w2 / p2;
            let e1 = (-p1 * t).exp_p();
            let e2 = (-p2 * t).exp_p();
            let two_r = 2.0 * r;
            Basis {
                g: (p2 * e1 - p1 * e2) / two_r,
                s: (e1 - e2) / two_r,
                ds: (p2 * e2 - p1 * e1) / two_r,
            }
        }
    }

    /// `(y, y')` at time `t` from `(y0, v0)` at time 0 under the constant forcing `f`.
    pub fn response(&self, y0: f64, v0: f64, f: f64, t: f64) -> (f64, f64) {
        let b = self.basis(t);
        let y_p = f / self.w2;
        let e0 = y0 - y_p;
        (y_p + e0 * b.g + v0 * b.s, -self.w2 * e0 * b.s + v0 * b.ds)
    }

    /// `y''` from the equation of motion.
    pub fn acceleration(&self, y: f64, v: f64, f: f64) -> f64 {
        f - 2.0 * self.a * v - self.w2 * y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Classic RK4 on the oscillator with `n` steps: an independent reference.
    fn rk4(o: &Oscillator, y0: f64, v0: f64, f: f64, t: f64, n: usize) -> (f64, f64) {
        let h = t / n as f64;
        let acc = |y: f64, v: f64| f - 2.0 * o.a * v - o.w2 * y;
        let (mut y, mut v) = (y0, v0);
        for _ in 0..n {
            let (k1y, k1v) = (v, acc(y, v));
            let (k2y, k2v) = (v + 0.5 * h * k1v, acc(y + 0.5 * h * k1y, v + 0.5 * h * k1v));
            let (k3y, k3v) = (v + 0.5 * h * k2v, acc(y + 0.5 * h * k2y, v + 0.5 * h * k2v));
            let (k4y, k4v) = (v + h * k3v, acc(y + h * k3y, v + h * k3v));
            y += h / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y);
            v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        }
        (y, v)
    }

    #[test]
    fn matches_rk4_for_every_damping_regime() {
        let w2 = 900.0;
        // zeta = 0, 0.3, 1 - 1e-9, 1, 1 + 1e-9, 1.7, 40
        for zeta in [0.0, 0.3, 1.0 - 1e-9, 1.0, 1.0 + 1e-9, 1.7, 40.0] {
            let o = Oscillator { w2, a: zeta * 30.0 };
            for t in [1e-4, 0.01, 0.07, 0.3, 1.1] {
                let (y, v) = o.response(0.02, -1.5, 7.0, t);
                let (yr, vr) = rk4(&o, 0.02, -1.5, 7.0, t, 200_000);
                let scale = 0.05;
                assert!(
                    (y - yr).abs() < 1e-11 * scale,
                    "zeta {zeta} t {t}: y {y} vs {yr}"
                );
                assert!(
                    (v - vr).abs() < 1e-11 * 30.0 * scale,
                    "zeta {zeta} t {t}: v {v} vs {vr}"
                );
            }
        }
    }

    #[test]
    fn continuous_across_critical_damping_and_branch_switch() {
        // Evaluate on both sides of zeta = 1 and of the series limit: no jump beyond rounding.
        let w2 = 4.0;
        let o1 = Oscillator { w2, a: 2.0 };
        for dz in [1e-12, 1e-8, 1e-5] {
            for t in [0.1, 0.49, 0.5, 0.51, 3.0] {
                let lo = Oscillator {
                    w2,
                    a: 2.0 * (1.0 - dz),
                }
                .basis(t);
                let hi = Oscillator {
                    w2,
                    a: 2.0 * (1.0 + dz),
                }
                .basis(t);
                let mid = o1.basis(t);
                // The exact functions are analytic in a: differences are O(dz).
                for (l, h, m) in [
                    (lo.g, hi.g, mid.g),
                    (lo.s, hi.s, mid.s),
                    (lo.ds, hi.ds, mid.ds),
                ] {
                    assert!((l - m).abs() < 10.0 * dz + 1e-15, "{l} {m}");
                    assert!((h - m).abs() < 10.0 * dz + 1e-15, "{h} {m}");
                }
            }
        }
        // The critically damped basis is t e^{-a t} and (1 + a t) e^{-a t}.
        for t in [0.2, 1.3, 9.0] {
            let b = o1.basis(t);
            let e = (-2.0 * t).exp_p();
            assert!((b.s - t * e).abs() < 1e-16);
            assert!((b.g - (1.0 + 2.0 * t) * e).abs() < 1e-15);
            assert!((b.ds - (1.0 - 2.0 * t) * e).abs() < 1e-15);
        }
    }

    #[test]
    fn strong_damping_neither_overflows_nor_cancels() {
        // zeta = 1e4: the slow rate is w2/(2a) to leading order.
        let o = Oscillator { w2: 1.0, a: 1e4 };
        let t = 5e3;
        let b = o.basis(t);
        assert!(b.g.is_finite() && b.s.is_finite() && b.ds.is_finite());
        let p1 = 1.0 / (1e4 + (1e8_f64 - 1.0).sqrt());
        let expect_ds = -p1 * (-p1 * t).exp_p() / (2.0 * (1e8_f64 - 1.0).sqrt());
        assert!(
            (b.ds - expect_ds).abs() < 1e-12 * expect_ds.abs(),
            "{} {expect_ds}",
            b.ds
        );
    }
}
