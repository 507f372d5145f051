//! Shared physics of the modal limit-cycle controlled arm (Lakatos et al., "Modal Limit Cycle
//! Control for Variable Stiffness Actuated Robots").
//!
//! Everything here is plain numerics on fixed-size `nalgebra` types, independent of FMI, so the
//! FMU crates (`modal_arm`, `vsa_arm`, `modal_controller`), the harness and the tests all use the
//! same equations:
//! - [`rigid`]: the link dynamics (1) of a planar two-link arm with point masses at half length;
//! - [`modal`]: the generalized eigenproblem `K_d w = lambda M(q) w` and the derivatives of its
//!   solution (Appendix A, and the second derivative obtained by differentiating it again);
//! - [`control`]: the computed-torque PD controller (2), the modal decoupling (15) and the
//!   energy-based limit cycle (26, corrected);
//! - [`spring`], [`torque_control`], [`vsa`]: the VSA joints (33)-(34) and the torque
//!   controller (37)-(39);
//! - [`parameters`]: the FMU parameters the arm's models share, declared once;
//! - [`memo`]: a one-entry memo of an evaluation the FMUs ask for twice in a row;
//! - [`rk4`]: a fixed-step reference integrator used to verify the models;
//! - [`scalar`]: the scalar type all of the above is generic over (`f64`, or a dual number for
//!   the exact Jacobians of the models).

pub mod control;
pub mod memo;
pub mod modal;
pub mod parameters;
pub mod rigid;
pub mod rk4;
pub mod scalar;
pub mod spring;
pub mod torque_control;
pub mod vsa;

pub use nalgebra::{Matrix2, Vector2};
