//! Closed-form response of the joint to an input held constant, from any initial state: the
//! reference the FMU is checked against.

use crate::joint::{Physical, Source};
use crate::oscillator::Oscillator;
use serde::{Deserialize, Serialize};

/// Link and motor positions [rad] and velocities [rad/s].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct JointState {
    pub q: f64,
    pub dq: f64,
    pub theta: f64,
    pub dtheta: f64,
}

impl JointState {
    /// Deflection `phi = theta - q` [rad].
    pub fn phi(&self) -> f64 {
        self.theta - self.q
    }
    /// Joint torque on the link, `K_J phi + D_J phi'` [N m].
    pub fn tau_j(&self, p: &Physical) -> f64 {
        p.k_j * self.phi() + p.d_j * (self.dtheta - self.dq)
    }
}

/// `x(t)` of `x'' + 2 D omega x' + omega^2 x = f`, `x(0) = x0`, `x'(0) = v0`, and `x'(t)`.
fn forced(osc: &Oscillator, f: f64, x0: f64, v0: f64, t: f64) -> (f64, f64) {
    let (h, dh) = osc.h_dh(t);
    let w2 = osc.omega * osc.omega;
    // g = h' + 2 D omega h is the free response with g(0) = 1, g'(0) = 0; g' = -omega^2 h.
    let g = dh + 2.0 * osc.damping * osc.omega * h;
    let c = x0 - f / w2;
    (f / w2 + c * g + v0 * h, -c * w2 * h + v0 * dh)
}

/// The state at time `t` after `x0` with the input `u` held constant (`theta'` [rad/s],
/// `theta''` [rad/s^2] or `tau_m` [N m]). For the velocity source the motor velocity is `u`
/// throughout (`x0.dtheta` is not used).
pub fn constant_input(p: &Physical, source: Source, x0: JointState, u: f64, t: f64) -> JointState {
    let n = p.normalized();
    match source {
        Source::Velocity => {
            // e = q - theta is a free oscillator when theta'' = 0.
            let osc = Oscillator::new(n.omega, n.damping);
            let (e, de) = forced(&osc, 0.0, x0.q - x0.theta, x0.dq - u, t);
            let theta = x0.theta + u * t;
            JointState {
                q: theta + e,
                dq: u + de,
                theta,
                dtheta: u,
            }
        }
        Source::Acceleration => {
            let osc = Oscillator::new(n.omega, n.damping);
            let (e, de) = forced(&osc, -u, x0.q - x0.theta, x0.dq - x0.dtheta, t);
            let theta = x0.theta + x0.dtheta * t + 0.5 * u * t * t;
            let dtheta = x0.dtheta + u * t;
            JointState {
                q: theta + e,
                dq: dtheta + de,
                theta,
                dtheta,
            }
        }
        Source::Torque => {
            // The deflection oscillates with omega_bar, D_bar; the momentum grows with tau_m.
            let osc = Oscillator::new(n.omega_bar(), n.damping_bar());
            let (phi, dphi) = forced(&osc, u / p.b, x0.theta - x0.q, x0.dtheta - x0.dq, t);
            let total = p.m + p.b;
            let momentum = p.m * x0.dq + p.b * x0.dtheta + u * t;
            let moment =
                p.m * x0.q + p.b * x0.theta + (p.m * x0.dq + p.b * x0.dtheta) * t + 0.5 * u * t * t;
            let q = (moment - p.b * phi) / total;
            let dq = (momentum - p.b * dphi) / total;
            JointState {
                q,
                dq,
                theta: q + phi,
                dtheta: dq + dphi,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RK4 on the physical equations of motion, independent of the closed forms.
    fn integrate(
        p: &Physical,
        source: Source,
        x0: JointState,
        u: f64,
        t: f64,
        n: usize,
    ) -> JointState {
        let f = |x: [f64; 4]| -> [f64; 4] {
            let [q, dq, th, dth] = x;
            let dth = if source == Source::Velocity { u } else { dth };
            let tau_j = p.k_j * (th - q) + p.d_j * (dth - dq);
            let ddq = tau_j / p.m;
            let ddth = match source {
                Source::Velocity => 0.0,
                Source::Acceleration => u,
                Source::Torque => (u - tau_j) / p.b,
            };
            [dq, ddq, dth, ddth]
        };
        let mut x = [
            x0.q,
            x0.dq,
            x0.theta,
            if source == Source::Velocity {
                u
            } else {
                x0.dtheta
            },
        ];
        let h = t / n as f64;
        for _ in 0..n {
            let k1 = f(x);
            let k2 = f(std::array::from_fn(|i| x[i] + h / 2.0 * k1[i]));
            let k3 = f(std::array::from_fn(|i| x[i] + h / 2.0 * k2[i]));
            let k4 = f(std::array::from_fn(|i| x[i] + h * k3[i]));
            for i in 0..4 {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        JointState {
            q: x[0],
            dq: x[1],
            theta: x[2],
            dtheta: x[3],
        }
    }

    #[test]
    fn closed_form_against_integration_for_every_source_and_regime() {
        let x0 = JointState {
            q: 0.1,
            dq: -0.3,
            theta: 0.15,
            dtheta: 0.2,
        };
        // D_J for D = 0, 0.4, 1 and 2 with the default M, K_J (D_J = 20 D).
        for d_j in [0.0, 8.0, 20.0, 40.0] {
            let p = Physical {
                d_j,
                ..Physical::default()
            };
            for source in Source::ALL {
                let u = if source == Source::Velocity { 0.7 } else { 5.0 };
                for t in [0.01, 0.37, 1.0] {
                    let cf = constant_input(&p, source, x0, u, t);
                    let num = integrate(&p, source, x0, u, t, 20_000);
                    for (a, b, name) in [
                        (cf.q, num.q, "q"),
                        (cf.dq, num.dq, "dq"),
                        (cf.theta, num.theta, "theta"),
                        (cf.dtheta, num.dtheta, "dtheta"),
                    ] {
                        assert!(
                            (a - b).abs() < 1e-10,
                            "{source:?} D_J={d_j} t={t} {name}: {a} vs {b}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn from_rest_under_a_velocity_step() {
        // Undamped: q' = u (1 - cos(omega t)).
        let p = Physical::default();
        let s = constant_input(&p, Source::Velocity, JointState::default(), 1.0, 0.2);
        assert!((s.dq - (1.0 - (2.0f64).cos())).abs() < 1e-15);
        assert!((s.tau_j(&p) - p.m * 10.0 * (2.0f64).sin()).abs() < 1e-12);
    }
}
