//! The link-side controller: computed-torque PD (2), modal decoupling (15) and the energy-based
//! limit cycle (26, corrected), for a constant desired configuration `q_d`.
//!
//! With (2) and (15) applied to the plant (1) the modal coordinates `z = W^-1 (q - q_d)`
//! (eq. 6) obey the decoupled dynamics (16). The coupling term `gamma` (eq. 14) contains `W''`,
//! and `W''` contains `(dW/dq) q''`: `q''` depends on the torque that `gamma` is part of. This
//! algebraic loop is linear in `q''`, `gamma = M J q'' + gamma_0` with column `i` of `J` equal to
//! `(dW/dq_i) z`, so the closed loop `M (I - J) q'' = W^-T u_z + gamma_0 - D_d q' - K_d q~` is
//! solved exactly.

use crate::modal::{ModalBasis, ModalExpansion, ModalRate, modal_basis};
use crate::rigid::{ArmParams, solve2};
use crate::scalar::Real;
use nalgebra::{Matrix2, Vector2};
use serde::{Deserialize, Serialize};

/// Energy regulation of one mode (Sec. III).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EnergyControl {
    /// Desired value `H_d` of the modal energy (24).
    pub h_d: f64,
    /// Feedback gain `k_V` of (26).
    pub k_v: f64,
}

/// Gains and options of the modal controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ModalController {
    /// Diagonal of the desired stiffness `K_d` (N m/rad).
    pub kd: Vector2<f64>,
    /// Modal damping factors `xi_i` of (10).
    pub xi: Vector2<f64>,
    /// Desired (constant) configuration `q_d` (rad).
    pub q_d: Vector2<f64>,
    /// Cancel the modal coupling `gamma` (15); `false` is `gamma = 0`.
    pub compensate_gamma: bool,
    /// The mode (0 = lowest eigenvalue) whose energy (24) is reported and, with
    /// `limit_cycle`, regulated.
    pub mode: usize,
    /// Energy-based limit cycle on `mode`; its damping is then taken as zero, as (23) requires.
    pub limit_cycle: Option<EnergyControl>,
}

impl Default for ModalController {
    /// Sec. V.A: `K_d = diag(20, 10)`, `xi = (0.7, 0)`, `q_d = 0`, `gamma` compensated.
    fn default() -> Self {
        ModalController {
            kd: Vector2::new(20.0, 10.0),
            xi: Vector2::new(0.7, 0.0),
            q_d: Vector2::zeros(),
            compensate_gamma: true,
            mode: 0,
            limit_cycle: None,
        }
    }
}

/// Everything the controller computes at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosedLoop<T: Real = f64> {
    /// Link accelerations of the closed loop.
    pub ddq: Vector2<T>,
    /// Joint torques (2) commanded to the plant.
    pub tau: Vector2<T>,
    /// Modal coordinates `z = W^-1 (q - q_d)` (6).
    pub z: Vector2<T>,
    /// Modal velocities `z' = W^-1 (q' - W' z)` (8).
    pub dz: Vector2<T>,
    /// Modal accelerations of (16) (`u_z - 2 xi sqrt(lambda) z' - lambda z` when decoupled).
    pub ddz: Vector2<T>,
    /// The modal basis at `q`.
    pub basis: ModalBasis<T>,
    /// Its time derivative.
    pub rate: ModalRate<T>,
    /// Modal input `u_z` applied: external input plus, on the limit-cycle mode, (26).
    pub u_z: Vector2<T>,
    /// Modal coupling `gamma` (14) (also when it is not compensated).
    pub gamma: Vector2<T>,
    /// Modal energy (24) of the chosen mode.
    pub energy: T,
}

/// Modal energy (24): `H = z'^2 / (2 lambda) + z^2 / 2`.
pub fn modal_energy<T: Real>(lambda: T, z: T, dz: T) -> T {
    dz * dz / (T::c(2.0) * lambda) + T::c(0.5) * z * z
}

/// Limit-cycle input (26) with the corrected compensation term `lambda'/(2 lambda^2) z'`:
/// `u = lambda (-k_V (H - H_d) z' + lambda' / (2 lambda^2) z')`, so that
/// `H' = -k_V (H - H_d) z'^2` (27) for an undamped mode.
pub fn limit_cycle_input<T: Real>(ec: &EnergyControl, lambda: T, dlambda: T, z: T, dz: T) -> T {
    let h = modal_energy(lambda, z, dz);
    lambda
        * (T::c(-ec.k_v) * (h - T::c(ec.h_d)) * dz + dlambda / (T::c(2.0) * lambda * lambda) * dz)
}

impl ModalController {
    /// Checks gains and options; the message names the offending value.
    pub fn validate(&self) -> Result<(), String> {
        for i in 0..2 {
            if !(self.kd[i].is_finite() && self.kd[i] > 0.0) {
                return Err(format!(
                    "K{} = {} must be finite and > 0",
                    i + 1,
                    self.kd[i]
                ));
            }
            if !(self.xi[i].is_finite() && self.xi[i] >= 0.0) {
                return Err(format!(
                    "xi{} = {} must be finite and >= 0",
                    i + 1,
                    self.xi[i]
                ));
            }
            if !self.q_d[i].is_finite() {
                return Err(format!("q{}_des = {} must be finite", i + 1, self.q_d[i]));
            }
        }
        if self.mode > 1 {
            return Err(format!("mode = {} must be 1 or 2", self.mode + 1));
        }
        if let Some(ec) = self.limit_cycle {
            if !(ec.h_d.is_finite() && ec.h_d > 0.0) {
                return Err(format!("H_d = {} must be finite and > 0", ec.h_d));
            }
            if !(ec.k_v.is_finite() && ec.k_v > 0.0) {
                return Err(format!("k_V = {} must be finite and > 0", ec.k_v));
            }
        }
        Ok(())
    }

    /// Modal damping actually used: the limit-cycle mode is undamped.
    pub fn effective_xi(&self) -> Vector2<f64> {
        let mut xi = self.xi;
        if self.limit_cycle.is_some() {
            xi[self.mode.min(1)] = 0.0;
        }
        xi
    }

    /// Evaluates the closed loop (1)+(2)+(15)(+26) at link state `(q, q')` with the external
    /// modal input `u_ext`. Generic over the scalar: with dual numbers it gives the exact
    /// derivatives of the closed loop, through the algebraic loop and the energy controller.
    pub fn evaluate<T: Real>(
        &self,
        arm: &ArmParams,
        q: &Vector2<T>,
        dq: &Vector2<T>,
        u_ext: &Vector2<T>,
    ) -> Result<ClosedLoop<T>, String> {
        Ok(self.accelerated(arm, q, dq, u_ext)?.complete(self, arm))
    }

    /// The link accelerations of [`ModalController::evaluate`] alone (the same bits), without
    /// the torque (2) and the modal accelerations: what a simulation of the closed loop needs
    /// at every stage (gravity, cancelled by (2), never enters them).
    pub fn accelerations<T: Real>(
        &self,
        arm: &ArmParams,
        q: &Vector2<T>,
        dq: &Vector2<T>,
        u_ext: &Vector2<T>,
    ) -> Result<Vector2<T>, String> {
        Ok(self.accelerated(arm, q, dq, u_ext)?.ddq())
    }

    /// The closed loop up to its accelerations, kept so that [`Accelerated::complete`] gives
    /// [`ModalController::evaluate`]'s bits without computing the basis and the loop again: a
    /// simulation needs the accelerations at every stage, its outputs the rest at the last.
    pub fn accelerated<T: Real>(
        &self,
        arm: &ArmParams,
        q: &Vector2<T>,
        dq: &Vector2<T>,
        u_ext: &Vector2<T>,
    ) -> Result<Accelerated<T>, String> {
        let mut out = Accelerated::default();
        self.accelerate_into(arm, q, dq, u_ext, &mut out)?;
        Ok(out)
    }

    /// [`ModalController::accelerated`] written into `out` (a memo's slot, filled in place).
    #[inline]
    pub fn accelerate_into<T: Real>(
        &self,
        arm: &ArmParams,
        q: &Vector2<T>,
        dq: &Vector2<T>,
        u_ext: &Vector2<T>,
        out: &mut Accelerated<T>,
    ) -> Result<(), String> {
        let k = Matrix2::from_diagonal(&self.kd.map(T::c));
        // M depends on q2 only: one sine and cosine give M, dM/dq2, d2M/dq2^2 and C(q, q').
        let inertia = arm.inertia(q);
        let m = inertia.m;
        let basis = modal_basis(&k, &m)?;
        let w = basis.w;
        let w_inv_t = m * w; // W^-T = M W, from W^T M W = I
        // dW/dq2 (the closed form is linear in M'), and W' = (dW/dq2) q2'.
        let partial = ModalExpansion::new(&basis, &inertia.m_q2);
        let expansion = partial.scaled(dq[1]);
        let rate = expansion.rate;
        let q_err = q - self.q_d.map(T::c);
        // W^-1 = W^T M = (W^-T)^T
        let w_inv = w_inv_t.transpose();
        let z = w_inv * q_err;
        let dz = w_inv * (dq - rate.w * z);
        let xi = self.effective_xi();
        // An undamped mode needs no square root (2 * 0 * sqrt(lambda) is 0 anyway).
        let zeta_of = |i: usize| {
            if xi[i] == 0.0 {
                T::zero()
            } else {
                T::c(2.0 * xi[i]) * basis.lambda[i].sqrt()
            }
        };
        let zeta = Vector2::new(zeta_of(0), zeta_of(1));
        // (10): D_d = W^-T diag(2 xi sqrt(lambda)) W^-1, a sum of the modes' outer products
        let mut d = Matrix2::zeros();
        for i in 0..2 {
            if xi[i] != 0.0 {
                let c = w_inv_t.column(i);
                d += c * c.transpose() * zeta[i];
            }
        }

        let mode = self.mode.min(1);
        let mut u_z = *u_ext;
        if let Some(ec) = &self.limit_cycle {
            u_z[mode] +=
                limit_cycle_input(ec, basis.lambda[mode], rate.lambda[mode], z[mode], dz[mode]);
        }

        // W'' = (dW/dq2) q2'' + W''_0, W''_0 being the second derivative with q'' = 0, where
        // M'' = (d2M/dq2^2) q2'^2.
        let rate2_0 = expansion.second_rate(&basis, &(inertia.m_q2q2 * (dq[1] * dq[1])));
        // J = [0, (dW/dq2) z] (dW/dq1 = 0)
        let j1 = partial.rate.w * z;
        let gamma0 = m * (rate2_0.w * z + rate.w * (dz * T::c(2.0))) + d * (rate.w * z);

        let base = w_inv_t * u_z - d * dq - k * q_err;
        let ddq = if self.compensate_gamma {
            // M (I - J) = [M e1, M (e2 - J e2)]
            let e2_j = Vector2::new(-j1[0], T::one() - j1[1]);
            let m_loop = Matrix2::from_columns(&[m.column(0).into(), m * e2_j]);
            solve2(&m_loop, &(base + gamma0))
        } else {
            solve2(&m, &base)
        };
        if !(ddq[0].value().is_finite() && ddq[1].value().is_finite()) {
            return Err(format!(
                "the decoupling loop (I - J) q'' is singular at q = ({}, {})",
                q[0].value(),
                q[1].value()
            ));
        }
        let energy = modal_energy(basis.lambda[mode], z[mode], dz[mode]);
        *out = Accelerated {
            ddq,
            z,
            dz,
            basis,
            rate,
            u_z,
            energy,
            gamma0,
            j1,
            m,
            w_inv_t,
            d,
            zeta,
            q: *q,
            dq: *dq,
            sin_q2: inertia.sin_q2,
            cos_q2: inertia.cos_q2,
        };
        Ok(())
    }
}

/// [`ModalController::accelerated`]: the closed loop at one state up to its accelerations,
/// and the intermediate values the torque (2) and the modal accelerations (11) are made of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Accelerated<T: Real = f64> {
    ddq: Vector2<T>,
    z: Vector2<T>,
    dz: Vector2<T>,
    basis: ModalBasis<T>,
    rate: ModalRate<T>,
    u_z: Vector2<T>,
    energy: T,
    gamma0: Vector2<T>,
    j1: Vector2<T>,
    m: Matrix2<T>,
    w_inv_t: Matrix2<T>,
    d: Matrix2<T>,
    zeta: Vector2<T>,
    q: Vector2<T>,
    dq: Vector2<T>,
    sin_q2: T,
    cos_q2: T,
}

/// Zero: a placeholder to be written over (a memo's slot).
impl<T: Real> Default for Accelerated<T> {
    fn default() -> Self {
        let (v, m, s) = (Vector2::zeros(), Matrix2::zeros(), T::zero());
        Accelerated {
            ddq: v,
            z: v,
            dz: v,
            basis: ModalBasis::default(),
            rate: ModalRate::default(),
            u_z: v,
            energy: s,
            gamma0: v,
            j1: v,
            m,
            w_inv_t: m,
            d: m,
            zeta: v,
            q: v,
            dq: v,
            sin_q2: s,
            cos_q2: s,
        }
    }
}

impl<T: Real> Accelerated<T> {
    /// Link accelerations of the closed loop.
    pub fn ddq(&self) -> Vector2<T> {
        self.ddq
    }

    /// The whole [`ClosedLoop`], as [`ModalController::evaluate`] gives it, for the
    /// controller and arm this was computed with.
    pub fn complete(&self, ctrl: &ModalController, arm: &ArmParams) -> ClosedLoop<T> {
        let Accelerated {
            ddq, m, d, q, dq, ..
        } = *self;
        let gamma = self.gamma0 + m * (self.j1 * ddq[1]);
        let u_q = if ctrl.compensate_gamma {
            self.w_inv_t * self.u_z + gamma
        } else {
            self.w_inv_t * self.u_z
        };
        // (2) with q_d constant; K_d and q~ as `accelerated` formed them.
        let k = Matrix2::from_diagonal(&ctrl.kd.map(T::c));
        let q_err = q - ctrl.q_d.map(T::c);
        let (s2, c2) = (self.sin_q2, self.cos_q2);
        let tau =
            u_q + arm.coriolis_at(s2, &dq) + arm.gravity_at(q[0], s2, c2) - d * dq - k * q_err;
        // (11): z'' = W^T (u_q - gamma) - 2 xi sqrt(lambda) z' - lambda z
        let (basis, z, dz) = (self.basis, self.z, self.dz);
        let ddz = basis.w.transpose() * (u_q - gamma)
            - self.zeta.component_mul(&dz)
            - basis.lambda.component_mul(&z);
        ClosedLoop {
            ddq,
            tau,
            z,
            dz,
            ddz,
            basis,
            rate: self.rate,
            u_z: self.u_z,
            gamma,
            energy: self.energy,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rk4;

    type State = [f64; 4];

    fn split(x: &State) -> (Vector2<f64>, Vector2<f64>) {
        (Vector2::new(x[0], x[1]), Vector2::new(x[2], x[3]))
    }

    fn rhs<'a>(
        arm: &'a ArmParams,
        c: &'a ModalController,
        u: Vector2<f64>,
    ) -> impl Fn(f64, &State) -> State + 'a {
        move |_t, x| {
            let (q, dq) = split(x);
            let cl = c.evaluate(arm, &q, &dq, &u).unwrap();
            [x[2], x[3], cl.ddq[0], cl.ddq[1]]
        }
    }

    /// The commanded torque (2) makes the plant (1) accelerate exactly as the closed loop says:
    /// the loop through q'' is solved consistently.
    #[test]
    fn torque_reproduces_closed_loop_acceleration() {
        let arm = ArmParams::default();
        for compensate in [true, false] {
            let c = ModalController {
                compensate_gamma: compensate,
                q_d: Vector2::new(0.3, -0.2),
                ..Default::default()
            };
            let q = Vector2::new(1.1, 0.7);
            let dq = Vector2::new(-2.0, 3.5);
            let cl = c
                .evaluate(&arm, &q, &dq, &Vector2::new(40.0, -7.0))
                .unwrap();
            let plant = arm.forward_dynamics(&q, &dq, &cl.tau);
            assert!((plant - cl.ddq).norm() < 1e-10 * cl.ddq.norm().max(1.0));
        }
    }

    /// With gamma compensated the modal dynamics are (16) exactly: z'' computed from the joint
    /// accelerations through (9) equals u_z - 2 xi sqrt(lambda) z' - lambda z.
    #[test]
    fn compensated_modal_dynamics_are_decoupled() {
        let arm = ArmParams::default();
        let c = ModalController::default();
        let q = Vector2::new(0.5, -1.3);
        let dq = Vector2::new(2.0, -1.0);
        let u = Vector2::new(100.0, 0.0);
        let cl = c.evaluate(&arm, &q, &dq, &u).unwrap();
        let expect = u
            - Vector2::new(2.0 * 0.7 * cl.basis.lambda[0].sqrt() * cl.dz[0], 0.0)
            - cl.basis.lambda.component_mul(&cl.z);
        assert!((cl.ddz - expect).norm() < 1e-10 * expect.norm());
        // and z'' by finite differences of z' along the closed-loop motion
        let h = 1e-6;
        let f = rhs(&arm, &c, u);
        let x0 = [q[0], q[1], dq[0], dq[1]];
        let dz_at = |x: &State| {
            let (q, dq) = split(x);
            c.evaluate(&arm, &q, &dq, &u).unwrap().dz
        };
        let xp = rk4::step(&f, 0.0, &x0, h);
        let xm = rk4::step(&f, 0.0, &x0, -h);
        let fd = (dz_at(&xp) - dz_at(&xm)) / (2.0 * h);
        assert!(
            (fd - expect).norm() < 1e-5 * expect.norm(),
            "{fd} vs {expect}"
        );
    }

    fn simulate(
        arm: &ArmParams,
        c: &ModalController,
        u: Vector2<f64>,
        x0: State,
        t_end: f64,
        h: f64,
        mut observe: impl FnMut(f64, &ClosedLoop),
    ) -> State {
        let f = rhs(arm, c, u);
        let n = (t_end / h).round() as usize;
        let mut x = x0;
        for i in 0..n {
            x = rk4::step(&f, i as f64 * h, &x, h);
            let (q, dq) = split(&x);
            observe((i + 1) as f64 * h, &c.evaluate(arm, &q, &dq, &u).unwrap());
        }
        x
    }

    /// Fig. 3: with gamma compensated the non-excited mode stays at integrator precision over
    /// 5 s of u_z1 = 100; without, it is clearly excited.
    #[test]
    #[cfg_attr(debug_assertions, ignore = "long simulation: run with --release")]
    fn decoupling_under_step_excitation() {
        let arm = ArmParams::default();
        let u = Vector2::new(100.0, 0.0);
        let mut peak = [0.0f64; 2];
        let mut peak_z1 = 0.0f64;
        for (i, compensate) in [true, false].into_iter().enumerate() {
            let c = ModalController {
                compensate_gamma: compensate,
                ..Default::default()
            };
            simulate(&arm, &c, u, [0.0; 4], 5.0, 2e-4, |_, cl| {
                peak[i] = peak[i].max(cl.z[1].abs());
                if compensate {
                    peak_z1 = peak_z1.max(cl.z[0].abs());
                }
            });
        }
        eprintln!(
            "decoupling: peak |z1| = {peak_z1:.4}, peak |z2| compensated = {:.3e}, uncompensated = {:.4}",
            peak[0], peak[1]
        );
        assert!(peak_z1 > 1.0, "mode 1 moves: {peak_z1}");
        assert!(peak[0] < 1e-8, "compensated: peak |z2| = {}", peak[0]);
        assert!(
            peak[1] > 0.1 && peak[1] < 2.0,
            "uncompensated: peak |z2| = {}",
            peak[1]
        );
    }

    /// (27): H' = -k_V (H - H_d) z'^2 along the trajectory, and H converges to H_d from below
    /// and from above.
    #[test]
    #[cfg_attr(debug_assertions, ignore = "long simulation: run with --release")]
    fn energy_control_converges_and_obeys_eq_27() {
        let arm = ArmParams::default();
        let ec = EnergyControl {
            h_d: 0.08,
            k_v: 1.5,
        };
        let c = ModalController {
            q_d: Vector2::new(std::f64::consts::FRAC_PI_6, std::f64::consts::FRAC_PI_3),
            xi: Vector2::new(0.0, 1.0),
            limit_cycle: Some(ec),
            ..Default::default()
        };
        for (offset, below) in [(0.05, true), (0.6, false)] {
            let x0 = [c.q_d[0] + offset, c.q_d[1], 0.0, 0.0];
            let (q, dq) = split(&x0);
            let h0 = c.evaluate(&arm, &q, &dq, &Vector2::zeros()).unwrap().energy;
            assert_eq!(h0 < ec.h_d, below, "start H = {h0}");
            let hstep = 4e-4;
            let mut worst = 0.0f64;
            let mut worst_fd = 0.0f64;
            let mut scale = 0.0f64;
            // (H, right-hand side of (27)) at the last two samples
            let mut hist: Vec<(f64, f64)> = Vec::new();
            let mut last = 0.0;
            simulate(&arm, &c, Vector2::zeros(), x0, 12.0, hstep, |_, cl| {
                let lam = cl.basis.lambda[0];
                let expect = -ec.k_v * (cl.energy - ec.h_d) * cl.dz[0] * cl.dz[0];
                // H' from the modal state, differentiating (24)
                let dh = cl.dz[0] * cl.ddz[0] / lam
                    - cl.rate.lambda[0] * cl.dz[0] * cl.dz[0] / (2.0 * lam * lam)
                    + cl.z[0] * cl.dz[0];
                worst = worst.max((dh - expect).abs());
                scale = scale.max(expect.abs());
                // H' by central differences of H along the integrated trajectory
                if hist.len() == 2 {
                    let fd = (cl.energy - hist[0].0) / (2.0 * hstep);
                    worst_fd = worst_fd.max((fd - hist[1].1).abs());
                    hist.remove(0);
                }
                hist.push((cl.energy, expect));
                last = cl.energy;
            });
            eprintln!(
                "energy: H {h0:.5} -> {last:.8}, eq. 27 residual {worst:.2e}, along trajectory {worst_fd:.2e} (scale {scale:.3})"
            );
            assert!(
                worst < 1e-10 * scale,
                "eq. 27 residual {worst} (scale {scale})"
            );
            assert!(
                worst_fd < 1e-4 * scale,
                "eq. 27 along trajectory {worst_fd} (scale {scale})"
            );
            assert!((last - ec.h_d).abs() < 1e-4 * ec.h_d, "H: {h0} -> {last}");
        }
    }
}
