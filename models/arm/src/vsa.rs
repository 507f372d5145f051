//! The VSA arm (Sec. IV): link dynamics (1), motor inertias (33) and joint springs (34); and
//! its controller: the modal limit cycle (2)+(15)+(26) as the desired torque, tracked by the
//! torque controller (37)-(39).
//!
//! The desired torque `tau_d(q, q')` is the torque the rigid-arm closed loop would apply at the
//! link state (the algebraic loop of `gamma` solved for the closed loop `tau = tau_d`). Its time
//! derivatives are computed from the model: the link acceleration from (1) with the measured
//! joint torque (footnote 3), the jerk from (1) differentiated along the measured torque rate,
//! and `tau_d'`, `tau_d''` by fourth-order central differences of `tau_d` along the local
//! Taylor expansion of the link motion, `q(s) = q + s q' + s^2/2 q'' + s^3/6 q'''`,
//! `q'(s) = q' + s q'' + s^2/2 q'''` (exact to the order the derivatives need).

use crate::control::{ClosedLoop, ModalController};
use crate::rigid::ArmParams;
use crate::scalar::Real;
use crate::spring::Spring;
use crate::torque_control::{TorqueDemand, TorqueGains};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// Step of the central differences of `tau_d` (s): truncation `O(h^4)` against roundoff
/// `O(eps / h^2)`.
pub const FD_STEP: f64 = 5e-4;

/// The plant: arm, motor inertias `B` and springs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VsaParams {
    pub arm: ArmParams,
    /// Diagonal of the motor inertia matrix `B` (kg m^2).
    pub b: Vector2<f64>,
    pub springs: [Spring; 2],
}

impl Default for VsaParams {
    /// The matched preset: `K_psi = K_d = (20, 10)` N m/rad, `phi0 = 0.2` rad, `B = 0.1` kg m^2.
    fn default() -> Self {
        VsaParams {
            arm: ArmParams::default(),
            b: Vector2::new(0.1, 0.1),
            springs: [
                Spring {
                    k_psi: 20.0,
                    phi0: 0.2,
                },
                Spring {
                    k_psi: 10.0,
                    phi0: 0.2,
                },
            ],
        }
    }
}

/// Link and motor state `(q, q', theta, theta')`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VsaState {
    pub q: Vector2<f64>,
    pub dq: Vector2<f64>,
    pub theta: Vector2<f64>,
    pub dtheta: Vector2<f64>,
}

impl VsaState {
    pub fn from_array(x: &[f64]) -> Self {
        VsaState {
            q: Vector2::new(x[0], x[1]),
            dq: Vector2::new(x[2], x[3]),
            theta: Vector2::new(x[4], x[5]),
            dtheta: Vector2::new(x[6], x[7]),
        }
    }
    pub fn to_array(&self) -> [f64; 8] {
        [
            self.q[0],
            self.q[1],
            self.dq[0],
            self.dq[1],
            self.theta[0],
            self.theta[1],
            self.dtheta[0],
            self.dtheta[1],
        ]
    }
}

/// What the controller measures: link and motor states, joint torques and their rates.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurement {
    pub state: VsaState,
    pub tau: Vector2<f64>,
    pub dtau: Vector2<f64>,
}

impl VsaParams {
    pub fn validate(&self) -> Result<(), String> {
        self.arm.validate()?;
        for i in 0..2 {
            if !(self.b[i].is_finite() && self.b[i] > 0.0) {
                return Err(format!("B{} = {} must be finite and > 0", i + 1, self.b[i]));
            }
            self.springs[i].validate(i + 1)?;
        }
        Ok(())
    }

    /// Joint torques `tau = psi(theta - q)` (34).
    pub fn joint_torque(&self, s: &VsaState) -> Vector2<f64> {
        self.spring_torques(&s.q, &s.theta)
    }

    fn spring_torques<T: Real>(&self, q: &Vector2<T>, theta: &Vector2<T>) -> Vector2<T> {
        let phi = theta - q;
        Vector2::new(
            self.springs[0].torque(phi[0]),
            self.springs[1].torque(phi[1]),
        )
    }

    /// Their rates `psi'(phi) (theta' - q')`.
    pub fn joint_torque_rate(&self, s: &VsaState) -> Vector2<f64> {
        let phi = s.theta - s.q;
        let dphi = s.dtheta - s.dq;
        Vector2::new(
            self.springs[0].stiffness(phi[0]) * dphi[0],
            self.springs[1].stiffness(phi[1]) * dphi[1],
        )
    }

    /// The measurement an ideal sensor gives at state `s`.
    pub fn measure(&self, s: &VsaState) -> Measurement {
        Measurement {
            state: *s,
            tau: self.joint_torque(s),
            dtau: self.joint_torque_rate(s),
        }
    }

    /// Accelerations `(q'', theta'')` of (1) and (33) under motor torques `tau_m`.
    pub fn accelerations(
        &self,
        s: &VsaState,
        tau_m: &Vector2<f64>,
    ) -> (Vector2<f64>, Vector2<f64>) {
        self.accelerations_of(&s.q, &s.dq, &s.theta, tau_m)
    }

    fn accelerations_of<T: Real>(
        &self,
        q: &Vector2<T>,
        dq: &Vector2<T>,
        theta: &Vector2<T>,
        tau_m: &Vector2<T>,
    ) -> (Vector2<T>, Vector2<T>) {
        let tau = self.spring_torques(q, theta);
        let ddq = self.arm.forward_dynamics(q, dq, &tau);
        let ddtheta = (tau_m - tau).component_div(&self.b.map(T::c));
        (ddq, ddtheta)
    }

    /// State derivative in the order of [`VsaState::to_array`]; generic over the scalar, so
    /// that dual numbers give its exact Jacobian.
    pub fn derivatives<T: Real>(&self, x: &[T], tau_m: &Vector2<T>) -> [T; 8] {
        let v = |i: usize| Vector2::new(x[i], x[i + 1]);
        let (q, dq, theta, dtheta) = (v(0), v(2), v(4), v(6));
        let (ddq, ddth) = self.accelerations_of(&q, &dq, &theta, tau_m);
        [
            dq[0], dq[1], ddq[0], ddq[1], dtheta[0], dtheta[1], ddth[0], ddth[1],
        ]
    }

    /// Motor positions holding the arm at rest at `q` against gravity.
    pub fn static_motor_positions(&self, q: &Vector2<f64>) -> Vector2<f64> {
        let g = self.arm.gravity(q);
        q + Vector2::new(
            self.springs[0].deflection(g[0]),
            self.springs[1].deflection(g[1]),
        )
    }
}

/// The VSA controller: modal limit cycle as desired torque, tracked by (37)-(39).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VsaController {
    /// The controller's model of the plant.
    pub plant: VsaParams,
    pub modal: ModalController,
    pub gains: TorqueGains,
    /// Feed `tau_d''` forward (the experiments gave the torque controller only `tau_d` and
    /// `tau_d'`).
    pub use_ddtau_d: bool,
}

/// One evaluation of the VSA controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VsaCommand {
    pub tau_m: Vector2<f64>,
    pub demand: TorqueDemand,
    /// Link acceleration from (1) with the measured torque.
    pub ddq: Vector2<f64>,
    /// The rigid closed loop at the measured link state (modal coordinates, energy).
    pub modal: ClosedLoop,
}

impl VsaController {
    pub fn validate(&self) -> Result<(), String> {
        self.plant.validate()?;
        self.modal.validate()?;
        self.gains.validate()
    }

    /// Desired torque and its derivatives, computed from the model (see the module doc).
    pub fn demand(
        &self,
        m: &Measurement,
        u_ext: &Vector2<f64>,
    ) -> Result<(TorqueDemand, Vector2<f64>, ClosedLoop), String> {
        let arm = &self.plant.arm;
        let (q, dq) = (m.state.q, m.state.dq);
        let ddq = arm.forward_dynamics(&q, &dq, &m.tau);
        let h = FD_STEP;
        let jerk_at =
            |s: f64| arm.forward_dynamics(&(q + dq * s), &(dq + ddq * s), &(m.tau + m.dtau * s));
        let dddq = (jerk_at(-2.0 * h) - jerk_at(-h) * 8.0 + jerk_at(h) * 8.0 - jerk_at(2.0 * h))
            / (12.0 * h);
        let tau_at = |s: f64| -> Result<Vector2<f64>, String> {
            let qs = q + dq * s + ddq * (0.5 * s * s) + dddq * (s * s * s / 6.0);
            let dqs = dq + ddq * s + dddq * (0.5 * s * s);
            Ok(self.modal.evaluate(arm, &qs, &dqs, u_ext)?.tau)
        };
        let centre = self.modal.evaluate(arm, &q, &dq, u_ext)?;
        let (tm2, tm1, tp1, tp2) = (tau_at(-2.0 * h)?, tau_at(-h)?, tau_at(h)?, tau_at(2.0 * h)?);
        let t0 = centre.tau;
        let dtau_d = (tm2 - tm1 * 8.0 + tp1 * 8.0 - tp2) / (12.0 * h);
        let ddtau_d = if self.use_ddtau_d {
            (-tm2 + tm1 * 16.0 - t0 * 30.0 + tp1 * 16.0 - tp2) / (12.0 * h * h)
        } else {
            Vector2::zeros()
        };
        Ok((
            TorqueDemand {
                tau_d: t0,
                dtau_d,
                ddtau_d,
            },
            ddq,
            centre,
        ))
    }

    /// Motor torques for the measurement `m` and external modal input `u_ext`.
    pub fn command(&self, m: &Measurement, u_ext: &Vector2<f64>) -> Result<VsaCommand, String> {
        let (demand, ddq, modal) = self.demand(m, u_ext)?;
        let phi = m.state.theta - m.state.q;
        let tau_m = self.gains.motor_torque(
            &self.plant.b,
            &self.plant.springs,
            &phi,
            &m.tau,
            &m.dtau,
            &ddq,
            &demand,
        );
        Ok(VsaCommand {
            tau_m,
            demand,
            ddq,
            modal,
        })
    }
}

#[cfg(test)]
mod tests;
