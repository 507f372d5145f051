//! The Thrower FMU's shared library: every FMI 2.0 and 3.0 function, exported for
//! [`thrower::Thrower`] by the model-independent exporter.

fmu::export_fmi!(thrower::Thrower);
