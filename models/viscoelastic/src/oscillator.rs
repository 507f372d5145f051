//! The unit impulse response of a damped oscillator, `h'' + 2 D omega h' + omega^2 h = 0` with
//! `h(0) = 0`, `h'(0) = 1`, and its derivatives.
//!
//! Every closed form of the joint reduces to it: the link's relative motion, the costates and
//! hence the switching functions (`sigma* = h''(t_f - t)` for the velocity source). One formula
//! covers all damping ratios; near `D = 1` it switches to series expansions so that it stays
//! accurate where the under- and overdamped forms would divide by `sqrt(|1 - D^2|) -> 0`.

use fmu::math::PortableMath as _;

/// A damped oscillator with natural frequency `omega` [rad/s] and damping ratio `damping`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oscillator {
    pub omega: f64,
    pub damping: f64,
}

/// `|z|` below which [`cos_sinc`] uses its series (error below `z^4/40320`, i.e. 2.5e-17).
const SERIES_LIMIT: f64 = 1e-3;

/// `(cos(sqrt z), sin(sqrt z)/sqrt z)` for `z >= 0`, continued to `(cosh, sinh/x)` for `z < 0`.
fn cos_sinc(z: f64) -> (f64, f64) {
    if z.abs() < SERIES_LIMIT {
        let c = 1.0 - z / 2.0 * (1.0 - z / 12.0 * (1.0 - z / 30.0));
        let s = 1.0 - z / 6.0 * (1.0 - z / 20.0 * (1.0 - z / 42.0));
        (c, s)
    } else if z > 0.0 {
        let x = z.sqrt();
        (x.cos_p(), x.sin_p() / x)
    } else {
        let x = (-z).sqrt();
        (x.cosh_p(), x.sinh_p() / x)
    }
}

impl Oscillator {
    pub fn new(omega: f64, damping: f64) -> Self {
        Oscillator { omega, damping }
    }

    /// `(h, h')` at `tau >= 0`.
    pub fn h_dh(&self, tau: f64) -> (f64, f64) {
        let (w, d) = (self.omega, self.damping);
        let z = (1.0 - d * d) * w * w * tau * tau;
        if z < -SERIES_LIMIT {
            // Overdamped: write the hyperbolic functions as two decaying exponentials so that
            // no cosh overflows for long horizons.
            let s = (d * d - 1.0).sqrt();
            let (slow, fast) = ((d - s) * w, (d + s) * w);
            let (es, ef) = ((-slow * tau).exp_p(), (-fast * tau).exp_p());
            let h = (es - ef) / (2.0 * s * w);
            let dh = (fast * ef - slow * es) / (2.0 * s * w);
            return (h, dh);
        }
        let (c, sinc) = cos_sinc(z);
        let e = (-d * w * tau).exp_p();
        (e * tau * sinc, e * (c - d * w * tau * sinc))
    }

    /// `h(tau)`.
    pub fn h(&self, tau: f64) -> f64 {
        self.h_dh(tau).0
    }

    /// `h'(tau)`.
    pub fn dh(&self, tau: f64) -> f64 {
        self.h_dh(tau).1
    }

    /// `h''(tau) = -omega^2 h - 2 D omega h'`.
    pub fn ddh(&self, tau: f64) -> f64 {
        let (h, dh) = self.h_dh(tau);
        -self.omega * self.omega * h - 2.0 * self.damping * self.omega * dh
    }

    /// `integral_0^tau h`, i.e. `(1 - h' - 2 D omega h)/omega^2`.
    pub fn int_h(&self, tau: f64) -> f64 {
        let (h, dh) = self.h_dh(tau);
        (1.0 - dh - 2.0 * self.damping * self.omega * h) / (self.omega * self.omega)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Classical fourth-order Runge-Kutta on the oscillator, as an independent reference.
    fn rk4(osc: &Oscillator, tau: f64, n: usize) -> (f64, f64) {
        let (w, d) = (osc.omega, osc.damping);
        let f = |x: [f64; 2]| [x[1], -w * w * x[0] - 2.0 * d * w * x[1]];
        let mut x = [0.0, 1.0];
        let dt = tau / n as f64;
        for _ in 0..n {
            let k1 = f(x);
            let k2 = f([x[0] + dt / 2.0 * k1[0], x[1] + dt / 2.0 * k1[1]]);
            let k3 = f([x[0] + dt / 2.0 * k2[0], x[1] + dt / 2.0 * k2[1]]);
            let k4 = f([x[0] + dt * k3[0], x[1] + dt * k3[1]]);
            for i in 0..2 {
                x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        (x[0], x[1])
    }

    #[test]
    fn matches_integration_in_every_regime() {
        for &d in &[
            0.0,
            0.05,
            0.4,
            0.9,
            1.0 - 1e-9,
            1.0,
            1.0 + 1e-9,
            1.3,
            2.0,
            7.0,
        ] {
            let osc = Oscillator::new(10.0, d);
            for &tau in &[0.0, 0.013, 0.3, 1.0, 2.5] {
                let (h, dh) = osc.h_dh(tau);
                let (hr, dhr) = rk4(&osc, tau, 20_000);
                assert!((h - hr).abs() < 1e-12, "h D={d} tau={tau}: {h} vs {hr}");
                assert!(
                    (dh - dhr).abs() < 1e-11,
                    "h' D={d} tau={tau}: {dh} vs {dhr}"
                );
            }
        }
    }

    #[test]
    fn textbook_forms() {
        let w: f64 = 10.0;
        let t: f64 = 0.37;
        let und = Oscillator::new(w, 0.0);
        assert!((und.h(t) - (w * t).sin_p() / w).abs() < 1e-15);
        let crit = Oscillator::new(w, 1.0);
        assert!((crit.h(t) - t * (-w * t).exp_p()).abs() < 1e-15);
        assert!((crit.dh(t) - (1.0 - w * t) * (-w * t).exp_p()).abs() < 1e-15);
        let d: f64 = 0.4;
        let wd = w * (1.0 - d * d).sqrt();
        let under = Oscillator::new(w, d);
        assert!((under.h(t) - (-d * w * t).exp_p() * (wd * t).sin_p() / wd).abs() < 1e-15);
    }

    #[test]
    fn integral_of_h_by_quadrature() {
        let osc = Oscillator::new(10.0, 0.3);
        let n = 10_000;
        let tau = 1.7;
        let dt = tau / n as f64;
        // composite Simpson
        let mut s = osc.h(0.0) + osc.h(tau);
        for i in 1..n {
            s += if i % 2 == 1 { 4.0 } else { 2.0 } * osc.h(i as f64 * dt);
        }
        s *= dt / 3.0;
        assert!((s - osc.int_h(tau)).abs() < 1e-13);
    }
}
