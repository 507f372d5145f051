//! `VsaArm`: the plant of Sec. IV of Lakatos et al.: the two-link arm (1) driven through
//! variable-stiffness joints, motor inertias `B` (33) and stiffening springs (34)
//! `tau = K_psi phi (1 + (phi/phi0)^2)`, `phi = theta - q`. Inputs are the motor torques.

mod model;

pub use model::VsaArm;

#[cfg(test)]
mod jacobian_tests;
#[cfg(test)]
mod tests;
