//! One FMU instance: lifecycle (the FMI state machine), value-reference dispatch, time stepping.
//!
//! Independent of the FMI version and of C: the C-ABI layers convert pointers to slices and
//! statuses to their enums, and call these methods. Every rule about which call is allowed when,
//! which values are accepted and what a failure does to the instance lives here, once.
//!
//! A call rejected for its arguments (or for the lifecycle state) returns `Status::Error`, logs
//! why, and leaves the instance exactly as it was. Only a failing `do_step` or
//! `exit_initialization_mode` moves the instance to [`Lifecycle::Error`], from which `reset`,
//! `set_state` and freeing lead out.

use crate::description;
use crate::log::{Category, LogFilter, LogSink, Status};
use crate::model::{
    Access, BaseType, Causality, Context, LogLevel, Model, ModelResult, Var, Variability,
};
use crate::solve::Engine;
use serde::{Deserialize, Serialize};

/// Where an instance is in the FMI Co-Simulation state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Lifecycle {
    Instantiated,
    InitializationMode,
    /// "slaveInitialized" with the last step complete.
    StepComplete,
    Terminated,
    Error,
    Fatal,
}

impl Lifecycle {
    pub fn describe(self) -> &'static str {
        match self {
            Lifecycle::Instantiated => "instantiated",
            Lifecycle::InitializationMode => "initialization mode",
            Lifecycle::StepComplete => "initialized (stepping)",
            Lifecycle::Terminated => "terminated",
            Lifecycle::Error => "error",
            Lifecycle::Fatal => "fatal",
        }
    }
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
}

impl<M: Model> Core<M> {
    fn fresh() -> Self {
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
        }
    }
}

/// A scalar value read or written through the FMI get/set calls.
pub trait Scalar: Copy + std::fmt::Debug {
    const BASE: BaseType;
    const CALL: &'static str;
    /// Names of the FMI 2.0 get and set functions of this type.
    const GET: &'static str;
    const SET: &'static str;
    fn read<M>(access: &Access<M>, m: &mut M) -> Option<Self>;
    fn write<M>(access: &Access<M>, m: &mut M, v: Self);
    /// Checks a value for the variable before anything is written.
    fn check<M>(access: &Access<M>, name: &str, v: Self) -> Result<(), String>;
}

impl Scalar for f64 {
    const BASE: BaseType = BaseType::Real;
    const CALL: &'static str = "Real";
    const GET: &'static str = "fmi2GetReal";
    const SET: &'static str = "fmi2SetReal";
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
    const GET: &'static str = "fmi2GetInteger";
    const SET: &'static str = "fmi2SetInteger";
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
    const GET: &'static str = "fmi2GetBoolean";
    const SET: &'static str = "fmi2SetBoolean";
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
}

/// Relative tolerance on `currentCommunicationPoint` against the instance's own time.
pub const TIME_MATCH_TOLERANCE: f64 = 1e-9;

impl<M: Model> Instance<M> {
    /// Creates an instance; fails (with the reason) if the model's declarations are inconsistent.
    pub fn new(name: &str, logging_on: bool, sink: Box<dyn LogSink>) -> Result<Self, String> {
        let token = description::checked_token::<M>()?;
        Ok(Instance {
            name: name.to_owned(),
            core: Core::fresh(),
            vars: M::variables(),
            token,
            filter: LogFilter::new(logging_on),
            logging_on_at_instantiate: logging_on,
            sink,
            outputs_dirty: true,
        })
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
            let m = message();
            self.sink.emit(Status::Ok, Category::All, &m);
        }
    }

    /// Marks the instance as failed after a panic caught in a C-ABI layer.
    pub fn poisoned(&mut self, call: &str, what: &str) -> Status {
        self.core.lifecycle = Lifecycle::Error;
        self.fail(
            Status::Error,
            format!("{call}: internal error ({what}); the instance is in the error state, call fmi2Reset or fmi2FreeInstance"),
        )
    }

    fn require(&mut self, call: &str, allowed: &[Lifecycle]) -> Result<(), Status> {
        let now = self.core.lifecycle;
        if allowed.contains(&now) {
            return Ok(());
        }
        let names: Vec<&str> = allowed.iter().map(|l| l.describe()).collect();
        Err(self.fail(
            Status::Error,
            format!(
                "{call} is not allowed in state {}; allowed in: {}",
                now.describe(),
                names.join(", ")
            ),
        ))
    }

    /// Runs a model method with a context that logs through this instance's filter and sink.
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
        let mut parsed = Vec::with_capacity(categories.len());
        for name in categories {
            match Category::from_name(name) {
                Some(c) => parsed.push(c),
                None => {
                    let known: Vec<&str> = Category::ALL.iter().map(|c| c.name()).collect();
                    return self.fail(
                        Status::Error,
                        format!(
                            "fmi2SetDebugLogging: unknown log category \"{name}\"; known: {}",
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
        if let Err(s) = self.require("fmi2SetupExperiment", &[Lifecycle::Instantiated]) {
            return s;
        }
        if !start_time.is_finite() {
            return self.fail(
                Status::Error,
                format!("fmi2SetupExperiment: startTime {start_time} is not finite"),
            );
        }
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return self.fail(
                    Status::Error,
                    format!("fmi2SetupExperiment: tolerance {tol} must be finite and > 0"),
                );
            }
        }
        if let Some(stop) = stop_time {
            if !(stop.is_finite() && stop >= start_time) {
                return self.fail(
                    Status::Error,
                    format!(
                        "fmi2SetupExperiment: stopTime {stop} must be finite and >= startTime {start_time}"
                    ),
                );
            }
        }
        self.trace(|| {
            format!("fmi2SetupExperiment(tolerance={tolerance:?}, startTime={start_time}, stopTime={stop_time:?})")
        });
        self.core.tolerance = tolerance;
        self.core.start_time = start_time;
        self.core.time = start_time;
        self.core.stop_time = stop_time;
        Status::Ok
    }

    /// The relative tolerance the solvers use: the one from `fmi2SetupExperiment`, else the
    /// model's default experiment.
    pub fn tolerance(&self) -> f64 {
        self.core
            .tolerance
            .unwrap_or(M::INFO.default_experiment.tolerance)
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.require("fmi2EnterInitializationMode", &[Lifecycle::Instantiated]) {
            return s;
        }
        self.trace(|| "fmi2EnterInitializationMode".into());
        self.core.lifecycle = Lifecycle::InitializationMode;
        self.core.time = self.core.start_time;
        self.core.initialized = false;
        self.outputs_dirty = true;
        Status::Ok
    }

    /// Checks every parameter against its declared min/max and enumeration items.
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
        if let Err(s) = self.require(
            "fmi2ExitInitializationMode",
            &[Lifecycle::InitializationMode],
        ) {
            return s;
        }
        self.trace(|| "fmi2ExitInitializationMode".into());
        let checked = self
            .check_declared_ranges()
            .and_then(|()| self.core.model.validate());
        if let Err(msg) = checked {
            self.core.lifecycle = Lifecycle::Error;
            return self.fail(
                Status::Error,
                format!("fmi2ExitInitializationMode: invalid parameters: {msg}"),
            );
        }
        let Logged { result, warned } = self.with_context(|c, ctx| c.model.initialize(ctx));
        if let Err(msg) = result {
            self.core.lifecycle = Lifecycle::Error;
            return self.fail(
                Status::Error,
                format!("fmi2ExitInitializationMode: initialization failed: {msg}"),
            );
        }
        self.core.initialized = true;
        self.core.lifecycle = Lifecycle::StepComplete;
        self.outputs_dirty = true;
        Self::ok_or_warning(warned)
    }

    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.require("fmi2Terminate", &[Lifecycle::StepComplete]) {
            return s;
        }
        self.trace(|| "fmi2Terminate".into());
        self.core.lifecycle = Lifecycle::Terminated;
        Status::Ok
    }

    pub fn reset(&mut self) -> Status {
        if let Err(s) = self.require(
            "fmi2Reset",
            &[
                Lifecycle::Instantiated,
                Lifecycle::InitializationMode,
                Lifecycle::StepComplete,
                Lifecycle::Terminated,
                Lifecycle::Error,
            ],
        ) {
            return s;
        }
        self.trace(|| "fmi2Reset".into());
        self.core = Core::fresh();
        self.filter = LogFilter::new(self.logging_on_at_instantiate);
        self.outputs_dirty = true;
        Status::Ok
    }

    /// Brings outputs up to date before values are read.
    fn refresh(&mut self) -> Result<(), String> {
        if self.core.lifecycle == Lifecycle::InitializationMode && !self.core.initialized {
            // Values read during initialization follow from the parameters set so far.
            let Logged { result, .. } = self.with_context(|c, ctx| c.model.initialize(ctx));
            result?;
            self.core.initialized = true;
            self.outputs_dirty = true;
        }
        if self.outputs_dirty {
            let t = self.core.time;
            self.core.model.outputs(t);
            self.outputs_dirty = false;
        }
        Ok(())
    }

    /// Finds the variable of `vr` with base type `T`, or says why not.
    fn lookup<T: Scalar>(&self, call: &str, vr: u32) -> Result<usize, String> {
        let i = vr as usize;
        match self.vars.get(i) {
            None => Err(format!(
                "fmi2{call}{}: unknown value reference {vr} (the model has {} variables)",
                T::CALL,
                self.vars.len()
            )),
            Some(v) if v.access.base_type() != T::BASE => Err(format!(
                "fmi2{call}{}: value reference {vr} is {} of type {:?}, not {}",
                T::CALL,
                v.name,
                v.access.base_type(),
                T::CALL
            )),
            Some(_) => Ok(i),
        }
    }

    pub fn get<T: Scalar>(&mut self, vrs: &[u32], out: &mut [T]) -> Status {
        let call = T::GET;
        if let Err(s) = self.require(
            call,
            &[
                Lifecycle::InitializationMode,
                Lifecycle::StepComplete,
                Lifecycle::Terminated,
                Lifecycle::Error,
            ],
        ) {
            return s;
        }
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
        // Value references are positions in the declaration list: check them all first.
        for &vr in vrs {
            if let Err(msg) = self.lookup::<T>("Get", vr) {
                return self.fail(Status::Error, msg);
            }
        }
        if let Err(msg) = self.refresh() {
            return self.fail(
                Status::Error,
                format!("{call}: cannot compute values: {msg}"),
            );
        }
        for (o, &vr) in out.iter_mut().zip(vrs) {
            if let Some(v) = T::read(&self.vars[vr as usize].access, &mut self.core.model) {
                *o = v;
            }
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
                .map(|(&vr, v)| format!("{}={v:?}", self.vars[vr as usize].name))
                .collect();
            self.trace(|| format!("{call}({})", pairs.join(", ")));
        }
    }

    /// Whether `var` may be set now, or the reason it may not.
    fn settable(&self, call: &str, var: &Var<M>) -> Result<(), String> {
        use Lifecycle as L;
        let lc = self.core.lifecycle;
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
            (L::StepComplete, Causality::Input) => Ok(()),
            (L::StepComplete, Causality::Parameter) if var.variability == Variability::Tunable => {
                Ok(())
            }
            (L::StepComplete, _) => Err(format!(
                "{call}: parameter {} is fixed; it can only be set before fmi2ExitInitializationMode",
                var.name
            )),
            (other, _) => Err(format!(
                "{call} is not allowed in state {} (setting {})",
                other.describe(),
                var.name
            )),
        }
    }

    pub fn set<T: Scalar>(&mut self, vrs: &[u32], values: &[T]) -> Status {
        let call = T::SET;
        if let Err(s) = self.require(
            call,
            &[
                Lifecycle::Instantiated,
                Lifecycle::InitializationMode,
                Lifecycle::StepComplete,
            ],
        ) {
            return s;
        }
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
        // Check everything first, so that a rejected call changes nothing.
        for (&vr, &value) in vrs.iter().zip(values) {
            let checked = self.lookup::<T>("Set", vr).and_then(|i| {
                let var = &self.vars[i];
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
        if let Err(s) = self.require("fmi2DoStep", &[Lifecycle::StepComplete]) {
            return s;
        }
        if !t.is_finite() {
            return self.fail(
                Status::Error,
                format!("fmi2DoStep: currentCommunicationPoint {t} is not finite"),
            );
        }
        if !(h.is_finite() && h > 0.0) {
            return self.fail(
                Status::Error,
                format!("fmi2DoStep: communicationStepSize {h} must be finite and > 0"),
            );
        }
        let now = self.core.time;
        if (t - now).abs() > TIME_MATCH_TOLERANCE * now.abs().max(1.0) {
            return self.fail(
                Status::Error,
                format!(
                    "fmi2DoStep: currentCommunicationPoint {t} differs from the FMU's time {now} (by {:e} s; at most {:e} s allowed)",
                    t - now,
                    TIME_MATCH_TOLERANCE * now.abs().max(1.0)
                ),
            );
        }
        let t_end = t + h;
        if let Some(stop) = self.core.stop_time {
            if t_end > stop + TIME_MATCH_TOLERANCE * stop.abs().max(1.0) {
                return self.fail(
                    Status::Error,
                    format!("fmi2DoStep: step to {t_end} goes beyond the stopTime {stop} given in fmi2SetupExperiment"),
                );
            }
        }
        self.trace(|| {
            format!("fmi2DoStep(currentCommunicationPoint={t}, communicationStepSize={h})")
        });
        // Adopt the master's time (within the tolerance), so that t = n*h masters work.
        self.core.time = t;
        let tolerance = self.tolerance();
        let Logged { result, warned } = self.with_context(|core, ctx| {
            core.model.step_begin(t, h, ctx)?;
            core.engine
                .advance(&mut core.model, t, t_end, tolerance, false, ctx)
        });
        self.outputs_dirty = true;
        match result {
            Ok(_) => {
                self.core.time = t_end;
                Self::ok_or_warning(warned)
            }
            Err(msg) => {
                self.core.lifecycle = Lifecycle::Error;
                self.fail(
                    Status::Error,
                    format!("fmi2DoStep from t = {t} with h = {h} failed: {msg}"),
                )
            }
        }
    }

    /// A copy of everything an FMU state holds.
    pub fn get_state(&mut self) -> Result<Core<M>, Status> {
        self.require(
            "fmi2GetFMUstate",
            &[
                Lifecycle::Instantiated,
                Lifecycle::InitializationMode,
                Lifecycle::StepComplete,
                Lifecycle::Terminated,
                Lifecycle::Error,
            ],
        )?;
        if !M::INFO.capabilities.can_get_and_set_fmu_state {
            return Err(self.fail(Status::Error, "fmi2GetFMUstate: this FMU does not support FMU states (canGetAndSetFMUstate=false)"));
        }
        let t = self.core.time;
        self.trace(|| format!("fmi2GetFMUstate at t = {t}"));
        Ok(self.core.clone())
    }

    /// Restores a state taken with [`Instance::get_state`] (also leaves the error state).
    pub fn set_state(&mut self, state: &Core<M>) -> Status {
        if let Err(s) = self.require(
            "fmi2SetFMUstate",
            &[
                Lifecycle::Instantiated,
                Lifecycle::InitializationMode,
                Lifecycle::StepComplete,
                Lifecycle::Terminated,
                Lifecycle::Error,
            ],
        ) {
            return s;
        }
        if !M::INFO.capabilities.can_get_and_set_fmu_state {
            return self.fail(Status::Error, "fmi2SetFMUstate: this FMU does not support FMU states (canGetAndSetFMUstate=false)");
        }
        self.trace(|| format!("fmi2SetFMUstate to t = {}", state.time));
        self.core = state.clone();
        self.outputs_dirty = true;
        Status::Ok
    }

    /// Checks that serialization is allowed now (capability and lifecycle).
    pub fn require_serialization(&mut self, call: &str) -> Result<(), Status> {
        self.require(
            call,
            &[
                Lifecycle::Instantiated,
                Lifecycle::InitializationMode,
                Lifecycle::StepComplete,
                Lifecycle::Terminated,
                Lifecycle::Error,
            ],
        )?;
        if !M::INFO.capabilities.can_serialize_fmu_state {
            return Err(self.fail(
                Status::Error,
                format!("{call}: this FMU does not support serialized FMU states (canSerializeFMUstate=false)"),
            ));
        }
        Ok(())
    }

    /// Rejects a call that this FMU does not provide, saying why.
    pub fn unsupported(&mut self, call: &str, why: &str) -> Status {
        self.fail(Status::Error, format!("{call} is not supported: {why}"))
    }
}
