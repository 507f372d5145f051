//! The VsaArm FMU's shared library: every FMI 2.0 and 3.0 function, exported for
//! [`vsa_arm::VsaArm`] by the model-independent exporter.

fmu::export_fmi!(vsa_arm::VsaArm);
