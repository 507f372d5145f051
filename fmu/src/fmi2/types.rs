//! The C types of `fmi2TypesPlatform.h` and `fmi2FunctionTypes.h` this layer needs, declared
//! once for the exporter and the importer in `fmi_common`.

pub use crate::ffi::status_code;
pub use fmi_common::fmi2::{
    FMI2_CO_SIMULATION, FMI2_DISCARD, FMI2_DO_STEP_STATUS, FMI2_ERROR, FMI2_FALSE, FMI2_FATAL,
    FMI2_LAST_SUCCESSFUL_TIME, FMI2_MODEL_EXCHANGE, FMI2_OK, FMI2_PENDING_STATUS, FMI2_TERMINATED,
    FMI2_TRUE, FMI2_WARNING, Fmi2Boolean, Fmi2Byte, Fmi2CallbackFunctions, Fmi2CallbackLogger,
    Fmi2Component, Fmi2ComponentEnvironment, Fmi2EventInfo, Fmi2FmuState, Fmi2Integer, Fmi2Real,
    Fmi2Status, Fmi2StatusKind, Fmi2String, Fmi2Type, Fmi2ValueReference, boolean,
};

#[cfg(test)]
mod tests {
    use crate::ffi::status_code;
    use crate::log::Status;
    use fmi_common::{fmi2, fmi3};

    #[test]
    fn the_exporters_status_codes_are_the_shared_ones() {
        let codes = [
            Status::Ok,
            Status::Warning,
            Status::Discard,
            Status::Error,
            Status::Fatal,
        ]
        .map(status_code);
        assert_eq!(
            codes,
            [
                fmi2::FMI2_OK,
                fmi2::FMI2_WARNING,
                fmi2::FMI2_DISCARD,
                fmi2::FMI2_ERROR,
                fmi2::FMI2_FATAL
            ]
        );
        assert_eq!(
            codes,
            [
                fmi3::FMI3_OK,
                fmi3::FMI3_WARNING,
                fmi3::FMI3_DISCARD,
                fmi3::FMI3_ERROR,
                fmi3::FMI3_FATAL
            ]
        );
    }
}
