//! The OptimalExcitation FMU's shared library: every FMI 2.0 and 3.0 function, exported for
//! [`optimal_excitation::OptimalExcitation`] by the model-independent exporter.

fmu::export_fmi!(optimal_excitation::OptimalExcitation);
