//! The authoring API: what a model implements and how it declares its variables.
//!
//! A model is a plain Rust type (`Default` gives the start values) plus one declaration of its
//! variables ([`Model::variables`]). Everything the FMI layers need — modelDescription.xml, value
//! reference dispatch, the instantiation token — is derived from that declaration, so the three
//! cannot drift apart. Value references are positions in the declaration list.
//!
//! The continuous part is exposed as states, derivatives (or the affine system of the current
//! mode, for exact propagation) and event indicators, so that Co-Simulation, Model Exchange and
//! FMI 3.0 layers can all drive the same model.

use nalgebra::{DMatrix, DVector};
use serde::{Serialize, de::DeserializeOwned};
use std::fmt;

/// FMI causality, variability and `initial` of a variable, as the importer knows them too.
/// The exporter's declarations use the FMI 2.0 subset (no structural parameters, no
/// independent variable: the description check refuses them).
pub use fmi_common::{Causality, Initial, Variability};

/// An enumeration type, listed once in TypeDefinitions and referenced by its variables.
#[derive(Debug)]
pub struct EnumType {
    /// Type name as it appears in `declaredType`.
    pub name: &'static str,
    pub description: &'static str,
    /// `(name, value, description)` of each item.
    pub items: &'static [(&'static str, i32, &'static str)],
}

impl EnumType {
    /// Whether `v` is the value of one of the items.
    pub fn contains(&self, v: i32) -> bool {
        self.items.iter().any(|&(_, value, _)| value == v)
    }
}

/// How the framework reads and writes a declared variable inside the model value.
///
/// A non-capturing closure `|m: &mut MyModel| &mut m.field` coerces to these function pointers.
pub enum Access<M> {
    Real(fn(&mut M) -> &mut f64),
    Integer(fn(&mut M) -> &mut i32),
    Boolean(fn(&mut M) -> &mut bool),
    Enumeration(fn(&mut M) -> &mut i32, &'static EnumType),
}

impl<M> Clone for Access<M> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<M> Copy for Access<M> {}

/// The FMI base type a variable is read and written with (enumerations use the Integer calls).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
}

impl<M> Access<M> {
    pub fn base_type(&self) -> BaseType {
        match self {
            Access::Real(_) => BaseType::Real,
            Access::Integer(_) | Access::Enumeration(..) => BaseType::Integer,
            Access::Boolean(_) => BaseType::Boolean,
        }
    }
}

/// Field types a variable can be declared on.
pub trait VarType: Sized {
    fn access<M>(f: fn(&mut M) -> &mut Self) -> Access<M>;
}
impl VarType for f64 {
    fn access<M>(f: fn(&mut M) -> &mut Self) -> Access<M> {
        Access::Real(f)
    }
}
impl VarType for i32 {
    fn access<M>(f: fn(&mut M) -> &mut Self) -> Access<M> {
        Access::Integer(f)
    }
}
impl VarType for bool {
    fn access<M>(f: fn(&mut M) -> &mut Self) -> Access<M> {
        Access::Boolean(f)
    }
}

/// One declared variable. Built with the constructors below and the chained modifiers.
pub struct Var<M> {
    pub name: &'static str,
    pub description: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub access: Access<M>,
    /// Unit symbol from [`crate::units`], e.g. `"N/m"`.
    pub unit: Option<&'static str>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub nominal: Option<f64>,
    /// For outputs: names of the inputs it depends on directly (feed-through). `None` means
    /// "not declared" (the XML then omits `dependencies`, i.e. depends on everything).
    pub depends_on: Option<&'static [&'static str]>,
    /// For continuous Real outputs and locals: the index of the continuous state this variable
    /// shows (its position in [`Model::states`]); see [`Var::state`].
    pub state: Option<usize>,
}

impl<M> Clone for Var<M> {
    fn clone(&self) -> Self {
        Var {
            access: self.access,
            ..*self
        }
    }
}

impl<M> Var<M> {
    fn new<T: VarType>(
        name: &'static str,
        description: &'static str,
        causality: Causality,
        variability: Variability,
        initial: Option<Initial>,
        f: fn(&mut M) -> &mut T,
    ) -> Self {
        Var {
            name,
            description,
            causality,
            variability,
            initial,
            access: T::access(f),
            unit: None,
            min: None,
            max: None,
            nominal: None,
            depends_on: None,
            state: None,
        }
    }

    /// A fixed parameter (set before initialization; start value from `M::default()`).
    pub fn parameter<T: VarType>(
        name: &'static str,
        description: &'static str,
        f: fn(&mut M) -> &mut T,
    ) -> Self {
        Self::new(
            name,
            description,
            Causality::Parameter,
            Variability::Fixed,
            Some(Initial::Exact),
            f,
        )
    }

    /// A parameter computed by the model from other parameters at initialization.
    pub fn calculated_parameter<T: VarType>(
        name: &'static str,
        description: &'static str,
        f: fn(&mut M) -> &mut T,
    ) -> Self {
        Self::new(
            name,
            description,
            Causality::CalculatedParameter,
            Variability::Fixed,
            Some(Initial::Calculated),
            f,
        )
    }

    /// An input (start value from `M::default()`); Real inputs are continuous, others discrete.
    pub fn input<T: VarType>(
        name: &'static str,
        description: &'static str,
        f: fn(&mut M) -> &mut T,
    ) -> Self {
        let mut v = Self::new(
            name,
            description,
            Causality::Input,
            Variability::Continuous,
            None,
            f,
        );
        if v.access.base_type() != BaseType::Real {
            v.variability = Variability::Discrete;
        }
        v
    }

    /// An output computed by the model (`initial="calculated"`); Real outputs are continuous.
    pub fn output<T: VarType>(
        name: &'static str,
        description: &'static str,
        f: fn(&mut M) -> &mut T,
    ) -> Self {
        let mut v = Self::new(
            name,
            description,
            Causality::Output,
            Variability::Continuous,
            Some(Initial::Calculated),
            f,
        );
        if v.access.base_type() != BaseType::Real {
            v.variability = Variability::Discrete;
        }
        v
    }

    /// A local variable visible to the importer (read-only).
    pub fn local<T: VarType>(
        name: &'static str,
        description: &'static str,
        f: fn(&mut M) -> &mut T,
    ) -> Self {
        let mut v = Self::new(
            name,
            description,
            Causality::Local,
            Variability::Continuous,
            Some(Initial::Calculated),
            f,
        );
        if v.access.base_type() != BaseType::Real {
            v.variability = Variability::Discrete;
        }
        v
    }

    pub fn unit(mut self, unit: &'static str) -> Self {
        self.unit = Some(unit);
        self
    }
    pub fn min(mut self, min: f64) -> Self {
        self.min = Some(min);
        self
    }
    pub fn max(mut self, max: f64) -> Self {
        self.max = Some(max);
        self
    }
    pub fn nominal(mut self, nominal: f64) -> Self {
        self.nominal = Some(nominal);
        self
    }
    /// Outputs only: the inputs this output depends on directly (`&[]` for none).
    pub fn depends_on(mut self, inputs: &'static [&'static str]) -> Self {
        self.depends_on = Some(inputs);
        self
    }
    /// Continuous Real outputs and locals only: this variable shows continuous state `index`
    /// (`x[index]` of [`Model::states`]), and `outputs` keeps it equal to that state. Model
    /// Exchange lists it as state `index`, with a generated `der(<name>)` variable as its
    /// derivative; the indices of a model's states are `0..N_STATES`, each declared once.
    pub fn state(mut self, index: usize) -> Self {
        self.state = Some(index);
        self
    }
    /// Turns an Integer variable into one of the enumeration `ty`.
    pub fn enumeration(mut self, ty: &'static EnumType) -> Self {
        if let Access::Integer(f) = self.access {
            self.access = Access::Enumeration(f, ty);
        }
        self
    }
    /// Parameters only: may be changed between steps (`variability="tunable"`).
    pub fn tunable(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }
}

/// `DefaultExperiment` of the model description.
#[derive(Debug, Clone, Copy)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub tolerance: f64,
    pub step_size: f64,
}

impl DefaultExperiment {
    /// `startTime`, `stopTime`, `tolerance` and `stepSize`, in the order the standard lists them.
    pub const fn new(start_time: f64, stop_time: f64, tolerance: f64, step_size: f64) -> Self {
        DefaultExperiment {
            start_time,
            stop_time,
            tolerance,
            step_size,
        }
    }
}

/// Capability flags written to the description and honoured by the FMI layers.
#[derive(Debug, Clone, Copy)]
pub struct Capabilities {
    pub can_handle_variable_communication_step_size: bool,
    pub can_interpolate_inputs: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
    /// FMI 3.0 `fixedInternalStepSize` of the Co-Simulation interface: the step the FMU takes
    /// internally (a sampled model's default period), written only when set. FMI 2.0 has no
    /// such attribute.
    pub fixed_internal_step_size: Option<f64>,
}

impl Capabilities {
    pub const DEFAULT: Capabilities = Capabilities {
        can_handle_variable_communication_step_size: true,
        can_interpolate_inputs: false,
        can_get_and_set_fmu_state: true,
        can_serialize_fmu_state: true,
        provides_directional_derivative: false,
        fixed_internal_step_size: None,
    };

    /// These capabilities with `providesDirectionalDerivative` (the model implements
    /// [`Model::jacobian`]).
    pub const fn with_directional_derivative(self) -> Self {
        Capabilities {
            provides_directional_derivative: true,
            ..self
        }
    }
}

impl Default for Capabilities {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Model-level metadata of the description.
#[derive(Debug, Clone, Copy)]
pub struct ModelInfo {
    /// modelName, modelIdentifier and the cdylib's name.
    pub name: &'static str,
    pub description: &'static str,
    pub author: &'static str,
    pub version: &'static str,
    pub default_experiment: DefaultExperiment,
    pub capabilities: Capabilities,
}

/// Severity of a model's log message; the FMI layer maps it to a category and status.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogLevel {
    /// An event (phase change, switch): category `logEvents`.
    Event,
    /// Something the user should know: category `logStatusWarning`.
    Warning,
    /// Details useful when debugging: category `logAll`.
    Debug,
}

/// Receives a model's log messages.
pub type LogFn<'a> = dyn FnMut(LogLevel, &str) + 'a;

/// What a model sees of its host while it handles events or initializes: a place to log.
pub struct Context<'a> {
    sink: Option<&'a mut LogFn<'a>>,
    /// Whether the host wants event and debug messages: when not, they are not even formatted
    /// (a whole throw logs a handful of events, and formatting them cost more than locating them).
    events: bool,
    debug: bool,
    /// Raised by [`Context::system_changed`].
    system_changed: bool,
}

impl<'a> Context<'a> {
    /// A context that forwards messages to `sink`.
    pub fn new(sink: &'a mut LogFn<'a>) -> Self {
        Context {
            sink: Some(sink),
            events: true,
            debug: true,
            system_changed: false,
        }
    }
    /// Forwards event and debug messages only where `events` / `debug` say so; warnings always
    /// reach the sink (they make the call's status a Warning even when not shown).
    pub fn with_levels(mut self, events: bool, debug: bool) -> Self {
        self.events = events;
        self.debug = debug;
        self
    }
    /// A context that drops every message (tests, closed-form checks).
    pub fn discard() -> Context<'static> {
        Context {
            sink: None,
            events: false,
            debug: false,
            system_changed: false,
        }
    }
    /// Passes `msg` to the sink; pass `format_args!(...)` so that a message nobody reads is
    /// never formatted.
    pub fn log(&mut self, level: LogLevel, msg: impl fmt::Display) {
        let wanted = match level {
            LogLevel::Event => self.events,
            LogLevel::Debug => self.debug,
            LogLevel::Warning => true,
        };
        if !wanted {
            return;
        }
        if let Some(sink) = self.sink.as_mut() {
            sink(level, &msg.to_string());
        }
    }
    pub fn event(&mut self, msg: impl fmt::Display) {
        self.log(LogLevel::Event, msg)
    }
    pub fn warning(&mut self, msg: impl fmt::Display) {
        self.log(LogLevel::Warning, msg)
    }
    pub fn debug(&mut self, msg: impl fmt::Display) {
        self.log(LogLevel::Debug, msg)
    }
    /// Says that [`Model::step_begin`] changed what [`Model::linear`] returns (a model with
    /// [`Model::STEADY_SYSTEM`] whose step start may switch its mode).
    pub fn system_changed(&mut self) {
        self.system_changed = true;
    }
    /// Whether [`Context::system_changed`] was called since the last time this was asked.
    pub(crate) fn take_system_changed(&mut self) -> bool {
        std::mem::take(&mut self.system_changed)
    }
}

/// A model's error: the message is logged by the FMI layer together with a non-OK status.
pub type ModelResult<T = ()> = Result<T, String>;

/// What a model implements. Physics only: no pointers, no FMI status codes.
///
/// The framework calls, in order: `variables` (once per instance), setters for parameters and
/// inputs, `validate` and `initialize` at the end of initialization, then repeatedly `step_begin`,
/// the continuous part (`linear` or `derivatives`, `event_indicators`, `event`, `time_event`)
/// while it advances time, and `outputs` before values are read.
///
/// `Serialize + DeserializeOwned` give the FMU state (`fmi2GetFMUstate`/serialization): every
/// field that influences the future must be serialized.
pub trait Model: Default + Clone + Send + Serialize + DeserializeOwned + 'static {
    const INFO: ModelInfo;
    /// Number of continuous states: as many variables are declared with [`Var::state`] (the
    /// declaration check compares the two); a constant, so the solver sizes its work at compile
    /// time.
    const N_STATES: usize;
    /// Number of event indicators (state events).
    const N_EVENT_INDICATORS: usize = 0;

    /// The variable declarations; value reference = position in this list.
    fn variables() -> Vec<Var<Self>>;

    /// Checks the parameters' physical domain (beyond the declared min/max, which the framework
    /// checks itself). The message names the parameter and its value.
    fn validate(&self) -> ModelResult {
        Ok(())
    }

    /// Computes the initial states (and calculated parameters) from parameters and start values.
    /// Must be idempotent: it may be called again when values are read during initialization.
    fn initialize(&mut self, ctx: &mut Context) -> ModelResult;

    /// Copies the continuous states into `x` (`x.len() == N_STATES`).
    fn states(&self, x: &mut [f64]);
    /// Takes the continuous states from `x`.
    fn set_states(&mut self, x: &[f64]);

    /// Time derivatives of the states at `(t, x)` with the current inputs and mode.
    fn derivatives(&self, t: f64, x: &[f64], dx: &mut [f64]);

    /// Whether what [`Model::linear`] returns changes only with the values the FMI calls set,
    /// with `initialize`, `event` and `time_event`, and in a `step_begin` that says so with
    /// [`Context::system_changed`], never with the time, the states or `outputs`. The engine
    /// then keeps `A` and `b` between steps instead of asking for them at every step (and a
    /// step with nothing to locate is one matrix product). False: asked at every segment.
    const STEADY_SYSTEM: bool = false;

    /// Whether the event indicators depend only on the states and on values that change as
    /// [`Model::STEADY_SYSTEM`] says (a `step_begin` that changes any value the indicators read
    /// says so with [`Context::system_changed`]), never on the time. The engine then takes the
    /// indicators a step ended with as those the next step starts from, when the states there
    /// have the same bits. False: evaluated at the start of every step.
    const STEADY_INDICATORS: bool = false;

    /// If the current mode is affine with the current inputs, `x' = A x + b`, fills `a`
    /// (N_STATES x N_STATES, zeroed by the caller) and `b` and returns true: the framework then
    /// propagates exactly with the matrix exponential. Returns false for nonlinear dynamics.
    fn linear(&self, a: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
        let _ = (a, b);
        false
    }

    /// The exact Jacobian of [`Model::derivatives`] at `(t, x)` with the current inputs and mode:
    /// `dfdx` (N_STATES x N_STATES) with respect to the states and `dfdu` (N_STATES x number of
    /// Real inputs, in declaration order) with respect to the Real inputs. Both are zeroed by the
    /// caller. Returns false when the model does not provide it (then
    /// `providesDirectionalDerivative` must be false).
    fn jacobian(
        &self,
        t: f64,
        x: &[f64],
        dfdx: &mut DMatrix<f64>,
        dfdu: &mut DMatrix<f64>,
    ) -> bool {
        let _ = (t, x, dfdx, dfdu);
        false
    }

    /// Event indicators at `(t, x)`: an event happens where one changes sign.
    fn event_indicators(&self, t: f64, x: &[f64], z: &mut [f64]) {
        let _ = (t, x, z);
    }

    /// Handles a state event at time `t` (the states are already those at the event);
    /// `crossed[i]` tells which indicators changed sign. The model may switch its mode or reset
    /// its states; a crossing that needs no action (a touch) is simply ignored.
    fn event(&mut self, t: f64, crossed: &[bool], ctx: &mut Context) -> ModelResult {
        let _ = (t, crossed, ctx);
        Ok(())
    }

    /// The next time event strictly after `t`, if any.
    fn next_time_event(&self, t: f64) -> Option<f64> {
        let _ = t;
        None
    }

    /// Handles the time event at `t` announced by `next_time_event`.
    fn time_event(&mut self, t: f64, ctx: &mut Context) -> ModelResult {
        let _ = (t, ctx);
        Ok(())
    }

    /// Called at the start of each communication step `[t, t + h]` (sampled controllers check
    /// their period and take their samples here).
    fn step_begin(&mut self, t: f64, h: f64, ctx: &mut Context) -> ModelResult {
        let _ = (t, h, ctx);
        Ok(())
    }

    /// Computes the outputs (and locals) at time `t` from the states, inputs and parameters.
    fn outputs(&mut self, t: f64);

    /// Whether every Real output is finite (after `outputs`), for a model that tells faster than
    /// the framework reading each output through its accessor after every step; `None`: the
    /// framework reads them. `Some` must cover every Real output
    /// ([`crate::testing::check_outputs_finite`] checks that).
    fn outputs_finite(&self) -> Option<bool> {
        None
    }
}
