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
//!
//! One type, its methods by concern: [`call`](Call) (the calls and their allowed states),
//! `lifecycle`, `values` (get and set), `access` (what a value type's calls may name, FMI 3.0's
//! added variables), `cosim`, `model_exchange`, `derivatives`, `state` (FMU states) and
//! `report` (logging and call names).

mod access;
mod call;
mod cosim;
mod derivatives;
mod lifecycle;
mod model_exchange;
mod report;
mod state;
mod values;

pub use call::{Api, Call, ClockTiming, States, StatusKind, ValueType};
pub use values::Scalar;

use crate::description::{self, Fmi3Vars};
use crate::layout::Layout;
use crate::log::{Category, LogFilter, LogSink, Status};
use crate::model::{Access, Context, LogLevel, Model, ModelResult, Var};
use crate::solve::Engine;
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
        let layout = Layout::new(&vars)?;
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
        let mut ctx = Context::new(&mut emit).with_levels(
            filter.enabled(Category::Events),
            filter.enabled(Category::All),
        );
        let result = f(&mut self.core, &mut ctx);
        Logged { result, warned }
    }

    fn ok_or_warning(warned: bool) -> Status {
        if warned { Status::Warning } else { Status::Ok }
    }

    /// The relative tolerance the solvers use: the one from `fmi2SetupExperiment`, else the
    /// model's default experiment.
    pub fn tolerance(&self) -> f64 {
        self.core
            .tolerance
            .unwrap_or(M::INFO.default_experiment.tolerance)
    }
}
