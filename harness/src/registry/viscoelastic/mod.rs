//! The visco-elastic joint of Özparpucu & Haddadin: `ViscoElasticJoint.fmu` and
//! `OptimalExcitation.fmu`, their responses and Table V against the closed forms and the LP,
//! and the paper's Tables IV and V and Fig. 2-5.

pub mod compat;
pub mod reproduce;
pub mod runs;
pub mod verify;

use super::{ModelEntry, fmu_entry};

pub const ENTRY: ModelEntry = ModelEntry {
    name: "viscoelastic",
    fixture: false,
    fmus: &[
        fmu_entry::<::viscoelastic_joint::ViscoElasticJoint>("viscoelastic_joint_fmu")
            .with_experiment(&compat::JOINT)
            .with_me_run(0.5, 1e-4)
            .with_state_run(1e-3, 100, 200),
        fmu_entry::<::optimal_excitation::OptimalExcitation>("optimal_excitation_fmu")
            .with_experiment(&compat::EXCITATION)
            .with_me_run(0.5, 1e-3),
    ],
    scenarios: &[verify::SCENARIO],
    scenarios3: &[],
    reproductions: &[reproduce::REPRODUCTION],
};
