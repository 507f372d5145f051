//! Which FMUs `harness package` builds: one entry per model crate, each naming the cargo
//! package (whose `export` feature emits the C ABI) and the function that writes its FMU.

use std::path::Path;

/// Writes the FMU of one model from its built shared object.
pub type WriteFmu = fn(shared_object: &Path, out: &Path) -> Result<(), String>;

#[derive(Debug, Clone, Copy)]
pub struct Entry {
    /// modelName = modelIdentifier = the FMU's file stem.
    pub model: &'static str,
    /// Cargo package name; its cdylib is `lib<package>.so`.
    pub package: &'static str,
    pub write: WriteFmu,
}

/// Packages model `M` with the exporter's packaging and no extra documentation.
pub fn write<M: fmu::Model>(shared_object: &Path, out: &Path) -> Result<(), String> {
    fmu::package::write_fmu::<M>(shared_object, out, &[])
}

/// The project's models, packaged into `target/fmus/`.
///
/// To add a model: add its crate to harness/Cargo.toml `[dependencies]` (without the `export`
/// feature) and one line here, e.g.
/// `Entry { model: "Thrower", package: "thrower", write: write::<thrower::Thrower> },`
pub const MODELS: &[Entry] = &[
    // --- model entries go here ---
    Entry {
        model: "Thrower",
        package: "thrower",
        write: write::<thrower::Thrower>,
    },
    Entry {
        model: "ViscoElasticJoint",
        package: "viscoelastic_joint",
        write: write::<viscoelastic_joint::ViscoElasticJoint>,
    },
    Entry {
        model: "OptimalExcitation",
        package: "optimal_excitation",
        write: write::<optimal_excitation::OptimalExcitation>,
    },
    Entry {
        model: "ModalArm",
        package: "modal_arm",
        write: write::<modal_arm::ModalArm>,
    },
    Entry {
        model: "VsaArm",
        package: "vsa_arm",
        write: write::<vsa_arm::VsaArm>,
    },
    Entry {
        model: "ModalLimitCycleController",
        package: "modal_controller",
        write: write::<modal_controller::ModalLimitCycleController>,
    },
];

/// FMUs built only for tests, packaged into `target/test-fmus/` by `harness package --fixtures`.
pub const FIXTURES: &[Entry] = &[Entry {
    model: "Oscillator",
    package: "oscillator",
    write: write::<oscillator::Oscillator>,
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
