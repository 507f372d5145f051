//! FMU states: copies of everything that influences results, taken and restored.

use super::{Call, Core, Instance};
use crate::log::Status;
use crate::model::Model;

impl<M: Model> Instance<M> {
    /// A copy of everything an FMU state holds.
    pub fn get_state(&mut self) -> Result<Core<M>, Status> {
        self.require(Call::GetFmuState)?;
        let call = self.name_of(Call::GetFmuState);
        if !M::INFO.capabilities.can_get_and_set_fmu_state {
            return Err(self.no_fmu_states(call));
        }
        let t = self.core.time;
        self.trace(|| format!("{call} at t = {t}"));
        Ok(self.core.clone())
    }

    /// Restores a state taken with [`Instance::get_state`] (also leaves the error state).
    pub fn set_state(&mut self, state: &Core<M>) -> Status {
        if let Err(s) = self.require(Call::SetFmuState) {
            return s;
        }
        let call = self.name_of(Call::SetFmuState);
        if !M::INFO.capabilities.can_get_and_set_fmu_state {
            return self.no_fmu_states(call);
        }
        if state.interface != self.core.interface {
            return self.fail(
                Status::Error,
                format!(
                    "{call}: the state was taken from a {} instance; this one is {}",
                    state.interface.describe(),
                    self.core.interface.describe()
                ),
            );
        }
        self.trace(|| format!("{call} to t = {}", state.time));
        self.core = state.clone();
        self.core.engine.system_changed();
        self.outputs_dirty = true;
        Status::Ok
    }

    /// The refusal of the FMU-state calls by an FMU without FMU states.
    pub(super) fn no_fmu_states(&mut self, call: &str) -> Status {
        let message = format!(
            "{call}: this FMU does not support FMU states (canGetAndSet{}=false)",
            self.api.fmu_state()
        );
        self.fail(Status::Error, message)
    }

    /// Checks that serialization is allowed now (lifecycle and capability).
    pub fn require_serialization(&mut self, call: Call) -> Result<(), Status> {
        self.require(call)?;
        if !M::INFO.capabilities.can_serialize_fmu_state {
            let message = format!(
                "{}: this FMU does not support serialized FMU states (canSerialize{}=false)",
                self.name_of(call),
                self.api.fmu_state()
            );
            return Err(self.fail(Status::Error, message));
        }
        Ok(())
    }
}
