//! Test-only references that share no code with the closed forms: the equations of motion
//! written out directly and integrated with classic fourth-order Runge-Kutta.

use crate::analytic::{Params, State};

/// Right-hand side of one phase, written from the equations of motion.
#[derive(Debug, Clone, Copy)]
pub enum Dynamics {
    /// Both masses coupled; constant force on the motor.
    Push { p: Params, force: f64 },
    /// Motor fixed; load on the spring-damper.
    Stopped { p: Params },
    /// Motor at constant velocity; load on the spring-damper.
    Sliding { p: Params },
}

impl Dynamics {
    pub fn push(p: &Params, force: f64) -> Self {
        Dynamics::Push { p: *p, force }
    }
    pub fn stopped(p: &Params) -> Self {
        Dynamics::Stopped { p: *p }
    }
    pub fn sliding(p: &Params) -> Self {
        Dynamics::Sliding { p: *p }
    }

    /// `[x_l, v_l, x_m, v_m]' `.
    pub fn rhs(&self, y: [f64; 4]) -> [f64; 4] {
        let [x_l, v_l, x_m, v_m] = y;
        let force_on_load = |p: &Params| p.k * (x_m - x_l) + p.b * (v_m - v_l);
        match *self {
            Dynamics::Push { p, force } => {
                let f_c = force_on_load(&p);
                [v_l, f_c / p.m_l, v_m, (force - f_c) / p.m_m]
            }
            Dynamics::Stopped { p } => [v_l, force_on_load(&p) / p.m_l, 0.0, 0.0],
            Dynamics::Sliding { p } => [v_l, force_on_load(&p) / p.m_l, v_m, 0.0],
        }
    }
}

/// One classic RK4 step of `f` with step `h`.
pub fn rk4_step(f: &impl Fn([f64; 4]) -> [f64; 4], y: [f64; 4], h: f64) -> [f64; 4] {
    let add = |a: [f64; 4], b: [f64; 4], s: f64| std::array::from_fn(|i| a[i] + s * b[i]);
    let k1 = f(y);
    let k2 = f(add(y, k1, 0.5 * h));
    let k3 = f(add(y, k2, 0.5 * h));
    let k4 = f(add(y, k3, h));
    std::array::from_fn(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// Integrates `d` from `s0` over `[0, t_end]` in `n` RK4 steps and returns `samples` states at
/// evenly spaced times (the last one at `t_end`).
pub fn integrate(
    d: Dynamics,
    s0: State,
    t_end: f64,
    n: usize,
    samples: usize,
) -> Vec<(f64, State)> {
    let h = t_end / n as f64;
    let every = (n / samples.max(1)).max(1);
    let mut y = [s0.x_l, s0.v_l, s0.x_m, s0.v_m];
    let mut out = Vec::with_capacity(samples);
    let f = |y: [f64; 4]| d.rhs(y);
    for i in 1..=n {
        y = rk4_step(&f, y, h);
        if i % every == 0 || i == n {
            let s = State {
                x_l: y[0],
                v_l: y[1],
                x_m: y[2],
                v_m: y[3],
            };
            let t = h * i as f64;
            if out.last().is_none_or(|(tl, _): &(f64, State)| *tl < t) {
                out.push((t, s));
            }
        }
    }
    out
}
