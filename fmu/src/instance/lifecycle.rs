//! The lifecycle calls: experiment, initialization, termination, reset.

use super::{Call, Core, Instance, Interface, Lifecycle, Logged};
use crate::log::{LogFilter, Status};
use crate::model::{Access, Causality, Model};

impl<M: Model> Instance<M> {
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Status {
        let call = Call::SetupExperiment;
        if let Err(s) = self.require(call) {
            return s;
        }
        let name = self.name_of(call);
        if !start_time.is_finite() {
            return self.fail(
                Status::Error,
                format!("{name}: startTime {start_time} is not finite"),
            );
        }
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return self.fail(
                    Status::Error,
                    format!("{name}: tolerance {tol} must be finite and > 0"),
                );
            }
        }
        if let Some(stop) = stop_time {
            if !(stop.is_finite() && stop >= start_time) {
                return self.fail(
                    Status::Error,
                    format!("{name}: stopTime {stop} must be finite and >= startTime {start_time}"),
                );
            }
        }
        self.trace(|| {
            format!(
                "{name}(tolerance={tolerance:?}, startTime={start_time}, stopTime={stop_time:?})"
            )
        });
        self.core.tolerance = tolerance;
        self.core.start_time = start_time;
        self.core.time = start_time;
        self.core.stop_time = stop_time;
        Status::Ok
    }

    /// FMI 3.0 `fmi3EnterInitializationMode`: the experiment (FMI 2.0's `fmi2SetupExperiment`)
    /// and the mode change in one call.
    pub fn enter_initialization_mode_with(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Status {
        let s = self.setup_experiment(tolerance, start_time, stop_time);
        if s > Status::Warning {
            return s;
        }
        s.max(self.enter_initialization_mode())
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        let call = Call::EnterInitializationMode;
        if let Err(s) = self.require(call) {
            return s;
        }
        let name = self.name_of(call);
        self.trace(|| name.into());
        self.core.lifecycle = Lifecycle::InitializationMode;
        self.core.time = self.core.start_time;
        self.core.initialized = false;
        self.outputs_dirty = true;
        Status::Ok
    }

    /// Checks every parameter against its declared min/max and enumeration items.
    /// The declared ranges, then the model's own domain checks.
    pub(super) fn check_parameters(&mut self) -> Result<(), String> {
        self.check_declared_ranges()
            .and_then(|()| self.core.model.validate())
    }

    pub(super) fn check_declared_ranges(&mut self) -> Result<(), String> {
        for v in self.vars.iter() {
            if v.causality != Causality::Parameter {
                continue;
            }
            let value = match &v.access {
                Access::Real(f) => *f(&mut self.core.model),
                Access::Integer(f) => f64::from(*f(&mut self.core.model)),
                Access::Enumeration(f, ty) => {
                    let x = *f(&mut self.core.model);
                    if !ty.contains(x) {
                        return Err(format!(
                            "parameter {} = {x} is not an item of enumeration {}",
                            v.name, ty.name
                        ));
                    }
                    f64::from(x)
                }
                Access::Boolean(_) => continue,
            };
            if let Some(min) = v.min {
                if value < min {
                    return Err(format!(
                        "parameter {} = {value} is below its minimum {min}",
                        v.name
                    ));
                }
            }
            if let Some(max) = v.max {
                if value > max {
                    return Err(format!(
                        "parameter {} = {value} is above its maximum {max}",
                        v.name
                    ));
                }
            }
        }
        Ok(())
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        let call = Call::ExitInitializationMode;
        if let Err(s) = self.require(call) {
            return s;
        }
        let name = self.name_of(call);
        self.trace(|| name.into());
        if let Err(msg) = self.check_parameters() {
            self.core.lifecycle = Lifecycle::Error;
            return self.fail(Status::Error, format!("{name}: invalid parameters: {msg}"));
        }
        let Logged { result, warned } = self.with_context(|c, ctx| {
            c.engine.system_changed();
            c.model.initialize(ctx)
        });
        if let Err(msg) = result {
            self.core.lifecycle = Lifecycle::Error;
            return self.fail(
                Status::Error,
                format!("{name}: initialization failed: {msg}"),
            );
        }
        self.core.initialized = true;
        let event_mode = self.core.interface == Interface::ModelExchange || self.event_mode_used;
        if event_mode {
            if let Err(msg) = self.rearm() {
                self.core.lifecycle = Lifecycle::Error;
                return self.fail(Status::Error, format!("{name}: {msg}"));
            }
            self.core.lifecycle = Lifecycle::EventMode;
        } else {
            self.core.lifecycle = Lifecycle::StepComplete;
        }
        self.outputs_dirty = true;
        if let Err(msg) = self.refresh().and_then(|()| self.check_outputs()) {
            self.core.lifecycle = Lifecycle::Error;
            return self.fail(
                Status::Error,
                format!("{name}: after initialization, {msg}"),
            );
        }
        Self::ok_or_warning(warned)
    }

    pub fn terminate(&mut self) -> Status {
        let call = Call::Terminate;
        if let Err(s) = self.require(call) {
            return s;
        }
        let name = self.name_of(call);
        self.trace(|| name.into());
        self.core.lifecycle = Lifecycle::Terminated;
        Status::Ok
    }

    pub fn reset(&mut self) -> Status {
        let call = Call::Reset;
        if let Err(s) = self.require(call) {
            return s;
        }
        let name = self.name_of(call);
        self.trace(|| name.into());
        let interface = self.core.interface;
        let old = std::mem::replace(&mut self.core, Core::fresh(interface));
        self.core.engine.keep_caches_of(old.engine);
        self.filter = LogFilter::new(self.logging_on_at_instantiate);
        self.outputs_dirty = true;
        Status::Ok
    }
}
