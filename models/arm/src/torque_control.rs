//! The decoupled joint-torque controller (37)-(39) of the VSA arm.
//!
//! With `c(tau) = d psi^-1 / d tau = 1 / psi'(phi)` per joint (the springs are uncoupled), the
//! motor torque
//! `tau_m = B q'' + tau_d + B c' tau' + B c (tau_d'' - D_tau e' - K_tau e)`, `e = tau - tau_d`,
//! turns the motor dynamics (33) into the error dynamics (40):
//! `e'' + D_tau e' + (K_tau + psi'(phi) / B) e = 0`.

use crate::spring::Spring;
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// Gains of (39): `K_tau` and `D_tau = 2 xi_tau omega_tau`, `omega_tau = sqrt(K_tau + psi'/B)`
/// (the experiments' choice, evaluated at the current deflection).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TorqueGains {
    /// Diagonal of `K_tau` (1/s^2).
    pub k_tau: Vector2<f64>,
    /// Damping ratio `xi_tau` of the torque error dynamics.
    pub xi_tau: f64,
}

impl Default for TorqueGains {
    /// The experiments: `K_tau = diag(10, 5)` 1/s^2, `xi_tau = 1`.
    fn default() -> Self {
        TorqueGains {
            k_tau: Vector2::new(10.0, 5.0),
            xi_tau: 1.0,
        }
    }
}

/// The desired joint torque and the derivatives the controller is given.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TorqueDemand {
    pub tau_d: Vector2<f64>,
    pub dtau_d: Vector2<f64>,
    pub ddtau_d: Vector2<f64>,
}

impl TorqueGains {
    pub fn validate(&self) -> Result<(), String> {
        for i in 0..2 {
            if !(self.k_tau[i].is_finite() && self.k_tau[i] >= 0.0) {
                return Err(format!(
                    "K_tau{} = {} must be finite and >= 0",
                    i + 1,
                    self.k_tau[i]
                ));
            }
        }
        if !(self.xi_tau.is_finite() && self.xi_tau >= 0.0) {
            return Err(format!("xi_tau = {} must be finite and >= 0", self.xi_tau));
        }
        Ok(())
    }

    /// Damping `D_tau` of joint `i` at deflection `phi`.
    pub fn damping(&self, i: usize, spring: &Spring, b: f64, phi: f64) -> f64 {
        2.0 * self.xi_tau * (self.k_tau[i] + spring.stiffness(phi) / b).sqrt()
    }

    /// Motor torques (37)+(39) from the measured deflection `phi = theta - q`, joint torque
    /// `tau` and its rate, the link acceleration `ddq` and the demand.
    #[allow(clippy::too_many_arguments)] // the quantities of (37)-(39), one per argument
    pub fn motor_torque(
        &self,
        b: &Vector2<f64>,
        springs: &[Spring; 2],
        phi: &Vector2<f64>,
        tau: &Vector2<f64>,
        dtau: &Vector2<f64>,
        ddq: &Vector2<f64>,
        demand: &TorqueDemand,
    ) -> Vector2<f64> {
        let mut tau_m = Vector2::zeros();
        for i in 0..2 {
            let s = &springs[i];
            let k = s.stiffness(phi[i]);
            let c = 1.0 / k;
            // c' = -psi''(phi) phi' / psi'(phi)^2 with phi' = tau' / psi'(phi)
            let dc = -s.stiffness_rate(phi[i]) * (dtau[i] / k) / (k * k);
            let e = tau[i] - demand.tau_d[i];
            let de = dtau[i] - demand.dtau_d[i];
            let d = self.damping(i, s, b[i], phi[i]);
            let u = demand.tau_d[i]
                + b[i] * dc * dtau[i]
                + b[i] * c * (demand.ddtau_d[i] - d * de - self.k_tau[i] * e);
            tau_m[i] = u + b[i] * ddq[i];
        }
        tau_m
    }
}
