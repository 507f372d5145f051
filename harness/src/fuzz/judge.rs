//! The FMI state machines, transcribed from the standard, not from the FMUs under test: one
//! table per version saying in which states each function may be called, and the state a call
//! leads to given the status it returned.
//!
//! FMI 2.0: the tables of FMI 2.0.4 section 3.2.3 (Model Exchange) and 4.2.4 (Co-Simulation).
//! Their states are disjoint (event and continuous-time mode are ME states, the step states CS
//! states), so one table holds both: a cell of either table is a bit of the same mask.
//! `fmi2Error` leads to the error state, `fmi2Fatal` to fatal (section 2.1.3).
//!
//! FMI 3.0: the "Allowed Function Calls" of each state in section 2.3 (common states), 3 (Model
//! Exchange) and 4 (Co-Simulation). An `fmi3Error` in the super state FMU State Setable leads to
//! Terminated (section 2.3); Intermediate Update Mode allows only what its own list names
//! (getting and setting intermediate variables when the callback's flags allow it, output
//! derivatives), so a call that would change the instance's mode from inside the callback is
//! refused there.
//!
//! Where the standard's text leaves a cell open, the table allows the call (it never reports a
//! call the standard may allow): `fmi2EnterEventMode` in event mode, the FMI 2.0 Model Exchange
//! reads of derivatives, event indicators and states in initialization mode, `fmi3SetTime` in
//! Event Mode. FMI 3.0 `fmi3Get{Type}` in Instantiated follows the state's list of allowed
//! calls, which does not name it.

use crate::import::FmiVersion;

/// A state of either version's machine, as one bit, so that a table row is a mask.
pub type State = u32;

/// States of FMI 2.0 (both interfaces).
pub mod s2 {
    use super::State;
    pub const START: State = 1 << 0;
    pub const INSTANTIATED: State = 1 << 1;
    pub const INITIALIZATION_MODE: State = 1 << 2;
    pub const STEP_COMPLETE: State = 1 << 3;
    pub const STEP_IN_PROGRESS: State = 1 << 4;
    pub const STEP_FAILED: State = 1 << 5;
    pub const STEP_CANCELED: State = 1 << 6;
    pub const EVENT_MODE: State = 1 << 7;
    pub const CONTINUOUS_TIME_MODE: State = 1 << 8;
    pub const TERMINATED: State = 1 << 9;
    pub const ERROR: State = 1 << 10;
    pub const FATAL: State = 1 << 11;
}

/// States of FMI 3.0 (Model Exchange and Co-Simulation).
pub mod s3 {
    use super::State;
    pub const START: State = 1 << 0;
    pub const INSTANTIATED: State = 1 << 1;
    pub const CONFIGURATION_MODE: State = 1 << 2;
    pub const INITIALIZATION_MODE: State = 1 << 3;
    pub const EVENT_MODE: State = 1 << 4;
    pub const CONTINUOUS_TIME_MODE: State = 1 << 5;
    pub const STEP_MODE: State = 1 << 6;
    pub const INTERMEDIATE_UPDATE_MODE: State = 1 << 7;
    pub const RECONFIGURATION_MODE: State = 1 << 8;
    pub const TERMINATED: State = 1 << 9;
    pub const FATAL: State = 1 << 10;
    /// Table bits, not states: allowed in Intermediate Update Mode when the callback said
    /// `intermediateVariableGetAllowed` / `intermediateVariableSetRequested`.
    pub const IUM_IF_GET_ALLOWED: State = 1 << 20;
    pub const IUM_IF_SET_REQUESTED: State = 1 << 21;
}

/// A judged state the fuzzer no longer knows (after a call the standard does not define the
/// outcome of, e.g. a foreign FMU state restored with OK): nothing is judged until a call with
/// a defined outcome (reset, free) brings the machine back.
pub const UNKNOWN: State = 1 << 31;

use s2::*;

const ALL2: State = START
    | INSTANTIATED
    | INITIALIZATION_MODE
    | STEP_COMPLETE
    | STEP_IN_PROGRESS
    | STEP_FAILED
    | STEP_CANCELED
    | EVENT_MODE
    | CONTINUOUS_TIME_MODE
    | TERMINATED
    | ERROR
    | FATAL;
/// Every state with an instance that is not fatal.
const LIVE2: State = ALL2 & !START & !FATAL;
/// LIVE2 without a step in progress: free, reset and the FMU-state functions.
const SETTLED2: State = LIVE2 & !STEP_IN_PROGRESS;
/// Where fmi2Get{Real,Integer,Boolean,String} and directional derivatives are allowed.
const GET2: State = SETTLED2 & !INSTANTIATED;

/// FMI 2.0: (function, states in which it may be called), ME and CS cells merged.
pub const FMI2_TABLE: &[(&str, State)] = &[
    ("fmi2GetTypesPlatform", ALL2),
    ("fmi2GetVersion", ALL2),
    ("fmi2SetDebugLogging", LIVE2),
    ("fmi2Instantiate", START),
    ("fmi2FreeInstance", SETTLED2),
    ("fmi2SetupExperiment", INSTANTIATED),
    ("fmi2EnterInitializationMode", INSTANTIATED),
    ("fmi2ExitInitializationMode", INITIALIZATION_MODE),
    (
        "fmi2Terminate",
        STEP_COMPLETE | STEP_FAILED | EVENT_MODE | CONTINUOUS_TIME_MODE,
    ),
    ("fmi2Reset", SETTLED2),
    ("fmi2GetReal", GET2),
    ("fmi2GetInteger", GET2),
    ("fmi2GetBoolean", GET2),
    ("fmi2GetString", GET2),
    (
        "fmi2SetReal",
        INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE | EVENT_MODE | CONTINUOUS_TIME_MODE,
    ),
    (
        "fmi2SetInteger",
        INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE | EVENT_MODE,
    ),
    (
        "fmi2SetBoolean",
        INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE | EVENT_MODE,
    ),
    (
        "fmi2SetString",
        INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE | EVENT_MODE,
    ),
    ("fmi2GetFMUstate", SETTLED2),
    ("fmi2SetFMUstate", SETTLED2),
    ("fmi2FreeFMUstate", SETTLED2),
    ("fmi2SerializedFMUstateSize", SETTLED2),
    ("fmi2SerializeFMUstate", SETTLED2),
    ("fmi2DeSerializeFMUstate", SETTLED2),
    ("fmi2GetDirectionalDerivative", GET2),
    // Co-Simulation only (section 4.2.4).
    (
        "fmi2SetRealInputDerivatives",
        INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE,
    ),
    (
        "fmi2GetRealOutputDerivatives",
        STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR,
    ),
    ("fmi2DoStep", STEP_COMPLETE),
    ("fmi2CancelStep", STEP_IN_PROGRESS),
    (
        "fmi2GetStatus",
        STEP_COMPLETE | STEP_IN_PROGRESS | STEP_FAILED | TERMINATED,
    ),
    (
        "fmi2GetRealStatus",
        STEP_COMPLETE | STEP_IN_PROGRESS | STEP_FAILED | TERMINATED,
    ),
    (
        "fmi2GetIntegerStatus",
        STEP_COMPLETE | STEP_IN_PROGRESS | STEP_FAILED | TERMINATED,
    ),
    (
        "fmi2GetBooleanStatus",
        STEP_COMPLETE | STEP_IN_PROGRESS | STEP_FAILED | TERMINATED,
    ),
    (
        "fmi2GetStringStatus",
        STEP_COMPLETE | STEP_IN_PROGRESS | STEP_FAILED | TERMINATED,
    ),
    // Model Exchange only (section 3.2.3).
    ("fmi2EnterEventMode", EVENT_MODE | CONTINUOUS_TIME_MODE),
    ("fmi2NewDiscreteStates", EVENT_MODE),
    ("fmi2EnterContinuousTimeMode", EVENT_MODE),
    ("fmi2CompletedIntegratorStep", CONTINUOUS_TIME_MODE),
    ("fmi2SetTime", EVENT_MODE | CONTINUOUS_TIME_MODE),
    ("fmi2SetContinuousStates", CONTINUOUS_TIME_MODE),
    // Initialization mode: open in the 2.0 text (FMI 3.0 allows these reads there).
    (
        "fmi2GetDerivatives",
        INITIALIZATION_MODE | EVENT_MODE | CONTINUOUS_TIME_MODE | TERMINATED | ERROR,
    ),
    (
        "fmi2GetEventIndicators",
        INITIALIZATION_MODE | EVENT_MODE | CONTINUOUS_TIME_MODE | TERMINATED | ERROR,
    ),
    (
        "fmi2GetContinuousStates",
        INITIALIZATION_MODE | EVENT_MODE | CONTINUOUS_TIME_MODE | TERMINATED | ERROR,
    ),
    (
        "fmi2GetNominalsOfContinuousStates",
        INSTANTIATED | EVENT_MODE | CONTINUOUS_TIME_MODE | TERMINATED | ERROR,
    ),
];

/// What a row of the FMI 3.0 table needs besides the state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Needs {
    Nothing,
    /// Only for FMUs that declare structural parameters (Configuration Mode).
    StructuralParameters,
    /// Only for a Co-Simulation instance.
    CoSimulation,
    /// Only for a Model Exchange instance.
    ModelExchange,
    /// In Step Mode only when instantiated with `eventModeUsed`.
    EventModeUsedInStepMode,
}

mod t3 {
    use super::State;
    use super::s3::*;
    pub const ALL: State = START
        | INSTANTIATED
        | CONFIGURATION_MODE
        | INITIALIZATION_MODE
        | EVENT_MODE
        | CONTINUOUS_TIME_MODE
        | STEP_MODE
        | INTERMEDIATE_UPDATE_MODE
        | RECONFIGURATION_MODE
        | TERMINATED
        | FATAL;
    /// The super state FMU State Setable, without Intermediate Update Mode (whose own list of
    /// allowed calls is shorter).
    pub const SETTABLE: State = INSTANTIATED
        | CONFIGURATION_MODE
        | INITIALIZATION_MODE
        | EVENT_MODE
        | CONTINUOUS_TIME_MODE
        | STEP_MODE
        | RECONFIGURATION_MODE
        | TERMINATED;
    pub const GET: State = INITIALIZATION_MODE
        | EVENT_MODE
        | CONTINUOUS_TIME_MODE
        | STEP_MODE
        | TERMINATED
        | IUM_IF_GET_ALLOWED;
    pub const SET: State = INSTANTIATED
        | CONFIGURATION_MODE
        | INITIALIZATION_MODE
        | EVENT_MODE
        | CONTINUOUS_TIME_MODE
        | STEP_MODE
        | RECONFIGURATION_MODE
        | IUM_IF_SET_REQUESTED;
    pub const DERIVATIVES: State =
        INITIALIZATION_MODE | EVENT_MODE | CONTINUOUS_TIME_MODE | STEP_MODE | TERMINATED;
    pub const ME_READS: State =
        INITIALIZATION_MODE | EVENT_MODE | CONTINUOUS_TIME_MODE | TERMINATED;
}

/// FMI 3.0: (function, states in which it may be called, condition). `fmi3Get{Type}` and
/// `fmi3Set{Type}` stand for every variable type.
pub const FMI3_TABLE: &[(&str, State, Needs)] = {
    use Needs::*;
    use s3::*;
    &[
        ("fmi3GetVersion", t3::ALL, Nothing),
        ("fmi3SetDebugLogging", t3::SETTABLE, Nothing),
        ("fmi3InstantiateModelExchange", START, Nothing),
        ("fmi3InstantiateCoSimulation", START, Nothing),
        ("fmi3FreeInstance", t3::SETTABLE, Nothing),
        ("fmi3Reset", t3::SETTABLE, Nothing),
        ("fmi3GetFMUState", t3::SETTABLE, Nothing),
        ("fmi3SetFMUState", t3::SETTABLE, Nothing),
        ("fmi3FreeFMUState", t3::SETTABLE, Nothing),
        ("fmi3SerializedFMUStateSize", t3::SETTABLE, Nothing),
        ("fmi3SerializeFMUState", t3::SETTABLE, Nothing),
        ("fmi3DeserializeFMUState", t3::SETTABLE, Nothing),
        (
            "fmi3EnterConfigurationMode",
            INSTANTIATED | EVENT_MODE | STEP_MODE,
            StructuralParameters,
        ),
        (
            "fmi3ExitConfigurationMode",
            CONFIGURATION_MODE | RECONFIGURATION_MODE,
            Nothing,
        ),
        ("fmi3EnterInitializationMode", INSTANTIATED, Nothing),
        ("fmi3ExitInitializationMode", INITIALIZATION_MODE, Nothing),
        (
            "fmi3EnterEventMode",
            CONTINUOUS_TIME_MODE | STEP_MODE,
            EventModeUsedInStepMode,
        ),
        (
            "fmi3Terminate",
            EVENT_MODE | CONTINUOUS_TIME_MODE | STEP_MODE,
            Nothing,
        ),
        ("fmi3Get{Type}", t3::GET, Nothing),
        ("fmi3Set{Type}", t3::SET, Nothing),
        ("fmi3GetDirectionalDerivative", t3::DERIVATIVES, Nothing),
        ("fmi3GetAdjointDerivative", t3::DERIVATIVES, Nothing),
        // Co-Simulation (section 4).
        (
            "fmi3GetOutputDerivatives",
            STEP_MODE | TERMINATED | IUM_IF_GET_ALLOWED,
            CoSimulation,
        ),
        ("fmi3DoStep", STEP_MODE, CoSimulation),
        ("fmi3EnterStepMode", EVENT_MODE, CoSimulation),
        // Model Exchange (section 3).
        ("fmi3EnterContinuousTimeMode", EVENT_MODE, ModelExchange),
        ("fmi3UpdateDiscreteStates", EVENT_MODE, Nothing),
        (
            "fmi3CompletedIntegratorStep",
            CONTINUOUS_TIME_MODE,
            ModelExchange,
        ),
        (
            "fmi3SetTime",
            EVENT_MODE | CONTINUOUS_TIME_MODE,
            ModelExchange,
        ),
        (
            "fmi3SetContinuousStates",
            CONTINUOUS_TIME_MODE,
            ModelExchange,
        ),
        (
            "fmi3GetContinuousStateDerivatives",
            t3::ME_READS,
            ModelExchange,
        ),
        ("fmi3GetEventIndicators", t3::ME_READS, ModelExchange),
        ("fmi3GetContinuousStates", t3::ME_READS, ModelExchange),
        (
            "fmi3GetNominalsOfContinuousStates",
            t3::ME_READS,
            ModelExchange,
        ),
        (
            "fmi3GetNumberOfContinuousStates",
            t3::SETTABLE & !STEP_MODE,
            ModelExchange,
        ),
        (
            "fmi3GetNumberOfEventIndicators",
            t3::SETTABLE & !STEP_MODE,
            ModelExchange,
        ),
    ]
};

/// What the FMI 3.0 rules depend on besides the state.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Context3 {
    pub co_simulation: bool,
    pub event_mode_used: bool,
    pub structural_parameters: bool,
    /// The flags of the intermediate-update callback being run (Intermediate Update Mode).
    pub get_allowed: bool,
    pub set_requested: bool,
}

/// The FMI 3.0 row of a function: `fmi3GetFloat64` is judged by the `fmi3Get{Type}` row.
fn row3(function: &str) -> Option<(State, Needs)> {
    let key = if is_typed(function, "fmi3Get") {
        "fmi3Get{Type}"
    } else if is_typed(function, "fmi3Set") {
        "fmi3Set{Type}"
    } else {
        function
    };
    FMI3_TABLE
        .iter()
        .find(|(f, _, _)| *f == key)
        .map(|&(_, m, n)| (m, n))
}

/// Whether `function` is `prefix` followed by a variable type (fmi3GetFloat64, fmi3SetBinary).
fn is_typed(function: &str, prefix: &str) -> bool {
    const TYPES: &[&str] = &[
        "Float32", "Float64", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64",
        "UInt64", "Boolean", "String", "Binary",
    ];
    function
        .strip_prefix(prefix)
        .is_some_and(|rest| TYPES.contains(&rest))
}

/// Whether the standard allows `function` in `state`. Functions the table does not name, and
/// the unknown state, are not judged (allowed).
pub fn allowed(version: FmiVersion, function: &str, state: State, ctx: &Context3) -> bool {
    if state == UNKNOWN {
        return true;
    }
    match version {
        FmiVersion::Fmi2 => FMI2_TABLE
            .iter()
            .find(|(f, _)| *f == function)
            .is_none_or(|&(_, mask)| mask & state != 0),
        FmiVersion::Fmi3 => {
            let Some((mask, needs)) = row3(function) else {
                return true;
            };
            let in_state = if state == s3::INTERMEDIATE_UPDATE_MODE {
                mask & s3::INTERMEDIATE_UPDATE_MODE != 0
                    || (mask & s3::IUM_IF_GET_ALLOWED != 0 && ctx.get_allowed)
                    || (mask & s3::IUM_IF_SET_REQUESTED != 0 && ctx.set_requested)
            } else {
                mask & state != 0
            };
            in_state
                && match needs {
                    Needs::Nothing => true,
                    Needs::StructuralParameters => ctx.structural_parameters,
                    Needs::CoSimulation => ctx.co_simulation,
                    Needs::ModelExchange => !ctx.co_simulation,
                    Needs::EventModeUsedInStepMode => state != s3::STEP_MODE || ctx.event_mode_used,
                }
        }
    }
}

/// A returned status: `fmi_common`'s, the codes both standards define.
pub use fmi_common::Status;

/// The status a C function returned; `None` for a code outside the standard's enumeration.
pub fn status_of(raw: i32) -> Option<Status> {
    match Status::from_raw(raw) {
        Status::Invalid(_) => None,
        s => Some(s),
    }
}

/// The state after `function` returned `status` in `state` (the FMU-state restore is decided
/// by the caller, which knows the state captured).
pub fn next_state(
    version: FmiVersion,
    function: &str,
    status: Status,
    state: State,
    ctx: &Context3,
) -> State {
    match version {
        FmiVersion::Fmi2 => next2(function, status, state, ctx.co_simulation),
        FmiVersion::Fmi3 => next3(function, status, state, ctx),
    }
}

fn next2(function: &str, status: Status, state: State, co_simulation: bool) -> State {
    match status {
        Status::Fatal => return FATAL,
        Status::Error => return if state == START { START } else { ERROR },
        Status::Discard => {
            return if function == "fmi2DoStep" {
                STEP_FAILED
            } else {
                state
            };
        }
        Status::Pending => {
            return if function == "fmi2DoStep" {
                STEP_IN_PROGRESS
            } else {
                state
            };
        }
        // status_of never gives one; as an unknown outcome, the state is kept
        Status::Invalid(_) => return state,
        Status::Ok | Status::Warning => {}
    }
    match function {
        "fmi2Instantiate" | "fmi2Reset" => INSTANTIATED,
        "fmi2EnterInitializationMode" => INITIALIZATION_MODE,
        "fmi2ExitInitializationMode" if co_simulation => STEP_COMPLETE,
        "fmi2ExitInitializationMode" => EVENT_MODE,
        "fmi2Terminate" => TERMINATED,
        "fmi2DoStep" => STEP_COMPLETE,
        "fmi2CancelStep" => STEP_CANCELED,
        "fmi2EnterEventMode" => EVENT_MODE,
        "fmi2EnterContinuousTimeMode" => CONTINUOUS_TIME_MODE,
        "fmi2FreeInstance" => START,
        _ => state,
    }
}

fn next3(function: &str, status: Status, state: State, ctx: &Context3) -> State {
    use s3::*;
    match status {
        Status::Fatal => return FATAL,
        Status::Error => return if state == START { START } else { TERMINATED },
        Status::Discard | Status::Pending | Status::Invalid(_) => return state,
        Status::Ok | Status::Warning => {}
    }
    match function {
        "fmi3InstantiateModelExchange" | "fmi3InstantiateCoSimulation" | "fmi3Reset" => {
            INSTANTIATED
        }
        "fmi3EnterConfigurationMode" if state == INSTANTIATED => CONFIGURATION_MODE,
        "fmi3EnterConfigurationMode" => RECONFIGURATION_MODE,
        "fmi3ExitConfigurationMode" if state == CONFIGURATION_MODE => INSTANTIATED,
        "fmi3ExitConfigurationMode" if ctx.co_simulation => STEP_MODE,
        "fmi3ExitConfigurationMode" => EVENT_MODE,
        "fmi3EnterInitializationMode" => INITIALIZATION_MODE,
        "fmi3ExitInitializationMode" if ctx.co_simulation && !ctx.event_mode_used => STEP_MODE,
        "fmi3ExitInitializationMode" => EVENT_MODE,
        "fmi3EnterEventMode" => EVENT_MODE,
        "fmi3EnterContinuousTimeMode" => CONTINUOUS_TIME_MODE,
        "fmi3EnterStepMode" | "fmi3DoStep" => STEP_MODE,
        "fmi3Terminate" => TERMINATED,
        "fmi3FreeInstance" => START,
        _ => state,
    }
}

/// `fmi2StatusKind` values.
pub const FMI2_DO_STEP_STATUS: i32 = 0;
pub const FMI2_PENDING_STATUS: i32 = 1;
pub const FMI2_LAST_SUCCESSFUL_TIME: i32 = 2;
pub const FMI2_TERMINATED: i32 = 3;

/// Whether FMI 2.0 (section 4.2.3) defines status `kind` for `function`: fmi2DoStepStatus for
/// fmi2GetStatus, fmi2PendingStatus for fmi2GetStringStatus, fmi2LastSuccessfulTime for
/// fmi2GetRealStatus, fmi2Terminated for fmi2GetBooleanStatus; no kind for
/// fmi2GetIntegerStatus. Any other pair cannot return a status and must not return OK.
pub fn status_kind_defined(function: &str, kind: i32) -> bool {
    matches!(
        (function, kind),
        ("fmi2GetStatus", FMI2_DO_STEP_STATUS)
            | ("fmi2GetStringStatus", FMI2_PENDING_STATUS)
            | ("fmi2GetRealStatus", FMI2_LAST_SUCCESSFUL_TIME)
            | ("fmi2GetBooleanStatus", FMI2_TERMINATED)
    )
}

/// The abstract phase of a judged state, which the generator chooses its next call by.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    NoInstance,
    Instantiated,
    Configuration,
    Initialization,
    /// FMI 2.0 stepComplete, FMI 3.0 Step Mode.
    Stepping,
    StepInProgress,
    StepFailed,
    EventMode,
    ContinuousTime,
    Terminated,
    Error,
    Fatal,
    Unknown,
}

pub fn phase(version: FmiVersion, state: State) -> Phase {
    if state == UNKNOWN {
        return Phase::Unknown;
    }
    match version {
        FmiVersion::Fmi2 => match state {
            START => Phase::NoInstance,
            INSTANTIATED => Phase::Instantiated,
            INITIALIZATION_MODE => Phase::Initialization,
            STEP_COMPLETE => Phase::Stepping,
            STEP_IN_PROGRESS | STEP_CANCELED => Phase::StepInProgress,
            STEP_FAILED => Phase::StepFailed,
            EVENT_MODE => Phase::EventMode,
            CONTINUOUS_TIME_MODE => Phase::ContinuousTime,
            TERMINATED => Phase::Terminated,
            ERROR => Phase::Error,
            _ => Phase::Fatal,
        },
        FmiVersion::Fmi3 => match state {
            s3::START => Phase::NoInstance,
            s3::INSTANTIATED => Phase::Instantiated,
            s3::CONFIGURATION_MODE | s3::RECONFIGURATION_MODE => Phase::Configuration,
            s3::INITIALIZATION_MODE => Phase::Initialization,
            s3::STEP_MODE | s3::INTERMEDIATE_UPDATE_MODE => Phase::Stepping,
            s3::EVENT_MODE => Phase::EventMode,
            s3::CONTINUOUS_TIME_MODE => Phase::ContinuousTime,
            s3::TERMINATED => Phase::Terminated,
            _ => Phase::Fatal,
        },
    }
}

/// The standard's name of a state, for messages.
pub fn state_name(version: FmiVersion, state: State) -> &'static str {
    if state == UNKNOWN {
        return "unknown";
    }
    match version {
        FmiVersion::Fmi2 => match state {
            START => "start",
            INSTANTIATED => "instantiated",
            INITIALIZATION_MODE => "initializationMode",
            STEP_COMPLETE => "stepComplete",
            STEP_IN_PROGRESS => "stepInProgress",
            STEP_FAILED => "stepFailed",
            STEP_CANCELED => "stepCanceled",
            EVENT_MODE => "eventMode",
            CONTINUOUS_TIME_MODE => "continuousTimeMode",
            TERMINATED => "terminated",
            ERROR => "error",
            _ => "fatal",
        },
        FmiVersion::Fmi3 => match state {
            s3::START => "Start",
            s3::INSTANTIATED => "Instantiated",
            s3::CONFIGURATION_MODE => "Configuration Mode",
            s3::INITIALIZATION_MODE => "Initialization Mode",
            s3::EVENT_MODE => "Event Mode",
            s3::CONTINUOUS_TIME_MODE => "Continuous-Time Mode",
            s3::STEP_MODE => "Step Mode",
            s3::INTERMEDIATE_UPDATE_MODE => "Intermediate Update Mode",
            s3::RECONFIGURATION_MODE => "Reconfiguration Mode",
            s3::TERMINATED => "Terminated",
            _ => "fatal",
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const V2: FmiVersion = FmiVersion::Fmi2;
    const V3: FmiVersion = FmiVersion::Fmi3;

    fn cs3() -> Context3 {
        Context3 {
            co_simulation: true,
            ..Context3::default()
        }
    }

    #[test]
    fn fmi2_do_step_only_after_a_completed_step() {
        let c = Context3::default();
        assert!(!allowed(V2, "fmi2DoStep", s2::INSTANTIATED, &c));
        assert!(!allowed(V2, "fmi2DoStep", s2::INITIALIZATION_MODE, &c));
        assert!(allowed(V2, "fmi2DoStep", s2::STEP_COMPLETE, &c));
        assert!(!allowed(V2, "fmi2DoStep", s2::STEP_FAILED, &c));
        assert!(!allowed(V2, "fmi2DoStep", s2::TERMINATED, &c));
        assert!(!allowed(V2, "fmi2DoStep", s2::ERROR, &c));
    }

    #[test]
    fn fmi2_the_cells_of_the_issue() {
        let c = Context3::default();
        // Gets are not allowed before initialization, sets not after termination or an error,
        // status calls only around steps: whatever nvr is.
        assert!(!allowed(V2, "fmi2GetString", s2::INSTANTIATED, &c));
        assert!(allowed(V2, "fmi2GetString", s2::INITIALIZATION_MODE, &c));
        assert!(!allowed(V2, "fmi2SetString", s2::TERMINATED, &c));
        assert!(!allowed(V2, "fmi2SetString", s2::ERROR, &c));
        assert!(allowed(V2, "fmi2SetString", s2::INSTANTIATED, &c));
        assert!(!allowed(V2, "fmi2GetRealStatus", s2::INSTANTIATED, &c));
        assert!(!allowed(
            V2,
            "fmi2GetRealStatus",
            s2::INITIALIZATION_MODE,
            &c
        ));
        assert!(allowed(V2, "fmi2GetRealStatus", s2::STEP_FAILED, &c));
        // Continuous inputs may change in continuous-time mode, discrete ones only at events.
        assert!(allowed(V2, "fmi2SetReal", s2::CONTINUOUS_TIME_MODE, &c));
        assert!(!allowed(V2, "fmi2SetInteger", s2::CONTINUOUS_TIME_MODE, &c));
        assert!(!allowed(V2, "fmi2FreeInstance", s2::FATAL, &c));
        assert!(allowed(V2, "fmi2SetFMUstate", s2::ERROR, &c));
    }

    #[test]
    fn every_fmi2_function_has_one_row() {
        let mut names: Vec<&str> = FMI2_TABLE.iter().map(|(f, _)| *f).collect();
        assert_eq!(names.len(), 44, "fmi2Functions.h declares 44 functions");
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 44);
    }

    #[test]
    fn the_table_names_every_function_of_the_header() {
        // The shared list comes from fmi2Functions.h, not from this table.
        let names: Vec<&str> = FMI2_TABLE.iter().map(|(f, _)| *f).collect();
        for f in fmi_common::fmi2::FUNCTIONS.iter() {
            assert!(names.contains(f), "{f} has no row");
        }
    }

    #[test]
    fn fmi2_transitions_follow_the_status() {
        let cs = Context3 {
            co_simulation: true,
            ..Context3::default()
        };
        let n = |f, s, st| next_state(V2, f, s, st, &cs);
        assert_eq!(
            n("fmi2DoStep", Status::Discard, s2::STEP_COMPLETE),
            s2::STEP_FAILED
        );
        assert_eq!(
            n("fmi2DoStep", Status::Ok, s2::STEP_COMPLETE),
            s2::STEP_COMPLETE
        );
        assert_eq!(
            n("fmi2SetReal", Status::Error, s2::STEP_COMPLETE),
            s2::ERROR
        );
        assert_eq!(
            n("fmi2SetReal", Status::Discard, s2::STEP_COMPLETE),
            s2::STEP_COMPLETE
        );
        assert_eq!(
            n(
                "fmi2ExitInitializationMode",
                Status::Ok,
                s2::INITIALIZATION_MODE
            ),
            s2::STEP_COMPLETE
        );
        assert_eq!(n("fmi2Reset", Status::Ok, s2::ERROR), s2::INSTANTIATED);
        assert_eq!(n("fmi2GetReal", Status::Fatal, s2::TERMINATED), s2::FATAL);
        let me = Context3::default();
        assert_eq!(
            next_state(
                V2,
                "fmi2ExitInitializationMode",
                Status::Warning,
                s2::INITIALIZATION_MODE,
                &me
            ),
            s2::EVENT_MODE
        );
    }

    #[test]
    fn fmi2_status_kinds() {
        assert!(status_kind_defined(
            "fmi2GetRealStatus",
            FMI2_LAST_SUCCESSFUL_TIME
        ));
        assert!(!status_kind_defined("fmi2GetRealStatus", FMI2_TERMINATED));
        assert!(status_kind_defined("fmi2GetBooleanStatus", FMI2_TERMINATED));
        assert!(!status_kind_defined(
            "fmi2GetIntegerStatus",
            FMI2_DO_STEP_STATUS
        ));
        assert!(!status_kind_defined("fmi2GetStatus", 7));
    }

    #[test]
    fn fmi3_intermediate_update_mode_allows_only_its_list() {
        let mut c = cs3();
        let ium = s3::INTERMEDIATE_UPDATE_MODE;
        for f in [
            "fmi3DoStep",
            "fmi3Terminate",
            "fmi3Reset",
            "fmi3EnterEventMode",
        ] {
            assert!(!allowed(V3, f, ium, &c), "{f}");
        }
        assert!(!allowed(V3, "fmi3GetFloat64", ium, &c));
        assert!(!allowed(V3, "fmi3SetFloat64", ium, &c));
        c.get_allowed = true;
        assert!(allowed(V3, "fmi3GetFloat64", ium, &c));
        assert!(!allowed(V3, "fmi3SetFloat64", ium, &c));
        c.set_requested = true;
        assert!(allowed(V3, "fmi3SetFloat64", ium, &c));
        assert!(allowed(V3, "fmi3DoStep", s3::STEP_MODE, &c));
    }

    #[test]
    fn fmi3_rows_and_conditions() {
        let c = cs3();
        assert!(!allowed(V3, "fmi3GetString", s3::INSTANTIATED, &c));
        assert!(!allowed(V3, "fmi3SetString", s3::TERMINATED, &c));
        assert!(allowed(V3, "fmi3SetBinary", s3::INSTANTIATED, &c));
        assert!(!allowed(V3, "fmi3EnterEventMode", s3::STEP_MODE, &c));
        let with_events = Context3 {
            event_mode_used: true,
            ..c
        };
        assert!(allowed(
            V3,
            "fmi3EnterEventMode",
            s3::STEP_MODE,
            &with_events
        ));
        assert!(!allowed(
            V3,
            "fmi3EnterConfigurationMode",
            s3::INSTANTIATED,
            &c
        ));
        assert!(!allowed(
            V3,
            "fmi3EnterContinuousTimeMode",
            s3::EVENT_MODE,
            &c
        ));
        assert!(allowed(
            V3,
            "fmi3EnterContinuousTimeMode",
            s3::EVENT_MODE,
            &Context3::default()
        ));
        assert!(!allowed(
            V3,
            "fmi3DoStep",
            s3::STEP_MODE,
            &Context3::default()
        ));
    }

    #[test]
    fn fmi3_error_terminates_and_exit_initialization_depends_on_event_mode() {
        let c = cs3();
        assert_eq!(
            next_state(V3, "fmi3DoStep", Status::Error, s3::STEP_MODE, &c),
            s3::TERMINATED
        );
        assert_eq!(
            next_state(V3, "fmi3DoStep", Status::Discard, s3::STEP_MODE, &c),
            s3::STEP_MODE
        );
        assert_eq!(
            next_state(
                V3,
                "fmi3ExitInitializationMode",
                Status::Ok,
                s3::INITIALIZATION_MODE,
                &c
            ),
            s3::STEP_MODE
        );
        let e = Context3 {
            event_mode_used: true,
            ..c
        };
        assert_eq!(
            next_state(
                V3,
                "fmi3ExitInitializationMode",
                Status::Ok,
                s3::INITIALIZATION_MODE,
                &e
            ),
            s3::EVENT_MODE
        );
    }

    #[test]
    fn nothing_is_judged_in_the_unknown_state() {
        assert!(allowed(V2, "fmi2DoStep", UNKNOWN, &Context3::default()));
        assert!(allowed(V3, "fmi3EnterConfigurationMode", UNKNOWN, &cs3()));
    }
}
