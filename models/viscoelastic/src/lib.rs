//! Visco-elastic joint of Özparpucu & Haddadin, "Optimal Control for Maximizing Link Velocity of
//! Visco-elastic Joints": the joint dynamics under three motor models, the switching functions of
//! the optimal controls, the speed gain (eq. 40, Table IV) and the discretised optimal-control
//! problem with a motor-velocity constraint (Table V) as a linear program.
//!
//! Link inertia `M`, motor inertia `B`, stiffness `K_J`, damping `D_J`:
//!
//! ```text
//! M q''     + D_J (q' - theta') + K_J (q - theta) = 0
//! B theta'' + D_J (theta' - q') + K_J (theta - q) = tau_m
//! ```
//!
//! with `omega^2 = K_J/M`, `D = D_J/(2 sqrt(K_J M))`, `alpha = M/B` and deflection
//! `phi = theta - q`. The FMU crates `viscoelastic_joint` and `optimal_excitation` build on this
//! library; the harness uses it for the reference values.

pub mod discretize;
pub mod enums;
pub mod joint;
#[cfg(feature = "lp")]
pub mod lp;
pub mod oscillator;
pub mod response;
pub mod speed_gain;
pub mod switching;

pub use joint::{Normalized, Physical, Source};
