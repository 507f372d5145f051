//! Two-mass elastic thrower (Vejdani & Hurst, "Optimal Passive Dynamics for Physical
//! Interaction: Throwing a Mass") as an FMU, with its closed-form solutions.
//!
//! - [`Thrower`]: the FMU model (`fmu::Model`): parameters, phase logic and events.
//! - [`analytic`]: the paper's closed forms, corrected (eq. 13-25 and the later phases).
//! - [`throw`]: a whole throw chained phase by phase in closed form (the analytic reference).
//! - [`sweep`]: figures of merit over a stiffness range (reference values of Fig. 5-9).

pub mod analytic;
pub mod oscillator;
pub mod roots;
pub mod sweep;
pub mod throw;
mod thrower;

pub use thrower::{DEFAULT_K, PHASE, Phase, Thrower, VELOCITY_LIMIT};

#[cfg(test)]
mod cache_tests;
#[cfg(test)]
mod jacobian_tests;
#[cfg(test)]
mod testkit;
#[cfg(test)]
mod thrower_tests;
