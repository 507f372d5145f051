//! `ModalArm`: the simulation of Sec. V.A of Lakatos et al., "Modal Limit Cycle Control for
//! Variable Stiffness Actuated Robots", as one closed-loop FMU.
//!
//! A planar two-link arm (point masses at half link length, vertical plane) under the
//! computed-torque PD controller (2), the modal decoupling (15) and, when enabled, the
//! energy-based limit cycle (26, corrected) on one mode. The physics lives in the `arm` crate;
//! this crate declares the FMU's variables and maps them onto it.

mod model;

pub use model::ModalArm;

#[cfg(test)]
mod jacobian_tests;
#[cfg(test)]
mod memo_tests;
#[cfg(test)]
mod tests;
