//! The thrower of Vejdani & Hurst: `Thrower.fmu`, its throws against the closed forms, the
//! FMI 3.0 early return at its events, and the stiffness sweeps of Fig. 5-9.

pub mod compat;
pub mod reproduce;
pub mod runs;
pub mod verify;

use super::{ModelEntry, fmu_entry};

pub const ENTRY: ModelEntry = ModelEntry {
    name: "thrower",
    fixture: false,
    fmus: &[fmu_entry::<::thrower::Thrower>("thrower_fmu")
        .with_experiment(&compat::EXPERIMENT)
        .with_me_run(0.3, 1e-4)
        .with_state_run(1e-3, 100, 200)],
    scenarios: &[verify::SCENARIO],
    scenarios3: &[verify::EARLY_RETURN_SCENARIO],
    reproductions: &[reproduce::REPRODUCTION],
};
