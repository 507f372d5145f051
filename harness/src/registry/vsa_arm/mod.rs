//! The modal limit-cycle arm of Lakatos et al.: `ModalArm.fmu`, `VsaArm.fmu` and
//! `ModalLimitCycleController.fmu`, decoupling, energy control and the sampled VSA loop against
//! the `arm` crate's references, and the paper's Fig. 3 and power ratio (43).

pub mod reproduce;
pub mod runs;
pub mod verify;

use super::{ModelEntry, fmu_entry};

pub const ENTRY: ModelEntry = ModelEntry {
    name: "vsa_arm",
    fixture: false,
    fmus: &[
        fmu_entry::<::modal_arm::ModalArm>("modal_arm_fmu"),
        fmu_entry::<::vsa_arm::VsaArm>("vsa_arm_fmu"),
        fmu_entry::<::modal_controller::ModalLimitCycleController>("modal_controller_fmu"),
    ],
    scenarios: &[verify::SCENARIO],
    scenarios3: &[],
    reproductions: &[reproduce::REPRODUCTION],
};
