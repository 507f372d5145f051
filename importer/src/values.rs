//! Variables by value reference, read and written the same way by a version's Co-Simulation
//! and Model Exchange instances: the [`Values`] trait, implemented once per version by the part
//! both interfaces share ([`crate::fmi2::instance::Fmi2Instance`],
//! [`crate::fmi3::instance::Fmi3Instance`]).

use crate::ValueReference;
use crate::error::Result;

/// Every call checks its status (OK and Warning are success) and the lengths it is given.
pub(crate) trait Values: Send {
    /// Reals into `out` (same length as `vrs`); FMI 3.0: Float64 and Float32 variables.
    fn get_real_into(&mut self, vrs: &[ValueReference], out: &mut [f64]) -> Result<()>;
    fn set_real(&mut self, vrs: &[ValueReference], values: &[f64]) -> Result<()>;
    /// Integers (FMI 3.0: every integer type and Enumeration; a value outside the `i32` range
    /// is an error).
    fn get_integer(&mut self, vrs: &[ValueReference]) -> Result<Vec<i32>>;
    fn set_integer(&mut self, vrs: &[ValueReference], values: &[i32]) -> Result<()>;
    fn get_boolean(&mut self, vrs: &[ValueReference]) -> Result<Vec<bool>>;
    fn set_boolean(&mut self, vrs: &[ValueReference], values: &[bool]) -> Result<()>;
    fn get_string(&mut self, vrs: &[ValueReference]) -> Result<Vec<String>>;
    fn set_string(&mut self, vrs: &[ValueReference], values: &[&str]) -> Result<()>;
}

/// The methods of [`crate::slave::Slave`] and [`crate::model_exchange::ModelExchange`] that
/// reach the version's shared instance, held in field `$field`.
macro_rules! shared_instance {
    ($field:ident) => {
        fn handle(&self) -> &$crate::handle::InstanceHandle {
            self.$field.handle()
        }

        fn values(&mut self) -> &mut dyn $crate::values::Values {
            &mut self.$field
        }
    };
}
pub(crate) use shared_instance;
