//! A catalogue of bad inputs: for each packaged FMU (FMI 2.0 and 3.0), short call sequences
//! that end in one call the standard forbids or whose arguments are illegal, with the status
//! that call must return and a text its logged message must contain.
//!
//! Most calls go through the importer; the arguments its safe API cannot express go through
//! the raw calls of `common/bad_inputs_support.rs`. Each case runs in its own thread with a
//! deadline, so that a hang is a failure rather than a stuck test. Set `BAD_INPUTS_SHOW=1` to
//! print every case's outcome.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

#[path = "common/bad_inputs_support.rs"]
mod support;

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use harness::import::model_exchange::MeInstance;
use harness::import::{
    BaseType, Causality, CoSimulationOptions, FmiVersion, Fmu, ImportError, Instance,
    InstanceOptions, Status,
};
use support::{Interface, RawFmu};

/// One model's variables the cases use (value references are looked up by name).
struct Model {
    name: &'static str,
    /// A Real parameter declared with `min="0.0"`.
    param: &'static str,
    /// A continuous Real input.
    input: Option<&'static str>,
    /// A calculated Real output.
    output: &'static str,
    /// An enumeration parameter and a value outside its items.
    enumeration: Option<(&'static str, i32)>,
    /// An Integer (or enumeration) variable and one of its valid values.
    integer: Option<(&'static str, i32)>,
    /// An Integer parameter without declared bounds whose range the model checks at
    /// initialization, and a value outside it.
    checked_integer: Option<(&'static str, i32)>,
    /// A Boolean variable.
    boolean: Option<&'static str>,
    /// Settings before initialization under which the model moves on its own.
    moving: &'static [(&'static str, f64)],
    /// What a step of 1e300 s from there must return, and a text of its message.
    huge_step: (Want, &'static str),
}

const MODELS: &[Model] = &[
    Model {
        name: "Thrower",
        param: "m_m",
        input: Some("throttle"),
        output: "x_l",
        enumeration: Some(("velocityLimit", 3)),
        integer: Some(("velocityLimit", 1)),
        checked_integer: None,
        boolean: None,
        moving: &[],
        // Exact (matrix-exponential) propagation: no part of the step is computed, Error.
        huge_step: (Want::Error, "failed: exact propagation"),
    },
    Model {
        name: "ViscoElasticJoint",
        param: "K_J",
        input: Some("u"),
        output: "q",
        enumeration: Some(("source", 4)),
        integer: Some(("source", 2)),
        checked_integer: None,
        boolean: None,
        moving: &[("u", 1.0)],
        // Exact propagation over 1e300 s of the joint driven at a constant velocity: the
        // transient has died out and the positions, about 1e300, are still representable, so
        // the step is OK with every output finite (checked with OK).
        huge_step: (Want::Ok, ""),
    },
    Model {
        name: "OptimalExcitation",
        param: "omega",
        input: None,
        output: "u",
        enumeration: Some(("source", 0)),
        integer: Some(("source", 2)),
        checked_integer: None,
        boolean: None,
        moving: &[],
        // A signal of time without dynamics: any step can be taken (its outputs must stay
        // finite).
        huge_step: (Want::Ok, ""),
    },
    Model {
        name: "ModalArm",
        param: "m1",
        input: Some("uz1"),
        output: "q1",
        enumeration: None,
        integer: Some(("mode", 2)),
        checked_integer: Some(("mode", 3)),
        boolean: Some("compensateGamma"),
        moving: &[("q1_start", 0.5)],
        // The integrator's work limit ends the step early.
        huge_step: (Want::Discard, "after the most work one call may do"),
    },
    Model {
        name: "VsaArm",
        param: "m2",
        input: Some("tau_m1"),
        output: "q1",
        enumeration: None,
        integer: None,
        checked_integer: None,
        boolean: Some("equilibriumStart"),
        moving: &[("tau_m1", 1.0)],
        huge_step: (Want::Discard, "after the most work one call may do"),
    },
    Model {
        name: "ModalLimitCycleController",
        param: "K1",
        input: Some("q1"),
        output: "tau_m1",
        enumeration: None,
        integer: Some(("mode", 2)),
        checked_integer: Some(("mode", 3)),
        boolean: Some("compensateGamma"),
        moving: &[("q1", 0.5)],
        // Sampled: a step of 1e300 s is a whole multiple of the 1 ms period (1e303 samples
        // with the inputs held, which the memoryless law takes in one evaluation).
        huge_step: (Want::Ok, ""),
    },
];

/// A value reference: a variable by name or one the model does not declare.
#[derive(Debug, Clone, Copy)]
enum Var {
    Named(&'static str),
    Unknown(u32),
}

/// Where a Co-Simulation instance is brought before the call under test.
#[derive(Debug, Clone, Copy)]
enum At {
    Instantiated,
    /// After exitInitializationMode (Step Mode).
    Initialized,
    Terminated,
}

/// How a state's serialized bytes are spoilt before deserializing them.
#[derive(Debug, Clone, Copy)]
enum Spoil {
    Truncated,
    FlippedByte,
    Empty,
    /// A state of this other model (same FMI version).
    OtherModel(&'static str),
}

/// What follows a step that returned Discard.
#[derive(Debug, Clone, Copy)]
enum Discarded {
    DoStep,
    LastSuccessfulTime,
    GetReal,
    Terminate,
}

/// What follows a call that returned Error.
#[derive(Debug, Clone, Copy)]
enum Then {
    DoStep,
    SetReal(Var),
    /// fmi2Reset / fmi3Reset, initialize and one step: all must succeed again.
    ResetAndRun,
}

/// The call sequence of a case; the last call is the one under test.
#[derive(Debug, Clone)]
enum Probe {
    GetReal(At, Var),
    SetReal(At, Var, f64),
    /// Set in Instantiated (must succeed), then initialize: the initialization is under test.
    SetThenInitialize(Var, f64),
    SetIntegerThenInitialize(Var, i32),
    SetInteger(At, Var, i32),
    /// Get or set with `nvr = 0` (legal arguments, illegal state).
    GetNone(At),
    SetNone(At),
    /// Raw: a NULL value-reference array with `nvr = 1`.
    NullVrs,
    /// Raw: a NULL value array with `nvr = 1`.
    NullValuesGet,
    NullValuesSet(Var),
    /// Raw, FMI 3.0: `nValues` differs from the variables' total size.
    SetCountMismatch(Var),
    GetCountMismatch(Var),
    /// Model Exchange, Continuous-Time Mode.
    MeSetInteger(Var, i32),
    MeSetBoolean(Var, bool),
    DoStep {
        at: At,
        t: f64,
        h: f64,
    },
    /// The model's `moving` settings, initialize, one step of `h`.
    MovingStep(f64),
    EnterInitializationTwice,
    TerminateBeforeInitialization,
    /// fmi2GetRealStatus(fmi2LastSuccessfulTime) in Instantiated.
    LastSuccessfulTimeBeforeInitialization,
    /// The same after initializing at t = 0.25, before any step: must be 0.25.
    LastSuccessfulTimeBeforeFirstStep,
    /// Raw: Model Exchange calls on an initialized Co-Simulation instance.
    SetTimeOnCoSimulation,
    GetContinuousStatesOnCoSimulation,
    /// Raw: a step on an initialized Model Exchange instance.
    DoStepOnModelExchange,
    /// Raw: instantiation with a token of another build.
    WrongToken(Interface),
    Deserialize(Spoil),
    /// Sets an unknown value reference (Error), then the follow-up under test.
    AfterError(Then),
    /// Sets Reals before initialization, initializes and takes `steps` steps of 1 ms: the
    /// first status that is not OK, or OK if all outputs stayed finite.
    Extreme(Vec<(Var, f64)>, usize),
    /// setupExperiment (FMI 2.0; FMI 3.0: the arguments of enterInitializationMode) with
    /// these start and stop times, then the initialization.
    Experiment(f64, Option<f64>),
    /// Stop time 0.01, then a step past it.
    StepPastStopTime,
    SetDebugLogging(&'static str),
    TerminateTwice,
    ExitInitializationWithoutEnter,
    SetupExperimentInInitializationMode,
    /// Deserialize a valid state with zero bytes appended.
    DeserializeTrailingBytes,
    /// Raw: serialize into a buffer one byte smaller than the size the FMU asked for.
    SerializeShortBuffer,
    /// Raw: fmi2SetReal / fmi3SetFloat64 on a variable of another type.
    RawSetRealOn(Var),
    /// Raw, FMI 2.0: a status query on an initialized instance.
    StatusQuery(&'static str, i32),
    CancelStep,
    /// Raw: input derivative (FMI 2.0) or output derivative of a variable.
    InputDerivative(Var),
    OutputDerivative(Var),
    /// Raw: directional derivative of the first with respect to the second.
    DirectionalDerivative(Var, Var),
    /// Raw, FMI 3.0: fmi3GetInt32 of a variable of another type.
    GetInt32(Var),
    /// Raw: instantiation with spoilt arguments.
    Instantiate(Interface, support::Bend),
    /// Raw, no logger: a failing call on the instance (if one is created) must not crash.
    NoLoggerThenFail(Interface),
    /// Raw, FMI 3.0: the model's `moving` settings, initialize, a step of 1e300: the status,
    /// and `lastSuccessfulTime` must lie inside the step.
    RawHugeStep,
    /// A tolerance at setupExperiment / enterInitializationMode, then the initialization.
    Tolerance(f64),
    /// The huge step (Discard), then the follow-up.
    AfterDiscard(Discarded),
    /// FMI 3.0 with Event Mode in use.
    DoStepInEventMode,
    EnterStepModeInStepMode,
    /// Raw, FMI 3.0 Co-Simulation without Event Mode.
    RawEnterEventModeWithoutEventMode,
    /// FMI 3.0 with Event Mode in use.
    UpdateDiscreteStatesInStepMode,
    EnterEventModeInEventMode,
    /// Raw, FMI 3.0 Model Exchange.
    NominalsInInstantiated,
}

/// The status the call under test must return.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Want {
    Ok,
    Discard,
    Error,
    /// The instantiate function returned NULL.
    NoInstance,
    /// Error or Discard with a logged reason, or OK with every Real output finite.
    RefusedOrFinite,
}

/// What the call under test did.
#[derive(Debug, Clone, PartialEq)]
enum Got {
    Status(Status),
    NoInstance,
    /// The importer refused before calling the FMU, or a step before the call under test
    /// failed.
    Host(String),
    Timeout,
}

impl Got {
    fn matches(&self, want: Want, log: &[String]) -> bool {
        match (self, want) {
            (Got::Status(Status::Ok), Want::RefusedOrFinite) => true,
            (Got::Status(Status::Error | Status::Discard), Want::RefusedOrFinite) => {
                !log.is_empty()
            }
            (Got::Status(s), Want::Ok) => *s == Status::Ok,
            (Got::Status(s), Want::Discard) => *s == Status::Discard,
            (Got::Status(s), Want::Error) => *s == Status::Error,
            (Got::NoInstance, Want::NoInstance) => true,
            _ => false,
        }
    }
}

#[derive(Debug, Clone)]
struct Case {
    name: &'static str,
    model: &'static str,
    version: FmiVersion,
    probe: Probe,
    want: Want,
    /// A text one of the messages logged during the call under test must contain (empty:
    /// none required, for calls that must succeed).
    message: String,
}

/// The catalogue, one row per kind of bad input, expanded over the FMUs it applies to.
/// `{var}` in a message stands for the variable the row names.
#[rustfmt::skip]
fn cases(ctx: &Context) -> Vec<Case> {
    use At::*;
    use Probe::*;
    use Var::*;
    use Want::*;
    let mut all = Vec::new();
    for m in MODELS {
        for version in [FmiVersion::Fmi2, FmiVersion::Fmi3] {
            let fmi3 = version == FmiVersion::Fmi3;
            let directional = provides_directional_derivatives(ctx, m.name, version);
            let mut add = |name: &'static str, probe: Probe, want: Want, message: &str, var: &str| {
                all.push(Case {
                    name,
                    model: m.name,
                    version,
                    probe,
                    want,
                    message: message.replace("{var}", var),
                });
            };
            let (p, out) = (m.param, m.output);
            // A Real the model reads continuously: its input, else its parameter.
            let real_in = m.input.unwrap_or(p);
            let after_error = "is not allowed in state error (an earlier call failed";

            // Value references and arrays.
            add("get unknown vr", GetReal(Initialized, Unknown(9999)), Error, "value reference 9999", "");
            add("set unknown vr", SetReal(Instantiated, Unknown(9999), 1.0), Error, "value reference 9999", "");
            add("get vr u32::MAX", GetReal(Initialized, Unknown(u32::MAX)), Error, "value reference 4294967295", "");
            add("get with a NULL vr array, nvr = 1", NullVrs, Error, "is NULL but 1 values were announced", "");
            add("get with a NULL value array, nvr = 1", NullValuesGet, Error, "is NULL but 1 values were announced", "");
            add("set with a NULL value array, nvr = 1", NullValuesSet(Named(p)), Error, "is NULL but 1 values were announced", "");
            if fmi3 {
                add("set nValues = 2 for one scalar", SetCountMismatch(Named(p)), Error, "1 value references but nValues = 2", "");
                add("get nValues = 0 for one scalar", GetCountMismatch(Named(p)), Error, "1 value references but nValues = 0", "");
            }

            // Values.
            add("NaN parameter", SetReal(Instantiated, Named(p), f64::NAN), Error, "value NaN for {var} is not finite", p);
            add("+inf Real", SetReal(Instantiated, Named(real_in), f64::INFINITY), Error, "value inf for {var} is not finite", real_in);
            add("-inf parameter", SetReal(Instantiated, Named(p), f64::NEG_INFINITY), Error, "value -inf for {var} is not finite", p);
            if let Some(i) = m.input {
                add("NaN input after initialization", SetReal(Initialized, Named(i), f64::NAN), Error, "value NaN for {var} is not finite", i);
                add("-inf input after initialization", SetReal(Initialized, Named(i), f64::NEG_INFINITY), Error, "value -inf for {var} is not finite", i);
            }
            add("parameter below min, refused at exitInitializationMode", SetThenInitialize(Named(p), -1.0), Error, "ExitInitializationMode: invalid parameters: parameter {var} = -1 is below its minimum 0", p);
            if let Some((e, bad)) = m.enumeration {
                add("enumeration value out of range", SetInteger(Instantiated, Named(e), bad), Error, &format!("value {bad} for {{var}} is not an item of enumeration"), e);
            }
            add("set calculated output", SetReal(Instantiated, Named(out), 1.0), Error, "{var} is an output; it is computed by the model and cannot be set", out);
            add("set calculated output after initialization", SetReal(Initialized, Named(out), 1.0), Error, "{var} is an output", out);
            add("set fixed parameter after initialization", SetReal(Initialized, Named(p), 1.0), Error, "parameter {var} is fixed; it can only be set before", p);
            if let Some((i, bad)) = m.checked_integer {
                add("Integer parameter out of range, refused at exitInitializationMode", SetIntegerThenInitialize(Named(i), bad), Error, &format!("ExitInitializationMode: invalid parameters: {{var}} = {bad} must be"), i);
            }
            if let Some((e, _)) = m.enumeration {
                add("negative enumeration value", SetInteger(Instantiated, Named(e), -1), Error, "value -1 for {var} is not an item of enumeration", e);
            }
            if !fmi3 {
                add("set Integer on a Real variable", SetInteger(Instantiated, Named(p), 1), Error, "is {var} of type Real, not Integer", p);
            }
            if let Some((i, _)) = m.integer {
                add("raw: set Real on an Integer variable", RawSetRealOn(Named(i)), Error, "is {var} of type Integer, not Real", i);
            }
            if let Some(b) = m.boolean {
                add("raw: set Real on a Boolean variable", RawSetRealOn(Named(b)), Error, "is {var} of type Boolean, not Real", b);
            }
            // Huge finite values are legal: refused with a reason, or computed finitely.
            add("parameter 1e300, initialize and step", Extreme(vec![(Named(p), 1e300)], 10), RefusedOrFinite, "", "");
            add("parameter 1e-300, initialize and step", Extreme(vec![(Named(p), 1e-300)], 10), RefusedOrFinite, "", "");
            if let Some(i) = m.input {
                add("input 1e300, initialize and step", Extreme(vec![(Named(i), 1e300)], 10), RefusedOrFinite, "", "");
                add("input -1e300, initialize and step", Extreme(vec![(Named(i), -1e300)], 10), RefusedOrFinite, "", "");
            }
            if let Some((i, value)) = m.integer {
                add("ME: set Integer in Continuous-Time Mode", MeSetInteger(Named(i), value), Error, "is not allowed in state continuous-time mode", "");
            }
            if let Some(b) = m.boolean {
                add("ME: set Boolean in Continuous-Time Mode", MeSetBoolean(Named(b), true), Error, "SetBoolean is not allowed in state continuous-time mode", "");
            }

            // Wrong states.
            add("doStep before initialization", DoStep { at: Instantiated, t: 0.0, h: 1e-3 }, Error, "DoStep is not allowed in state instantiated", "");
            add("get before enterInitializationMode", GetReal(Instantiated, Named(out)), Error, "is not allowed in state instantiated", "");
            add("enterInitializationMode twice", EnterInitializationTwice, Error, "EnterInitializationMode is not allowed in state initialization mode", "");
            add("terminate before initialization", TerminateBeforeInitialization, Error, "Terminate is not allowed in state instantiated", "");
            add("doStep after terminate", DoStep { at: Terminated, t: 0.0, h: 1e-3 }, Error, "DoStep is not allowed in state terminated", "");
            add("ME setTime on a CS instance", SetTimeOnCoSimulation, Error, "SetTime: this instance was created for Co-Simulation", "");
            add("ME getContinuousStates on a CS instance", GetContinuousStatesOnCoSimulation, Error, "GetContinuousStates: this instance was created for Co-Simulation", "");
            add("CS doStep on an ME instance", DoStepOnModelExchange, Error, "DoStep is not allowed in state event mode", "");
            if !fmi3 {
                add("getRealStatus(lastSuccessfulTime) before initialization", LastSuccessfulTimeBeforeInitialization, Error, "GetRealStatus is not allowed in state instantiated", "");
                add("getRealStatus(lastSuccessfulTime) before the first step: the start time", LastSuccessfulTimeBeforeFirstStep, Ok, "", "");
            }
            add("terminate twice", TerminateTwice, Error, "Terminate is not allowed in state terminated", "");
            add("exitInitializationMode without enter", ExitInitializationWithoutEnter, Error, "ExitInitializationMode is not allowed in state instantiated", "");
            if !fmi3 {
                add("setupExperiment in Initialization Mode", SetupExperimentInInitializationMode, Error, "SetupExperiment is not allowed in state initialization mode", "");
            }
            add("unknown log category", SetDebugLogging("noSuchCategory"), Error, "unknown log category \"noSuchCategory\"", "");
            add("get with nvr = 0 in Instantiated", GetNone(Instantiated), Error, "is not allowed in state instantiated", "");
            add("set with nvr = 0 in Terminated", SetNone(Terminated), Error, "is not allowed in state terminated", "");

            // Bad steps.
            add("doStep h = 0", DoStep { at: Initialized, t: 0.0, h: 0.0 }, Error, "communicationStepSize 0 must be finite and > 0", "");
            add("doStep h < 0", DoStep { at: Initialized, t: 0.0, h: -1e-3 }, Error, "communicationStepSize -0.001 must be finite and > 0", "");
            add("doStep h = NaN", DoStep { at: Initialized, t: 0.0, h: f64::NAN }, Error, "communicationStepSize NaN must be finite and > 0", "");
            add("doStep h = +inf", DoStep { at: Initialized, t: 0.0, h: f64::INFINITY }, Error, "communicationStepSize inf must be finite and > 0", "");
            add("doStep from a time that is not the FMU's", DoStep { at: Initialized, t: 0.5, h: 1e-3 }, Error, "currentCommunicationPoint 0.5 differs from the FMU's time 0", "");
            add("doStep from t = NaN", DoStep { at: Initialized, t: f64::NAN, h: 1e-3 }, Error, "currentCommunicationPoint NaN is not finite", "");
            add("start time NaN", Experiment(f64::NAN, None), Error, "startTime NaN is not finite", "");
            add("start time +inf", Experiment(f64::INFINITY, None), Error, "startTime inf is not finite", "");
            add("stop time before start time", Experiment(1.0, Some(0.5)), Error, "stopTime 0.5 must be finite and >= startTime 1", "");
            add("stop time NaN", Experiment(0.0, Some(f64::NAN)), Error, "stopTime NaN must be finite and >= startTime 0", "");
            add("doStep past the stop time", StepPastStopTime, Error, "step to 0.1 goes beyond the stopTime 0.01", "");
            let (want, message) = m.huge_step;
            add("huge step h = 1e300, model in motion", MovingStep(1e300), want, message, "");

            // FMU states.
            add("deserialize truncated bytes", Deserialize(Spoil::Truncated), Error, "serialized FMU state is truncated", "");
            add("deserialize a flipped byte", Deserialize(Spoil::FlippedByte), Error, "serialized FMU state is corrupt (CRC-32", "");
            add("deserialize empty bytes", Deserialize(Spoil::Empty), Error, "serialized FMU state is truncated (0 bytes", "");
            add("deserialize a state of another model", Deserialize(Spoil::OtherModel(next_model(m.name))), Error, "serialized FMU state belongs to another model", "");
            add("deserialize with trailing bytes", DeserializeTrailingBytes, Error, "serialized FMU state has 16 trailing bytes", "");
            add("raw: serialize into a buffer one byte short", SerializeShortBuffer, Error, "differs from", "");
            add("CS instantiate with a wrong token", WrongToken(Interface::CoSimulation), NoInstance, "does not match this FMU's", "");
            add("ME instantiate with a wrong token", WrongToken(Interface::ModelExchange), NoInstance, "does not match this FMU's", "");

            // Instantiation arguments.
            let no_name = support::Bend { name: Some(c""), ..Default::default() };
            add("CS instantiate with an empty instance name", Instantiate(Interface::CoSimulation, no_name), NoInstance, "instanceName is NULL", "");
            add("ME instantiate with an empty instance name", Instantiate(Interface::ModelExchange, no_name), NoInstance, "instanceName is NULL", "");
            if fmi3 {
                // FMI 3.0 makes the logger optional: the instance exists and fails quietly.
                add("CS without a logger, then get unknown vr", NoLoggerThenFail(Interface::CoSimulation), Error, "", "");
                add("ME without a logger, then get unknown vr", NoLoggerThenFail(Interface::ModelExchange), Error, "", "");
            } else {
                // FMI 2.0's callbacks include the logger: without it the FMU refuses to
                // instantiate, silently (it has nowhere to say why).
                add("CS instantiate without a logger", NoLoggerThenFail(Interface::CoSimulation), NoInstance, "", "");
                add("fmuType neither ME nor CS", Instantiate(Interface::CoSimulation, support::Bend { fmu_type: Some(7), ..Default::default() }), NoInstance, "fmuType 7 is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)", "");
            }

            // Functions the FMUs export but do not provide, and their arguments.
            add("output derivatives with maxOutputDerivativeOrder = 0", OutputDerivative(Named(out)), Error, "OutputDerivatives is not supported: maxOutputDerivativeOrder is 0", "");
            if !fmi3 {
                add("input derivatives with canInterpolateInputs = false", InputDerivative(Named(real_in)), Error, "SetRealInputDerivatives is not supported: canInterpolateInputs is false", "");
                add("cancelStep without an asynchronous step", CancelStep, Error, "CancelStep is not supported", "");
                // Kinds with no value here (not defined for the function, 99, or defined only
                // after an fmi2Pending step, which never happens): Discard, never OK.
                for (f, k) in [("fmi2GetStatus", 0), ("fmi2GetStatus", 99), ("fmi2GetRealStatus", 0), ("fmi2GetRealStatus", 99), ("fmi2GetIntegerStatus", 0), ("fmi2GetBooleanStatus", 2), ("fmi2GetStringStatus", 1)] {
                    let message = if f == "fmi2GetRealStatus" || f == "fmi2GetBooleanStatus" { format!("status kind {k} has no") } else { "fmi2DoStep never returns fmi2Pending".to_string() };
                    add("status query of a kind without a value", StatusQuery(f, k), Discard, &message, "");
                }
            }
            if directional {
                add("directional derivative of an unknown vr", DirectionalDerivative(Unknown(9999), Named(real_in)), Error, "unknown value reference 9999 is neither a state derivative nor a state", "");
                add("directional derivative w.r.t. an unknown vr", DirectionalDerivative(Named(out), Unknown(9999)), Error, "known value reference 9999 is neither a continuous state nor a Real input", "");
                add("directional derivative of a parameter", DirectionalDerivative(Named(p), Named(real_in)), Error, "unknown {var} is neither a state derivative nor a state", p);
            } else {
                add("directional derivative without providesDirectionalDerivative", DirectionalDerivative(Named(out), Named(p)), Error, "GetDirectionalDerivative is not supported: providesDirectionalDerivative is false", "");
            }
            if fmi3 {
                if let Some((en, _)) = m.enumeration {
                    add("fmi3GetInt32 on an enumeration", GetInt32(Named(en)), Error, "FMI 3.0 accesses enumerations with fmi3GetInt64", "");
                }
                add("fmi3GetInt32 on a Float64", GetInt32(Named(out)), Error, "is {var} of type Real, not Integer", out);
            }
            add("tolerance NaN", Tolerance(f64::NAN), Error, "tolerance NaN must be finite and > 0", "");
            add("tolerance < 0", Tolerance(-1.0), Error, "tolerance -1 must be finite and > 0", "");
            add("tolerance = 0", Tolerance(0.0), Error, "tolerance 0 must be finite and > 0", "");

            // After a Discarded step (the arms' huge step).
            if m.huge_step.0 == Discard {
                if fmi3 {
                    add("huge step: lastSuccessfulTime inside the step", RawHugeStep, Discard, "after the most work one call may do", "");
                    // The importer keeps the time a discarded step reached.
                    add("lastSuccessfulTime after a Discard", AfterDiscard(Discarded::LastSuccessfulTime), Ok, "", "");
                } else {
                    add("lastSuccessfulTime after a Discard", AfterDiscard(Discarded::LastSuccessfulTime), Ok, "", "");
                    add("doStep after a Discard", AfterDiscard(Discarded::DoStep), Error, "DoStep is not allowed in state step failed (discarded)", "");
                }
                add("get outputs after a Discard", AfterDiscard(Discarded::GetReal), Ok, "", "");
                add("terminate after a Discard", AfterDiscard(Discarded::Terminate), Ok, "", "");
            }

            // The error state: refused until reset, which leads back to a working instance.
            add("doStep after an Error", AfterError(Then::DoStep), Error, after_error, "");
            add("setReal after an Error", AfterError(Then::SetReal(Named(real_in))), Error, after_error, "");
            add("reset after an Error, then initialize and step", AfterError(Then::ResetAndRun), Ok, "", "");

            // FMI 3.0 only.
            if fmi3 {
                add("updateDiscreteStates in Step Mode", UpdateDiscreteStatesInStepMode, Error, "UpdateDiscreteStates is not allowed in state initialized (stepping)", "");
                add("enterEventMode in Event Mode", EnterEventModeInEventMode, Error, "EnterEventMode is not allowed in state event mode", "");
                add("doStep in Event Mode", DoStepInEventMode, Error, "DoStep is not allowed in state event mode", "");
                add("enterStepMode in Step Mode", EnterStepModeInStepMode, Error, "EnterStepMode is not allowed in state initialized (stepping)", "");
                add("raw: enterEventMode without Event Mode in use", RawEnterEventModeWithoutEventMode, Error, "the instance was created with eventModeUsed = false", "");
                add("getNominalsOfContinuousStates in Instantiated", NominalsInInstantiated, Error, "GetNominalsOfContinuousStates is not allowed in state instantiated", "");
            }
        }
    }
    all
}

/// The FMU's Co-Simulation capability flag.
fn provides_directional_derivatives(
    ctx: &Context,
    model: &'static str,
    version: FmiVersion,
) -> bool {
    ctx.targets
        .get(&(model, version == FmiVersion::Fmi3))
        .and_then(|t| t.fmu.description().co_simulation.as_ref())
        .is_some_and(|c| c.provides_directional_derivative)
}

/// The model after `name` in [`MODELS`] (cyclically): whose state is foreign to `name`.
fn next_model(name: &str) -> &'static str {
    let i = MODELS.iter().position(|m| m.name == name).unwrap_or(0);
    MODELS[(i + 1) % MODELS.len()].name
}

/// One FMU of the catalogue, opened once, with a serialized state of an initialized instance.
struct Target {
    fmu: Fmu,
    raw: RawFmu,
    state: Vec<u8>,
}

/// A model and whether it is the FMI 3.0 FMU.
type Key = (&'static str, bool);

struct Context {
    targets: HashMap<Key, Target>,
}

fn fmu_path(model: &str, version: FmiVersion) -> PathBuf {
    let root = harness::package::workspace_root();
    let out = harness::package::output_dir(&root, false);
    match version {
        FmiVersion::Fmi2 => out.join(format!("{model}.fmu")),
        FmiVersion::Fmi3 => harness::package::fmi3_dir(&out).join(format!("{model}.fmu")),
    }
}

fn e(err: ImportError) -> String {
    err.to_string()
}

fn open_target(model: &'static str, version: FmiVersion) -> Result<Target, String> {
    let path = fmu_path(model, version);
    let fmu = Fmu::open(&path).map_err(e)?;
    let raw = RawFmu::open(&fmu)?;
    let mut inst = fmu
        .instantiate("state", InstanceOptions::default())
        .map_err(e)?;
    initialize(&mut inst).map_err(e)?;
    inst.do_step(0.0, 1e-3, true).map_err(e)?;
    let s = inst.get_fmu_state().map_err(e)?;
    let state = inst.serialize_fmu_state(&s).map_err(e)?;
    inst.free_fmu_state(s).map_err(e)?;
    Ok(Target { fmu, raw, state })
}

/// The catalogue's FMUs, packaged (all models) if one is missing.
fn context() -> Context {
    let missing = MODELS.iter().any(|m| {
        [FmiVersion::Fmi2, FmiVersion::Fmi3]
            .iter()
            .any(|&v| !fmu_path(m.name, v).is_file())
    });
    if missing {
        let root = harness::package::workspace_root();
        let out = harness::package::output_dir(&root, false);
        harness::package::package(&root, &harness::registry::models(), &out, false).unwrap();
    }
    let mut targets = HashMap::new();
    for m in MODELS {
        for v in [FmiVersion::Fmi2, FmiVersion::Fmi3] {
            let t = open_target(m.name, v)
                .unwrap_or_else(|err| panic!("{} ({v:?}): cannot set up: {err}", m.name));
            targets.insert((m.name, v == FmiVersion::Fmi3), t);
        }
    }
    Context { targets }
}

fn initialize(inst: &mut Instance) -> Result<(), ImportError> {
    inst.setup_experiment(None, 0.0, None)?;
    inst.enter_initialization_mode()?;
    inst.exit_initialization_mode()
}

fn vr(fmu: &Fmu, var: Var) -> Result<u32, String> {
    match var {
        Var::Unknown(vr) => Ok(vr),
        Var::Named(name) => fmu
            .description()
            .variable(name)
            .map(|v| v.value_reference)
            .ok_or_else(|| format!("model has no variable {name}")),
    }
}

/// Value references of the model's Real outputs.
fn real_outputs(fmu: &Fmu) -> Vec<u32> {
    fmu.description()
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output && v.ty.base() == BaseType::Real)
        .map(|v| v.value_reference)
        .collect()
}

/// A Co-Simulation instance that also logs warnings and discards, brought to `at`.
fn cs_at(fmu: &Fmu, modes: CoSimulationOptions, at: At) -> Result<Instance, String> {
    let mut inst = fmu
        .instantiate_with("bad", InstanceOptions::default(), modes)
        .map_err(e)?;
    inst.set_debug_logging(true, &["logStatusWarning", "logStatusDiscard"])
        .map_err(e)?;
    match at {
        At::Instantiated => {}
        At::Initialized => initialize(&mut inst).map_err(e)?,
        At::Terminated => {
            initialize(&mut inst).map_err(e)?;
            inst.terminate().map_err(e)?;
        }
    }
    Ok(inst)
}

/// An initialized Co-Simulation instance with the model set in motion (its `moving` values).
fn moving(fmu: &Fmu, model: &Model) -> Result<Instance, String> {
    let mut inst = cs(fmu, At::Instantiated)?;
    for (name, value) in model.moving {
        let vr = vr(fmu, Var::Named(name))?;
        inst.set_real(&[vr], &[*value]).map_err(e)?;
    }
    initialize(&mut inst).map_err(e)?;
    Ok(inst)
}

fn cs(fmu: &Fmu, at: At) -> Result<Instance, String> {
    cs_at(fmu, CoSimulationOptions::default(), at)
}

/// Runs the call under test on `inst`: its status and the messages logged during it.
fn under_test<T>(
    inst: &mut Instance,
    call: impl FnOnce(&mut Instance) -> Result<T, ImportError>,
) -> (Got, Vec<String>) {
    inst.clear_log();
    let result = call(inst);
    let log = inst.log();
    let warned = log.iter().any(|m| m.status == Status::Warning);
    let got = match result {
        Ok(_) if warned => Got::Status(Status::Warning),
        Ok(_) => Got::Status(Status::Ok),
        Err(err) => match err.status() {
            Some(s) => Got::Status(s),
            None => Got::Host(err.to_string()),
        },
    };
    (got, log.iter().map(ToString::to_string).collect())
}

fn raw_status(status: i32) -> Got {
    Got::Status(Status::from_raw(status))
}

/// A Model Exchange instance in Continuous-Time Mode.
fn me_continuous(fmu: &Fmu) -> Result<MeInstance, String> {
    let mut me = MeInstance::new(fmu, "bad").map_err(e)?;
    me.enter_initialization_mode(None, 0.0, None).map_err(e)?;
    me.exit_initialization_mode().map_err(e)?;
    // The initial event iteration, as a host runs it before leaving Event Mode.
    for _ in 0..100 {
        if !me
            .update_discrete_states()
            .map_err(e)?
            .discrete_states_need_update
        {
            break;
        }
    }
    me.enter_continuous_time_mode().map_err(e)?;
    Ok(me)
}

fn me_under_test<T>(
    me: &mut MeInstance,
    call: impl FnOnce(&mut MeInstance) -> Result<T, ImportError>,
) -> (Got, Vec<String>) {
    let before = me.log().len();
    let result = call(me);
    let log: Vec<String> = me
        .log()
        .iter()
        .skip(before)
        .map(ToString::to_string)
        .collect();
    let got = match result {
        Ok(_) => Got::Status(Status::Ok),
        Err(err) => match err.status() {
            Some(s) => Got::Status(s),
            None => Got::Host(err.to_string()),
        },
    };
    (got, log)
}

fn run(case: &Case, ctx: &Context) -> Result<(Got, Vec<String>), String> {
    let t = &ctx.targets[&(case.model, case.version == FmiVersion::Fmi3)];
    let fmu = &t.fmu;
    let model = MODELS
        .iter()
        .find(|m| m.name == case.model)
        .ok_or("unknown model")?;
    Ok(match case.probe.clone() {
        Probe::GetReal(at, var) => {
            let vr = vr(fmu, var)?;
            let mut inst = cs(fmu, at)?;
            under_test(&mut inst, |i| i.get_real(&[vr]))
        }
        Probe::SetReal(at, var, value) => {
            let vr = vr(fmu, var)?;
            let mut inst = cs(fmu, at)?;
            under_test(&mut inst, |i| i.set_real(&[vr], &[value]))
        }
        Probe::SetThenInitialize(var, value) => {
            let vr = vr(fmu, var)?;
            let mut inst = cs(fmu, At::Instantiated)?;
            inst.set_real(&[vr], &[value]).map_err(e)?;
            under_test(&mut inst, initialize)
        }
        Probe::SetInteger(at, var, value) => {
            let vr = vr(fmu, var)?;
            let mut inst = cs(fmu, at)?;
            under_test(&mut inst, |i| i.set_integer(&[vr], &[value]))
        }
        Probe::GetNone(at) => {
            let mut inst = cs(fmu, at)?;
            under_test(&mut inst, |i| i.get_real(&[]))
        }
        Probe::SetNone(at) => {
            let mut inst = cs(fmu, at)?;
            under_test(&mut inst, |i| i.set_real(&[], &[]))
        }
        Probe::NullVrs => {
            let mut inst = raw_initialized(t, Interface::CoSimulation)?;
            let mut out = [0.0; 4];
            let s = inst.get_real(None, 1, Some(&mut out), 1)?;
            (raw_status(s), inst.take_log())
        }
        Probe::NullValuesGet => {
            let vr = vr(fmu, Var::Named(model.output))?;
            let mut inst = raw_initialized(t, Interface::CoSimulation)?;
            let s = inst.get_real(Some(&[vr]), 1, None, 1)?;
            (raw_status(s), inst.take_log())
        }
        Probe::NullValuesSet(var) => {
            let vr = vr(fmu, var)?;
            let mut inst = raw_instantiated(t, Interface::CoSimulation)?;
            let s = inst.set_real(Some(&[vr]), 1, None, 1)?;
            (raw_status(s), inst.take_log())
        }
        Probe::SetCountMismatch(var) => {
            let vr = vr(fmu, var)?;
            let mut inst = raw_instantiated(t, Interface::CoSimulation)?;
            let s = inst.set_real(Some(&[vr]), 1, Some(&[1.0, 2.0]), 2)?;
            (raw_status(s), inst.take_log())
        }
        Probe::GetCountMismatch(var) => {
            let vr = vr(fmu, var)?;
            let mut inst = raw_initialized(t, Interface::CoSimulation)?;
            let mut out = [0.0; 4];
            let s = inst.get_real(Some(&[vr]), 1, Some(&mut out), 0)?;
            (raw_status(s), inst.take_log())
        }
        Probe::MeSetInteger(var, value) => {
            let vr = vr(fmu, var)?;
            let mut me = me_continuous(fmu)?;
            me_under_test(&mut me, |m| m.set_integer(&[vr], &[value]))
        }
        Probe::MeSetBoolean(var, value) => {
            let vr = vr(fmu, var)?;
            let mut me = me_continuous(fmu)?;
            me_under_test(&mut me, |m| m.set_boolean(&[vr], &[value]))
        }
        Probe::DoStep { at, t, h } => {
            let mut inst = cs(fmu, at)?;
            under_test(&mut inst, |i| i.do_step(t, h, true))
        }
        Probe::MovingStep(h) => {
            let mut inst = moving(fmu, model)?;
            let (got, log) = under_test(&mut inst, |i| i.do_step(0.0, h, true));
            // A step the FMU accepts must leave finite outputs.
            if got == Got::Status(Status::Ok) {
                let outputs = real_outputs(fmu);
                let values = inst.get_real(&outputs).map_err(e)?;
                if let Some((vr, x)) = outputs.iter().zip(&values).find(|(_, x)| !x.is_finite()) {
                    return Ok((Got::Host(format!("OK, but output vr {vr} is {x}")), log));
                }
            }
            (got, log)
        }
        Probe::EnterInitializationTwice => {
            let mut inst = cs(fmu, At::Instantiated)?;
            inst.setup_experiment(None, 0.0, None).map_err(e)?;
            inst.enter_initialization_mode().map_err(e)?;
            under_test(&mut inst, Instance::enter_initialization_mode)
        }
        Probe::TerminateBeforeInitialization => {
            let mut inst = cs(fmu, At::Instantiated)?;
            under_test(&mut inst, Instance::terminate)
        }
        Probe::LastSuccessfulTimeBeforeInitialization => {
            let mut inst = cs(fmu, At::Instantiated)?;
            under_test(&mut inst, Instance::last_successful_time)
        }
        Probe::LastSuccessfulTimeBeforeFirstStep => {
            let mut inst = cs(fmu, At::Instantiated)?;
            inst.setup_experiment(None, 0.25, None).map_err(e)?;
            inst.enter_initialization_mode().map_err(e)?;
            inst.exit_initialization_mode().map_err(e)?;
            let (got, log) = under_test(&mut inst, Instance::last_successful_time);
            let t = inst.last_successful_time().map_err(e)?;
            if got == Got::Status(Status::Ok) && t != 0.25 {
                return Ok((Got::Host(format!("OK, but lastSuccessfulTime = {t}")), log));
            }
            (got, log)
        }
        Probe::SetTimeOnCoSimulation => {
            let mut inst = raw_initialized(t, Interface::CoSimulation)?;
            let s = inst.set_time(0.5)?;
            (raw_status(s), inst.take_log())
        }
        Probe::GetContinuousStatesOnCoSimulation => {
            let mut inst = raw_initialized(t, Interface::CoSimulation)?;
            let s = inst.get_continuous_states()?;
            (raw_status(s), inst.take_log())
        }
        Probe::DoStepOnModelExchange => {
            let mut inst = raw_initialized(t, Interface::ModelExchange)?;
            let s = inst.do_step(0.0, 1e-3)?;
            (raw_status(s), inst.take_log())
        }
        Probe::WrongToken(interface) => {
            let token = "{00000000-0000-0000-0000-000000000000}";
            match t.raw.instantiate(interface, token)? {
                Ok(inst) => (Got::Status(Status::Ok), inst.take_log()),
                Err(log) => (Got::NoInstance, log),
            }
        }
        Probe::Deserialize(spoil) => {
            let bytes = match spoil {
                Spoil::Truncated => t.state[..t.state.len() / 2].to_vec(),
                Spoil::FlippedByte => {
                    let mut b = t.state.clone();
                    let mid = b.len() / 2;
                    b[mid] ^= 0x5a;
                    b
                }
                Spoil::Empty => Vec::new(),
                Spoil::OtherModel(other) => ctx.targets[&(other, case.version == FmiVersion::Fmi3)]
                    .state
                    .clone(),
            };
            let mut inst = cs(fmu, At::Initialized)?;
            under_test(&mut inst, |i| {
                let s = i.deserialize_fmu_state(&bytes)?;
                i.free_fmu_state(s)
            })
        }
        Probe::AfterError(then) => {
            let mut inst = cs(fmu, At::Initialized)?;
            if inst.set_real(&[9999], &[1.0]).is_ok() {
                return Err("setting value reference 9999 did not fail".into());
            }
            match then {
                Then::DoStep => under_test(&mut inst, |i| i.do_step(0.0, 1e-3, true)),
                Then::SetReal(var) => {
                    let vr = vr(fmu, var)?;
                    under_test(&mut inst, |i| i.set_real(&[vr], &[0.5]))
                }
                Then::ResetAndRun => under_test(&mut inst, |i| {
                    i.reset()?;
                    initialize(i)?;
                    i.do_step(0.0, 1e-3, true)
                }),
            }
        }
        Probe::Extreme(sets, steps) => {
            let mut inst = cs(fmu, At::Instantiated)?;
            for (var, value) in sets {
                let vr = vr(fmu, var)?;
                inst.set_real(&[vr], &[value]).map_err(e)?;
            }
            finite_run(fmu, &mut inst, steps)?
        }
        Probe::SetIntegerThenInitialize(var, value) => {
            let vr = vr(fmu, var)?;
            let mut inst = cs(fmu, At::Instantiated)?;
            inst.set_integer(&[vr], &[value]).map_err(e)?;
            under_test(&mut inst, initialize)
        }
        Probe::Experiment(start, stop) => {
            let mut inst = cs(fmu, At::Instantiated)?;
            under_test(&mut inst, |i| {
                i.setup_experiment(None, start, stop)?;
                i.enter_initialization_mode()?;
                i.exit_initialization_mode()
            })
        }
        Probe::StepPastStopTime => {
            let mut inst = cs(fmu, At::Instantiated)?;
            inst.setup_experiment(None, 0.0, Some(0.01)).map_err(e)?;
            inst.enter_initialization_mode().map_err(e)?;
            inst.exit_initialization_mode().map_err(e)?;
            under_test(&mut inst, |i| i.do_step(0.0, 0.1, true))
        }
        Probe::SetDebugLogging(category) => {
            let mut inst = cs(fmu, At::Instantiated)?;
            under_test(&mut inst, |i| i.set_debug_logging(true, &[category]))
        }
        Probe::TerminateTwice => {
            let mut inst = cs(fmu, At::Terminated)?;
            under_test(&mut inst, Instance::terminate)
        }
        Probe::ExitInitializationWithoutEnter => {
            let mut inst = cs(fmu, At::Instantiated)?;
            under_test(&mut inst, Instance::exit_initialization_mode)
        }
        Probe::SetupExperimentInInitializationMode => {
            let mut inst = cs(fmu, At::Instantiated)?;
            inst.setup_experiment(None, 0.0, None).map_err(e)?;
            inst.enter_initialization_mode().map_err(e)?;
            under_test(&mut inst, |i| i.setup_experiment(None, 0.0, None))
        }
        Probe::DeserializeTrailingBytes => {
            let mut bytes = t.state.clone();
            bytes.extend([0u8; 16]);
            let mut inst = cs(fmu, At::Initialized)?;
            under_test(&mut inst, |i| {
                let s = i.deserialize_fmu_state(&bytes)?;
                i.free_fmu_state(s)
            })
        }
        Probe::SerializeShortBuffer => {
            let mut inst = raw_initialized(t, Interface::CoSimulation)?;
            let s = inst.serialize_short(1)?;
            (raw_status(s), inst.take_log())
        }
        Probe::RawSetRealOn(var) => {
            let vr = vr(fmu, var)?;
            let mut inst = raw_instantiated(t, Interface::CoSimulation)?;
            let s = inst.set_real(Some(&[vr]), 1, Some(&[1.0]), 1)?;
            (raw_status(s), inst.take_log())
        }
        Probe::StatusQuery(function, kind) => {
            let bend = support::Bend {
                logging_on: true,
                ..Default::default()
            };
            let mut inst = t
                .raw
                .instantiate_with(Interface::CoSimulation, t.raw.token(), &bend)?
                .map_err(|log| format!("instantiation failed: {log:?}"))?;
            if inst.initialize()? != 0 {
                return Err(format!("initialization failed: {:?}", inst.take_log()));
            }
            let s = inst.do_step(0.0, 1e-3)?;
            if s != 0 {
                return Err(format!("the step returned {s}"));
            }
            let s = inst.status_query(function, kind)?;
            (raw_status(s), inst.take_log())
        }
        Probe::CancelStep => {
            let mut inst = cs(fmu, At::Initialized)?;
            inst.do_step(0.0, 1e-3, true).map_err(e)?;
            under_test(&mut inst, Instance::cancel_step)
        }
        Probe::InputDerivative(var) => {
            let vr = vr(fmu, var)?;
            let mut inst = raw_initialized(t, Interface::CoSimulation)?;
            let s = inst.set_input_derivative(vr)?;
            (raw_status(s), inst.take_log())
        }
        Probe::OutputDerivative(var) => {
            let vr = vr(fmu, var)?;
            let mut inst = raw_initialized(t, Interface::CoSimulation)?;
            let s = inst.get_output_derivative(vr)?;
            (raw_status(s), inst.take_log())
        }
        Probe::DirectionalDerivative(unknown, known) => {
            let (u, k) = (vr(fmu, unknown)?, vr(fmu, known)?);
            let mut inst = raw_initialized(t, Interface::CoSimulation)?;
            let s = inst.directional_derivative(u, k)?;
            (raw_status(s), inst.take_log())
        }
        Probe::GetInt32(var) => {
            let vr = vr(fmu, var)?;
            let mut inst = raw_initialized(t, Interface::CoSimulation)?;
            let s = inst.get_int32(vr)?;
            (raw_status(s), inst.take_log())
        }
        Probe::Instantiate(interface, bend) => {
            match t.raw.instantiate_with(interface, t.raw.token(), &bend)? {
                Ok(inst) => (Got::Status(Status::Ok), inst.take_log()),
                Err(log) => (Got::NoInstance, log),
            }
        }
        Probe::NoLoggerThenFail(interface) => {
            let bend = support::Bend {
                no_logger: true,
                ..Default::default()
            };
            match t.raw.instantiate_with(interface, t.raw.token(), &bend)? {
                Ok(mut inst) => {
                    let mut out = [0.0];
                    let s = inst.get_real(Some(&[9999]), 1, Some(&mut out), 1)?;
                    (raw_status(s), inst.take_log())
                }
                Err(log) => (Got::NoInstance, log),
            }
        }
        Probe::RawHugeStep => {
            let bend = support::Bend {
                logging_on: true,
                ..Default::default()
            };
            let mut inst = t
                .raw
                .instantiate_with(Interface::CoSimulation, t.raw.token(), &bend)?
                .map_err(|log| format!("instantiation failed: {log:?}"))?;
            for (name, value) in model.moving {
                let vr = vr(fmu, Var::Named(name))?;
                if inst.set_real(Some(&[vr]), 1, Some(&[*value]), 1)? != 0 {
                    return Err(format!("setting {name} failed: {:?}", inst.take_log()));
                }
            }
            if inst.initialize()? != 0 {
                return Err(format!("initialization failed: {:?}", inst.take_log()));
            }
            inst.take_log();
            let (s, last) = inst.do_step_reporting(0.0, 1e300)?;
            let log = inst.take_log();
            if !(last > 0.0 && last < 1e300) {
                return Ok((
                    Got::Host(format!(
                        "{}, but lastSuccessfulTime = {last}",
                        Status::from_raw(s)
                    )),
                    log,
                ));
            }
            (raw_status(s), log)
        }
        Probe::Tolerance(tolerance) => {
            let mut inst = cs(fmu, At::Instantiated)?;
            under_test(&mut inst, |i| {
                i.setup_experiment(Some(tolerance), 0.0, None)?;
                i.enter_initialization_mode()?;
                i.exit_initialization_mode()
            })
        }
        Probe::AfterDiscard(then) => {
            let mut inst = moving(fmu, model)?;
            match inst.do_step(0.0, 1e300, true).map_err(|err| err.status()) {
                Err(Some(Status::Discard)) => {}
                other => return Err(format!("the huge step did not return Discard: {other:?}")),
            }
            match then {
                Discarded::DoStep => under_test(&mut inst, |i| i.do_step(0.0, 1e-3, true)),
                Discarded::GetReal => {
                    let outputs = real_outputs(fmu);
                    under_test(&mut inst, |i| i.get_real(&outputs))
                }
                Discarded::Terminate => under_test(&mut inst, Instance::terminate),
                Discarded::LastSuccessfulTime => {
                    let (got, log) = under_test(&mut inst, Instance::last_successful_time);
                    let t = inst.last_successful_time().map_err(e)?;
                    if got == Got::Status(Status::Ok) && !(t > 0.0 && t < 1e300) {
                        return Ok((Got::Host(format!("OK, but lastSuccessfulTime = {t}")), log));
                    }
                    (got, log)
                }
            }
        }
        Probe::DoStepInEventMode => {
            let mut inst = cs_at(fmu, EVENTS, At::Initialized)?;
            inst.enter_event_mode().map_err(e)?;
            under_test(&mut inst, |i| i.do_step(0.0, 1e-3, true))
        }
        Probe::EnterStepModeInStepMode => {
            let mut inst = cs_at(fmu, EVENTS, At::Initialized)?;
            under_test(&mut inst, Instance::enter_step_mode)
        }
        Probe::RawEnterEventModeWithoutEventMode => {
            let mut inst = raw_initialized(t, Interface::CoSimulation)?;
            let s = inst.enter_event_mode()?;
            (raw_status(s), inst.take_log())
        }
        Probe::UpdateDiscreteStatesInStepMode => {
            let mut inst = cs_at(fmu, EVENTS, At::Initialized)?;
            under_test(&mut inst, Instance::update_discrete_states)
        }
        Probe::EnterEventModeInEventMode => {
            let mut inst = cs_at(fmu, EVENTS, At::Initialized)?;
            inst.enter_event_mode().map_err(e)?;
            under_test(&mut inst, Instance::enter_event_mode)
        }
        Probe::NominalsInInstantiated => {
            let mut inst = raw_instantiated(t, Interface::ModelExchange)?;
            let s = inst.get_nominals()?;
            (raw_status(s), inst.take_log())
        }
    })
}

/// Initializes and takes `steps` steps of 1 ms: the first status that is not OK, else OK if
/// every Real output stayed finite.
fn finite_run(fmu: &Fmu, inst: &mut Instance, steps: usize) -> Result<(Got, Vec<String>), String> {
    let outputs = real_outputs(fmu);
    let mut all = Vec::new();
    let (got, log) = under_test(inst, initialize);
    all.extend(log);
    if got != Got::Status(Status::Ok) {
        return Ok((got, all));
    }
    for k in 0..steps {
        let t = k as f64 * 1e-3;
        let (got, log) = under_test(inst, |i| i.do_step(t, 1e-3, true));
        all.extend(log);
        if got != Got::Status(Status::Ok) {
            return Ok((got, all));
        }
        let values = inst.get_real(&outputs).map_err(e)?;
        if let Some((vr, x)) = outputs.iter().zip(&values).find(|(_, x)| !x.is_finite()) {
            return Ok((
                Got::Host(format!("OK at t = {}, but output vr {vr} is {x}", t + 1e-3)),
                all,
            ));
        }
    }
    Ok((Got::Status(Status::Ok), all))
}

const EVENTS: CoSimulationOptions = CoSimulationOptions {
    event_mode_used: true,
    early_return_allowed: false,
};

fn raw_instantiated(t: &Target, interface: Interface) -> Result<support::RawInstance<'_>, String> {
    t.raw
        .instantiate(interface, t.raw.token())?
        .map_err(|log| format!("instantiation failed: {log:?}"))
}

fn raw_initialized(t: &Target, interface: Interface) -> Result<support::RawInstance<'_>, String> {
    let mut inst = raw_instantiated(t, interface)?;
    let s = inst.initialize()?;
    if s != 0 {
        return Err(format!(
            "initialization returned {}: {:?}",
            Status::from_raw(s),
            inst.take_log()
        ));
    }
    inst.take_log();
    Ok(inst)
}

/// A case that hangs longer than this fails.
const DEADLINE: Duration = Duration::from_secs(10);

fn label(version: FmiVersion) -> &'static str {
    match version {
        FmiVersion::Fmi2 => "FMI 2.0",
        FmiVersion::Fmi3 => "FMI 3.0",
    }
}

/// Cases run at the same time (each on its own instances): the Discarded huge steps take
/// most of the time.
const PARALLEL: usize = 2;

type Outcome = Result<(Got, Vec<String>), String>;

/// A running case: its index, start and the channel its result arrives on.
type Running = (usize, Instant, mpsc::Receiver<Outcome>);

/// Waits for a running case until its deadline; the outcome and its run time.
fn finish((_, started, rx): &Running) -> ((Got, Vec<String>), Duration) {
    let outcome = match rx.recv_timeout(DEADLINE.saturating_sub(started.elapsed())) {
        Ok(Ok(outcome)) => outcome,
        Ok(Err(setup)) => (Got::Host(format!("setup failed: {setup}")), Vec::new()),
        Err(_) => (Got::Timeout, Vec::new()),
    };
    (outcome, started.elapsed())
}

#[test]
fn bad_inputs_are_refused_with_a_reason() {
    let begin = Instant::now();
    let ctx = Arc::new(context());
    let cases = cases(&ctx);
    let show = std::env::var_os("BAD_INPUTS_SHOW").is_some();
    let mut failures = Vec::new();
    let mut judge = |case: &Case, (got, log): (Got, Vec<String>), took: Duration| {
        let said = case.message.is_empty() || log.iter().any(|m| m.contains(&case.message));
        let pass = got.matches(case.want, &log) && said;
        let line = format!(
            "{} on {} ({}): want {:?} with {:?}, got {:?}; logged: {:#?}",
            case.name,
            case.model,
            label(case.version),
            case.want,
            case.message,
            got,
            log
        );
        if show {
            let verdict = if pass { "pass" } else { "FAIL" };
            let ms = took.as_secs_f64() * 1e3;
            eprintln!("{verdict} [{ms:.0} ms] {line}");
        }
        if !pass {
            failures.push(line);
        }
    };
    let mut running: std::collections::VecDeque<Running> = std::collections::VecDeque::new();
    for (i, case) in cases.iter().enumerate() {
        if running.len() == PARALLEL {
            if let Some(r) = running.pop_front() {
                let (outcome, took) = finish(&r);
                judge(&cases[r.0], outcome, took);
            }
        }
        let (tx, rx) = mpsc::channel();
        let (c, shared) = (case.clone(), ctx.clone());
        std::thread::spawn(move || {
            let _ = tx.send(run(&c, &shared));
        });
        running.push_back((i, Instant::now(), rx));
    }
    while let Some(r) = running.pop_front() {
        let (outcome, took) = finish(&r);
        judge(&cases[r.0], outcome, took);
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases failed ({:.1} s):\n{}",
        failures.len(),
        cases.len(),
        begin.elapsed().as_secs_f64(),
        failures.join("\n")
    );
}
