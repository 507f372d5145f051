//! The one list of what the harness knows about each model: its FMUs (what `harness package`
//! builds), its verification scenarios (`harness verify`) and its reproductions (`harness
//! reproduce`) and its FMUs' compatibility experiments (`harness package --compat`). A model's
//! harness code lives in its folder here (`registry/<model>/`): `mod.rs` with the model's
//! [`ModelEntry`], `verify.rs`, `reproduce.rs`, `runs.rs` for the FMU runs both of them use,
//! and `compat.rs`. `verify` and `reproduce` only define the scenario and reproduction types
//! and run what they are given.
//!
//! To add a model: its crates (`models/<m>/`, `models/<m>/fmu/`), its dependency line in
//! harness/Cargo.toml, its folder `registry/<m>/` with `pub const ENTRY: ModelEntry`, and two
//! lines here: `pub mod <m>;` and `<m>::ENTRY` in [`ENTRIES`] (docs/authoring.md walks through
//! it with the test fixture).

pub mod oscillator;
pub mod thrower;
pub mod viscoelastic;
pub mod vsa_arm;

use std::path::Path;

use fmu::package::Binary;

use crate::compat::experiments::Experiment;
use crate::reproduce::Reproduction;
use crate::verify::Scenario;

/// Writes the FMU of one model from its built shared objects, one per platform.
pub type WriteFmu = fn(binaries: &[Binary], out: &Path) -> Result<(), String>;

/// One FMU `harness package` builds.
#[derive(Debug, Clone, Copy)]
pub struct FmuEntry {
    /// modelName = modelIdentifier = the FMU's file stem.
    pub model: &'static str,
    /// The cargo package of the FMU's binary (the model crate's `fmu/` crate, which only calls
    /// `fmu::export_fmi!`); its cdylib is `lib<package>.so` (`<package>.dll` on Windows).
    pub package: &'static str,
    pub write: WriteFmu,
    /// Writes the FMI 3.0 FMU (`target/fmus/fmi3/<model>.fmu`).
    pub write3: WriteFmu,
    /// The experiment behind its compatibility information (`harness package --compat`);
    /// every model has one, the fixtures none.
    pub experiment: Option<&'static Experiment>,
    /// How `harness bench` sets the model in motion for a second row (label, excitation), for
    /// models whose caches make a run at the defaults, at rest, unrepresentative.
    pub motion: Option<(&'static str, &'static [Excite])>,
    /// `harness check-platforms`' Model Exchange run of the fixed-step host loop, if it has one.
    pub me_run: Option<MeRun>,
    /// `harness check-platforms`' state saved on one platform and resumed on another, if it
    /// has one.
    pub state_run: Option<StateExchange>,
}

/// A Model Exchange run of the fixed-step host loop ([`FmuEntry::me_run`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeRun {
    pub stop: f64,
    pub step: f64,
}

/// A state exchange ([`FmuEntry::state_run`]): `before` steps of `step`, the state saved,
/// `after` steps more from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateExchange {
    pub step: f64,
    pub before: usize,
    pub after: usize,
}

/// One excitation of a benchmarked model ([`FmuEntry::motion`]).
#[derive(Debug, Clone, Copy)]
pub enum Excite {
    /// A start value or input set before every initialization.
    Set(&'static str, f64),
    /// An input set to `amplitude · sin(2π t)` before every step (the call is timed too).
    Moving(&'static str, f64),
}

/// The FMU of model `M`, built from cargo package `package`, named after `M`'s declaration.
pub const fn fmu_entry<M: fmu::Model>(package: &'static str) -> FmuEntry {
    FmuEntry {
        model: M::INFO.name,
        package,
        write: write::<M>,
        write3: write3::<M>,
        experiment: None,
        motion: None,
        me_run: None,
        state_run: None,
    }
}

impl FmuEntry {
    /// The entry with its compatibility experiment.
    pub const fn with_experiment(self, experiment: &'static Experiment) -> FmuEntry {
        FmuEntry {
            experiment: Some(experiment),
            ..self
        }
    }

    /// The entry with its benchmark in motion, under `label`.
    pub const fn with_motion(self, label: &'static str, excite: &'static [Excite]) -> FmuEntry {
        FmuEntry {
            motion: Some((label, excite)),
            ..self
        }
    }

    /// The entry with its Model Exchange run in `harness check-platforms`.
    pub const fn with_me_run(self, stop: f64, step: f64) -> FmuEntry {
        FmuEntry {
            me_run: Some(MeRun { stop, step }),
            ..self
        }
    }

    /// The entry with its state exchange in `harness check-platforms`.
    pub const fn with_state_run(self, step: f64, before: usize, after: usize) -> FmuEntry {
        FmuEntry {
            state_run: Some(StateExchange {
                step,
                before,
                after,
            }),
            ..self
        }
    }
}

/// Packages model `M` with the exporter's packaging and no extra documentation.
pub fn write<M: fmu::Model>(binaries: &[Binary], out: &Path) -> Result<(), String> {
    fmu::package::write_fmu::<M>(binaries, out, &[])
}

/// Packages model `M` as an FMI 3.0 FMU with the exporter's packaging.
pub fn write3<M: fmu::Model>(binaries: &[Binary], out: &Path) -> Result<(), String> {
    fmu::package::write_fmu3::<M>(binaries, out, &[])
}

/// Everything the harness does with one model (or one test fixture).
#[derive(Clone, Copy)]
pub struct ModelEntry {
    /// The folder name under `registry/`.
    pub name: &'static str,
    /// The FMUs are test fixtures: packaged into `target/test-fmus/` by `harness package
    /// --fixtures`, not into `target/fmus/` with the models.
    pub fixture: bool,
    pub fmus: &'static [FmuEntry],
    /// `harness verify`'s scenarios, run on the FMI 2.0 FMUs and again on the FMI 3.0 FMUs.
    pub scenarios: &'static [Scenario],
    /// Scenarios only FMI 3.0 has, run with the FMI 3.0 FMUs' context; their rows name their
    /// scenarios with [`crate::verify::fmi3::PREFIX`] themselves.
    pub scenarios3: &'static [Scenario],
    /// What `harness reproduce <model>` can regenerate.
    pub reproductions: &'static [Reproduction],
}

/// Every model and fixture. The order is the order of `harness verify`'s rows (after the
/// importer's and the master's own scenarios) and of `harness package`.
pub const ENTRIES: &[ModelEntry] = &[
    oscillator::ENTRY,
    viscoelastic::ENTRY,
    thrower::ENTRY,
    vsa_arm::ENTRY,
];

fn fmus_of(fixture: bool) -> Vec<FmuEntry> {
    ENTRIES
        .iter()
        .filter(|e| e.fixture == fixture)
        .flat_map(|e| e.fmus.iter().copied())
        .collect()
}

/// The project's models, packaged into `target/fmus/` and `target/fmus/fmi3/`.
pub fn models() -> Vec<FmuEntry> {
    fmus_of(false)
}

/// FMUs built only for tests, packaged into `target/test-fmus/` by `harness package --fixtures`.
pub fn fixtures() -> Vec<FmuEntry> {
    fmus_of(true)
}

/// The models' scenarios, run on the FMI 2.0 FMUs and again on the FMI 3.0 FMUs.
pub fn model_scenarios() -> Vec<&'static Scenario> {
    ENTRIES.iter().flat_map(|e| e.scenarios).collect()
}

/// The scenarios only FMI 3.0 has.
pub fn fmi3_scenarios() -> Vec<&'static Scenario> {
    ENTRIES.iter().flat_map(|e| e.scenarios3).collect()
}

/// Every scenario `harness verify` runs on the FMI 2.0 FMUs: the harness's own (importer and
/// master, on C test FMUs), then the models'.
pub fn scenarios() -> Vec<&'static Scenario> {
    crate::verify::HARNESS_SCENARIOS
        .iter()
        .chain(model_scenarios())
        .collect()
}

/// Every reproduction `harness reproduce` knows.
pub fn reproductions() -> Vec<&'static Reproduction> {
    ENTRIES.iter().flat_map(|e| e.reproductions).collect()
}

/// Finds the reproduction for `model` or says which exist.
pub fn find_reproduction(model: &str) -> Result<&'static Reproduction, String> {
    let all = reproductions();
    all.iter()
        .find(|r| r.model == model)
        .copied()
        .ok_or_else(|| {
            let mut known: Vec<&str> = all.iter().map(|r| r.model).collect();
            known.sort_unstable();
            format!(
                "no reproduction for {model}; known: {}",
                if known.is_empty() {
                    "none yet".to_string()
                } else {
                    known.join(", ")
                }
            )
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn names_are_unique() {
        let mut fmus = HashSet::new();
        let mut packages = HashSet::new();
        for e in models_and_fixtures() {
            assert!(fmus.insert(e.model), "model {} listed twice", e.model);
            assert!(
                packages.insert(e.package),
                "package {} listed twice",
                e.package
            );
        }
        let mut names = HashSet::new();
        for s in scenarios().into_iter().chain(fmi3_scenarios()) {
            assert!(names.insert(s.name), "scenario {} listed twice", s.name);
        }
        let mut commands = HashSet::new();
        for r in reproductions() {
            assert!(commands.insert(r.model), "{} listed twice", r.model);
        }
        let mut entries = HashSet::new();
        for e in ENTRIES {
            assert!(entries.insert(e.name), "entry {} listed twice", e.name);
        }
    }

    fn models_and_fixtures() -> Vec<FmuEntry> {
        models().into_iter().chain(fixtures()).collect()
    }

    #[test]
    fn the_fixture_is_registered_by_its_one_entry() {
        // The oscillator fixture's FMU, its scenario and nothing else come from
        // `oscillator::ENTRY`: it is packaged with the fixtures, not the models, and its
        // scenario runs on both FMI versions.
        let fixture: Vec<&str> = fixtures().iter().map(|e| e.model).collect();
        assert_eq!(fixture, ["Oscillator"]);
        assert!(!models().iter().any(|e| e.model == "Oscillator"));
        assert_eq!(fixtures()[0].package, "oscillator_fmu");
        let name = oscillator::verify::NAME;
        assert_eq!(scenarios().iter().filter(|s| s.name == name).count(), 1);
        assert_eq!(
            model_scenarios().iter().filter(|s| s.name == name).count(),
            1
        );
        assert!(
            !reproductions()
                .iter()
                .any(|r| r.model == oscillator::ENTRY.name)
        );
    }

    #[test]
    fn unknown_reproductions_name_the_known_ones() {
        let e = find_reproduction("nope").err().unwrap_or_default();
        assert!(e.ends_with("known: thrower, viscoelastic, vsa_arm"), "{e}");
        assert_eq!(find_reproduction("vsa_arm").map(|r| r.model), Ok("vsa_arm"));
    }

    /// The source files of a folder of this crate (`harness/src/<dir>`), with their paths.
    fn sources(dir: &str) -> Vec<(String, String)> {
        let dir = crate::package::workspace_root()
            .join("harness/src")
            .join(dir);
        let mut files: Vec<(String, String)> = std::fs::read_dir(&dir)
            .into_iter()
            .flatten()
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "rs"))
            .map(|p| {
                let text = std::fs::read_to_string(&p).unwrap_or_default();
                (p.display().to_string(), text)
            })
            .collect();
        files.sort();
        files
    }

    #[test]
    fn verify_and_reproduce_do_not_import_each_other_nor_the_models() {
        for (dir, others) in [
            ("verify", ["crate::reproduce::", "crate::registry::"]),
            ("reproduce", ["crate::verify::", "crate::registry::"]),
        ] {
            let files = sources(dir);
            assert!(!files.is_empty(), "no sources in {dir}");
            for (path, text) in files {
                for other in others {
                    assert!(!text.contains(other), "{path} uses {other}");
                }
            }
        }
    }

    #[test]
    fn the_walkthrough_shows_the_fixture_entry_as_it_is() {
        let root = crate::package::workspace_root();
        let page = std::fs::read_to_string(root.join("docs/authoring.md")).unwrap_or_default();
        let marker = "<!-- registry-example: harness/src/registry/oscillator/mod.rs -->\n```rust\n";
        let start = page.find(marker).map(|i| i + marker.len());
        let shown = start.and_then(|s| page[s..].find("```").map(|e| &page[s..s + e]));
        let file = std::fs::read_to_string(root.join("harness/src/registry/oscillator/mod.rs"))
            .unwrap_or_default();
        assert!(!file.is_empty());
        assert_eq!(shown, Some(file.as_str()));
    }
}
