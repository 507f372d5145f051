//! The shipped binaries of an `--all-platforms` build: every FMU carries one per platform, the
//! Linux ones need at most GLIBC_2.17 and the Windows ones import system DLLs only.
//!
//! The FMUs come from `harness package --all-platforms` (and `--fixtures --all-platforms`),
//! which `tests/run.sh` runs first and sets `ELASTIC_FMU_ALL_PLATFORMS=1` for; without that
//! variable a native-only build (which needs this machine's glibc) is skipped with a note.

use harness::binary_deps::{glibc_version, highest_glibc, is_system_dll, pe_imports};
use harness::package::workspace_root;
use harness::platforms::{binaries_of, check_binaries, packaged_fmus};

fn required() -> bool {
    std::env::var("ELASTIC_FMU_ALL_PLATFORMS").is_ok_and(|v| v == "1")
}

/// The packaged FMUs if they are an all-platforms build; `None` (skip) otherwise.
fn all_platform_fmus() -> Option<Vec<std::path::PathBuf>> {
    let fmus = packaged_fmus(&workspace_root());
    let complete = !fmus.is_empty() && fmus.iter().all(|p| binaries_of(p).is_ok());
    if complete {
        return Some(fmus);
    }
    assert!(
        !required(),
        "ELASTIC_FMU_ALL_PLATFORMS=1 but target/fmus does not hold an all-platforms build \
         (run `harness package --all-platforms` and `harness package --fixtures --all-platforms`)"
    );
    eprintln!("note: no all-platforms build in target/fmus; platform checks skipped");
    None
}

#[test]
fn every_fmu_has_every_platform_and_both_versions() {
    let Some(fmus) = all_platform_fmus() else {
        return;
    };
    // Six models and one fixture, each as FMI 2.0 and FMI 3.0.
    assert!(fmus.len() >= 14, "{fmus:?}");
    for p in &fmus {
        let binaries = binaries_of(p).unwrap();
        assert_eq!(binaries.len(), 3, "{}", p.display());
        for (platform, bytes) in &binaries {
            let magic: &[u8] = if platform.is_linux() {
                b"\x7fELF"
            } else {
                b"MZ"
            };
            assert!(
                bytes.starts_with(magic),
                "{} {}",
                p.display(),
                platform.triple
            );
        }
    }
}

#[test]
fn linux_binaries_need_at_most_glibc_2_17() {
    let Some(fmus) = all_platform_fmus() else {
        return;
    };
    let floor = glibc_version("GLIBC_2.17");
    let mut checked = 0;
    for p in &fmus {
        for (platform, bytes) in binaries_of(p).unwrap() {
            if !platform.is_linux() {
                continue;
            }
            let highest = highest_glibc(&bytes).unwrap();
            assert!(
                highest.is_some(),
                "{} {}: no glibc versions",
                p.display(),
                platform.triple
            );
            assert!(
                highest <= floor,
                "{} ({}) needs {highest:?}, above GLIBC_2.17",
                p.display(),
                platform.triple
            );
            checked += 1;
        }
    }
    assert!(checked >= 28, "{checked}");
}

#[test]
fn windows_binaries_import_system_dlls_only() {
    let Some(fmus) = all_platform_fmus() else {
        return;
    };
    for p in &fmus {
        for (platform, bytes) in binaries_of(p).unwrap() {
            if platform.is_linux() {
                continue;
            }
            let dlls = pe_imports(&bytes).unwrap();
            assert!(
                dlls.iter().any(|d| d.eq_ignore_ascii_case("KERNEL32.dll")),
                "{dlls:?}"
            );
            let foreign: Vec<_> = dlls.iter().filter(|d| !is_system_dll(d)).collect();
            assert!(foreign.is_empty(), "{}: {foreign:?}", p.display());
        }
    }
    // The same check as `harness check-platforms --binaries-only` reports.
    assert!(check_binaries(&fmus).iter().all(|f| f.pass));
}
