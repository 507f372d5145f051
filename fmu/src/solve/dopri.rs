//! Dormand–Prince 5(4): explicit Runge–Kutta with embedded error estimate, FSAL, and the
//! 4th-order continuous extension of Hairer, Nørsett & Wanner (Solving ODEs I, §II.6), used to
//! locate events inside a step.
//!
//! Error norm (as in Hairer's `dopri5`): `err = sqrt(mean_i (e_i / sc_i)²)` with
//! `sc_i = tol · (1 + max(|y_i|, |y_new_i|))`, i.e. relative and absolute tolerance both equal to
//! the FMU's tolerance; a step is accepted when `err <= 1`.

use crate::math::PortableMath as _;
use serde::{Deserialize, Serialize};

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Work vectors of one step: stages, trial and new state.
#[derive(Debug, Clone, Default)]
pub struct Stages {
    pub k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    k5: Vec<f64>,
    k6: Vec<f64>,
    /// Derivative at the end of the step (first stage of the next one).
    pub k7: Vec<f64>,
    tmp: Vec<f64>,
    /// State at the end of the step.
    pub y_new: Vec<f64>,
}

impl Stages {
    pub fn resize(&mut self, n: usize) {
        for v in [
            &mut self.k1,
            &mut self.k2,
            &mut self.k3,
            &mut self.k4,
            &mut self.k5,
            &mut self.k6,
            &mut self.k7,
            &mut self.tmp,
            &mut self.y_new,
        ] {
            v.resize(n, 0.0);
        }
    }

    /// One step of size `h` from `(t, y)` with `k1 = f(t, y)` already set. Fills `y_new`, `k7`
    /// and returns the error norm (see the module docs). `t_new` is the end time to evaluate
    /// the last stage at (exactly `t + h`, or a stop time the step was clipped to).
    #[allow(clippy::needless_range_loop)] // stages combine element-wise across seven vectors
    pub fn step(
        &mut self,
        f: &mut impl FnMut(f64, &[f64], &mut [f64]),
        t: f64,
        t_new: f64,
        y: &[f64],
        h: f64,
        tol: f64,
    ) -> f64 {
        let n = y.len();
        // Every vector cut to `n` once, so that the loops below carry no bounds checks.
        let Stages {
            k1,
            k2,
            k3,
            k4,
            k5,
            k6,
            k7,
            tmp,
            y_new,
        } = self;
        let (k1, k2, k3, k4, k5, k6, k7, tmp, y_new) = (
            &mut k1[..n],
            &mut k2[..n],
            &mut k3[..n],
            &mut k4[..n],
            &mut k5[..n],
            &mut k6[..n],
            &mut k7[..n],
            &mut tmp[..n],
            &mut y_new[..n],
        );
        for i in 0..n {
            tmp[i] = y[i] + h * A21 * k1[i];
        }
        f(t + C2 * h, tmp, k2);
        for i in 0..n {
            tmp[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        f(t + C3 * h, tmp, k3);
        for i in 0..n {
            tmp[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        f(t + C4 * h, tmp, k4);
        for i in 0..n {
            tmp[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        f(t + C5 * h, tmp, k5);
        for i in 0..n {
            tmp[i] =
                y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        f(t_new, tmp, k6);
        for i in 0..n {
            y_new[i] =
                y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        }
        f(t_new, y_new, k7);
        let mut sum = 0.0;
        for i in 0..n {
            let e =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let sc = tol * (1.0 + y[i].abs().max(y_new[i].abs()));
            sum += (e / sc) * (e / sc);
        }
        if n == 0 {
            return 0.0;
        }
        let err = (sum / n as f64).sqrt();
        if err.is_nan() { f64::INFINITY } else { err }
    }

    /// Continuous extension of the last step from `(t, y)` with size `h`, at `t + θh`.
    pub fn dense(&self, y: &[f64], h: f64, theta: f64, out: &mut [f64]) {
        let t1 = 1.0 - theta;
        for i in 0..y.len() {
            let dy = self.y_new[i] - y[i];
            let bspl = h * self.k1[i] - dy;
            let r4 = dy - h * self.k7[i] - bspl;
            let r5 = h
                * (D1 * self.k1[i]
                    + D3 * self.k3[i]
                    + D4 * self.k4[i]
                    + D5 * self.k5[i]
                    + D6 * self.k6[i]
                    + D7 * self.k7[i]);
            out[i] = y[i] + theta * (dy + t1 * (bspl + theta * (r4 + t1 * r5)));
        }
    }
}

/// Step size control carried between steps and between `advance` calls (part of the FMU state,
/// so that a restored state continues bit-identically).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Controller {
    /// Next step size to try; 0 means "not chosen yet".
    pub h: f64,
    /// Error norm of the last accepted step (memory of the PI controller).
    pub err_old: f64,
    /// Whether the last attempt was rejected (no growth right after a rejection).
    pub rejected: bool,
}

/// PI controller constants of Hairer's `dopri5`.
const SAFE: f64 = 0.9;
const BETA: f64 = 0.04;
const EXPO1: f64 = 0.2 - BETA * 0.75;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;

impl Controller {
    /// Updates the proposal after a step of size `h` with error `err`; returns whether the
    /// step is accepted. `clipped` tells the step was shortened to hit a stop time: then an
    /// accepted step does not shrink the proposal it was cut from.
    pub fn update(&mut self, h: f64, err: f64, clipped: bool) -> bool {
        let fac11 = err.powf_p(EXPO1);
        if err <= 1.0 {
            let err_old = if self.err_old > 0.0 {
                self.err_old
            } else {
                1e-4
            };
            let fac = (fac11 / err_old.powf_p(BETA) / SAFE).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
            let mut h_new = h / fac;
            if self.rejected {
                h_new = h_new.min(h);
            }
            if clipped {
                h_new = h_new.max(self.h);
            }
            self.h = h_new;
            self.err_old = err.max(1e-4);
            self.rejected = false;
            true
        } else {
            let fac = (fac11 / SAFE).min(1.0 / FAC_MIN);
            self.h = h / fac.max(1.0);
            self.rejected = true;
            false
        }
    }
}

impl Stages {
    /// Initial step size (Hairer's `hinit` for order 5) from `(t, y)` with `k1 = f(t, y)`
    /// already set, bounded by `h_max`. Uses the stage vectors as scratch.
    pub fn initial_step(
        &mut self,
        f: &mut impl FnMut(f64, &[f64], &mut [f64]),
        t: f64,
        y: &[f64],
        tol: f64,
        h_max: f64,
    ) -> f64 {
        let Stages {
            k1: f0,
            k2: f1,
            tmp: y1,
            ..
        } = self;
        initial_step(f, t, y, f0, tol, h_max, y1, f1)
    }
}

/// See [`Stages::initial_step`]; `y1` and `f1` are scratch vectors.
#[allow(clippy::too_many_arguments)] // private helper behind the method above
fn initial_step(
    f: &mut impl FnMut(f64, &[f64], &mut [f64]),
    t: f64,
    y: &[f64],
    f0: &[f64],
    tol: f64,
    h_max: f64,
    y1: &mut [f64],
    f1: &mut [f64],
) -> f64 {
    let n = y.len().max(1) as f64;
    let sc = |v: f64| tol * (1.0 + v.abs());
    let dnf = y
        .iter()
        .zip(f0)
        .map(|(&yi, &fi)| (fi / sc(yi)).powi(2))
        .sum::<f64>()
        / n;
    let dny = y.iter().map(|&yi| (yi / sc(yi)).powi(2)).sum::<f64>() / n;
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
        1e-6
    } else {
        0.01 * (dny / dnf).sqrt()
    };
    h = h.min(h_max);
    for ((o, &yi), &fi) in y1.iter_mut().zip(y).zip(f0) {
        *o = yi + h * fi;
    }
    f(t + h, y1, f1);
    let der2 = (y
        .iter()
        .zip(f0.iter().zip(f1.iter()))
        .map(|(&yi, (&a, &b))| ((b - a) / sc(yi)).powi(2))
        .sum::<f64>()
        / n)
        .sqrt()
        / h;
    let der12 = der2.max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 {
        (h * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf_p(0.2)
    };
    let h = (100.0 * h).min(h1).min(h_max);
    if h.is_finite() && h > 0.0 { h } else { h_max }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integrates `f` from `t0` to `t1` with the controller, returning the final state and
    /// the number of steps (test driver; the engine has its own loop with events).
    fn integrate(
        mut f: impl FnMut(f64, &[f64], &mut [f64]),
        y0: &[f64],
        t0: f64,
        t1: f64,
        tol: f64,
    ) -> (Vec<f64>, usize) {
        let n = y0.len();
        let mut st = Stages::default();
        st.resize(n);
        let mut y = y0.to_vec();
        let mut t = t0;
        f(t, &y, &mut st.k1);
        let mut ctl = Controller {
            h: st.initial_step(&mut f, t, &y, tol, t1 - t0),
            ..Controller::default()
        };
        let mut steps = 0;
        while t < t1 {
            let clipped = t + ctl.h >= t1;
            let h = if clipped { t1 - t } else { ctl.h };
            let t_new = if clipped { t1 } else { t + h };
            let err = st.step(&mut f, t, t_new, &y, h, tol);
            if ctl.update(h, err, clipped) {
                t = t_new;
                y.copy_from_slice(&st.y_new);
                st.k1.copy_from_slice(&st.k7.clone());
                steps += 1;
            }
        }
        (y, steps)
    }

    #[test]
    fn exponential_decay_global_error_scales_with_tolerance() {
        let mut last = f64::INFINITY;
        for &tol in &[1e-4, 1e-6, 1e-8, 1e-10, 1e-12] {
            let (y, steps) = integrate(|_, y, d| d[0] = -y[0], &[1.0], 0.0, 5.0, tol);
            let err = (y[0] - (-5.0f64).exp_p()).abs();
            println!("y' = -y, tol {tol:e}: global error {err:e}, {steps} steps");
            assert!(err < 10.0 * tol, "tol {tol}: err {err}");
            assert!(err < last, "tol {tol}: err {err} not below {last}");
            assert!(steps < 2000);
            last = err;
        }
    }

    #[test]
    fn harmonic_oscillator_over_ten_periods() {
        let w = 3.0;
        let t1 = 10.0 * 2.0 * std::f64::consts::PI / w;
        for &tol in &[1e-6, 1e-9, 1e-12] {
            let (y, _) = integrate(
                |_, y, d| {
                    d[0] = y[1];
                    d[1] = -w * w * y[0];
                },
                &[1.0, 0.0],
                0.0,
                t1,
                tol,
            );
            let err = (y[0] - 1.0).abs().max(y[1].abs() / w);
            println!("oscillator, tol {tol:e}: global error after 10 periods {err:e}");
            // Global error grows linearly over ten periods; allow that growth.
            assert!(err < 100.0 * tol, "tol {tol}: err {err}");
        }
    }

    #[test]
    fn dense_output_is_fourth_order_accurate() {
        // One step of y' = y from y = 1: the dense output error at interior points is O(h^5).
        let mut f = |_: f64, y: &[f64], d: &mut [f64]| d[0] = y[0];
        let mut errs = Vec::new();
        for &h in &[0.2, 0.1] {
            let mut st = Stages::default();
            st.resize(1);
            st.k1[0] = 1.0;
            st.step(&mut f, 0.0, h, &[1.0], h, 1.0);
            let mut worst = 0.0f64;
            for i in 0..=10 {
                let th = f64::from(i) / 10.0;
                let mut out = [0.0];
                st.dense(&[1.0], h, th, &mut out);
                worst = worst.max((out[0] - (th * h).exp_p()).abs());
            }
            println!("dense output, one step h = {h}: max interior error {worst:e}");
            errs.push(worst);
        }
        assert!(errs[0] < 1e-6, "{errs:?}");
        // Halving h divides the local error by ~2^5.
        assert!(errs[0] / errs[1] > 20.0, "{errs:?}");
        // Ends of the step are reproduced exactly.
        let mut st = Stages::default();
        st.resize(1);
        st.k1[0] = 1.0;
        st.step(&mut f, 0.0, 0.1, &[1.0], 0.1, 1.0);
        let (mut a, mut b) = ([0.0], [0.0]);
        st.dense(&[1.0], 0.1, 0.0, &mut a);
        st.dense(&[1.0], 0.1, 1.0, &mut b);
        assert_eq!(a[0], 1.0);
        assert_eq!(b[0], st.y_new[0]);
    }

    #[test]
    fn controller_rejects_large_errors_and_grows_after_small_ones() {
        let mut c = Controller {
            h: 0.1,
            ..Controller::default()
        };
        assert!(!c.update(0.1, 50.0, false));
        assert!(c.h < 0.1 && c.h >= 0.1 * FAC_MIN);
        assert!(c.update(c.h, 1e-6, false));
        let h = c.h;
        assert!(c.update(h, 1e-8, false));
        assert!(c.h > h && c.h <= FAC_MAX * h);
    }
}
