//! Co-Simulation: the communication step, and FMI 3.0's step mode after event mode.

use super::{Api, States};
use super::{
    Call, Instance, Interface, Lifecycle, Logged, MAX_CONTINUATIONS, StepInfo, TIME_MATCH_TOLERANCE,
};
use crate::log::Status;
use crate::model::Model;
use crate::solve::Span;

/// Where a step may start: [`Call::DoStep`]'s row of the table, taken once (it is the same
/// for every interface and version), so that the step's one precondition branch tests a mask.
const STEP_STATES: States = Call::DoStep.allowed(Interface::CoSimulation, Api::Fmi2);

impl<M: Model> Instance<M> {
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        // FMI 2.0 has no step information to return: none is assembled and copied out.
        let mut info = StepInfo::default();
        self.do_step_inner(t, h, &mut info)
    }

    /// [`Instance::do_step`] with what FMI 3.0 reports: with early return allowed (see
    /// [`Instance::set_co_simulation_options`]) the step ends right after the first located
    /// event, which the model has already handled.
    pub fn do_step_info(&mut self, t: f64, h: f64) -> (Status, StepInfo) {
        let mut info = StepInfo {
            last_successful_time: self.core.time,
            ..StepInfo::default()
        };
        (self.do_step_inner(t, h, &mut info), info)
    }

    /// [`Instance::do_step_info`] with the host's intermediate update (FMI 3.0): at each event
    /// the step stops at, `intermediate(t)` is asked whether the host takes the early return
    /// (`true`); if not, the step goes on to its end. Each continuation is bounded by the
    /// engine's work budget, their number by [`MAX_CONTINUATIONS`], so that events without end
    /// inside one step cannot keep the call going.
    pub fn do_step_with_updates(
        &mut self,
        t: f64,
        h: f64,
        intermediate: &mut dyn FnMut(f64) -> bool,
    ) -> (Status, StepInfo) {
        let t_end = t + h;
        let (mut status, mut info) = self.do_step_info(t, h);
        let mut total = info;
        let mut continuations = 0usize;
        while status <= Status::Warning && info.early_return && !info.work_exhausted {
            continuations += 1;
            if continuations > MAX_CONTINUATIONS {
                let message = format!(
                    "{}: returns early at t = {} after {MAX_CONTINUATIONS} events inside one \
                     step; call {} again to go on",
                    self.name_of(Call::DoStep),
                    info.last_successful_time,
                    self.name_of(Call::DoStep)
                );
                status = status.max(self.fail(Status::Warning, message));
                break;
            }
            if intermediate(info.last_successful_time) {
                break;
            }
            // The host lets the step go on: continue from the event to the step's end.
            let t = info.last_successful_time;
            let (s, next) = self.do_step_info(t, t_end - t);
            status = status.max(s);
            info = next;
            total = StepInfo {
                event_handling_needed: total.event_handling_needed || next.event_handling_needed,
                terminate_simulation: total.terminate_simulation || next.terminate_simulation,
                early_return: next.early_return,
                work_exhausted: next.work_exhausted,
                last_successful_time: next.last_successful_time,
            };
        }
        (status, total)
    }

    /// Why `fmi2DoStep(t, h)` cannot start (the checks of [`Instance::do_step_inner`] one by
    /// one, in the standard's order: state, interface, arguments, time, stop time).
    #[cold]
    #[inline(never)]
    pub(super) fn refuse_step(&mut self, t: f64, h: f64) -> Status {
        if let Err(s) = self.require(Call::DoStep) {
            return s;
        }
        let name = self.name_of(Call::DoStep);
        if self.core.interface != Interface::CoSimulation {
            return self.fail(
                Status::Error,
                format!("{name}: this instance was created for Model Exchange"),
            );
        }
        if !t.is_finite() {
            return self.fail(
                Status::Error,
                format!("{name}: currentCommunicationPoint {t} is not finite"),
            );
        }
        if !(h.is_finite() && h > 0.0) {
            return self.fail(
                Status::Error,
                format!("{name}: communicationStepSize {h} must be finite and > 0"),
            );
        }
        let now = self.core.time;
        if (t - now).abs() > TIME_MATCH_TOLERANCE * now.abs().max(1.0) {
            return self.fail(
                Status::Error,
                format!(
                    "{name}: currentCommunicationPoint {t} differs from the FMU's time {now} (by {:e} s; at most {:e} s allowed)",
                    t - now,
                    TIME_MATCH_TOLERANCE * now.abs().max(1.0)
                ),
            );
        }
        let t_end = t + h;
        let stop = self.core.stop_time.unwrap_or(f64::NAN);
        self.fail(
            Status::Error,
            format!(
                "{name}: step to {t_end} goes beyond the stopTime {stop} given in {}",
                self.name_of(Call::SetupExperiment)
            ),
        )
    }

    pub(super) fn do_step_inner(&mut self, t: f64, h: f64, info: &mut StepInfo) -> Status {
        // Every rule in one branch on the way in; the refusal, out of line, says which failed.
        let now = self.core.time;
        let t_end = t + h;
        // `&` rather than `&&`: the tests are cheap and free of effects, one branch for all.
        // Finite values times zero are zero, the others NaN.
        let acceptable = STEP_STATES.contains(self.core.lifecycle)
            & (self.core.interface == Interface::CoSimulation)
            & (t * 0.0 + h * 0.0 == 0.0)
            & (h > 0.0)
            & ((t - now).abs() <= TIME_MATCH_TOLERANCE * now.abs().max(1.0))
            && self
                .core
                .stop_time
                .is_none_or(|stop| t_end <= stop + TIME_MATCH_TOLERANCE * stop.abs().max(1.0));
        if !acceptable {
            return self.refuse_step(t, h);
        }
        let api = self.api;
        self.trace(|| {
            let name = Call::DoStep.name(api);
            format!("{name}(currentCommunicationPoint={t}, communicationStepSize={h})")
        });
        // Adopt the master's time (within the tolerance), so that t = n*h masters work.
        self.core.time = t;
        let tolerance = self.tolerance();
        let early = self.early_return_allowed;
        let Logged { result, warned } = self.with_context(|core, ctx| {
            core.model.step_begin(t, h, ctx)?;
            let span = Span {
                t,
                t_end,
                tolerance,
                early_return: early,
            };
            core.engine.advance_tracked(&mut core.model, span, ctx)
        });
        self.outputs_dirty = true;
        match result {
            Ok(adv) => {
                // An event right at the end counts as reaching it.
                let reached = !adv.exhausted
                    && adv.time >= t_end - TIME_MATCH_TOLERANCE * t_end.abs().max(1.0);
                self.core.time = if reached { t_end } else { adv.time };
                info.last_successful_time = self.core.time;
                info.early_return = !reached;
                info.work_exhausted = adv.exhausted;
                info.event_handling_needed = adv.event && self.event_mode_used;
                // OK only with finite outputs: computed now rather than at the next read.
                if let Err(msg) = self.refresh_after_step() {
                    return self.step_failed(t, h, msg, true);
                }
                if !adv.exhausted {
                    return Self::ok_or_warning(warned);
                }
                self.work_exhausted(t, h, adv.time, early, info)
            }
            Err(msg) => self.step_failed(t, h, msg, false),
        }
    }

    /// A step that stopped at `reached` after the most work one call may do.
    #[cold]
    #[inline(never)]
    fn work_exhausted(
        &mut self,
        t: f64,
        h: f64,
        reached: f64,
        early: bool,
        info: &mut StepInfo,
    ) -> Status {
        let why = format!(
            "{} from t = {t} with h = {h} stopped at t = {reached} after the most work one \
             call may do ({} solver steps): the model needs very small steps here (stiff \
             dynamics or extreme parameters); take shorter communication steps or check \
             the parameters",
            Call::DoStep.name(self.api),
            crate::solve::WORK_BUDGET
        );
        if early {
            // FMI 3.0 with early return: the host continues from the time reached.
            return self.fail(Status::Warning, why);
        }
        info.early_return = false;
        self.core.lifecycle = Lifecycle::StepFailed;
        self.fail(Status::Discard, why)
    }

    /// A step that failed with `msg`: discarded when its outputs are not finite
    /// (`discard`), else the model or the solver failed and the instance is in the error state.
    /// The failures of a step are out of line, so that the step's own path stays short.
    #[cold]
    #[inline(never)]
    fn step_failed(&mut self, t: f64, h: f64, msg: String, discard: bool) -> Status {
        let name = Call::DoStep.name(self.api);
        if discard {
            self.core.lifecycle = Lifecycle::StepFailed;
            let message = format!("{name} from t = {t} with h = {h}: {msg}");
            return self.fail(Status::Discard, message);
        }
        self.core.lifecycle = Lifecycle::Error;
        let message = format!("{name} from t = {t} with h = {h} failed: {msg}");
        self.fail(Status::Error, message)
    }

    /// FMI 3.0 Co-Simulation: back from event mode to stepping.
    pub fn enter_step_mode(&mut self) -> Status {
        let call = self.name_of(Call::EnterStepMode);
        if let Err(s) = self.require(Call::EnterStepMode) {
            return s;
        }
        if self.core.interface != Interface::CoSimulation {
            return self.fail(
                Status::Error,
                format!("{call}: the instance was created for Model Exchange"),
            );
        }
        self.core.lifecycle = Lifecycle::StepComplete;
        Status::Ok
    }
}
