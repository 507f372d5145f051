//! The joint's parameters and its dynamics as affine systems, one per motor model.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Which motor model drives the joint (Table I), with the FMU enumeration values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Source {
    /// The input is the motor velocity `theta'` [rad/s].
    Velocity = 1,
    /// The input is the motor acceleration `theta''` [rad/s^2].
    Acceleration = 2,
    /// The input is the motor torque; the paper's control is `u1 = tau_m/B`.
    Torque = 3,
}

impl Source {
    pub const ALL: [Source; 3] = [Source::Velocity, Source::Acceleration, Source::Torque];

    /// The source with enumeration value `v`.
    pub fn from_i32(v: i32) -> Option<Source> {
        match v {
            1 => Some(Source::Velocity),
            2 => Some(Source::Acceleration),
            3 => Some(Source::Torque),
            _ => None,
        }
    }

    /// The source of the parameter `source = v`, or the message naming it (a model's
    /// `validate`).
    pub fn of_parameter(v: i32) -> Result<Source, String> {
        Source::from_i32(v).ok_or_else(|| {
            format!("source = {v} is not a motor model (1 velocity, 2 acceleration, 3 torque)")
        })
    }

    /// The enumeration value.
    pub fn value(self) -> i32 {
        self as i32
    }
}

/// Physical parameters: link inertia `m` and motor inertia `b` [kg m^2], stiffness `k_j`
/// [N m/rad], damping `d_j` [N m s/rad].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Physical {
    pub m: f64,
    pub b: f64,
    pub k_j: f64,
    pub d_j: f64,
}

impl Default for Physical {
    /// The paper's simulation setting: omega = 10 rad/s, alpha = 3, undamped.
    fn default() -> Self {
        Physical {
            m: 1.0,
            b: 1.0 / 3.0,
            k_j: 100.0,
            d_j: 0.0,
        }
    }
}

impl Physical {
    /// Checks the physical domain; the message names the offending parameter.
    pub fn validate(&self) -> Result<(), String> {
        for (name, v) in [("M", self.m), ("B", self.b), ("K_J", self.k_j)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} = {v} must be finite and > 0"));
            }
        }
        if !(self.d_j.is_finite() && self.d_j >= 0.0) {
            return Err(format!("D_J = {} must be finite and >= 0", self.d_j));
        }
        Ok(())
    }

    /// `omega`, `D` and `alpha` of these parameters.
    pub fn normalized(&self) -> Normalized {
        Normalized {
            omega: (self.k_j / self.m).sqrt(),
            damping: self.d_j / (2.0 * (self.k_j * self.m).sqrt()),
            alpha: self.m / self.b,
        }
    }
}

/// Normalised parameters: `omega^2 = K_J/M` [rad/s], `D = D_J/(2 sqrt(K_J M))`, `alpha = M/B`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Normalized {
    pub omega: f64,
    pub damping: f64,
    pub alpha: f64,
}

impl Normalized {
    /// Checks the domain; the message names the offending parameter.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.omega.is_finite() && self.omega > 0.0) {
            return Err(format!("omega = {} must be finite and > 0", self.omega));
        }
        if !(self.damping.is_finite() && self.damping >= 0.0) {
            return Err(format!("D = {} must be finite and >= 0", self.damping));
        }
        if !(self.alpha.is_finite() && self.alpha > 0.0) {
            return Err(format!("alpha = {} must be finite and > 0", self.alpha));
        }
        Ok(())
    }

    /// Natural frequency `omega_bar = omega sqrt(1 + alpha)` of the deflection when the motor is
    /// a torque source (eq. 28, corrected).
    pub fn omega_bar(&self) -> f64 {
        self.omega * (1.0 + self.alpha).sqrt()
    }

    /// Damping ratio `D_bar = D sqrt(1 + alpha)` of the deflection under a torque source.
    pub fn damping_bar(&self) -> f64 {
        self.damping * (1.0 + self.alpha).sqrt()
    }

    /// The reduced dynamics `x' = A x + B u` of the optimal-control problems.
    ///
    /// States: velocity source `(phi, q')`; acceleration and torque sources `(phi, q', theta')`.
    /// The control `u` is `theta'`, `theta''` or `tau_m/B` respectively (Table I).
    pub fn affine(&self, source: Source) -> (DMatrix<f64>, DVector<f64>) {
        let (w, d, al) = (self.omega, self.damping, self.alpha);
        let w2 = w * w;
        let c = 2.0 * d * w;
        match source {
            Source::Velocity => (
                DMatrix::from_row_slice(2, 2, &[0.0, -1.0, w2, -c]),
                DVector::from_row_slice(&[1.0, c]),
            ),
            Source::Acceleration => (
                DMatrix::from_row_slice(3, 3, &[0.0, -1.0, 1.0, w2, -c, c, 0.0, 0.0, 0.0]),
                DVector::from_row_slice(&[0.0, 0.0, 1.0]),
            ),
            Source::Torque => (
                DMatrix::from_row_slice(
                    3,
                    3,
                    &[0.0, -1.0, 1.0, w2, -c, c, -al * w2, al * c, -al * c],
                ),
                DVector::from_row_slice(&[0.0, 0.0, 1.0]),
            ),
        }
    }
}

/// Index of `q'` in the reduced state of [`Normalized::affine`].
pub const DQ: usize = 1;
/// Index of `theta'` in the reduced state (acceleration and torque sources).
pub const DTHETA: usize = 2;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalisation_of_the_defaults() {
        let n = Physical::default().normalized();
        assert!((n.omega - 10.0).abs() < 1e-15);
        assert_eq!(n.damping, 0.0);
        assert!((n.alpha - 3.0).abs() < 1e-15);
        let p = Physical {
            d_j: 8.0,
            ..Physical::default()
        };
        assert!((p.normalized().damping - 0.4).abs() < 1e-15);
    }

    /// The reduced torque-source system equals the two physical equations of motion.
    #[test]
    fn torque_source_matches_the_physical_equations() {
        let p = Physical {
            m: 1.3,
            b: 0.7,
            k_j: 55.0,
            d_j: 2.1,
        };
        let (a, b) = p.normalized().affine(Source::Torque);
        let (phi, dq, dth, tau) = (0.03, -0.4, 0.9, 2.5);
        let x = DVector::from_row_slice(&[phi, dq, dth]);
        let dx = &a * &x + &b * (tau / p.b);
        let ddq = (p.d_j * (dth - dq) + p.k_j * phi) / p.m;
        let ddth = (tau - p.d_j * (dth - dq) - p.k_j * phi) / p.b;
        assert!((dx[0] - (dth - dq)).abs() < 1e-14);
        assert!((dx[1] - ddq).abs() < 1e-13);
        assert!((dx[2] - ddth).abs() < 1e-12);
    }

    #[test]
    fn rejects_unphysical_parameters() {
        let p = Physical {
            b: 0.0,
            ..Physical::default()
        };
        assert!(p.validate().is_err_and(|e| e.contains("B = 0")));
        let p = Physical {
            d_j: -1.0,
            ..Physical::default()
        };
        assert!(p.validate().is_err_and(|e| e.contains("D_J")));
        assert!(Physical::default().validate().is_ok());
        assert_eq!(Source::from_i32(4), None);
        assert_eq!(Source::from_i32(2), Some(Source::Acceleration));
        assert_eq!(Source::of_parameter(3), Ok(Source::Torque));
        assert!(Source::of_parameter(0).is_err_and(|e| e.starts_with("source = 0 ")));
    }
}
