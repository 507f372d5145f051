//! The exported C ABI against the standard's headers that fmpy ships in the test venv: each
//! function `export_fmi!` emits must have the header's C signature (in the normalized form of
//! `fmi_common::c_type`). The functions are taken as function pointers with inferred argument
//! types, so a changed argument changes the signature compared here, and a changed number of
//! arguments fails to compile.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use fmi_common::c_type::{CType, Signature};
use fmi_common::headers;
use oscillator::Oscillator;

fmu::export_fmi!(Oscillator);

fn signature<F: CType>(name: &str, _: F) -> Signature {
    Signature::of::<F>(name)
}

/// The signature of each listed exported function, its arguments written as `_`.
macro_rules! exported {
    ($module:ident: $($name:ident($($arg:tt),*)),* $(,)?) => {
        vec![$(signature(
            stringify!($name),
            $module::$name as unsafe extern "C" fn($($arg),*) -> _,
        )),*]
    };
}

fn check(version: u8, exported: &[Signature], names: &[&str]) {
    let dir = headers::find_dir().unwrap_or_else(|e| panic!("{e}"));
    let header = headers::function_types(&dir, version).unwrap();
    let mut listed: Vec<&str> = exported.iter().map(|s| s.name.as_str()).collect();
    listed.sort_unstable();
    let mut expected: Vec<&str> = names.to_vec();
    expected.sort_unstable();
    assert_eq!(
        listed, expected,
        "the test lists other functions than the exporter's list"
    );
    let wrong = headers::mismatches(exported, &header);
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn the_fmi2_exports_have_the_signatures_of_fmi2_function_types_h() {
    let exported = exported!(__fmi2_exports:
        fmi2GetTypesPlatform(),
        fmi2GetVersion(),
        fmi2SetDebugLogging(_, _, _, _),
        fmi2Instantiate(_, _, _, _, _, _, _),
        fmi2FreeInstance(_),
        fmi2SetupExperiment(_, _, _, _, _, _),
        fmi2EnterInitializationMode(_),
        fmi2ExitInitializationMode(_),
        fmi2Terminate(_),
        fmi2Reset(_),
        fmi2GetReal(_, _, _, _),
        fmi2GetInteger(_, _, _, _),
        fmi2GetBoolean(_, _, _, _),
        fmi2GetString(_, _, _, _),
        fmi2SetReal(_, _, _, _),
        fmi2SetInteger(_, _, _, _),
        fmi2SetBoolean(_, _, _, _),
        fmi2SetString(_, _, _, _),
        fmi2GetFMUstate(_, _),
        fmi2SetFMUstate(_, _),
        fmi2FreeFMUstate(_, _),
        fmi2SerializedFMUstateSize(_, _, _),
        fmi2SerializeFMUstate(_, _, _, _),
        fmi2DeSerializeFMUstate(_, _, _, _),
        fmi2GetDirectionalDerivative(_, _, _, _, _, _, _),
        fmi2EnterEventMode(_),
        fmi2NewDiscreteStates(_, _),
        fmi2EnterContinuousTimeMode(_),
        fmi2CompletedIntegratorStep(_, _, _, _),
        fmi2SetTime(_, _),
        fmi2SetContinuousStates(_, _, _),
        fmi2GetDerivatives(_, _, _),
        fmi2GetEventIndicators(_, _, _),
        fmi2GetContinuousStates(_, _, _),
        fmi2GetNominalsOfContinuousStates(_, _, _),
        fmi2SetRealInputDerivatives(_, _, _, _, _),
        fmi2GetRealOutputDerivatives(_, _, _, _, _),
        fmi2DoStep(_, _, _, _),
        fmi2CancelStep(_),
        fmi2GetStatus(_, _, _),
        fmi2GetRealStatus(_, _, _),
        fmi2GetIntegerStatus(_, _, _),
        fmi2GetBooleanStatus(_, _, _),
        fmi2GetStringStatus(_, _, _),
    );
    check(2, &exported, &fmu::fmi2::FUNCTIONS);
}

#[test]
fn the_fmi3_exports_have_the_signatures_of_fmi3_function_types_h() {
    let exported = exported!(__fmi3_exports:
        fmi3GetVersion(),
        fmi3SetDebugLogging(_, _, _, _),
        fmi3InstantiateModelExchange(_, _, _, _, _, _, _),
        fmi3InstantiateCoSimulation(_, _, _, _, _, _, _, _, _, _, _, _),
        fmi3InstantiateScheduledExecution(_, _, _, _, _, _, _, _, _, _),
        fmi3FreeInstance(_),
        fmi3EnterInitializationMode(_, _, _, _, _, _),
        fmi3ExitInitializationMode(_),
        fmi3EnterEventMode(_),
        fmi3Terminate(_),
        fmi3Reset(_),
        fmi3GetFloat32(_, _, _, _, _),
        fmi3GetFloat64(_, _, _, _, _),
        fmi3GetInt8(_, _, _, _, _),
        fmi3GetUInt8(_, _, _, _, _),
        fmi3GetInt16(_, _, _, _, _),
        fmi3GetUInt16(_, _, _, _, _),
        fmi3GetInt32(_, _, _, _, _),
        fmi3GetUInt32(_, _, _, _, _),
        fmi3GetInt64(_, _, _, _, _),
        fmi3GetUInt64(_, _, _, _, _),
        fmi3GetBoolean(_, _, _, _, _),
        fmi3GetString(_, _, _, _, _),
        fmi3GetBinary(_, _, _, _, _, _),
        fmi3GetClock(_, _, _, _),
        fmi3SetFloat32(_, _, _, _, _),
        fmi3SetFloat64(_, _, _, _, _),
        fmi3SetInt8(_, _, _, _, _),
        fmi3SetUInt8(_, _, _, _, _),
        fmi3SetInt16(_, _, _, _, _),
        fmi3SetUInt16(_, _, _, _, _),
        fmi3SetInt32(_, _, _, _, _),
        fmi3SetUInt32(_, _, _, _, _),
        fmi3SetInt64(_, _, _, _, _),
        fmi3SetUInt64(_, _, _, _, _),
        fmi3SetBoolean(_, _, _, _, _),
        fmi3SetString(_, _, _, _, _),
        fmi3SetBinary(_, _, _, _, _, _),
        fmi3SetClock(_, _, _, _),
        fmi3GetNumberOfVariableDependencies(_, _, _),
        fmi3GetVariableDependencies(_, _, _, _, _, _, _),
        fmi3GetFMUState(_, _),
        fmi3SetFMUState(_, _),
        fmi3FreeFMUState(_, _),
        fmi3SerializedFMUStateSize(_, _, _),
        fmi3SerializeFMUState(_, _, _, _),
        fmi3DeserializeFMUState(_, _, _, _),
        fmi3GetDirectionalDerivative(_, _, _, _, _, _, _, _, _),
        fmi3GetAdjointDerivative(_, _, _, _, _, _, _, _, _),
        fmi3EnterConfigurationMode(_),
        fmi3ExitConfigurationMode(_),
        fmi3GetIntervalDecimal(_, _, _, _, _),
        fmi3GetIntervalFraction(_, _, _, _, _, _),
        fmi3GetShiftDecimal(_, _, _, _),
        fmi3GetShiftFraction(_, _, _, _, _),
        fmi3SetIntervalDecimal(_, _, _, _),
        fmi3SetIntervalFraction(_, _, _, _, _),
        fmi3SetShiftDecimal(_, _, _, _),
        fmi3SetShiftFraction(_, _, _, _, _),
        fmi3EvaluateDiscreteStates(_),
        fmi3UpdateDiscreteStates(_, _, _, _, _, _, _),
        fmi3EnterContinuousTimeMode(_),
        fmi3CompletedIntegratorStep(_, _, _, _),
        fmi3SetTime(_, _),
        fmi3SetContinuousStates(_, _, _),
        fmi3GetContinuousStateDerivatives(_, _, _),
        fmi3GetEventIndicators(_, _, _),
        fmi3GetContinuousStates(_, _, _),
        fmi3GetNominalsOfContinuousStates(_, _, _),
        fmi3GetNumberOfEventIndicators(_, _),
        fmi3GetNumberOfContinuousStates(_, _),
        fmi3EnterStepMode(_),
        fmi3GetOutputDerivatives(_, _, _, _, _, _),
        fmi3DoStep(_, _, _, _, _, _, _, _),
        fmi3ActivateModelPartition(_, _, _),
    );
    check(3, &exported, &fmu::fmi3::FUNCTIONS);
}
