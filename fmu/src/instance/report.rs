//! What the instance says: errors and traces through the host's logger, call names in the
//! instance's FMI version, the log categories the host switches.

use super::{Api, Call, Instance, Lifecycle, Scalar};
use crate::layout::Layout;
use crate::log::{Category, Status};
use crate::model::Model;

impl<M: Model> Instance<M> {
    /// Logs `message` under the category of `status` and returns `status`.
    pub fn fail(&mut self, status: Status, message: impl AsRef<str>) -> Status {
        let category = Category::for_status(status);
        if self.filter.enabled(category) {
            self.sink.emit(status, category, message.as_ref());
        }
        status
    }

    /// Logs a call trace under `logAll` (formatted only when that category is on).
    pub fn trace(&mut self, message: impl FnOnce() -> String) {
        if self.filter.tracing() {
            self.sink.emit(Status::Ok, Category::All, &message());
        }
    }

    /// Moves the instance to the error state after `call` returned `Error`: the standard's
    /// state machines (FMI 2.0 section 2.1.3, FMI 3.0 section 2.2.3) say the simulation cannot
    /// be continued with the instance then, so calls other than reading values, restoring an FMU
    /// state, `reset` and freeing are refused from here on (the refusal says why), rather than
    /// carrying on from an unknown point. The fatal state stays fatal.
    pub fn failed(&mut self) {
        if self.core.lifecycle != Lifecycle::Fatal {
            self.core.lifecycle = Lifecycle::Error;
        }
    }

    /// Marks the instance as failed after a panic caught in a C-ABI layer.
    pub fn poisoned(&mut self, call: Call, what: &str) -> Status {
        self.core.lifecycle = Lifecycle::Error;
        let message = format!(
            "{}: internal error ({what}); the instance is in the error state, call {} or {}",
            self.name_of(call),
            self.name_of(Call::Reset),
            self.name_of(Call::FreeInstance)
        );
        self.fail(Status::Error, message)
    }

    /// The FMI version whose C ABI drives the instance.
    pub fn api(&self) -> Api {
        self.api
    }

    /// The function name of `call` in this instance's FMI version, for messages.
    pub fn name_of(&self, call: Call) -> &'static str {
        call.name(self.api)
    }

    pub fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> Status {
        let call = Call::SetDebugLogging;
        if let Err(s) = self.require(call) {
            return s;
        }
        let mut parsed = Vec::with_capacity(categories.len());
        for name in categories {
            match Category::from_name(name) {
                Some(c) => parsed.push(c),
                None => {
                    let known: Vec<&str> = Category::ALL.iter().map(|c| c.name()).collect();
                    return self.fail(
                        Status::Error,
                        format!(
                            "{}: unknown log category \"{name}\"; known: {}",
                            self.name_of(call),
                            known.join(", ")
                        ),
                    );
                }
            }
        }
        self.filter.set(logging_on, &parsed);
        Status::Ok
    }

    /// Traces a get/set call with its (already checked) variables and values under `logAll`.
    pub(super) fn trace_values<T: Scalar>(&mut self, call: &str, vrs: &[u32], values: &[T]) {
        if self.filter.tracing() {
            let pairs: Vec<String> = vrs
                .iter()
                .zip(values)
                .map(|(&vr, v)| format!("{}={v:?}", self.var_name(vr)))
                .collect();
            self.trace(|| format!("{call}({})", pairs.join(", ")));
        }
    }

    /// Name of the variable or generated derivative `vr` (already checked).
    pub(super) fn var_name(&self, vr: u32) -> String {
        match self.vars.get(vr as usize) {
            Some(v) => v.name.to_owned(),
            None => match self.layout.derivative_of(vr) {
                Some(i) => {
                    Layout::derivative_name(self.vars[self.layout.state_vrs[i] as usize].name)
                }
                None => format!("#{vr}"),
            },
        }
    }

    /// Rejects a call that this FMU does not provide, saying why (after its state rule).
    pub fn unsupported(&mut self, call: Call, why: &str) -> Status {
        if let Err(s) = self.require(call) {
            return s;
        }
        let message = format!("{} is not supported: {why}", self.name_of(call));
        self.fail(Status::Error, message)
    }
}
