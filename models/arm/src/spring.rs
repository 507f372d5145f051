//! The joint spring of the VSA (34): strictly monotone, odd and stiffening.
//!
//! The paper gives no spring law; this one is `tau = K_psi phi (1 + (phi/phi0)^2)` with the
//! deflection `phi = theta - q`. `K_psi` (the stiffness at zero deflection) plays the role of the
//! stiffness preset `theta_psi`; `phi0` sets where the stiffening becomes strong.

use crate::scalar::Real;
use serde::{Deserialize, Serialize};

/// One joint spring.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spring {
    /// Stiffness at zero deflection (N m/rad): the stiffness preset.
    pub k_psi: f64,
    /// Deflection at which the stiffness has quadrupled (rad).
    pub phi0: f64,
}

impl Spring {
    /// Checks the physical domain; `joint` names the parameters in the message.
    pub fn validate(&self, joint: usize) -> Result<(), String> {
        if !(self.k_psi.is_finite() && self.k_psi > 0.0) {
            return Err(format!(
                "K_psi{joint} = {} must be finite and > 0",
                self.k_psi
            ));
        }
        if !(self.phi0.is_finite() && self.phi0 > 0.0) {
            return Err(format!("phi0 = {} must be finite and > 0", self.phi0));
        }
        Ok(())
    }

    /// Joint torque `psi(phi)`.
    pub fn torque<T: Real>(&self, phi: T) -> T {
        let r = phi / T::c(self.phi0);
        T::c(self.k_psi) * phi * (T::one() + r * r)
    }

    /// Stiffness `psi'(phi)`, always >= `k_psi`.
    pub fn stiffness(&self, phi: f64) -> f64 {
        let r = phi / self.phi0;
        self.k_psi * (1.0 + 3.0 * r * r)
    }

    /// `psi''(phi)`.
    pub fn stiffness_rate(&self, phi: f64) -> f64 {
        6.0 * self.k_psi * phi / (self.phi0 * self.phi0)
    }

    /// Deflection for a torque, `psi^-1(tau)` (35): the real root of the cubic by Cardano's
    /// formula, polished by Newton steps.
    pub fn deflection(&self, tau: f64) -> f64 {
        // phi^3 + p phi + q = 0 with p = phi0^2, q = -tau phi0^2 / K_psi
        let p = self.phi0 * self.phi0;
        let q = -tau * p / self.k_psi;
        let s = (0.25 * q * q + p * p * p / 27.0).sqrt();
        let mut phi = libm::cbrt(-0.5 * q + s) + libm::cbrt(-0.5 * q - s);
        for _ in 0..3 {
            phi -= (self.torque(phi) - tau) / self.stiffness(phi);
        }
        phi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const S: Spring = Spring {
        k_psi: 20.0,
        phi0: 0.2,
    };

    #[test]
    fn odd_monotone_and_inverse() {
        for i in -200..=200 {
            let phi = i as f64 * 0.005;
            assert_eq!(S.torque(-phi), -S.torque(phi));
            assert!(S.stiffness(phi) >= S.k_psi);
            let back = S.deflection(S.torque(phi));
            assert!((back - phi).abs() < 1e-14, "{phi} -> {back}");
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let h = 1e-6;
        for phi in [-0.7, -0.1, 0.0, 0.05, 0.3] {
            let fd = (S.torque(phi + h) - S.torque(phi - h)) / (2.0 * h);
            assert!((fd - S.stiffness(phi)).abs() < 1e-7 * S.stiffness(phi));
            let fd2 = (S.stiffness(phi + h) - S.stiffness(phi - h)) / (2.0 * h);
            assert!((fd2 - S.stiffness_rate(phi)).abs() < 1e-6);
        }
    }
}
