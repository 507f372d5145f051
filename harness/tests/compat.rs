//! `harness::compat::write` on the packaged models: every folder of the FMI Cross-Check layout
//! with its files, the rules' CSV dialect and limits, and an earlier run's folders replaced
//! while other tools' stay.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use harness::compat::{self, csv::MAX_CSV_BYTES, layout::TOOL_VERSION};

/// The packaged model FMUs (FMI 2.0 and 3.0), packaged first (once) if one is missing.
fn packaged() -> Vec<PathBuf> {
    static PATHS: OnceLock<Vec<PathBuf>> = OnceLock::new();
    PATHS
        .get_or_init(|| {
            let root = harness::package::workspace_root();
            let out = harness::package::output_dir(&root, false);
            let fmi3 = harness::package::fmi3_dir(&out);
            let paths: Vec<PathBuf> = harness::registry::models()
                .iter()
                .flat_map(|e| {
                    let name = format!("{}.fmu", e.model);
                    [out.join(&name), fmi3.join(&name)]
                })
                .collect();
            if !paths.iter().all(|p| p.is_file()) {
                harness::package::package(&root, &harness::registry::models(), &out, false)
                    .unwrap();
            }
            paths
        })
        .clone()
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn every_fmu_gets_every_folder_with_its_files() {
    let root = harness::package::workspace_root();
    let fmus = packaged();
    let out = common::scratch("compat", "layout");
    let other = out.join("fmus/2.0/cs/linux64/OtherTool/1.0/Model/Model.fmu");
    let stale = out.join("fmus/2.0/me/linux64/elastic-fmu/0.0.1/Gone");
    for dir in [other.parent().unwrap(), stale.as_path()] {
        std::fs::create_dir_all(dir).unwrap();
    }
    std::fs::write(&other, b"x").unwrap();

    let written = compat::write(&root, &fmus, &out).unwrap();

    assert!(other.is_file(), "another tool's folder was removed");
    assert!(!stale.exists(), "an earlier run's folder was kept");
    let native: Vec<&PathBuf> = written
        .iter()
        .filter(|d| d.components().any(|c| c.as_os_str() == "linux64"))
        .collect();
    // 6 models, FMI 2.0 and 3.0, Co-Simulation and Model Exchange.
    assert_eq!(native.len(), 24, "{native:?}");
    assert_eq!(written.len() % 24, 0);
    for version in ["2.0", "3.0"] {
        for interface in ["cs", "me"] {
            let d = out
                .join("fmus")
                .join(version)
                .join(interface)
                .join("linux64/elastic-fmu")
                .join(TOOL_VERSION)
                .join("Thrower");
            assert!(written.contains(&d), "{} not written", d.display());
        }
    }
    for d in &written {
        let m = d.file_name().unwrap().to_string_lossy().into_owned();
        let mut names: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        let mut want = vec![
            "README.md".to_string(),
            format!("{m}.fmu"),
            format!("{m}_ref.csv"),
            format!("{m}_ref.opt"),
        ];
        if m != "OptimalExcitation" {
            want.push(format!("{m}_in.csv"));
        }
        want.sort();
        assert_eq!(names, want, "{}", d.display());
        for csv in ["_ref.csv", "_in.csv"] {
            let path = d.join(format!("{m}{csv}"));
            if !path.exists() {
                continue;
            }
            let text = read(&path);
            assert!(text.len() <= MAX_CSV_BYTES, "{}", path.display());
            let header = text.lines().next().unwrap();
            assert!(header.starts_with("\"time\","), "{header}");
            for name in header.split(',') {
                assert!(name.len() > 2 && name.starts_with('"') && name.ends_with('"'));
            }
            let columns = header.split(',').count();
            assert!(csv == "_in.csv" || columns <= 11, "{}", path.display());
            for line in text.lines().skip(1) {
                assert_eq!(line.split(',').count(), columns, "{line}");
                for field in line.split(',') {
                    field.parse::<f64>().unwrap();
                }
            }
        }
    }
    let thrower = native[0].parent().unwrap().join("Thrower");
    let reference = read(&thrower.join("Thrower_ref.csv"));
    // 0 to 0.5 s every 2 ms, the header first.
    assert_eq!(reference.lines().count(), 1 + 251);
    assert!(reference.lines().last().unwrap().starts_with("0.5,"));
    let options = read(&thrower.join("Thrower_ref.opt"));
    assert!(options.contains("StopTime, 0.5\n") && options.contains("StepSize, 0.001\n"));
    let readme = read(&thrower.join("README.md"));
    assert!(readme.contains("| FMPy | "), "{readme}");
    let _ = std::fs::remove_dir_all(&out);
}

/// A copy of the FMI 2.0 `fmu` in `dir` with its Linux x86_64 binary and a stand-in for the
/// Windows one (whatever binaries it had besides).
fn with_windows_binary(fmu: &Path, dir: &Path) -> PathBuf {
    use std::io::Write;
    let mut archive = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    let out = dir.join(fmu.file_name().unwrap());
    let mut w = zip::ZipWriter::new(std::fs::File::create(&out).unwrap());
    for i in 0..archive.len() {
        let entry = archive.by_index_raw(i).unwrap();
        let name = entry.name().unwrap().to_string();
        if !name.starts_with("binaries/") || name.starts_with("binaries/linux64/") {
            w.raw_copy_file(entry).unwrap();
        }
    }
    let stem = fmu.file_stem().unwrap().to_string_lossy();
    w.start_file(
        format!("binaries/win64/{stem}.dll"),
        zip::write::SimpleFileOptions::default(),
    )
    .unwrap();
    w.write_all(b"MZ stand-in").unwrap();
    w.finish().unwrap();
    out
}

#[test]
fn each_platform_of_the_fmu_gets_its_folders() {
    let root = harness::package::workspace_root();
    let thrower = packaged()
        .into_iter()
        .find(|p| p.ends_with("fmus/Thrower.fmu"))
        .unwrap();
    let dir = common::scratch("compat", "platforms");
    let fmu = with_windows_binary(&thrower, &dir);
    let out = dir.join("compat");
    let written = compat::write(&root, std::slice::from_ref(&fmu), &out).unwrap();
    let base = |interface: &str, platform: &str| {
        out.join("fmus/2.0")
            .join(interface)
            .join(platform)
            .join("elastic-fmu")
            .join(TOOL_VERSION)
            .join("Thrower")
    };
    for interface in ["cs", "me"] {
        for platform in ["linux64", "win64"] {
            assert!(
                written.contains(&base(interface, platform)),
                "{interface} {platform}"
            );
        }
    }
    assert_eq!(written.len(), 4, "{written:?}");
    let readme = read(&base("cs", "win64").join("README.md"));
    assert!(readme.contains("binaries for linux64, win64; this folder is for Windows x86_64"));
    assert_eq!(
        read(&base("me", "win64").join("Thrower_ref.csv")),
        read(&base("cs", "linux64").join("Thrower_ref.csv"))
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_experiment_the_rules_or_the_fmu_reject_is_an_error() {
    let thrower = packaged()
        .into_iter()
        .find(|p| p.ends_with("fmus/Thrower.fmu"))
        .unwrap();
    let fmu = harness::import::Fmu::open(&thrower).unwrap();
    let good = *compat::experiments::find("Thrower").unwrap();
    compat::files(&fmu, &good).unwrap();
    let error = |e: compat::experiments::Experiment| match compat::files(&fmu, &e) {
        Ok(_) => panic!("accepted {e:?}"),
        Err(m) => m,
    };
    let m = error(compat::experiments::Experiment {
        record: &["x_l", "throttle"],
        ..good
    });
    assert!(m.contains("'throttle' is not a numeric output"), "{m}");
    let m = error(compat::experiments::Experiment {
        record: &["x_l"; 11],
        ..good
    });
    assert!(m.contains("11 reference variables, at most 10"), "{m}");
    let m = error(compat::experiments::Experiment {
        output_interval: 1.5e-3,
        ..good
    });
    assert!(m.contains("not a whole number of steps"), "{m}");
    let m = error(compat::experiments::Experiment {
        input: || None,
        ..good
    });
    assert!(
        m.contains("has inputs but the experiment gives none"),
        "{m}"
    );
}
