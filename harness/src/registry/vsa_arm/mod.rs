//! The modal limit-cycle arm of Lakatos et al.: `ModalArm.fmu`, `VsaArm.fmu` and
//! `ModalLimitCycleController.fmu`, decoupling, energy control and the sampled VSA loop against
//! the `arm` crate's references, and the paper's Fig. 3 and power ratio (43).

pub mod compat;
pub mod reproduce;
pub mod runs;
pub mod verify;

use super::{ModelEntry, fmu_entry};

pub const ENTRY: ModelEntry = ModelEntry {
    name: "vsa_arm",
    fixture: false,
    fmus: &[
        fmu_entry::<::modal_arm::ModalArm>("modal_arm_fmu").with_experiment(&compat::MODAL_ARM),
        fmu_entry::<::vsa_arm::VsaArm>("vsa_arm_fmu").with_experiment(&compat::VSA_ARM),
        fmu_entry::<::modal_controller::ModalLimitCycleController>("modal_controller_fmu")
            .with_experiment(&compat::CONTROLLER),
    ],
    scenarios: &[verify::SCENARIO],
    scenarios3: &[],
    reproductions: &[reproduce::REPRODUCTION],
};
