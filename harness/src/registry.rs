//! Which FMUs `harness package` builds: one entry per model crate, each naming the cargo
//! package of its binary (the model's `fmu/` crate, which emits the C ABI) and the functions
//! that write its FMI 2.0 and FMI 3.0 FMUs (both from the same shared object).

use std::path::Path;

use fmu::package::Binary;

/// Writes the FMU of one model from its built shared objects, one per platform.
pub type WriteFmu = fn(binaries: &[Binary], out: &Path) -> Result<(), String>;

#[derive(Debug, Clone, Copy)]
pub struct Entry {
    /// modelName = modelIdentifier = the FMU's file stem.
    pub model: &'static str,
    /// The cargo package of the FMU's binary (the model crate's `fmu/` crate, which only calls
    /// `fmu::export_fmi!`); its cdylib is `lib<package>.so` (`<package>.dll` on Windows).
    pub package: &'static str,
    pub write: WriteFmu,
    /// Writes the FMI 3.0 FMU (`target/fmus/fmi3/<model>.fmu`).
    pub write3: WriteFmu,
}

/// Packages model `M` with the exporter's packaging and no extra documentation.
pub fn write<M: fmu::Model>(binaries: &[Binary], out: &Path) -> Result<(), String> {
    fmu::package::write_fmu::<M>(binaries, out, &[])
}

/// Packages model `M` as an FMI 3.0 FMU with the exporter's packaging.
pub fn write3<M: fmu::Model>(binaries: &[Binary], out: &Path) -> Result<(), String> {
    fmu::package::write_fmu3::<M>(binaries, out, &[])
}

/// The project's models, packaged into `target/fmus/` and `target/fmus/fmi3/`.
///
/// To add a model: add its crate to harness/Cargo.toml `[dependencies]`, give it an `fmu/`
/// crate whose lib.rs is `fmu::export_fmi!(my_model::MyModel);` (the FMI 2.0 and 3.0 functions)
/// and one line here, e.g.
/// `Entry { model: "Thrower", package: "thrower_fmu", write: write::<thrower::Thrower>,
/// write3: write3::<thrower::Thrower> },`.
pub const MODELS: &[Entry] = &[
    // --- model entries go here ---
    Entry {
        model: "Thrower",
        package: "thrower_fmu",
        write: write::<thrower::Thrower>,
        write3: write3::<thrower::Thrower>,
    },
    Entry {
        model: "ViscoElasticJoint",
        package: "viscoelastic_joint_fmu",
        write: write::<viscoelastic_joint::ViscoElasticJoint>,
        write3: write3::<viscoelastic_joint::ViscoElasticJoint>,
    },
    Entry {
        model: "OptimalExcitation",
        package: "optimal_excitation_fmu",
        write: write::<optimal_excitation::OptimalExcitation>,
        write3: write3::<optimal_excitation::OptimalExcitation>,
    },
    Entry {
        model: "ModalArm",
        package: "modal_arm_fmu",
        write: write::<modal_arm::ModalArm>,
        write3: write3::<modal_arm::ModalArm>,
    },
    Entry {
        model: "VsaArm",
        package: "vsa_arm_fmu",
        write: write::<vsa_arm::VsaArm>,
        write3: write3::<vsa_arm::VsaArm>,
    },
    Entry {
        model: "ModalLimitCycleController",
        package: "modal_controller_fmu",
        write: write::<modal_controller::ModalLimitCycleController>,
        write3: write3::<modal_controller::ModalLimitCycleController>,
    },
];

/// FMUs built only for tests, packaged into `target/test-fmus/` by `harness package --fixtures`.
pub const FIXTURES: &[Entry] = &[Entry {
    model: "Oscillator",
    package: "oscillator_fmu",
    write: write::<oscillator::Oscillator>,
    write3: write3::<oscillator::Oscillator>,
}];

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn names_are_unique_and_match_the_models() {
        let mut models = HashSet::new();
        let mut packages = HashSet::new();
        for e in MODELS.iter().chain(FIXTURES) {
            assert!(models.insert(e.model), "model {} listed twice", e.model);
            assert!(
                packages.insert(e.package),
                "package {} listed twice",
                e.package
            );
        }
        assert_eq!(
            <oscillator::Oscillator as fmu::Model>::INFO.name,
            FIXTURES[0].model
        );
    }
}
