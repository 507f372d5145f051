//! `harness package`: build every registered model's cdylib in one cargo invocation and write
//! its FMU.
//!
//! The build uses its own target directories (`target/fmu-build`, `target/cross/...`) so that
//! the `export` feature, which emits the C ABI, never leaks into the rlibs the harness itself
//! links. `--all-platforms` builds every platform of [`fmu::platform::ALL`] ([`crate::cross`]).

use std::path::{Path, PathBuf};
use std::process::Command;

use fmu::package::Binary;
use fmu::platform::Platform;

use crate::cross::{self, Route};
use crate::registry::FmuEntry;

/// The workspace root, found from this crate's manifest directory at compile time.
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

/// `target/fmus` (models) or `target/test-fmus` (fixtures) under `root`.
pub fn output_dir(root: &Path, fixtures: bool) -> PathBuf {
    root.join("target")
        .join(if fixtures { "test-fmus" } else { "fmus" })
}

/// Where the FMI 3.0 FMUs of `out_dir` (an [`output_dir`]) go: its `fmi3` subdirectory.
pub fn fmi3_dir(out_dir: &Path) -> PathBuf {
    out_dir.join("fmi3")
}

/// Which platforms `harness package` builds binaries for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Platforms {
    /// x86_64 Linux only: linked against glibc 2.17 by zig when `cargo-zigbuild` and zig are
    /// installed (the same build as `All`'s, so the two share their artifacts), else a plain
    /// native build (whose binary needs this machine's glibc).
    #[default]
    Native,
    /// Every platform of [`fmu::platform::ALL`], each built portably ([`crate::cross`]).
    All,
}

impl Platforms {
    fn routes(self) -> Vec<Route> {
        match self {
            Platforms::Native if cross::zig_available() => {
                vec![Route::Portable(fmu::platform::X86_64_LINUX)]
            }
            Platforms::Native => vec![Route::Native],
            Platforms::All => fmu::platform::ALL.map(Route::Portable).to_vec(),
        }
    }
}

/// Builds the FMU binaries of every registered package (models and fixtures, release) for
/// `route` in one cargo call, and on the emulated platforms the harness that
/// `harness check-platforms` runs there; returns the folder holding them.
///
/// Always the same package set, so that cargo unifies the dependencies' features the same way
/// on every call: a subset (a test's two models, the fixtures alone) would otherwise rebuild
/// nalgebra and the rest with other features, once per subset and target. The harness joins
/// the same call for the same reason: built apart, it would rebuild the whole dependency tree
/// of the target a second time.
pub fn build(root: &Path, route: Route) -> Result<PathBuf, String> {
    let mut cmd = route.cargo(root, None)?;
    cmd.arg("--lib");
    for e in crate::registry::models()
        .into_iter()
        .chain(crate::registry::fixtures())
    {
        cmd.args(["-p", e.package]);
    }
    if builds_harness(route) {
        // Without the `figures` feature (plotters): the emulated harness verifies, it does not
        // draw.
        cmd.args(["-p", "harness", "--bin", "harness", "--no-default-features"]);
    }
    run_build(
        &mut cmd,
        &format!("the FMU binaries for {}", route.platform().triple),
    )?;
    Ok(route.artifact_dir(&root.join("target")))
}

/// Whether [`build`] for `route` also builds the harness: for the platforms this machine runs
/// only under emulation (wine, qemu).
fn builds_harness(route: Route) -> bool {
    matches!(route, Route::Portable(p) if p != fmu::platform::X86_64_LINUX)
}

/// Runs a cargo build, naming `what` if it fails.
pub fn run_build(cmd: &mut Command, what: &str) -> Result<(), String> {
    let program = cmd.get_program().to_string_lossy().into_owned();
    let status = cmd
        .status()
        .map_err(|e| format!("cannot run {program} to build {what}: {e}"))?;
    if !status.success() {
        return Err(format!("building {what} failed ({status})"));
    }
    Ok(())
}

/// Builds and packages `entries` into `out_dir` (FMI 2.0) and [`fmi3_dir`]`(out_dir)` (FMI 3.0,
/// from the same shared objects), with binaries for `platforms`; with `exclusive`, other `.fmu`
/// files there are removed so the directories hold exactly these FMUs. Returns the written
/// paths (FMI 2.0 first).
pub fn package(
    root: &Path,
    entries: &[FmuEntry],
    out_dir: &Path,
    exclusive: bool,
) -> Result<Vec<PathBuf>, String> {
    package_for(root, entries, out_dir, exclusive, Platforms::Native)
}

/// [`package`] for the chosen platforms.
pub fn package_for(
    root: &Path,
    entries: &[FmuEntry],
    out_dir: &Path,
    exclusive: bool,
    platforms: Platforms,
) -> Result<Vec<PathBuf>, String> {
    let mut built = Vec::new();
    for route in platforms.routes() {
        built.push((route.platform(), build(root, route)?));
    }
    std::fs::create_dir_all(out_dir)
        .map_err(|e| format!("cannot create {}: {e}", out_dir.display()))?;
    let dir3 = fmi3_dir(out_dir);
    std::fs::create_dir_all(&dir3).map_err(|e| format!("cannot create {}: {e}", dir3.display()))?;
    let mut written = Vec::new();
    let mut written3 = Vec::new();
    for e in entries {
        let files: Vec<(Platform, PathBuf)> = built
            .iter()
            .map(|(p, dir)| (*p, dir.join(cross::cdylib_name(e.package, *p))))
            .collect();
        let binaries: Vec<Binary> = files
            .iter()
            .map(|(platform, path)| Binary {
                platform: *platform,
                path,
            })
            .collect();
        let out = out_dir.join(format!("{}.fmu", e.model));
        (e.write)(&binaries, &out).map_err(|m| format!("packaging {}: {m}", e.model))?;
        written.push(out);
        let out3 = dir3.join(format!("{}.fmu", e.model));
        (e.write3)(&binaries, &out3)
            .map_err(|m| format!("packaging {} (FMI 3.0): {m}", e.model))?;
        written3.push(out3);
    }
    if exclusive {
        remove_stale(out_dir, &written)?;
        remove_stale(&dir3, &written3)?;
    }
    written.extend(written3);
    Ok(written)
}

/// Removes `.fmu` files in `dir` that are not in `keep`.
fn remove_stale(dir: &Path, keep: &[PathBuf]) -> Result<(), String> {
    let entries =
        std::fs::read_dir(dir).map_err(|e| format!("cannot list {}: {e}", dir.display()))?;
    for entry in entries.flatten() {
        let path = entry.path();
        if path.extension().is_some_and(|x| x == "fmu") && !keep.contains(&path) {
            std::fs::remove_file(&path)
                .map_err(|e| format!("cannot remove stale {}: {e}", path.display()))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_root_is_the_workspace() {
        let root = workspace_root();
        assert!(root.join("harness").join("Cargo.toml").is_file());
        assert!(root.join("Cargo.toml").is_file());
    }

    #[test]
    fn stale_fmus_are_removed_and_others_kept() {
        let dir = std::env::temp_dir().join(format!("harness-stale-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let keep = dir.join("A.fmu");
        for name in ["A.fmu", "Old.fmu", "notes.txt"] {
            std::fs::write(dir.join(name), b"x").unwrap();
        }
        remove_stale(&dir, std::slice::from_ref(&keep)).unwrap();
        assert!(keep.exists());
        assert!(!dir.join("Old.fmu").exists());
        assert!(dir.join("notes.txt").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
