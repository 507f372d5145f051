//! The affine flow from one point at any time inside a short interval, in closed form, for event
//! location: a trial time costs a polynomial evaluation instead of a matrix exponential.
//!
//! From `x0` with `x' = A x + b`, every derivative is `x⁽ʲ⁾ = Aʲ⁻¹ (A x0 + b)`, so
//! `x(τ) = x0 + Σⱼ τʲ/j! Aʲ⁻¹ (A x0 + b)`: a Taylor series that is the exact solution, not an
//! approximation of the dynamics. On an interval `[0, τmax]` with `ρ(A)·τmax <= 0.2` (the
//! engine's checked sub-intervals) its terms fall by a factor of about 0.2/j each, so a dozen
//! of them reach rounding level. The series is kept only where it is as accurate as the
//! exponential: the terms must reach rounding level within [`MAX_TERMS`], must not cancel each
//! other (their magnitudes summed stay within a small multiple of the states' own size over the
//! interval, so rounding stays at a few ulps of that size, whatever the matrix's normality), and
//! the series at the interval's end must agree with the exponential's result there. Otherwise
//! the caller propagates with an exponential as before.

/// Terms allowed before the series counts as not converging.
pub const MAX_TERMS: usize = 40;
/// How much larger than the states' size the summed magnitudes of the terms may be.
const CANCELLATION: f64 = 8.0;
/// Agreement asked of the series and the exponential at the interval's end, in units of
/// `f64::EPSILON` times the states' size.
const AGREEMENT: f64 = 64.0;

/// The series from one point, its coefficients scaled to the interval (`cⱼ = τmaxʲ/j! dⱼ`), so
/// that evaluating at `θ = τ/τmax ∈ [0, 1]` cannot overflow.
#[derive(Debug, Clone, Default)]
pub struct Flow {
    n: usize,
    terms: usize,
    tau_max: f64,
    x0: Vec<f64>,
    /// `terms` blocks of `n` coefficients, term 1 first.
    coeffs: Vec<f64>,
    d: Vec<f64>,
    d1: Vec<f64>,
    scale: Vec<f64>,
    magnitude: Vec<f64>,
}

impl Flow {
    /// Prepares the series from `x0` (derivative `dx0 = A x0 + b`) for `τ ∈ [0, tau_max]`;
    /// `x_end`, `dx_end` are the states and derivatives at `at_end` (the exponential's result,
    /// `at_end <= tau_max`). Returns whether the series may be used ([`Flow::eval`]).
    /// Inlined, so that a caller's slices of constant length unroll its loops.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn prepare(
        &mut self,
        a: &nalgebra::DMatrix<f64>,
        x0: &[f64],
        dx0: &[f64],
        tau_max: f64,
        at_end: f64,
        x_end: &[f64],
        dx_end: &[f64],
    ) -> bool {
        let n = x0.len();
        self.n = n;
        self.tau_max = tau_max;
        self.terms = 0;
        self.x0.clear();
        self.x0.extend_from_slice(x0);
        self.coeffs.clear();
        self.scale.clear();
        self.magnitude.clear();
        self.magnitude.resize(n, 0.0);
        // The states' size over the interval: their values at both ends and how far their
        // slopes carry them (a component crossing zero inside is not small).
        for i in 0..n {
            self.scale
                .push(x0[i].abs() + x_end[i].abs() + tau_max * (dx0[i].abs() + dx_end[i].abs()));
        }
        if !(tau_max.is_finite() && tau_max > 0.0 && at_end <= tau_max) {
            return false;
        }
        let small = 0.0625 * f64::EPSILON;
        self.d.clear();
        self.d.extend(dx0.iter().map(|v| v * tau_max));
        let data = a.as_slice();
        let mut quiet = 0;
        for j in 1..=MAX_TERMS {
            // Term j is in `d`; keep it, then form term j + 1 = A · term j · τmax / (j + 1).
            let mut negligible = true;
            for i in 0..n {
                let c = self.d[i];
                if !c.is_finite() {
                    return false;
                }
                self.magnitude[i] += c.abs();
                negligible &= c.abs() <= small * self.scale[i];
            }
            self.coeffs.extend_from_slice(&self.d);
            self.terms = j;
            // Two negligible terms in a row: the series has settled (a single small term can
            // be a component passing zero).
            quiet = if negligible { quiet + 1 } else { 0 };
            if quiet == 2 {
                break;
            }
            let f = tau_max / (j + 1) as f64;
            self.d1.clear();
            self.d1.resize(n, 0.0);
            for (col, &dj) in self.d.iter().enumerate() {
                let column = &data[col * n..(col + 1) * n];
                for (o, &aij) in self.d1.iter_mut().zip(column) {
                    *o += aij * dj;
                }
            }
            for (d, d1) in self.d.iter_mut().zip(&self.d1) {
                *d = d1 * f;
            }
        }
        if quiet < 2 {
            return false;
        }
        if (0..n).any(|i| self.magnitude[i] > CANCELLATION * self.scale[i]) {
            return false;
        }
        // The series and the exponential agree where both are known.
        let mut at = std::mem::take(&mut self.d1);
        self.eval(at_end, &mut at);
        let agree =
            (0..n).all(|i| (at[i] - x_end[i]).abs() <= AGREEMENT * f64::EPSILON * self.scale[i]);
        self.d1 = at;
        agree
    }

    /// The states at `tau` (in `[0, tau_max]`) after a successful [`Flow::prepare`].
    #[inline]
    pub fn eval(&self, tau: f64, out: &mut [f64]) {
        let th = tau / self.tau_max;
        let (c, x0) = (&self.coeffs[..self.terms * self.n], &self.x0[..]);
        // Fixed sizes (the models' 1 to 8 states) keep the sums in registers; the operations
        // and their order are those of the general loop, so the bits are the same.
        match self.n {
            1 => eval_fixed::<1>(c, x0, th, out),
            2 => eval_fixed::<2>(c, x0, th, out),
            3 => eval_fixed::<3>(c, x0, th, out),
            4 => eval_fixed::<4>(c, x0, th, out),
            5 => eval_fixed::<5>(c, x0, th, out),
            6 => eval_fixed::<6>(c, x0, th, out),
            7 => eval_fixed::<7>(c, x0, th, out),
            8 => eval_fixed::<8>(c, x0, th, out),
            n => {
                // Horner in θ from the highest term down.
                out[..n].fill(0.0);
                for cj in c.chunks_exact(n).rev() {
                    for (o, &v) in out.iter_mut().zip(cj) {
                        *o = (*o + v) * th;
                    }
                }
                for (o, &x) in out.iter_mut().zip(x0) {
                    *o += x;
                }
            }
        }
    }
}

/// [`Flow::eval`] for `N` states.
fn eval_fixed<const N: usize>(c: &[f64], x0: &[f64], th: f64, out: &mut [f64]) {
    let mut acc = [0.0f64; N];
    for cj in c.chunks_exact(N).rev() {
        for i in 0..N {
            acc[i] = (acc[i] + cj[i]) * th;
        }
    }
    for i in 0..N {
        acc[i] += x0[i];
    }
    out[..N].copy_from_slice(&acc);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::linear::Propagation;
    use nalgebra::{DMatrix, DVector};

    fn prepared(a: &DMatrix<f64>, b: &DVector<f64>, x0: &[f64], tau: f64) -> (Flow, bool) {
        let n = x0.len();
        let mut dx0 = vec![0.0; n];
        crate::solve::linear::affine(a, x0, b.as_slice(), &mut dx0);
        let mut x_end = vec![0.0; n];
        Propagation::default()
            .propagate(a, b, x0, tau, &mut x_end)
            .unwrap();
        let mut dx_end = vec![0.0; n];
        crate::solve::linear::affine(a, &x_end, b.as_slice(), &mut dx_end);
        let mut f = Flow::default();
        let ok = f.prepare(a, x0, &dx0, tau, tau, &x_end, &dx_end);
        (f, ok)
    }

    /// Two masses on a spring with a damper, with the load `b` of a motor force.
    fn two_masses(k: f64, damping: f64) -> (DMatrix<f64>, DVector<f64>) {
        let a = crate::solve::expm::tests::two_masses(k, damping);
        (a, DVector::from_vec(vec![0.0, 0.0, 0.0, 100.0 / 5.0]))
    }

    #[test]
    fn the_series_matches_the_exponential_inside_the_interval() {
        let (ml, mm) = (0.5_f64, 5.0_f64);
        for (k, damping) in [
            (10.0, 0.0),
            (2693.0, 0.0),
            (1e5, 0.0),
            (2693.0, 200.0),
            // Critical damping: a defective pair of eigenvalues.
            (2693.0, 2.0 * (2693.0 * ml * mm / (ml + mm)).sqrt()),
        ] {
            let (a, b) = two_masses(k, damping);
            let rho = crate::solve::linear::spectral_radius_bound(&a);
            let tau = crate::solve::CHECK_FRACTION / rho;
            let x0 = [0.01, -0.3, 0.02, 1.5];
            let (f, ok) = prepared(&a, &b, &x0, tau);
            assert!(ok, "k = {k}, B = {damping}: series refused");
            for q in [0.0, 0.1, 0.37, 0.5, 0.99, 1.0] {
                let mut by_series = [0.0; 4];
                let mut by_exp = [0.0; 4];
                f.eval(q * tau, &mut by_series);
                Propagation::default()
                    .propagate(&a, &b, &x0, q * tau, &mut by_exp)
                    .unwrap();
                for i in 0..4 {
                    let scale = x0[i].abs() + by_exp[i].abs() + 1e-3;
                    assert!(
                        (by_series[i] - by_exp[i]).abs() <= 1e-14 * scale,
                        "k = {k}, B = {damping}, τ = {q}·τmax, state {i}: {} vs {}",
                        by_series[i],
                        by_exp[i]
                    );
                }
            }
        }
    }

    #[test]
    fn a_long_interval_or_a_wrong_end_is_refused() {
        let (a, b) = two_masses(2693.0, 0.0);
        let rho = crate::solve::linear::spectral_radius_bound(&a);
        let x0 = [0.01, -0.3, 0.02, 1.5];
        // Many periods: the terms grow far beyond the states before they fall.
        let (_, ok) = prepared(&a, &b, &x0, 400.0 / rho);
        assert!(!ok);
        // An end that is not the flow's: the agreement check refuses.
        let tau = 0.1 / rho;
        let (f, ok) = prepared(&a, &b, &x0, tau);
        assert!(ok);
        let mut x_end = [0.0; 4];
        f.eval(tau, &mut x_end);
        let mut dx0 = [0.0; 4];
        let mut dx_end = [0.0; 4];
        crate::solve::linear::affine(&a, &x0, b.as_slice(), &mut dx0);
        crate::solve::linear::affine(&a, &x_end, b.as_slice(), &mut dx_end);
        x_end[1] *= 1.0 + 1e-9;
        let mut g = Flow::default();
        assert!(!g.prepare(&a, &x0, &dx0, tau, tau, &x_end, &dx_end));
        // Not finite or not positive.
        assert!(!g.prepare(&a, &x0, &dx0, f64::NAN, 0.0, &x_end, &dx_end));
        assert!(!g.prepare(&a, &x0, &dx0, 0.0, 0.0, &x_end, &dx_end));
    }

    #[test]
    fn zero_states_and_inputs_give_zero() {
        let (a, _) = two_masses(2693.0, 10.0);
        let b = DVector::zeros(4);
        let (f, ok) = prepared(&a, &b, &[0.0; 4], 1e-3);
        assert!(ok);
        let mut out = [1.0; 4];
        f.eval(5e-4, &mut out);
        assert_eq!(out, [0.0; 4]);
    }
}
