//! The FMI calls an instance serves, each with the lifecycle states it is allowed in and its
//! name in either version of the standard.
//!
//! The allowed states are one table ([`Call::allowed`]), written from the state tables of the
//! standards (FMI 2.0 sections 3.2.3 and 4.2.4, FMI 3.0 sections 3.2 and 4.2) in the manner of
//! the Reference FMUs' per-call masks. The instance checks a call against it before anything
//! else, so a call in a wrong state is refused even when it has nothing to do.

use super::{Instance, Interface, Lifecycle};
use crate::log::Status;
use crate::model::Model;

/// The FMI version whose C ABI drives the instance: only the call names in messages differ.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Api {
    Fmi2,
    Fmi3,
}

impl Api {
    /// The name of the FMU-state argument and attributes (`FMUstate` in FMI 2.0, `FMUState`
    /// in FMI 3.0).
    pub const fn fmu_state(self) -> &'static str {
        match self {
            Api::Fmi2 => "FMUstate",
            Api::Fmi3 => "FMUState",
        }
    }

    /// The names of the value-reference and value arguments of the get and set calls.
    pub const fn value_args(self) -> (&'static str, &'static str) {
        match self {
            Api::Fmi2 => ("vr", "value"),
            Api::Fmi3 => ("valueReferences", "values"),
        }
    }

    /// The name of the instantiate argument that carries the description's token.
    pub const fn token_arg(self) -> &'static str {
        match self {
            Api::Fmi2 => "fmuGUID",
            Api::Fmi3 => "instantiationToken",
        }
    }
}

/// A set of lifecycle states, one bit per state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct States(u16);

impl States {
    /// The set of `states`.
    pub const fn of(states: &[Lifecycle]) -> States {
        let mut bits = 0;
        let mut i = 0;
        while i < states.len() {
            bits |= 1 << states[i] as u16;
            i += 1;
        }
        States(bits)
    }

    #[inline]
    pub const fn contains(self, state: Lifecycle) -> bool {
        self.0 & (1 << state as u16) != 0
    }

    /// The states of the set, in the order of [`Lifecycle::ALL`].
    pub fn iter(self) -> impl Iterator<Item = Lifecycle> {
        Lifecycle::ALL
            .into_iter()
            .filter(move |&l| self.contains(l))
    }
}

use Lifecycle::{
    ContinuousTimeMode as CONT, Error as ERROR, EventMode as EVENT, Fatal as FATAL,
    InitializationMode as INIT, Instantiated as INST, StepComplete as STEP, StepFailed as FAILED,
    Terminated as TERM,
};

/// Every state: calls without a state rule of their own.
const ANY: States = States::of(&[INST, INIT, STEP, FAILED, EVENT, CONT, TERM, ERROR, FATAL]);
/// Every state but the fatal one: reset and the FMU-state calls.
const NOT_FATAL: States = States::of(&[INST, INIT, STEP, FAILED, EVENT, CONT, TERM, ERROR]);
/// Reading values (and derivatives computed from them): from Initialization Mode on.
const GET: States = States::of(&[INIT, STEP, FAILED, EVENT, CONT, TERM, ERROR]);
/// Setting Real values (`fmi2SetReal`, `fmi3SetFloat64`).
const SET_REAL: States = States::of(&[INST, INIT, STEP, EVENT, CONT]);
/// Setting values that cannot be continuous-time: not in Continuous-Time Mode.
const SET_DISCRETE: States = States::of(&[INST, INIT, STEP, EVENT]);
/// The Co-Simulation status queries (this FMU's steps are never in progress).
const STATUS: States = States::of(&[STEP, FAILED, TERM]);
/// Reading the continuous part of a Model Exchange instance.
const READ_CONTINUOUS: States = States::of(&[INIT, EVENT, CONT, TERM, ERROR]);
/// `fmi2Terminate` / `fmi3Terminate`.
const RUNNING: States = States::of(&[STEP, FAILED, EVENT, CONT]);

/// The value types of the get and set calls.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ValueType {
    Float32,
    /// FMI 2.0 Real.
    Float64,
    Int8,
    UInt8,
    Int16,
    UInt16,
    /// FMI 2.0 Integer.
    Int32,
    UInt32,
    Int64,
    UInt64,
    Boolean,
    String,
    Binary,
    Clock,
}

impl ValueType {
    /// Whether variables of this type can be continuous-time (set in Continuous-Time Mode).
    const fn continuous(self) -> bool {
        matches!(self, ValueType::Float32 | ValueType::Float64)
    }
}

/// The timing of clocks (FMI 3.0 `fmi3GetIntervalDecimal`, ...).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClockTiming {
    IntervalDecimal,
    IntervalFraction,
    ShiftDecimal,
    ShiftFraction,
}

/// What an FMI 2.0 status query asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StatusKind {
    Status,
    Real,
    Integer,
    Boolean,
    String,
}

/// An FMI call, version-neutral: one variant per function of either standard that the
/// instance serves (FMI 2.0 `fmi2SetupExperiment` is the experiment part of FMI 3.0
/// `fmi3EnterInitializationMode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
    /// FMI 2.0 `fmi2Instantiate` (either interface), FMI 3.0 `fmi3InstantiateModelExchange`
    /// and `fmi3InstantiateCoSimulation`: named in messages, never checked against a state.
    Instantiate(Interface),
    /// FMI 3.0 only: this FMU refuses it.
    InstantiateScheduledExecution,
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    Get(ValueType),
    Set(ValueType),
    GetTiming(ClockTiming),
    SetTiming(ClockTiming),
    GetNumberOfVariableDependencies,
    GetVariableDependencies,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedFmuStateSize,
    SerializeFmuState,
    DeserializeFmuState,
    GetDirectionalDerivative,
    GetAdjointDerivative,
    EnterConfigurationMode,
    ExitConfigurationMode,
    EvaluateDiscreteStates,
    EnterEventMode,
    /// FMI 2.0 `fmi2NewDiscreteStates`, FMI 3.0 `fmi3UpdateDiscreteStates`.
    UpdateDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    /// FMI 2.0 `fmi2GetDerivatives`, FMI 3.0 `fmi3GetContinuousStateDerivatives`.
    GetDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominals,
    GetNumberOfEventIndicators,
    GetNumberOfContinuousStates,
    SetInputDerivatives,
    GetOutputDerivatives,
    EnterStepMode,
    DoStep,
    CancelStep,
    GetStatus(StatusKind),
    ActivateModelPartition,
}

impl Call {
    /// The lifecycle states the call is allowed in, for an instance of `interface` driven
    /// through `api`: the one table of the state rules.
    pub const fn allowed(self, interface: Interface, api: Api) -> States {
        use Call::*;
        match self {
            SetupExperiment | EnterInitializationMode => States::of(&[INST]),
            ExitInitializationMode => States::of(&[INIT]),
            Terminate => RUNNING,
            Reset => NOT_FATAL,
            Get(_) | GetTiming(_) => GET,
            Set(t) if t.continuous() => SET_REAL,
            Set(_) | SetTiming(_) => SET_DISCRETE,
            GetFmuState | SetFmuState => NOT_FATAL,
            SerializedFmuStateSize | SerializeFmuState | DeserializeFmuState => NOT_FATAL,
            GetDirectionalDerivative | GetAdjointDerivative => GET,
            // FMI 2.0's table leaves a call in Event Mode open; FMI 3.0's Event Mode does not
            // list it.
            EnterEventMode => match (interface, api) {
                (Interface::ModelExchange, Api::Fmi2) => States::of(&[EVENT, CONT]),
                (Interface::ModelExchange, Api::Fmi3) => States::of(&[CONT]),
                (Interface::CoSimulation, _) => States::of(&[STEP]),
            },
            UpdateDiscreteStates | EnterContinuousTimeMode | EnterStepMode => States::of(&[EVENT]),
            CompletedIntegratorStep => States::of(&[CONT]),
            SetTime => States::of(&[EVENT, CONT]),
            // Continuous-Time Mode only: Event Mode changes states through the model's event
            // handling.
            SetContinuousStates => States::of(&[CONT]),
            GetDerivatives | GetEventIndicators | GetContinuousStates => READ_CONTINUOUS,
            // FMI 2.0's table allows it once instantiated but not in Initialization Mode;
            // FMI 3.0's from Initialization Mode on.
            GetNominals => match api {
                Api::Fmi2 => States::of(&[INST, EVENT, CONT, TERM, ERROR]),
                Api::Fmi3 => READ_CONTINUOUS,
            },
            DoStep => States::of(&[STEP]),
            GetStatus(_) => STATUS,
            Instantiate(_) | InstantiateScheduledExecution => ANY,
            SetDebugLogging | FreeInstance | FreeFmuState => ANY,
            GetNumberOfVariableDependencies | GetVariableDependencies => ANY,
            GetNumberOfEventIndicators | GetNumberOfContinuousStates => ANY,
            // Not provided: refused in every state, saying why.
            EnterConfigurationMode | ExitConfigurationMode | EvaluateDiscreteStates => ANY,
            SetInputDerivatives | GetOutputDerivatives | CancelStep | ActivateModelPartition => ANY,
        }
    }

    /// Whether the call belongs to Model Exchange only (refused by Co-Simulation instances
    /// before the state is looked at).
    pub const fn model_exchange_only(self) -> bool {
        use Call::*;
        matches!(
            self,
            SetTime
                | SetContinuousStates
                | GetContinuousStates
                | GetDerivatives
                | GetEventIndicators
                | GetNominals
                | EnterContinuousTimeMode
                | CompletedIntegratorStep
        )
    }

    /// The call as `api` has it: FMI 3.0 sets up the experiment in
    /// `fmi3EnterInitializationMode`.
    pub const fn in_version(self, api: Api) -> Call {
        match (self, api) {
            (Call::SetupExperiment, Api::Fmi3) => Call::EnterInitializationMode,
            (call, _) => call,
        }
    }

    /// The call's function name in `api` (a call only one version has keeps its name).
    pub const fn name(self, api: Api) -> &'static str {
        match api {
            Api::Fmi2 => self.fmi2_name(),
            Api::Fmi3 => self.fmi3_name(),
        }
    }

    const fn fmi2_name(self) -> &'static str {
        use Call::*;
        match self {
            Instantiate(_) => "fmi2Instantiate",
            SetDebugLogging => "fmi2SetDebugLogging",
            FreeInstance => "fmi2FreeInstance",
            SetupExperiment => "fmi2SetupExperiment",
            EnterInitializationMode => "fmi2EnterInitializationMode",
            ExitInitializationMode => "fmi2ExitInitializationMode",
            Terminate => "fmi2Terminate",
            Reset => "fmi2Reset",
            Get(ValueType::Float64) => "fmi2GetReal",
            Get(ValueType::Int32) => "fmi2GetInteger",
            Get(ValueType::Boolean) => "fmi2GetBoolean",
            Get(ValueType::String) => "fmi2GetString",
            Set(ValueType::Float64) => "fmi2SetReal",
            Set(ValueType::Int32) => "fmi2SetInteger",
            Set(ValueType::Boolean) => "fmi2SetBoolean",
            Set(ValueType::String) => "fmi2SetString",
            GetFmuState => "fmi2GetFMUstate",
            SetFmuState => "fmi2SetFMUstate",
            FreeFmuState => "fmi2FreeFMUstate",
            SerializedFmuStateSize => "fmi2SerializedFMUstateSize",
            SerializeFmuState => "fmi2SerializeFMUstate",
            DeserializeFmuState => "fmi2DeSerializeFMUstate",
            GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            EnterEventMode => "fmi2EnterEventMode",
            UpdateDiscreteStates => "fmi2NewDiscreteStates",
            EnterContinuousTimeMode => "fmi2EnterContinuousTimeMode",
            CompletedIntegratorStep => "fmi2CompletedIntegratorStep",
            SetTime => "fmi2SetTime",
            SetContinuousStates => "fmi2SetContinuousStates",
            GetDerivatives => "fmi2GetDerivatives",
            GetEventIndicators => "fmi2GetEventIndicators",
            GetContinuousStates => "fmi2GetContinuousStates",
            GetNominals => "fmi2GetNominalsOfContinuousStates",
            SetInputDerivatives => "fmi2SetRealInputDerivatives",
            GetOutputDerivatives => "fmi2GetRealOutputDerivatives",
            DoStep => "fmi2DoStep",
            CancelStep => "fmi2CancelStep",
            GetStatus(StatusKind::Status) => "fmi2GetStatus",
            GetStatus(StatusKind::Real) => "fmi2GetRealStatus",
            GetStatus(StatusKind::Integer) => "fmi2GetIntegerStatus",
            GetStatus(StatusKind::Boolean) => "fmi2GetBooleanStatus",
            GetStatus(StatusKind::String) => "fmi2GetStringStatus",
            // FMI 3.0 only.
            other => other.fmi3_name(),
        }
    }

    const fn fmi3_name(self) -> &'static str {
        use Call::*;
        use ValueType as T;
        match self {
            Instantiate(Interface::ModelExchange) => "fmi3InstantiateModelExchange",
            Instantiate(Interface::CoSimulation) => "fmi3InstantiateCoSimulation",
            InstantiateScheduledExecution => "fmi3InstantiateScheduledExecution",
            SetDebugLogging => "fmi3SetDebugLogging",
            FreeInstance => "fmi3FreeInstance",
            SetupExperiment | EnterInitializationMode => "fmi3EnterInitializationMode",
            ExitInitializationMode => "fmi3ExitInitializationMode",
            Terminate => "fmi3Terminate",
            Reset => "fmi3Reset",
            Get(t) => match t {
                T::Float32 => "fmi3GetFloat32",
                T::Float64 => "fmi3GetFloat64",
                T::Int8 => "fmi3GetInt8",
                T::UInt8 => "fmi3GetUInt8",
                T::Int16 => "fmi3GetInt16",
                T::UInt16 => "fmi3GetUInt16",
                T::Int32 => "fmi3GetInt32",
                T::UInt32 => "fmi3GetUInt32",
                T::Int64 => "fmi3GetInt64",
                T::UInt64 => "fmi3GetUInt64",
                T::Boolean => "fmi3GetBoolean",
                T::String => "fmi3GetString",
                T::Binary => "fmi3GetBinary",
                T::Clock => "fmi3GetClock",
            },
            Set(t) => match t {
                T::Float32 => "fmi3SetFloat32",
                T::Float64 => "fmi3SetFloat64",
                T::Int8 => "fmi3SetInt8",
                T::UInt8 => "fmi3SetUInt8",
                T::Int16 => "fmi3SetInt16",
                T::UInt16 => "fmi3SetUInt16",
                T::Int32 => "fmi3SetInt32",
                T::UInt32 => "fmi3SetUInt32",
                T::Int64 => "fmi3SetInt64",
                T::UInt64 => "fmi3SetUInt64",
                T::Boolean => "fmi3SetBoolean",
                T::String => "fmi3SetString",
                T::Binary => "fmi3SetBinary",
                T::Clock => "fmi3SetClock",
            },
            GetTiming(ClockTiming::IntervalDecimal) => "fmi3GetIntervalDecimal",
            GetTiming(ClockTiming::IntervalFraction) => "fmi3GetIntervalFraction",
            GetTiming(ClockTiming::ShiftDecimal) => "fmi3GetShiftDecimal",
            GetTiming(ClockTiming::ShiftFraction) => "fmi3GetShiftFraction",
            SetTiming(ClockTiming::IntervalDecimal) => "fmi3SetIntervalDecimal",
            SetTiming(ClockTiming::IntervalFraction) => "fmi3SetIntervalFraction",
            SetTiming(ClockTiming::ShiftDecimal) => "fmi3SetShiftDecimal",
            SetTiming(ClockTiming::ShiftFraction) => "fmi3SetShiftFraction",
            GetNumberOfVariableDependencies => "fmi3GetNumberOfVariableDependencies",
            GetVariableDependencies => "fmi3GetVariableDependencies",
            GetFmuState => "fmi3GetFMUState",
            SetFmuState => "fmi3SetFMUState",
            FreeFmuState => "fmi3FreeFMUState",
            SerializedFmuStateSize => "fmi3SerializedFMUStateSize",
            SerializeFmuState => "fmi3SerializeFMUState",
            DeserializeFmuState => "fmi3DeserializeFMUState",
            GetDirectionalDerivative => "fmi3GetDirectionalDerivative",
            GetAdjointDerivative => "fmi3GetAdjointDerivative",
            EnterConfigurationMode => "fmi3EnterConfigurationMode",
            ExitConfigurationMode => "fmi3ExitConfigurationMode",
            EvaluateDiscreteStates => "fmi3EvaluateDiscreteStates",
            EnterEventMode => "fmi3EnterEventMode",
            UpdateDiscreteStates => "fmi3UpdateDiscreteStates",
            EnterContinuousTimeMode => "fmi3EnterContinuousTimeMode",
            CompletedIntegratorStep => "fmi3CompletedIntegratorStep",
            SetTime => "fmi3SetTime",
            SetContinuousStates => "fmi3SetContinuousStates",
            GetDerivatives => "fmi3GetContinuousStateDerivatives",
            GetEventIndicators => "fmi3GetEventIndicators",
            GetContinuousStates => "fmi3GetContinuousStates",
            GetNominals => "fmi3GetNominalsOfContinuousStates",
            GetNumberOfEventIndicators => "fmi3GetNumberOfEventIndicators",
            GetNumberOfContinuousStates => "fmi3GetNumberOfContinuousStates",
            GetOutputDerivatives => "fmi3GetOutputDerivatives",
            EnterStepMode => "fmi3EnterStepMode",
            DoStep => "fmi3DoStep",
            ActivateModelPartition => "fmi3ActivateModelPartition",
            // FMI 2.0 only.
            SetInputDerivatives | CancelStep | GetStatus(_) => self.fmi2_name(),
        }
    }
}

impl<M: Model> Instance<M> {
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
    pub(super) fn refuse_interface(&mut self, call: Call) -> Status {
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
    pub(super) fn refuse(&mut self, call: Call) -> Status {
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
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A few rows of the standards' tables, read from the standards rather than the table.
    #[test]
    fn rows_of_the_standards_tables() {
        let cs = Interface::CoSimulation;
        let me = Interface::ModelExchange;
        let set_string = Call::Set(ValueType::String).allowed(cs, Api::Fmi2);
        assert!(set_string.contains(INST) && !set_string.contains(TERM));
        assert!(!set_string.contains(ERROR) && !set_string.contains(CONT));
        let get_string = Call::Get(ValueType::String).allowed(cs, Api::Fmi2);
        assert!(!get_string.contains(INST) && get_string.contains(INIT));
        let real_status = Call::GetStatus(StatusKind::Real).allowed(cs, Api::Fmi2);
        assert!(!real_status.contains(INST) && !real_status.contains(INIT));
        assert!(real_status.contains(FAILED));
        assert!(
            Call::Set(ValueType::Float64)
                .allowed(me, Api::Fmi2)
                .contains(CONT)
        );
        let ev = Call::EnterEventMode;
        assert!(ev.allowed(me, Api::Fmi2).contains(EVENT));
        assert!(!ev.allowed(me, Api::Fmi3).contains(EVENT));
        assert_eq!(Call::DoStep.allowed(cs, Api::Fmi3).iter().count(), 1);
        for (i, api) in [(cs, Api::Fmi2), (me, Api::Fmi2), (me, Api::Fmi3)] {
            assert_eq!(
                Call::DoStep.allowed(i, api),
                Call::DoStep.allowed(cs, Api::Fmi3)
            );
        }
    }

    /// The calls with a parameter, each once.
    fn parameterised_calls() -> Vec<Call> {
        use Call::*;
        let types = [
            ValueType::Float32,
            ValueType::Float64,
            ValueType::Int8,
            ValueType::UInt8,
            ValueType::Int16,
            ValueType::UInt16,
            ValueType::Int32,
            ValueType::UInt32,
            ValueType::Int64,
            ValueType::UInt64,
            ValueType::Boolean,
            ValueType::String,
            ValueType::Binary,
            ValueType::Clock,
        ];
        let timings = [
            ClockTiming::IntervalDecimal,
            ClockTiming::IntervalFraction,
            ClockTiming::ShiftDecimal,
            ClockTiming::ShiftFraction,
        ];
        let kinds = [
            StatusKind::Status,
            StatusKind::Real,
            StatusKind::Integer,
            StatusKind::Boolean,
            StatusKind::String,
        ];
        let mut all: Vec<Call> = types.iter().flat_map(|&t| [Get(t), Set(t)]).collect();
        all.extend(timings.iter().flat_map(|&t| [GetTiming(t), SetTiming(t)]));
        all.extend(kinds.iter().map(|&k| GetStatus(k)));
        // FMI 2.0 names both interfaces' instantiation alike: one of them here.
        all.extend([
            Instantiate(Interface::CoSimulation),
            InstantiateScheduledExecution,
        ]);
        all
    }

    /// Each parameterised call has its own name in each version, and the calls FMI 3.0
    /// renamed have the FMI 3.0 spelling.
    #[test]
    fn names_are_distinct_and_spelled_per_version() {
        let all = parameterised_calls();
        for api in [Api::Fmi2, Api::Fmi3] {
            let mut names: Vec<&str> = all.iter().map(|c| c.name(api)).collect();
            assert!(
                names
                    .iter()
                    .all(|n| n.starts_with("fmi2") || n.starts_with("fmi3"))
            );
            names.sort_unstable();
            names.dedup();
            assert_eq!(names.len(), all.len(), "{api:?}: {names:?}");
        }
        let renamed = [
            (Call::GetFmuState, "fmi2GetFMUstate", "fmi3GetFMUState"),
            (
                Call::DeserializeFmuState,
                "fmi2DeSerializeFMUstate",
                "fmi3DeserializeFMUState",
            ),
            (
                Call::UpdateDiscreteStates,
                "fmi2NewDiscreteStates",
                "fmi3UpdateDiscreteStates",
            ),
            (
                Call::SetupExperiment,
                "fmi2SetupExperiment",
                "fmi3EnterInitializationMode",
            ),
            (
                Call::Get(ValueType::Int32),
                "fmi2GetInteger",
                "fmi3GetInt32",
            ),
            (
                Call::SetInputDerivatives,
                "fmi2SetRealInputDerivatives",
                "fmi2SetRealInputDerivatives",
            ),
        ];
        for (call, fmi2, fmi3) in renamed {
            assert_eq!((call.name(Api::Fmi2), call.name(Api::Fmi3)), (fmi2, fmi3));
        }
    }

    #[test]
    fn names_per_version() {
        assert_eq!(Call::Get(ValueType::Float64).name(Api::Fmi2), "fmi2GetReal");
        assert_eq!(
            Call::Get(ValueType::Float64).name(Api::Fmi3),
            "fmi3GetFloat64"
        );
        assert_eq!(
            Call::GetDerivatives.name(Api::Fmi3),
            "fmi3GetContinuousStateDerivatives"
        );
        assert_eq!(
            Call::DeserializeFmuState.name(Api::Fmi2),
            "fmi2DeSerializeFMUstate"
        );
        assert_eq!(Call::EnterStepMode.name(Api::Fmi2), "fmi3EnterStepMode");
    }
}
