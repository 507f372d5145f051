//! The visco-elastic joint of Özparpucu & Haddadin as an FMU: link and motor coupled by a
//! spring and a damper, driven by a velocity, acceleration or torque source.
//!
//! The dynamics are affine for every source, so the framework propagates them exactly with the
//! matrix exponential over each communication step (input held constant). The closed forms and
//! the optimal-control results live in the `viscoelastic` library.

mod model;

pub use model::ViscoElasticJoint;

#[cfg(test)]
mod cache_tests;
#[cfg(test)]
mod jacobian_tests;
#[cfg(test)]
mod model_tests;
