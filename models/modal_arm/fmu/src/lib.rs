//! The ModalArm FMU's shared library: every FMI 2.0 and 3.0 function, exported for
//! [`modal_arm::ModalArm`] by the model-independent exporter.

fmu::export_fmi!(modal_arm::ModalArm);
