//! Helpers the integration tests share: scratch directories, opening a built FMU and running a
//! system file. Each test file uses only some of them.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

use harness::cosim::{SystemFile, cosimulate};
use harness::import::{Fmu, ImportError, InstanceOptions};
use harness::results::ResultTable;

/// A fresh scratch directory per test; `kind` keeps the test files apart.
pub fn scratch(kind: &str, test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("harness-{kind}-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The FMU that `build` writes into the fresh scratch directory `kind`/`test`, opened; the
/// directory is returned too, since the test owns it.
pub fn built(
    kind: &str,
    test: &str,
    build: impl FnOnce(&Path) -> Result<PathBuf, String>,
) -> (PathBuf, Fmu) {
    let dir = scratch(kind, test);
    let fmu = Fmu::open(build(&dir).unwrap()).unwrap();
    (dir, fmu)
}

/// The error of opening and instantiating the FMU that `build` writes into the fresh scratch
/// directory `kind`/`test`.
pub fn built_err(
    kind: &str,
    test: &str,
    build: impl FnOnce(&Path) -> Result<PathBuf, String>,
) -> ImportError {
    open_err(&build(&scratch(kind, test)).unwrap())
}

/// The error of opening and instantiating the FMU at `path`, which must fail.
pub fn open_err(path: &Path) -> ImportError {
    Fmu::open(path)
        .and_then(|f| f.instantiate("i", InstanceOptions::default()).map(|_| ()))
        .expect_err("expected an error")
}

/// Writes `toml` to `dir/system.toml` and co-simulates it.
pub fn run_system(dir: &Path, toml: &str) -> Result<ResultTable, String> {
    let path = dir.join("system.toml");
    std::fs::write(&path, toml).unwrap();
    cosimulate(&SystemFile::read(&path)?)
}
