//! The exporter's test model (`tests/fixtures/oscillator`): one FMU, packaged with the test
//! fixtures, and one scenario against the closed-form free response. Its entry is the smallest
//! complete one, the example of docs/authoring.md.

pub mod verify;

use super::{ModelEntry, fmu_entry};

pub const ENTRY: ModelEntry = ModelEntry {
    name: "oscillator",
    fixture: true,
    fmus: &[fmu_entry::<::oscillator::Oscillator>("oscillator_fmu")],
    scenarios: &[verify::SCENARIO],
    scenarios3: &[],
    reproductions: &[],
};
