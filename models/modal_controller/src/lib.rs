//! `ModalLimitCycleController`: the controller of the VSA arm (Lakatos et al., Sec. IV) as a
//! sampled FMU: modal decoupling and limit cycle (2), (15), (26) give the desired joint torque,
//! the torque controller (37)-(39) the motor torques. It samples at a fixed period like a robot
//! controller; the motor torques are a static function of the sampled measurement (no internal
//! state), held by the master between samples.

mod model;

pub use model::ModalLimitCycleController;

#[cfg(test)]
mod tests;
