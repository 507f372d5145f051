//! Model Exchange: the host integrates the states; the instance evaluates derivatives and event
//! indicators and handles the events the host finds.

use super::{Call, EventInfo, Instance, Interface, Lifecycle, Logged, TIME_MATCH_TOLERANCE};
use crate::log::Status;
use crate::model::Model;
use crate::solve::events::{adopt, crossed};

/// Look-ahead time (relative to max(1, |t|)) that decides the direction of an event indicator
/// found exactly at zero in Model Exchange event mode.
const LOOK_AHEAD: f64 = 1e-9;

impl<M: Model> Instance<M> {
    /// Derivatives at the current time, states and inputs.
    pub(super) fn current_derivatives(&mut self) -> Vec<f64> {
        let mut dx = vec![0.0; M::N_STATES];
        self.derivatives_into(&mut dx);
        dx
    }

    /// Derivatives at the current time, states and inputs into `dx` (`N_STATES` long), without
    /// allocating: Model Exchange hosts call this at every right-hand-side evaluation.
    pub(super) fn derivatives_into(&mut self, dx: &mut [f64]) {
        if M::N_STATES == 0 {
            return;
        }
        let mut x = std::mem::take(&mut self.scratch);
        x.resize(M::N_STATES, 0.0);
        self.core.model.states(&mut x);
        self.core.model.derivatives(self.core.time, &x, dx);
        self.scratch = x;
    }

    /// Takes the reference signs of the indicators and the next time event at the current
    /// time (after initialization and after each event handling).
    pub(super) fn rearm(&mut self) -> Result<(), String> {
        let t = self.core.time;
        let z = self.indicators()?;
        self.core.signs.resize(z.len(), 0);
        adopt(&mut self.core.signs, &z);
        self.core.next_event = self.core.model.next_time_event(t);
        Ok(())
    }

    /// Event indicators at the current time and states (an error if one is not finite).
    pub(super) fn indicators(&mut self) -> Result<Vec<f64>, String> {
        let mut z = vec![0.0; M::N_EVENT_INDICATORS];
        self.evaluate_indicators(&mut z)?;
        Ok(z)
    }

    /// [`Instance::indicators`] into `z` (`N_EVENT_INDICATORS` long), without allocating: the
    /// host's root finder calls this at every evaluation.
    pub(super) fn evaluate_indicators(&mut self, z: &mut [f64]) -> Result<(), String> {
        if z.is_empty() {
            return Ok(());
        }
        let t = self.core.time;
        let mut x = std::mem::take(&mut self.scratch);
        x.resize(M::N_STATES, 0.0);
        self.core.model.states(&mut x);
        self.core.model.event_indicators(t, &x, z);
        self.scratch = x;
        match z.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(format!(
                "event indicator {i} is not finite ({}) at t = {t}",
                z[i]
            )),
            None => Ok(()),
        }
    }

    /// Indicators that are exactly zero at an event instant while their reference sign is
    /// not: an integrator's root finder may stop right on the zero (a position that reaches a
    /// limit exactly). Such an indicator counts as crossed when a short look ahead along the
    /// derivatives shows it moving to the other side; a touch (moving back, or not at all) is no
    /// crossing, as in Co-Simulation. Returns `(index, new side)`.
    pub(super) fn landed_on_zero(&mut self, x: &[f64], z: &[f64]) -> Vec<(usize, i8)> {
        let candidates: Vec<usize> = (0..z.len())
            .filter(|&i| z[i] == 0.0 && self.core.signs.get(i).is_some_and(|&s| s != 0))
            .collect();
        if candidates.is_empty() {
            return Vec::new();
        }
        let t = self.core.time;
        let n = x.len();
        let mut dx = vec![0.0; n];
        if n > 0 {
            self.core.model.derivatives(t, x, &mut dx);
        }
        let dt = LOOK_AHEAD * t.abs().max(1.0);
        let ahead: Vec<f64> = x.iter().zip(&dx).map(|(xi, di)| xi + dt * di).collect();
        let mut z_ahead = vec![0.0; z.len()];
        self.core
            .model
            .event_indicators(t + dt, &ahead, &mut z_ahead);
        candidates
            .into_iter()
            .filter_map(|i| {
                let reference = self.core.signs[i];
                let v = z_ahead[i];
                let side = if v > 0.0 {
                    1
                } else if v < 0.0 {
                    -1
                } else {
                    0
                };
                (side != 0 && side != reference).then_some((i, side))
            })
            .collect()
    }

    /// Checks an array length against what the model has.
    pub(super) fn require_len(
        &mut self,
        call: &str,
        what: &str,
        got: usize,
        want: usize,
    ) -> Result<(), Status> {
        if got == want {
            Ok(())
        } else {
            Err(self.fail(
                Status::Error,
                format!("{call}: {got} {what} passed, but the model has {want}"),
            ))
        }
    }

    pub fn set_time(&mut self, t: f64) -> Status {
        if let Err(s) = self.require(Call::SetTime) {
            return s;
        }
        let call = self.name_of(Call::SetTime);
        if !t.is_finite() {
            return self.fail(Status::Error, format!("{call}: time {t} is not finite"));
        }
        self.trace(|| format!("{call}(time={t})"));
        self.core.time = t;
        self.outputs_dirty = true;
        Status::Ok
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        if let Err(s) = self.require(Call::SetContinuousStates) {
            return s;
        }
        let call = self.name_of(Call::SetContinuousStates);
        if let Err(s) = self.require_len(call, "states", x.len(), M::N_STATES) {
            return s;
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return self.fail(
                Status::Error,
                format!(
                    "{call}: state {i} ({}) is not finite: {}",
                    self.var_name(self.layout.state_vrs[i]),
                    x[i]
                ),
            );
        }
        self.trace(|| format!("{call}({x:?})"));
        self.core.model.set_states(x);
        self.core.engine.system_changed();
        self.outputs_dirty = true;
        Status::Ok
    }

    /// Brings the model up to date for reading its continuous part (initialization mode runs
    /// `initialize` first).
    pub(super) fn prepare_read(&mut self, call: &str) -> Result<(), Status> {
        self.refresh().map_err(|msg| {
            self.fail(
                Status::Error,
                format!("{call}: cannot compute values: {msg}"),
            )
        })?;
        self.check_outputs().map_err(|msg| {
            let status = self.non_finite_status();
            self.fail(status, format!("{call}: {msg}"))
        })
    }

    pub fn get_continuous_states(&mut self, out: &mut [f64]) -> Status {
        let call = self.name_of(Call::GetContinuousStates);
        if let Err(s) = self
            .require(Call::GetContinuousStates)
            .and_then(|()| self.require_len(call, "states", out.len(), M::N_STATES))
            .and_then(|()| self.prepare_read(call))
        {
            return s;
        }
        self.core.model.states(out);
        Status::Ok
    }

    pub fn get_derivatives(&mut self, out: &mut [f64]) -> Status {
        let call = self.name_of(Call::GetDerivatives);
        if let Err(s) = self
            .require(Call::GetDerivatives)
            .and_then(|()| self.require_len(call, "derivatives", out.len(), M::N_STATES))
            .and_then(|()| self.prepare_read(call))
        {
            return s;
        }
        self.derivatives_into(out);
        match self.check_finite_result(call, "the derivative of state", out) {
            Ok(()) => Status::Ok,
            Err(s) => s,
        }
    }

    pub fn get_event_indicators(&mut self, out: &mut [f64]) -> Status {
        if let Err(s) = self.require(Call::GetEventIndicators) {
            return s;
        }
        let call = self.name_of(Call::GetEventIndicators);
        self.indicators_into(call, out)
    }

    /// The event indicators at the current time and states into `out`, after the length
    /// check and bringing the model up to date.
    pub(super) fn indicators_into(&mut self, call: &str, out: &mut [f64]) -> Status {
        if let Err(s) = self
            .require_len(call, "event indicators", out.len(), M::N_EVENT_INDICATORS)
            .and_then(|()| self.prepare_read(call))
        {
            return s;
        }
        match self.evaluate_indicators(out) {
            Ok(()) => Status::Ok,
            Err(msg) => {
                let status = self.non_finite_status();
                self.fail(status, format!("{call}: {msg}"))
            }
        }
    }

    pub fn get_nominals(&mut self, out: &mut [f64]) -> Status {
        let call = self.name_of(Call::GetNominals);
        if let Err(s) = self
            .require(Call::GetNominals)
            .and_then(|()| self.require_len(call, "nominals", out.len(), M::N_STATES))
        {
            return s;
        }
        for (o, &vr) in out.iter_mut().zip(&self.layout.state_vrs) {
            *o = self.vars[vr as usize].nominal.unwrap_or(1.0);
        }
        Status::Ok
    }

    pub fn enter_event_mode(&mut self) -> Status {
        if let Err(s) = self.require(Call::EnterEventMode) {
            return s;
        }
        let call = self.name_of(Call::EnterEventMode);
        if self.core.interface == Interface::CoSimulation && !self.event_mode_used {
            return self.fail(
                Status::Error,
                format!("{call}: the instance was created with eventModeUsed = false"),
            );
        }
        let t = self.core.time;
        self.trace(|| format!("{call} at t = {t}"));
        self.core.lifecycle = Lifecycle::EventMode;
        Status::Ok
    }

    /// Handles the events due at the current time: crossed indicators (against their signs at
    /// the last event handling) and the announced time event. The model handles an instant in
    /// one call, so no further iteration is ever needed.
    pub fn new_discrete_states(&mut self) -> (Status, EventInfo) {
        let mut info = EventInfo::default();
        if let Err(s) = self.require(Call::UpdateDiscreteStates) {
            return (s, info);
        }
        let call = self.name_of(Call::UpdateDiscreteStates);
        if self.core.interface == Interface::CoSimulation {
            // Co-Simulation (FMI 3.0 event mode): the events of the step were handled inside
            // it; only the next time event is reported.
            info.next_event_time = self.core.model.next_time_event(self.core.time);
            return (Status::Ok, info);
        }
        if let Err(msg) = self.refresh() {
            self.core.lifecycle = Lifecycle::Error;
            return (self.fail(Status::Error, format!("{call}: {msg}")), info);
        }
        let t = self.core.time;
        let n = M::N_STATES;
        let mut x0 = vec![0.0; n];
        self.core.model.states(&mut x0);
        let z = match self.indicators() {
            Ok(z) => z,
            Err(msg) => {
                self.core.lifecycle = Lifecycle::Error;
                return (self.fail(Status::Error, format!("{call}: {msg}")), info);
            }
        };
        let mut hit = vec![false; z.len()];
        crossed(&self.core.signs, &z, &mut hit);
        let landed = self.landed_on_zero(&x0, &z);
        for &(i, _) in &landed {
            hit[i] = true;
        }
        let state_event = hit.iter().any(|&c| c);
        let due = self
            .core
            .next_event
            .is_some_and(|te| t >= te - TIME_MATCH_TOLERANCE * te.abs().max(1.0));
        let signs = &self.core.signs;
        let detail = if self.filter.tracing() {
            format!(" (indicators {z:?}, reference signs {signs:?})")
        } else {
            String::new()
        };
        self.trace(|| {
            format!("{call} at t = {t}: state event {state_event}, time event {due}{detail}")
        });
        let Logged { result, warned } = self.with_context(|core, ctx| {
            core.engine.system_changed();
            if state_event {
                core.model.event(t, &hit, ctx)?;
            }
            if due {
                core.model.time_event(t, ctx)?;
            }
            Ok(())
        });
        if let Err(msg) = result.and_then(|()| self.rearm()) {
            self.core.lifecycle = Lifecycle::Error;
            return (
                self.fail(
                    Status::Error,
                    format!("{call} at t = {t}: event handling failed: {msg}"),
                ),
                info,
            );
        }

        // An indicator handled at exactly zero keeps the side it was moving to, so that its
        // leaving zero later is not a second crossing.
        if !landed.is_empty() {
            if let Ok(now) = self.indicators() {
                for &(i, side) in &landed {
                    if now.get(i) == Some(&0.0) && i < self.core.signs.len() {
                        self.core.signs[i] = side;
                    }
                }
            }
        }
        let mut x1 = vec![0.0; n];
        self.core.model.states(&mut x1);
        info.values_of_continuous_states_changed = x0 != x1;
        info.next_event_time = self.core.next_event;
        self.outputs_dirty = true;
        (Self::ok_or_warning(warned), info)
    }

    pub fn enter_continuous_time_mode(&mut self) -> Status {
        let call = self.name_of(Call::EnterContinuousTimeMode);
        if let Err(s) = self.require(Call::EnterContinuousTimeMode) {
            return s;
        }
        self.trace(|| call.into());
        self.core.lifecycle = Lifecycle::ContinuousTimeMode;
        Status::Ok
    }

    /// Returns `(status, enter_event_mode, terminate_simulation)`. The model has no step
    /// events: its events are state and time events the host locates.
    pub fn completed_integrator_step(&mut self) -> (Status, bool, bool) {
        if let Err(s) = self.require(Call::CompletedIntegratorStep) {
            return (s, false, false);
        }
        (Status::Ok, false, false)
    }

    /// FMI 3.0: the event indicators read as variables (`eventIndicator_<k>`), in any
    /// interface, as `fmi2GetEventIndicators` computes them.
    pub fn read_event_indicators(&mut self, call: Call, out: &mut [f64]) -> Status {
        if let Err(s) = self.require(call) {
            return s;
        }
        let call = self.name_of(call);
        self.indicators_into(call, out)
    }
}
