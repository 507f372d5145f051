//! Link dynamics (1) of a planar two-link arm with point masses at half link length.
//!
//! Conventions: `q1` is the angle of link 1 from the horizontal x-axis, `q2` the angle of link 2
//! relative to link 1 (both counter-clockwise); gravity `g` acts along -y, so the arm moves in a
//! vertical plane (`g = 0`: horizontal plane). The masses have no inertia about their centres.

use crate::scalar::Real;
use nalgebra::{Matrix2, Vector2};
use serde::{Deserialize, Serialize};

/// Geometry, masses and gravity of the arm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ArmParams {
    /// Length of link 1 (m).
    pub l1: f64,
    /// Length of link 2 (m).
    pub l2: f64,
    /// Point mass at the middle of link 1 (kg).
    pub m1: f64,
    /// Point mass at the middle of link 2 (kg).
    pub m2: f64,
    /// Gravitational acceleration along -y (m/s^2).
    pub g: f64,
}

impl Default for ArmParams {
    /// The simulation of Sec. V.A: links 0.4 m, point masses 5 kg, vertical plane.
    fn default() -> Self {
        ArmParams {
            l1: 0.4,
            l2: 0.4,
            m1: 5.0,
            m2: 5.0,
            g: 9.81,
        }
    }
}

impl ArmParams {
    /// Checks the physical domain; the message names the parameter and its value.
    pub fn validate(&self) -> Result<(), String> {
        for (name, v) in [
            ("l1", self.l1),
            ("l2", self.l2),
            ("m1", self.m1),
            ("m2", self.m2),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} = {v} must be finite and > 0"));
            }
        }
        if !self.g.is_finite() {
            return Err(format!("g = {} must be finite", self.g));
        }
        Ok(())
    }

    /// The constant coefficients `(a, b, d)` of `M11 = a + 2 b cos q2`, `M12 = d + b cos q2`,
    /// `M22 = d`.
    fn coefficients(&self) -> (f64, f64, f64) {
        let (c1, c2) = (0.5 * self.l1, 0.5 * self.l2);
        let a = self.m1 * c1 * c1 + self.m2 * (self.l1 * self.l1 + c2 * c2);
        let b = self.m2 * self.l1 * c2;
        let d = self.m2 * c2 * c2;
        (a, b, d)
    }

    /// Inertia matrix `M(q)`.
    pub fn mass_matrix<T: Real>(&self, q: &Vector2<T>) -> Matrix2<T> {
        self.inertia(q).m
    }

    /// Partial derivatives `dM/dq_i` (`M` depends on `q2` only).
    pub fn mass_matrix_partials<T: Real>(&self, q: &Vector2<T>) -> [Matrix2<T>; 2] {
        [Matrix2::zeros(), self.inertia(q).m_q2]
    }

    /// Second partial derivatives `d^2 M/(dq_i dq_j)`.
    pub fn mass_matrix_second_partials<T: Real>(&self, q: &Vector2<T>) -> [[Matrix2<T>; 2]; 2] {
        let z = Matrix2::zeros();
        [[z, z], [z, self.inertia(q).m_q2q2]]
    }

    /// `M`, its derivatives in `q2` (the only coordinate it depends on), `sin q2` and `cos q2`,
    /// from one evaluation of `sin` and `cos`: what the modal controller needs at every state.
    pub fn inertia<T: Real>(&self, q: &Vector2<T>) -> Inertia<T> {
        let (a, b, d) = self.coefficients();
        let (s, c) = q[1].sin_cos_p();
        let m12 = T::c(d) + T::c(b) * c;
        let m12_q2 = T::c(-b) * s;
        let m12_q2q2 = T::c(-b) * c;
        Inertia {
            m: Matrix2::new(T::c(a) + T::c(2.0 * b) * c, m12, m12, T::c(d)),
            m_q2: Matrix2::new(T::c(-2.0 * b) * s, m12_q2, m12_q2, T::zero()),
            m_q2q2: Matrix2::new(T::c(-2.0 * b) * c, m12_q2q2, m12_q2q2, T::zero()),
            sin_q2: s,
            cos_q2: c,
        }
    }

    /// Coriolis/centrifugal torques `C(q, q') q'`.
    pub fn coriolis<T: Real>(&self, q: &Vector2<T>, dq: &Vector2<T>) -> Vector2<T> {
        self.coriolis_at(q[1].sin_p(), dq)
    }

    /// [`ArmParams::coriolis`] given `sin q2` (the only way it depends on `q`).
    pub fn coriolis_at<T: Real>(&self, sin_q2: T, dq: &Vector2<T>) -> Vector2<T> {
        let (_, b, _) = self.coefficients();
        let s = sin_q2;
        Vector2::new(
            T::c(-b) * s * (T::c(2.0) * dq[0] * dq[1] + dq[1] * dq[1]),
            T::c(b) * s * dq[0] * dq[0],
        )
    }

    /// Gravity torques `g(q) = dU/dq`.
    pub fn gravity<T: Real>(&self, q: &Vector2<T>) -> Vector2<T> {
        let (s2, c2) = q[1].sin_cos_p();
        self.gravity_at(q[0], s2, c2)
    }

    /// [`ArmParams::gravity`] given `sin q2` and `cos q2`: `cos(q1 + q2)` by the angle sum, so
    /// that one more sine and cosine (of `q1`) suffice.
    pub fn gravity_at<T: Real>(&self, q1: T, sin_q2: T, cos_q2: T) -> Vector2<T> {
        let (s1, c1) = q1.sin_cos_p();
        let c12 = c1 * cos_q2 - s1 * sin_q2;
        let t2 = T::c(self.m2 * self.g * 0.5 * self.l2) * c12;
        Vector2::new(
            T::c(self.m1 * self.g * 0.5 * self.l1) * c1
                + T::c(self.m2 * self.g * self.l1) * c1
                + t2,
            t2,
        )
    }

    /// Potential energy of gravity, zero with both links horizontal at height 0.
    pub fn potential_energy(&self, q: &Vector2<f64>) -> f64 {
        let y1 = 0.5 * self.l1 * libm::sin(q[0]);
        let y2 = self.l1 * libm::sin(q[0]) + 0.5 * self.l2 * libm::sin(q[0] + q[1]);
        self.g * (self.m1 * y1 + self.m2 * y2)
    }

    /// Kinetic plus potential energy of the links.
    pub fn energy(&self, q: &Vector2<f64>, dq: &Vector2<f64>) -> f64 {
        0.5 * dq.dot(&(self.mass_matrix(q) * dq)) + self.potential_energy(q)
    }

    /// Link accelerations `q'' = M^-1 (tau - C q' - g)` of the plant (1).
    pub fn forward_dynamics<T: Real>(
        &self,
        q: &Vector2<T>,
        dq: &Vector2<T>,
        tau: &Vector2<T>,
    ) -> Vector2<T> {
        let inertia = self.inertia(q);
        let rhs = tau
            - self.coriolis_at(inertia.sin_q2, dq)
            - self.gravity_at(q[0], inertia.sin_q2, inertia.cos_q2);
        solve2(&inertia.m, &rhs)
    }
}

/// The inertia matrix at one configuration with its `q2` derivatives ([`ArmParams::inertia`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia<T: Real = f64> {
    pub m: Matrix2<T>,
    /// `dM/dq2` (`dM/dq1 = 0`).
    pub m_q2: Matrix2<T>,
    /// `d^2 M/dq2^2` (the other second partials are zero).
    pub m_q2q2: Matrix2<T>,
    pub sin_q2: T,
    pub cos_q2: T,
}

/// Solves the 2x2 system `a x = b` by Cramer's rule (NaN if `a` is singular).
pub fn solve2<T: Real>(a: &Matrix2<T>, b: &Vector2<T>) -> Vector2<T> {
    let det = a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)];
    Vector2::new(
        (b[0] * a[(1, 1)] - a[(0, 1)] * b[1]) / det,
        (a[(0, 0)] * b[1] - a[(1, 0)] * b[0]) / det,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rk4;

    /// Coriolis terms from the Christoffel symbols of `M`: `c_i = sum_jk (dM_ij/dq_k -
    /// 1/2 dM_jk/dq_i) q_j' q_k'`.
    #[test]
    fn coriolis_matches_christoffel_symbols() {
        let p = ArmParams::default();
        let q = Vector2::new(0.3, -1.1);
        let dq = Vector2::new(1.7, -2.3);
        let dm = p.mass_matrix_partials(&q);
        let mut c = Vector2::zeros();
        for i in 0..2 {
            for j in 0..2 {
                for k in 0..2 {
                    c[i] += (dm[k][(i, j)] - 0.5 * dm[i][(j, k)]) * dq[j] * dq[k];
                }
            }
        }
        assert!((c - p.coriolis(&q, &dq)).norm() < 1e-13);
    }

    #[test]
    fn mass_matrix_partials_match_finite_differences() {
        let p = ArmParams::default();
        let q = Vector2::new(0.2, 0.9);
        let h = 1e-6;
        for i in 0..2 {
            let mut e = Vector2::zeros();
            e[i] = h;
            let fd = (p.mass_matrix(&(q + e)) - p.mass_matrix(&(q - e))) / (2.0 * h);
            assert!((fd - p.mass_matrix_partials(&q)[i]).norm() < 1e-9);
            let fd2 = (p.mass_matrix_partials(&(q + e))[1] - p.mass_matrix_partials(&(q - e))[1])
                / (2.0 * h);
            assert!((fd2 - p.mass_matrix_second_partials(&q)[i][1]).norm() < 1e-9);
        }
    }

    #[test]
    fn gravity_is_gradient_of_potential() {
        let p = ArmParams::default();
        let q = Vector2::new(0.7, -0.4);
        let h = 1e-6;
        for i in 0..2 {
            let mut e = Vector2::zeros();
            e[i] = h;
            let fd = (p.potential_energy(&(q + e)) - p.potential_energy(&(q - e))) / (2.0 * h);
            assert!((fd - p.gravity(&q)[i]).abs() < 1e-8);
        }
    }

    /// The unactuated arm conserves its energy: M, C and g are mutually consistent.
    #[test]
    fn free_motion_conserves_energy() {
        let p = ArmParams::default();
        let f = |_t: f64, x: &[f64; 4]| {
            let q = Vector2::new(x[0], x[1]);
            let dq = Vector2::new(x[2], x[3]);
            let a = p.forward_dynamics(&q, &dq, &Vector2::zeros());
            [x[2], x[3], a[0], a[1]]
        };
        let mut x = [0.3, 0.5, 1.0, -2.0];
        let e0 = p.energy(&Vector2::new(x[0], x[1]), &Vector2::new(x[2], x[3]));
        let mut t = 0.0;
        for _ in 0..20000 {
            x = rk4::step(&f, t, &x, 1e-4);
            t += 1e-4;
        }
        let e1 = p.energy(&Vector2::new(x[0], x[1]), &Vector2::new(x[2], x[3]));
        assert!((e1 - e0).abs() < 1e-9 * e0.abs().max(1.0), "{e0} -> {e1}");
    }
}
