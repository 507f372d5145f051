//! The ModalLimitCycleController FMU's shared library: every FMI 2.0 and 3.0 function, exported for
//! [`modal_controller::ModalLimitCycleController`] by the model-independent exporter.

fmu::export_fmi!(modal_controller::ModalLimitCycleController);
