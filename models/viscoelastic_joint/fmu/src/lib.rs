//! The ViscoElasticJoint FMU's shared library: every FMI 2.0 and 3.0 function, exported for
//! [`viscoelastic_joint::ViscoElasticJoint`] by the model-independent exporter.

fmu::export_fmi!(viscoelastic_joint::ViscoElasticJoint);
