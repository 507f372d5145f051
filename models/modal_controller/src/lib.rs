//! `ModalLimitCycleController`: the controller of the VSA arm (Lakatos et al., Sec. IV) as a
//! sampled FMU: modal decoupling and limit cycle (2), (15), (26) give the desired joint torque,
//! the torque controller (37)-(39) the motor torques. It samples at a fixed period like a robot
//! controller; the motor torques are a static function of the sampled measurement (no internal
//! state), held by the master between samples. A communication step may span a whole number of
//! periods: its samples see the inputs held over the step.

mod model;

pub use model::{ModalLimitCycleController, samples_in_step};

#[cfg(test)]
mod tests;
