//! The modal limit-cycle arm of Lakatos et al.: `ModalArm.fmu`, `VsaArm.fmu` and
//! `ModalLimitCycleController.fmu`, decoupling, energy control and the sampled VSA loop against
//! the `arm` crate's references, and the paper's Fig. 3 and power ratio (43).

pub mod compat;
pub mod reproduce;
pub mod runs;
pub mod verify;

use super::{Excite, ModelEntry, fmu_entry};

pub const ENTRY: ModelEntry = ModelEntry {
    name: "vsa_arm",
    fixture: false,
    fmus: &[
        fmu_entry::<::modal_arm::ModalArm>("modal_arm_fmu")
            .with_experiment(&compat::MODAL_ARM)
            .with_motion("ModalArm (uz1 = 100)", &[Excite::Set("uz1", 100.0)])
            .with_me_run(1.0, 1e-3),
        fmu_entry::<::vsa_arm::VsaArm>("vsa_arm_fmu")
            .with_experiment(&compat::VSA_ARM)
            .with_me_run(0.5, 1e-4)
            .with_state_run(1e-3, 100, 100)
            .with_motion(
                "VsaArm (tau_m = 3, -1)",
                &[Excite::Set("tau_m1", 3.0), Excite::Set("tau_m2", -1.0)],
            ),
        fmu_entry::<::modal_controller::ModalLimitCycleController>("modal_controller_fmu")
            .with_experiment(&compat::CONTROLLER)
            .with_motion("Controller (q1 moving)", &[Excite::Moving("q1", 0.1)])
            .with_me_run(0.05, 1e-3),
    ],
    scenarios: &[verify::SCENARIO],
    scenarios3: &[],
    reproductions: &[reproduce::REPRODUCTION],
};
