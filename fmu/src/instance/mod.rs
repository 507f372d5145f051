//! One FMU instance: lifecycle (the FMI state machine), value-reference dispatch, time stepping.
//!
//! Independent of the FMI version and of C: the C-ABI layers convert pointers to slices and
//! statuses to their enums, and call these methods. Every rule about which call is allowed when,
//! which values are accepted and what a failure does to the instance lives here, once.
//!
//! A call rejected for its arguments (or for the lifecycle state) returns `Status::Error`, logs
//! why, and leaves the model's values as they were; the C-ABI layer then moves the instance to
//! [`Lifecycle::Error`] ([`Instance::failed`]), as the standard's state machines do after any
//! error, from which reading values, `reset`, `set_state` and freeing lead out.

mod access;
mod call;

pub use call::{Api, Call, ClockTiming, States, StatusKind, ValueType};

use crate::description::{self, Fmi3Vars};
use crate::layout::Layout;
use crate::log::{Category, LogFilter, LogSink, Status};
use crate::model::{
    Access, BaseType, Causality, Context, LogLevel, Model, ModelResult, Var, Variability,
};
use crate::solve::Engine;
use crate::solve::events::{adopt, crossed};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// Where an instance is in the FMI state machine (Co-Simulation and Model Exchange).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Lifecycle {
    Instantiated,
    InitializationMode,
    /// Co-Simulation: "slaveInitialized" with the last step complete (FMI 3.0: Step Mode).
    StepComplete,
    /// Co-Simulation after a step returned Discard (FMI 2.0 "stepFailed"): values and the
    /// time reached can be read, the FMU state restored, the instance terminated or reset; no
    /// further step.
    StepFailed,
    /// Model Exchange (and FMI 3.0 Co-Simulation with event mode): discrete changes allowed.
    EventMode,
    /// Model Exchange: the host integrates the states.
    ContinuousTimeMode,
    Terminated,
    Error,
    Fatal,
}

impl Lifecycle {
    /// Every state, in declaration order.
    pub const ALL: [Lifecycle; 9] = [
        Lifecycle::Instantiated,
        Lifecycle::InitializationMode,
        Lifecycle::StepComplete,
        Lifecycle::StepFailed,
        Lifecycle::EventMode,
        Lifecycle::ContinuousTimeMode,
        Lifecycle::Terminated,
        Lifecycle::Error,
        Lifecycle::Fatal,
    ];

    pub fn describe(self) -> &'static str {
        match self {
            Lifecycle::Instantiated => "instantiated",
            Lifecycle::InitializationMode => "initialization mode",
            Lifecycle::StepComplete => "initialized (stepping)",
            Lifecycle::StepFailed => "step failed (discarded)",
            Lifecycle::EventMode => "event mode",
            Lifecycle::ContinuousTimeMode => "continuous-time mode",
            Lifecycle::Terminated => "terminated",
            Lifecycle::Error => "error",
            Lifecycle::Fatal => "fatal",
        }
    }
}

/// The FMI interface an instance was created for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Interface {
    ModelExchange,
    CoSimulation,
}

impl Interface {
    pub fn describe(self) -> &'static str {
        match self {
            Interface::ModelExchange => "Model Exchange",
            Interface::CoSimulation => "Co-Simulation",
        }
    }
}

/// What a derivative call's unknown is: the derivative of state `i` (a row of the model's
/// Jacobian) or state `i` itself (a unit row).
#[derive(Debug, Clone, Copy)]
enum JacobianRow {
    Derivative(usize),
    State(usize),
}

/// The selection of a derivative call and the model's Jacobian it selects from.
struct JacobianParts {
    rows: Vec<JacobianRow>,
    /// Column of each known: `0..n` a state, `n..` a Real input.
    cols: Vec<usize>,
    dfdx: DMatrix<f64>,
    dfdu: DMatrix<f64>,
}

/// What `fmi2NewDiscreteStates` (`fmi3UpdateDiscreteStates`) reports.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EventInfo {
    pub new_discrete_states_needed: bool,
    pub terminate_simulation: bool,
    pub nominals_of_continuous_states_changed: bool,
    pub values_of_continuous_states_changed: bool,
    pub next_event_time: Option<f64>,
}

/// What a Co-Simulation step reports beyond its status (FMI 3.0 `fmi3DoStep` out-arguments).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepInfo {
    /// An event was located (and handled) in the step.
    pub event_handling_needed: bool,
    pub terminate_simulation: bool,
    /// The step ended before `t + h`, at `last_successful_time`.
    pub early_return: bool,
    /// The early return is the end of the call's work budget, not an event: the host, not
    /// this call, decides whether to go on.
    pub work_exhausted: bool,
    pub last_successful_time: f64,
}

/// Everything an FMU state captures: the model value, lifecycle, time, experiment and solver.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Core<M> {
    pub model: M,
    pub lifecycle: Lifecycle,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub engine: Engine,
    /// `Model::initialize` has run since the last change of a parameter in initialization mode.
    pub initialized: bool,
    pub interface: Interface,
    /// Model Exchange: reference signs of the event indicators (those at the last event
    /// handling), against which crossings are found in event mode.
    pub signs: Vec<i8>,
    /// Model Exchange: the time event announced at the last event handling.
    pub next_event: Option<f64>,
}

impl<M: Model> Core<M> {
    fn fresh(interface: Interface) -> Self {
        let model = M::default();
        Core {
            model,
            lifecycle: Lifecycle::Instantiated,
            time: M::INFO.default_experiment.start_time,
            start_time: M::INFO.default_experiment.start_time,
            stop_time: None,
            tolerance: None,
            engine: Engine::new::<M>(),
            initialized: false,
            interface,
            signs: vec![0; M::N_EVENT_INDICATORS],
            next_event: None,
        }
    }
}

/// A scalar value read or written through the FMI get/set calls.
pub trait Scalar: Copy + std::fmt::Debug {
    const BASE: BaseType;
    /// The FMI 2.0 name of the type, in messages.
    const CALL: &'static str;
    /// The value type of its get and set calls.
    const TYPE: ValueType;
    fn read<M>(access: &Access<M>, m: &mut M) -> Option<Self>;
    fn write<M>(access: &Access<M>, m: &mut M, v: Self);
    /// Checks a value for the variable before anything is written.
    fn check<M>(access: &Access<M>, name: &str, v: Self) -> Result<(), String>;
    /// A computed Real (a state derivative) as this type, if it is Real.
    fn from_real(v: f64) -> Option<Self> {
        let _ = v;
        None
    }
    /// `values` as Reals, if this is the Real type.
    fn as_reals(values: &mut [Self]) -> Option<&mut [f64]> {
        let _ = values;
        None
    }
    /// Whether the value may be returned with OK (Reals must be finite).
    fn finite(self) -> bool {
        true
    }
}

impl Scalar for f64 {
    const BASE: BaseType = BaseType::Real;
    const CALL: &'static str = "Real";
    const TYPE: ValueType = ValueType::Float64;
    fn read<M>(access: &Access<M>, m: &mut M) -> Option<Self> {
        match access {
            Access::Real(f) => Some(*f(m)),
            _ => None,
        }
    }
    fn write<M>(access: &Access<M>, m: &mut M, v: Self) {
        if let Access::Real(f) = access {
            *f(m) = v;
        }
    }
    fn from_real(v: f64) -> Option<Self> {
        Some(v)
    }
    fn as_reals(values: &mut [Self]) -> Option<&mut [f64]> {
        Some(values)
    }
    fn finite(self) -> bool {
        self.is_finite()
    }
    fn check<M>(_: &Access<M>, name: &str, v: Self) -> Result<(), String> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(format!("value {v} for {name} is not finite"))
        }
    }
}

impl Scalar for i32 {
    const BASE: BaseType = BaseType::Integer;
    const CALL: &'static str = "Integer";
    const TYPE: ValueType = ValueType::Int32;
    fn read<M>(access: &Access<M>, m: &mut M) -> Option<Self> {
        match access {
            Access::Integer(f) | Access::Enumeration(f, _) => Some(*f(m)),
            _ => None,
        }
    }
    fn write<M>(access: &Access<M>, m: &mut M, v: Self) {
        if let Access::Integer(f) | Access::Enumeration(f, _) = access {
            *f(m) = v;
        }
    }
    fn check<M>(access: &Access<M>, name: &str, v: Self) -> Result<(), String> {
        match access {
            Access::Enumeration(_, ty) if !ty.contains(v) => {
                let items: Vec<String> = ty
                    .items
                    .iter()
                    .map(|(n, val, _)| format!("{val} ({n})"))
                    .collect();
                Err(format!(
                    "value {v} for {name} is not an item of enumeration {}: allowed are {}",
                    ty.name,
                    items.join(", ")
                ))
            }
            _ => Ok(()),
        }
    }
}

impl Scalar for bool {
    const BASE: BaseType = BaseType::Boolean;
    const CALL: &'static str = "Boolean";
    const TYPE: ValueType = ValueType::Boolean;
    fn read<M>(access: &Access<M>, m: &mut M) -> Option<Self> {
        match access {
            Access::Boolean(f) => Some(*f(m)),
            _ => None,
        }
    }
    fn write<M>(access: &Access<M>, m: &mut M, v: Self) {
        if let Access::Boolean(f) = access {
            *f(m) = v;
        }
    }
    fn check<M>(_: &Access<M>, _: &str, _: Self) -> Result<(), String> {
        Ok(())
    }
}

/// Outcome of a model call made with a logging context: whether it warned.
struct Logged<T> {
    result: ModelResult<T>,
    warned: bool,
}

/// An FMU instance.
pub struct Instance<M: Model> {
    name: String,
    core: Core<M>,
    vars: Vec<Var<M>>,
    token: String,
    filter: LogFilter,
    logging_on_at_instantiate: bool,
    sink: Box<dyn LogSink>,
    outputs_dirty: bool,
    /// The first Real output found not finite when the outputs were last computed.
    bad_output: Option<(&'static str, f64)>,
    layout: Layout,
    /// FMI 3.0: the variables its description declares beyond the model's (time, event
    /// indicators); `None` for FMI 2.0, whose descriptions declare none.
    added: Option<Fmi3Vars>,
    api: Api,
    /// FMI 3.0 Co-Simulation: the host asked for event mode after located events.
    event_mode_used: bool,
    /// FMI 3.0 Co-Simulation: the host allows returning early at events.
    early_return_allowed: bool,
    /// Work vector for the states in the Model Exchange calls (no allocation per call).
    scratch: Vec<f64>,
    /// Name and accessor of every Real output, in value-reference order: the finite check after
    /// each step walks this list rather than looking each output up in `vars`.
    real_outputs: Vec<(&'static str, RealAccess<M>)>,
}

/// The accessor of a Real variable.
type RealAccess<M> = fn(&mut M) -> &mut f64;

/// Look-ahead time (relative to max(1, |t|)) that decides the direction of an event indicator
/// found exactly at zero in Model Exchange event mode.
const LOOK_AHEAD: f64 = 1e-9;

/// Events one Co-Simulation step continues past through the host's intermediate update.
pub const MAX_CONTINUATIONS: usize = 10_000;

/// Relative tolerance on `currentCommunicationPoint` against the instance's own time.
pub const TIME_MATCH_TOLERANCE: f64 = 1e-9;

impl<M: Model> Instance<M> {
    /// Creates an instance; fails (with the reason) if the model's declarations are inconsistent.
    pub fn new(name: &str, logging_on: bool, sink: Box<dyn LogSink>) -> Result<Self, String> {
        Self::create(name, Interface::CoSimulation, Api::Fmi2, logging_on, sink)
    }

    /// Creates an instance for `interface`, driven through the C ABI of `api`.
    pub fn create(
        name: &str,
        interface: Interface,
        api: Api,
        logging_on: bool,
        sink: Box<dyn LogSink>,
    ) -> Result<Self, String> {
        let token = description::checked_token::<M>()?;
        let vars = M::variables();
        let layout = Layout::new(&vars, M::STATE_NAMES)?;
        let added = match api {
            Api::Fmi2 => None,
            Api::Fmi3 => Some(description::fmi3_vars::<M>()?),
        };
        let real_outputs = layout
            .real_outputs
            .iter()
            .filter_map(|&vr| match vars[vr as usize].access {
                Access::Real(f) => Some((vars[vr as usize].name, f)),
                _ => None,
            })
            .collect();
        Ok(Instance {
            name: name.to_owned(),
            core: Core::fresh(interface),
            vars,
            token,
            filter: LogFilter::new(logging_on),
            logging_on_at_instantiate: logging_on,
            sink,
            outputs_dirty: true,
            bad_output: None,
            layout,
            added,
            api,
            event_mode_used: false,
            early_return_allowed: false,
            scratch: vec![0.0; M::N_STATES],
            real_outputs,
        })
    }

    pub fn interface(&self) -> Interface {
        self.core.interface
    }
    pub fn layout(&self) -> &Layout {
        &self.layout
    }
    /// FMI 3.0 Co-Simulation options of `fmi3InstantiateCoSimulation`.
    pub fn set_co_simulation_options(&mut self, event_mode_used: bool, early_return: bool) {
        self.event_mode_used = event_mode_used;
        self.early_return_allowed = early_return;
    }

    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn token(&self) -> &str {
        &self.token
    }
    pub fn lifecycle(&self) -> Lifecycle {
        self.core.lifecycle
    }
    pub fn time(&self) -> f64 {
        self.core.time
    }
    pub fn variables(&self) -> &[Var<M>] {
        &self.vars
    }
    /// Matrix exponentials computed so far (diagnostics of the solver's cache).
    pub fn transitions_computed(&self) -> u64 {
        self.core.engine.transitions_computed()
    }
    /// The model value (read-only), e.g. for in-process drivers and tests.
    pub fn model(&self) -> &M {
        &self.core.model
    }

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

    /// The rules of `call` that come before anything else it does: the interface of a
    /// Model Exchange call, then the lifecycle state (an empty call in a wrong state is
    /// refused too). See [`Call::allowed`].
    #[inline]
    pub fn require(&mut self, call: Call) -> Result<(), Status> {
        if call.model_exchange_only() && self.core.interface != Interface::ModelExchange {
            return Err(self.refuse_interface(call));
        }
        if call
            .allowed(self.core.interface, self.api)
            .contains(self.core.lifecycle)
        {
            return Ok(());
        }
        Err(self.refuse(call))
    }

    /// The refusal of a Model Exchange call by a Co-Simulation instance.
    #[cold]
    #[inline(never)]
    fn refuse_interface(&mut self, call: Call) -> Status {
        let how = match self.api {
            Api::Fmi2 => "fmuType fmi2ModelExchange",
            Api::Fmi3 => "fmi3InstantiateModelExchange",
        };
        let message = format!(
            "{}: this instance was created for Co-Simulation; Model Exchange calls need {how}",
            self.name_of(call)
        );
        self.fail(Status::Error, message)
    }

    /// The refusal of [`Instance::require`] for the state, out of the callers' fast path.
    #[cold]
    #[inline(never)]
    fn refuse(&mut self, call: Call) -> Status {
        let now = self.core.lifecycle;
        let allowed = call.allowed(self.core.interface, self.api);
        let names: Vec<&str> = allowed.iter().map(|l| l.describe()).collect();
        let why = if now == Lifecycle::Error {
            format!(
                " (an earlier call failed: values can be read, and {}, {} or {} lead on)",
                self.name_of(Call::SetFmuState),
                self.name_of(Call::Reset),
                self.name_of(Call::FreeInstance)
            )
        } else {
            String::new()
        };
        let message = format!(
            "{} is not allowed in state {}{why}; allowed in: {}",
            self.name_of(call),
            now.describe(),
            names.join(", ")
        );
        self.fail(Status::Error, message)
    }

    /// Runs `f` on the core with a context that logs through this instance's filter and sink.
    fn with_context<T>(
        &mut self,
        f: impl FnOnce(&mut Core<M>, &mut Context) -> ModelResult<T>,
    ) -> Logged<T> {
        let filter = self.filter;
        let sink = &mut self.sink;
        let mut warned = false;
        let mut emit = |level: LogLevel, msg: &str| {
            let (status, category) = match level {
                LogLevel::Event => (Status::Ok, Category::Events),
                LogLevel::Warning => (Status::Warning, Category::StatusWarning),
                LogLevel::Debug => (Status::Ok, Category::All),
            };
            if status == Status::Warning {
                warned = true;
            }
            if filter.enabled(category) {
                sink.emit(status, category, msg);
            }
        };
        let mut ctx = Context::new(&mut emit);
        let result = f(&mut self.core, &mut ctx);
        Logged { result, warned }
    }

    fn ok_or_warning(warned: bool) -> Status {
        if warned { Status::Warning } else { Status::Ok }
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

    /// The relative tolerance the solvers use: the one from `fmi2SetupExperiment`, else the
    /// model's default experiment.
    pub fn tolerance(&self) -> f64 {
        self.core
            .tolerance
            .unwrap_or(M::INFO.default_experiment.tolerance)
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
    fn check_parameters(&mut self) -> Result<(), String> {
        self.check_declared_ranges()
            .and_then(|()| self.core.model.validate())
    }

    fn check_declared_ranges(&mut self) -> Result<(), String> {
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
        let Logged { result, warned } = self.with_context(|c, ctx| c.model.initialize(ctx));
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

    /// Brings outputs up to date before values are read.
    fn refresh(&mut self) -> Result<(), String> {
        if self.core.lifecycle == Lifecycle::InitializationMode && !self.core.initialized {
            // Values read during initialization follow from the parameters set so far, checked
            // first as at fmi2ExitInitializationMode: an initialization with parameters outside
            // their ranges may need unbounded work or memory (the instance stays in
            // Initialization Mode, so the host can correct them).
            self.check_parameters()
                .map_err(|m| format!("invalid parameters: {m}"))?;
            let Logged { result, .. } = self.with_context(|c, ctx| c.model.initialize(ctx));
            result?;
            self.core.initialized = true;
            self.outputs_dirty = true;
        }
        if self.outputs_dirty {
            let t = self.core.time;
            self.core.model.outputs(t);
            self.outputs_dirty = false;
            self.bad_output = None;
            for &(name, f) in &self.real_outputs {
                let x = *f(&mut self.core.model);
                if !x.is_finite() {
                    self.bad_output = Some((name, x));
                    break;
                }
            }
        }
        Ok(())
    }

    /// Whether every Real output is finite (after [`Instance::refresh`]); else what to say.
    fn check_outputs(&self) -> Result<(), String> {
        match self.bad_output {
            None => Ok(()),
            Some((name, v)) => Err(format!(
                "output {name} = {v} is not finite at t = {}: the parameters, inputs or states \
                 are outside the range the model can compute with",
                self.core.time
            )),
        }
    }

    /// The status of a result that is not finite: Discard where the host's integrator set the
    /// states (Model Exchange in Continuous-Time Mode: retry with a smaller step), else Error.
    fn non_finite_status(&self) -> Status {
        if self.core.interface == Interface::ModelExchange
            && self.core.lifecycle == Lifecycle::ContinuousTimeMode
        {
            Status::Discard
        } else {
            Status::Error
        }
    }

    /// Finds the variable of `vr` with base type `T`, or says why not.
    fn lookup<T: Scalar>(&self, call: Call, vr: u32) -> Result<usize, String> {
        let i = vr as usize;
        let name = self.name_of(call);
        if self.layout.derivative_of(vr).is_some() {
            return if T::BASE == BaseType::Real {
                Ok(i)
            } else {
                Err(format!(
                    "{name}: value reference {vr} is a state derivative of type Real, not {}",
                    T::CALL
                ))
            };
        }
        match self.vars.get(i) {
            None if i < self.layout.n_total() => {
                Err(format!("{name}: unknown value reference {vr}"))
            }
            None => Err(format!(
                "{name}: unknown value reference {vr} (the model has {} variables)",
                self.layout.n_total()
            )),
            Some(v) if v.access.base_type() != T::BASE => Err(format!(
                "{name}: value reference {vr} is {} of type {:?}, not {}",
                v.name,
                v.access.base_type(),
                T::CALL
            )),
            Some(_) => Ok(i),
        }
    }

    pub fn get<T: Scalar>(&mut self, vrs: &[u32], out: &mut [T]) -> Status {
        self.get_as(Call::Get(T::TYPE), vrs, out)
    }

    /// [`Instance::get`] as the call `call` (FMI 3.0 reads enumerations, stored as `i32`,
    /// with `fmi3GetInt64`).
    pub fn get_as<T: Scalar>(&mut self, call: Call, vrs: &[u32], out: &mut [T]) -> Status {
        if let Err(s) = self.require(call) {
            return s;
        }
        let (id, call) = (call, self.name_of(call));
        if vrs.len() != out.len() {
            return self.fail(
                Status::Error,
                format!(
                    "{call}: {} value references but {} values",
                    vrs.len(),
                    out.len()
                ),
            );
        }
        if let Err(s) = self.check_access(id, vrs) {
            return s;
        }
        if self.names_added(vrs) {
            if let Some(reals) = T::as_reals(out) {
                return self.get_with_added(id, vrs, reals);
            }
        }
        // Value references are positions in the declaration list: check them all first.
        for &vr in vrs {
            if let Err(msg) = self.lookup::<T>(id, vr) {
                return self.fail(Status::Error, msg);
            }
        }
        if let Err(msg) = self.refresh() {
            return self.fail(
                Status::Error,
                format!("{call}: cannot compute values: {msg}"),
            );
        }
        if let Err(msg) = self.check_outputs() {
            let status = self.non_finite_status();
            return self.fail(status, format!("{call}: {msg}"));
        }
        let mut dx: Vec<f64> = Vec::new();
        for (o, &vr) in out.iter_mut().zip(vrs) {
            if let Some(i) = self.layout.derivative_of(vr) {
                if dx.is_empty() {
                    dx = self.current_derivatives();
                }
                if let Some(v) = T::from_real(dx[i]) {
                    *o = v;
                }
            } else if let Some(v) = T::read(&self.vars[vr as usize].access, &mut self.core.model) {
                *o = v;
            }
        }
        if let Some(k) = out.iter().position(|v| !v.finite()) {
            let status = self.non_finite_status();
            return self.fail(
                status,
                format!(
                    "{call}: {} = {:?} is not finite at t = {}: the parameters, inputs or \
                     states are outside the range the model can compute with",
                    self.var_name(vrs[k]),
                    out[k],
                    self.core.time
                ),
            );
        }
        self.trace_values(call, vrs, out);
        Status::Ok
    }

    /// Traces a get/set call with its (already checked) variables and values under `logAll`.
    fn trace_values<T: Scalar>(&mut self, call: &str, vrs: &[u32], values: &[T]) {
        if self.filter.tracing() {
            let pairs: Vec<String> = vrs
                .iter()
                .zip(values)
                .map(|(&vr, v)| format!("{}={v:?}", self.var_name(vr)))
                .collect();
            self.trace(|| format!("{call}({})", pairs.join(", ")));
        }
    }

    /// Whether `var` may be set now, or the reason it may not.
    fn settable(&self, call: &str, var: &Var<M>) -> Result<(), String> {
        use Lifecycle as L;
        let lc = self.core.lifecycle;
        if lc == L::ContinuousTimeMode
            && !(var.causality == Causality::Input && var.variability == Variability::Continuous)
        {
            return Err(format!(
                "{call}: {} cannot be set in continuous-time mode (only continuous Real inputs can; enter event mode first)",
                var.name
            ));
        }
        match var.causality {
            Causality::Output | Causality::CalculatedParameter | Causality::Local => {
                return Err(format!(
                    "{call}: {} is {}; it is computed by the model and cannot be set",
                    var.name,
                    match var.causality {
                        Causality::Output => "an output",
                        Causality::CalculatedParameter => "a calculated parameter",
                        _ => "a local variable",
                    }
                ));
            }
            Causality::Parameter | Causality::Input => {}
        }
        match (lc, var.causality) {
            (L::Instantiated | L::InitializationMode, _) => Ok(()),
            (L::StepComplete | L::EventMode | L::ContinuousTimeMode, Causality::Input) => Ok(()),
            (L::StepComplete | L::EventMode, Causality::Parameter)
                if var.variability == Variability::Tunable =>
            {
                Ok(())
            }
            (L::StepComplete | L::EventMode, _) => Err(format!(
                "{call}: parameter {} is fixed; it can only be set before {}",
                var.name,
                self.name_of(Call::ExitInitializationMode)
            )),
            (other, _) => Err(format!(
                "{call} is not allowed in state {} (setting {})",
                other.describe(),
                var.name
            )),
        }
    }

    pub fn set<T: Scalar>(&mut self, vrs: &[u32], values: &[T]) -> Status {
        self.set_as(Call::Set(T::TYPE), vrs, values)
    }

    /// [`Instance::set`] as the call `call` (see [`Instance::get_as`]).
    pub fn set_as<T: Scalar>(&mut self, call: Call, vrs: &[u32], values: &[T]) -> Status {
        if let Err(s) = self.require(call) {
            return s;
        }
        let (id, call) = (call, self.name_of(call));
        if vrs.len() != values.len() {
            return self.fail(
                Status::Error,
                format!(
                    "{call}: {} value references but {} values",
                    vrs.len(),
                    values.len()
                ),
            );
        }
        if let Err(s) = self.check_access(id, vrs) {
            return s;
        }
        // Check everything first, so that a rejected call changes nothing.
        for (&vr, &value) in vrs.iter().zip(values) {
            let checked = self.lookup::<T>(id, vr).and_then(|i| {
                let Some(var) = self.vars.get(i) else {
                    return Err(format!(
                        "{call}: {} is a state derivative; it is computed by the model and cannot be set",
                        self.var_name(vr)
                    ));
                };
                self.settable(call, var)?;
                T::check(&var.access, var.name, value).map_err(|m| format!("{call}: {m}"))
            });
            if let Err(msg) = checked {
                return self.fail(Status::Error, msg);
            }
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            T::write(&self.vars[vr as usize].access, &mut self.core.model, value);
        }
        self.trace_values(call, vrs, values);
        if !vrs.is_empty() {
            if self.core.lifecycle == Lifecycle::InitializationMode {
                self.core.initialized = false;
            }
            self.outputs_dirty = true;
        }
        Status::Ok
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        self.do_step_info(t, h).0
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
    fn refuse_step(&mut self, t: f64, h: f64) -> Status {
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

    fn do_step_inner(&mut self, t: f64, h: f64, info: &mut StepInfo) -> Status {
        // Every rule in one branch on the way in; the refusal, out of line, says which failed.
        let now = self.core.time;
        let t_end = t + h;
        let acceptable = Call::DoStep
            .allowed(self.core.interface, self.api)
            .contains(self.core.lifecycle)
            && self.core.interface == Interface::CoSimulation
            && t.is_finite()
            && h.is_finite()
            && h > 0.0
            && (t - now).abs() <= TIME_MATCH_TOLERANCE * now.abs().max(1.0)
            && self
                .core
                .stop_time
                .is_none_or(|stop| t_end <= stop + TIME_MATCH_TOLERANCE * stop.abs().max(1.0));
        if !acceptable {
            return self.refuse_step(t, h);
        }
        let name = self.name_of(Call::DoStep);
        self.trace(|| format!("{name}(currentCommunicationPoint={t}, communicationStepSize={h})"));
        // Adopt the master's time (within the tolerance), so that t = n*h masters work.
        self.core.time = t;
        let tolerance = self.tolerance();
        let early = self.early_return_allowed;
        let Logged { result, warned } = self.with_context(|core, ctx| {
            core.model.step_begin(t, h, ctx)?;
            core.engine
                .advance(&mut core.model, t, t_end, tolerance, early, ctx)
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
                if let Err(msg) = self.refresh().and_then(|()| self.check_outputs()) {
                    self.core.lifecycle = Lifecycle::StepFailed;
                    return self.fail(
                        Status::Discard,
                        format!("{name} from t = {t} with h = {h}: {msg}"),
                    );
                }
                if !adv.exhausted {
                    return Self::ok_or_warning(warned);
                }
                let why = format!(
                    "{name} from t = {t} with h = {h} stopped at t = {} after the most work one \
                     call may do ({} solver steps): the model needs very small steps here (stiff \
                     dynamics or extreme parameters); take shorter communication steps or check \
                     the parameters",
                    adv.time,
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
            Err(msg) => {
                self.core.lifecycle = Lifecycle::Error;
                self.fail(
                    Status::Error,
                    format!("{name} from t = {t} with h = {h} failed: {msg}"),
                )
            }
        }
    }

    /// Name of the variable or generated derivative `vr` (already checked).
    fn var_name(&self, vr: u32) -> String {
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

    /// Derivatives at the current time, states and inputs.
    fn current_derivatives(&mut self) -> Vec<f64> {
        let mut dx = vec![0.0; M::N_STATES];
        self.derivatives_into(&mut dx);
        dx
    }

    /// Derivatives at the current time, states and inputs into `dx` (`N_STATES` long), without
    /// allocating: Model Exchange hosts call this at every right-hand-side evaluation.
    fn derivatives_into(&mut self, dx: &mut [f64]) {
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
    fn rearm(&mut self) -> Result<(), String> {
        let t = self.core.time;
        let z = self.indicators()?;
        self.core.signs.resize(z.len(), 0);
        adopt(&mut self.core.signs, &z);
        self.core.next_event = self.core.model.next_time_event(t);
        Ok(())
    }

    /// Event indicators at the current time and states (an error if one is not finite).
    fn indicators(&mut self) -> Result<Vec<f64>, String> {
        let mut z = vec![0.0; M::N_EVENT_INDICATORS];
        self.evaluate_indicators(&mut z)?;
        Ok(z)
    }

    /// [`Instance::indicators`] into `z` (`N_EVENT_INDICATORS` long), without allocating: the
    /// host's root finder calls this at every evaluation.
    fn evaluate_indicators(&mut self, z: &mut [f64]) -> Result<(), String> {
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
    fn landed_on_zero(&mut self, x: &[f64], z: &[f64]) -> Vec<(usize, i8)> {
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
    fn require_len(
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
        self.outputs_dirty = true;
        Status::Ok
    }

    /// Brings the model up to date for reading its continuous part (initialization mode runs
    /// `initialize` first).
    fn prepare_read(&mut self, call: &str) -> Result<(), Status> {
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
    fn indicators_into(&mut self, call: &str, out: &mut [f64]) -> Status {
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

    /// Returns `(status, enter_event_mode, terminate_simulation)`. The model has no step
    /// events: its events are state and time events the host locates.
    pub fn completed_integrator_step(&mut self) -> (Status, bool, bool) {
        if let Err(s) = self.require(Call::CompletedIntegratorStep) {
            return (s, false, false);
        }
        (Status::Ok, false, false)
    }

    /// `dv_unknown = J dv_known` for unknowns among the state derivatives and the state
    /// variables, knowns among the states and the Real inputs, with the model's exact Jacobian.
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Status {
        let call = self.name_of(Call::GetDirectionalDerivative);
        let checked = self
            .require_derivatives(
                Call::GetDirectionalDerivative,
                "providesDirectionalDerivative",
            )
            .and_then(|()| {
                self.check_seed(call, ("knowns", knowns), ("unknowns", unknowns), seed, out)
            })
            .and_then(|()| self.jacobian_parts(call, unknowns, knowns, "directional derivatives"));
        let jac = match checked {
            Ok(j) => j,
            Err(s) => return s,
        };
        let n = M::N_STATES;
        for (o, row) in out.iter_mut().zip(&jac.rows) {
            *o = match *row {
                JacobianRow::Derivative(i) => jac
                    .cols
                    .iter()
                    .zip(seed)
                    .map(|(&c, &s)| {
                        if c < n {
                            jac.dfdx[(i, c)] * s
                        } else {
                            jac.dfdu[(i, c - n)] * s
                        }
                    })
                    .sum(),
                JacobianRow::State(i) => jac
                    .cols
                    .iter()
                    .zip(seed)
                    .filter(|(c, _)| **c == i)
                    .map(|(_, s)| *s)
                    .sum(),
            };
        }
        if let Err(s) = self.check_finite_result(call, "result", out) {
            return s;
        }
        self.trace(|| {
            format!(
                "{call}: {} unknowns, {} knowns",
                unknowns.len(),
                knowns.len()
            )
        });
        Status::Ok
    }

    /// A derivative or Jacobian product returned with OK must be finite (extreme states, inputs
    /// or seeds can overflow it); `what` names one element in the message.
    fn check_finite_result(&mut self, call: &str, what: &str, out: &[f64]) -> Result<(), Status> {
        match out.iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(i) => {
                let status = self.non_finite_status();
                Err(self.fail(
                    status,
                    format!(
                        "{call}: {what} {i} is not finite ({}) at t = {}: the states, inputs, parameters \
                         or seed are outside the range the model can compute with",
                        out[i], self.core.time
                    ),
                ))
            }
        }
    }

    /// The lifecycle and capability check of the derivative calls; `flag` names the
    /// capability attribute in the message.
    fn require_derivatives(&mut self, call: Call, flag: &str) -> Result<(), Status> {
        self.require(call)?;
        if !M::INFO.capabilities.provides_directional_derivative {
            let call = self.name_of(call);
            return Err(self.fail(
                Status::Error,
                format!("{call} is not supported: {flag} is false"),
            ));
        }
        Ok(())
    }

    /// The seed has one finite value per `seed_side` variable, the result one slot per
    /// `out_side` variable (knowns and unknowns, the other way round for the adjoint).
    fn check_seed(
        &mut self,
        call: &str,
        seed_side: (&str, &[u32]),
        out_side: (&str, &[u32]),
        seed: &[f64],
        out: &[f64],
    ) -> Result<(), Status> {
        let ((seed_name, seed_vrs), (out_name, out_vrs)) = (seed_side, out_side);
        if seed_vrs.len() != seed.len() || out_vrs.len() != out.len() {
            return Err(self.fail(
                Status::Error,
                format!(
                    "{call}: {} {seed_name} with {} seed values, {} {out_name} with {} result values",
                    seed_vrs.len(),
                    seed.len(),
                    out_vrs.len(),
                    out.len()
                ),
            ));
        }
        if let Some(i) = seed.iter().position(|v| !v.is_finite()) {
            return Err(self.fail(
                Status::Error,
                format!("{call}: seed value {i} is not finite ({})", seed[i]),
            ));
        }
        Ok(())
    }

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
        self.outputs_dirty = true;
        Status::Ok
    }

    /// The refusal of the FMU-state calls by an FMU without FMU states.
    fn no_fmu_states(&mut self, call: &str) -> Status {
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

    /// Rejects a call that this FMU does not provide, saying why (after its state rule).
    pub fn unsupported(&mut self, call: Call, why: &str) -> Status {
        if let Err(s) = self.require(call) {
            return s;
        }
        let message = format!("{} is not supported: {why}", self.name_of(call));
        self.fail(Status::Error, message)
    }

    /// FMI 3.0 `fmi3GetAdjointDerivative`: `out = J^T seed`, the transpose product with the
    /// Jacobian of [`Instance::directional_derivative`] (rows: the unknowns, columns: the
    /// knowns), so `out[j] = sum_i seed[i] J[i][j]`; `seed` has one value per unknown and `out`
    /// one per known.
    pub fn adjoint_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Status {
        let id = Call::GetAdjointDerivative;
        let call = self.name_of(id);
        let checked = self
            .require_derivatives(id, "providesAdjointDerivatives")
            .and_then(|()| {
                self.check_seed(call, ("unknowns", unknowns), ("knowns", knowns), seed, out)
            })
            .and_then(|()| self.jacobian_of(call, unknowns, knowns));
        let jac = match checked {
            Ok(j) => j,
            Err(s) => return s,
        };
        for (j, o) in out.iter_mut().enumerate() {
            *o = (0..unknowns.len()).map(|i| seed[i] * jac[(i, j)]).sum();
        }
        if let Err(s) = self.check_finite_result(call, "result", out) {
            return s;
        }
        self.trace(|| {
            format!(
                "{call}: {} unknowns, {} knowns",
                unknowns.len(),
                knowns.len()
            )
        });
        Status::Ok
    }

    /// The Jacobian `d unknowns / d knowns` (rows: unknowns, columns: knowns) for unknowns
    /// among the state derivatives and the states and knowns among the states and the Real
    /// inputs, from [`Model::jacobian`]: the same matrix [`Instance::directional_derivative`]
    /// multiplies with.
    fn jacobian_of(
        &mut self,
        call: &str,
        unknowns: &[u32],
        knowns: &[u32],
    ) -> Result<DMatrix<f64>, Status> {
        let parts = self.jacobian_parts(call, unknowns, knowns, "derivatives")?;
        let n = M::N_STATES;
        let mut jac = DMatrix::zeros(unknowns.len(), knowns.len());
        for (r, row) in parts.rows.iter().enumerate() {
            for (k, &c) in parts.cols.iter().enumerate() {
                jac[(r, k)] = match *row {
                    JacobianRow::Derivative(i) if c < n => parts.dfdx[(i, c)],
                    JacobianRow::Derivative(i) => parts.dfdu[(i, c - n)],
                    JacobianRow::State(i) => f64::from(u8::from(c == i)),
                };
            }
        }
        Ok(jac)
    }

    /// What a derivative call multiplies with: the rows and columns the unknowns and knowns
    /// select, and the model's full Jacobian at the current state. `provided` says in the
    /// message for a wrong unknown what the call provides.
    fn jacobian_parts(
        &mut self,
        call: &str,
        unknowns: &[u32],
        knowns: &[u32],
        provided: &str,
    ) -> Result<JacobianParts, Status> {
        let n = M::N_STATES;
        let describe = |this: &Self, vr: u32| {
            if (vr as usize) < this.layout.n_total() {
                this.var_name(vr)
            } else {
                format!("value reference {vr}")
            }
        };
        // Columns: 0..n states, n.. Real inputs.
        let mut cols = Vec::with_capacity(knowns.len());
        for &vr in knowns {
            match self
                .layout
                .state_of(vr)
                .or_else(|| self.layout.input_of(vr).map(|j| n + j))
            {
                Some(c) => cols.push(c),
                None => {
                    let what = describe(self, vr);
                    return Err(self.fail(
                        Status::Error,
                        format!(
                            "{call}: known {what} is neither a continuous state nor a Real input"
                        ),
                    ));
                }
            }
        }
        let mut rows = Vec::with_capacity(unknowns.len());
        for &vr in unknowns {
            match (self.layout.derivative_of(vr), self.layout.state_of(vr)) {
                (Some(i), _) => rows.push(JacobianRow::Derivative(i)),
                (None, Some(i)) => rows.push(JacobianRow::State(i)),
                (None, None) => {
                    let what = describe(self, vr);
                    return Err(self.fail(
                        Status::Error,
                        format!("{call}: unknown {what} is neither a state derivative nor a state; {provided} are provided for those"),
                    ));
                }
            }
        }
        self.prepare_read(call)?;
        let m = self.layout.real_inputs.len();
        let mut dfdx = DMatrix::zeros(n, n);
        let mut dfdu = DMatrix::zeros(n, m);
        let mut x = vec![0.0; n];
        self.core.model.states(&mut x);
        if !self
            .core
            .model
            .jacobian(self.core.time, &x, &mut dfdx, &mut dfdu)
        {
            return Err(self.fail(
                Status::Error,
                format!("{call}: the model provides no Jacobian here"),
            ));
        }
        Ok(JacobianParts {
            rows,
            cols,
            dfdx,
            dfdu,
        })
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
