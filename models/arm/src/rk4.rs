//! Classical fixed-step Runge-Kutta 4, the reference integrator of the verification tests
//! (independent of the FMU solvers it helps to check).

/// One RK4 step of `x' = f(t, x)` from `(t, x)` with step `h`.
pub fn step<const N: usize>(
    f: &impl Fn(f64, &[f64; N]) -> [f64; N],
    t: f64,
    x: &[f64; N],
    h: f64,
) -> [f64; N] {
    let add = |x: &[f64; N], k: &[f64; N], s: f64| {
        let mut y = *x;
        for (yi, ki) in y.iter_mut().zip(k) {
            *yi += s * ki;
        }
        y
    };
    let k1 = f(t, x);
    let k2 = f(t + 0.5 * h, &add(x, &k1, 0.5 * h));
    let k3 = f(t + 0.5 * h, &add(x, &k2, 0.5 * h));
    let k4 = f(t + h, &add(x, &k3, h));
    let mut y = *x;
    for i in 0..N {
        y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    y
}

#[cfg(test)]
mod tests {
    /// Fourth order: halving the step divides the error of `x' = x` by about 16.
    #[test]
    fn fourth_order_convergence() {
        let f = |_t: f64, x: &[f64; 1]| [x[0]];
        let run = |n: usize| {
            let h = 1.0 / n as f64;
            let mut x = [1.0];
            for i in 0..n {
                x = super::step(&f, i as f64 * h, &x, h);
            }
            (x[0] - 1f64.exp()).abs()
        };
        let ratio = run(20) / run(40);
        assert!((ratio - 16.0).abs() < 1.0, "ratio {ratio}");
    }
}
