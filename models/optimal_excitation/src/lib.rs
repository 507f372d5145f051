//! The optimal excitation of the visco-elastic joint as an FMU: the control that maximises the
//! link velocity `q'(t_f)` (Özparpucu & Haddadin, Tables II and III, eq. 23 and 29), to be
//! connected to the `ViscoElasticJoint` FMU's input.

mod model;

pub use model::OptimalExcitation;

#[cfg(test)]
mod model_tests;
