//! SSP packages through `harness cosim`: the papers' systems written by `harness package` run bit
//! for bit as their TOML (as a `.ssp` and as a bare `.ssd` next to its FMUs), and so does a
//! system using every setting the vendor annotation carries.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};
use std::process::Command;

use harness::c_fmu::{Variant, build_dahlquist};
use harness::cosim::{SystemFile, cosimulate};
use harness::results::ResultTable;
use harness::ssp::{Overrides, PAPER_SYSTEMS, load, write_paper_systems, write_ssp};

mod common;

/// Same names, times and values, compared as bit patterns.
fn assert_bit_identical(a: &ResultTable, b: &ResultTable, what: &str) {
    assert_eq!(a.names, b.names, "{what}");
    assert_eq!(a.time.len(), b.time.len(), "{what}");
    assert!(a.time.len() > 10, "{what}: only {} rows", a.time.len());
    for (i, (ta, tb)) in a.time.iter().zip(&b.time).enumerate() {
        assert_eq!(ta.to_bits(), tb.to_bits(), "{what}: time of row {i}");
        for (j, (x, y)) in a.rows[i].iter().zip(&b.rows[i]).enumerate() {
            assert_eq!(
                x.to_bits(),
                y.to_bits(),
                "{what}: row {i} (t = {ta}), {}: {x} vs {y}",
                a.names[j]
            );
        }
    }
}

/// Runs `harness` with `args`, which must succeed; returns its standard error.
fn cli(args: &[&Path]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "harness {args:?}: {stderr}");
    stderr
}

fn run(path: &Path) -> ResultTable {
    cosimulate(&load(path, Overrides::default()).unwrap().system).unwrap()
}

/// Unzips `ssp` into `dir`, for running its SystemStructure.ssd next to the FMUs.
fn unzip(ssp: &Path, dir: &Path) {
    let file = std::fs::File::open(ssp).unwrap();
    zip::ZipArchive::new(file).unwrap().extract(dir).unwrap();
}

#[test]
fn the_papers_systems_as_packaged_run_bit_for_bit_as_their_toml() {
    // A tree <dir>/docs/examples/*.toml + <dir>/target/fmus/*.fmu, as in the repository.
    let root = harness::package::workspace_root();
    let dir = common::scratch("ssp", "papers");
    let entries: Vec<_> = harness::registry::models()
        .iter()
        .copied()
        .filter(|e| {
            [
                "ViscoElasticJoint",
                "OptimalExcitation",
                "VsaArm",
                "ModalLimitCycleController",
            ]
            .contains(&e.model)
        })
        .collect();
    assert_eq!(entries.len(), 4);
    harness::package::package(&root, &entries, &dir.join("target/fmus"), false).unwrap();
    std::fs::create_dir_all(dir.join("docs/examples")).unwrap();
    for rel in PAPER_SYSTEMS {
        std::fs::copy(root.join(rel), dir.join(rel)).unwrap();
    }
    let written = write_paper_systems(&dir).unwrap();
    assert_eq!(
        written,
        [
            dir.join("target/ssp/joint_with_excitation.ssp"),
            dir.join("target/ssp/vsa_arm.ssp")
        ]
    );
    for (rel, ssp) in PAPER_SYSTEMS.iter().zip(&written) {
        let toml = run(&dir.join(rel));
        assert_bit_identical(&toml, &run(ssp), &format!("{}", ssp.display()));
        let bare = dir.join("unpacked").join(ssp.file_stem().unwrap());
        unzip(ssp, &bare);
        let ssd = bare.join("SystemStructure.ssd");
        assert_bit_identical(&toml, &run(&ssd), &format!("{}", ssd.display()));
        // The package carries the FMI 2.0 FMUs, not references to the tree.
        for f in load(ssp, Overrides::default()).unwrap().system.fmus {
            assert!(f.path.starts_with("resources"), "{}", f.path.display());
        }
    }
    // The joint's switching instants are communication points of the package's run too: 101
    // grid points and 3 announced instants.
    assert_eq!(run(&written[0]).time.len(), 104);
}

const EVERY_SETTING: &str = r#"
record = ["b.x", "a.x", "a.y"]

[experiment]
start = 0.1
stop = 1.3
step = 0.07
tolerance = 1e-7
algorithm = "gauss-seidel"

[[fmu]]
name = "a"
path = "fmus/Dahlquist.fmu"
parameters = { k = 0.7, period = 0.25, label = "a & <b>" }
events = ["nextEvent"]

[[fmu]]
name = "b"
path = "fmus/Dahlquist.fmu"
parameters = { k = 1.3333333333333333, x0 = -0.2 }

[[connection]]
from = "a.y"
to = "b.u"

[[input]]
to = "a.u"
csv = "inputs/u.csv"
column = "drive"
interpolation = "hold"
"#;

#[test]
fn every_setting_of_a_toml_system_survives_the_conversion() {
    let dir = common::scratch("ssp", "settings");
    std::fs::create_dir_all(dir.join("fmus")).unwrap();
    std::fs::create_dir_all(dir.join("inputs")).unwrap();
    build_dahlquist(&dir.join("fmus"), "Dahlquist.fmu", &Variant::default()).unwrap();
    std::fs::write(
        dir.join("inputs/u.csv"),
        "time,drive\n0,0.5\n0.33,-1.25\n0.9,2\n",
    )
    .unwrap();
    let toml = dir.join("system.toml");
    std::fs::write(&toml, EVERY_SETTING).unwrap();
    let ssp = dir.join("out/every.ssp");

    cli(&[Path::new("cosim"), &toml, Path::new("--write-ssp"), &ssp]);
    let expected = cosimulate(&SystemFile::read(&toml).unwrap()).unwrap();
    // The held input's row times (0.33, 0.9) and a's announced events are communication points.
    for t in [0.33, 0.9, 0.25, 1.25] {
        assert!(expected.time.contains(&t), "{t} in {:?}", expected.time);
    }
    let loaded = load(&ssp, Overrides::default()).unwrap();
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    assert_eq!(
        loaded.system.fmus[0].path,
        PathBuf::from("resources/Dahlquist.fmu")
    );
    assert_eq!(loaded.system.fmus[1].path, loaded.system.fmus[0].path);
    assert_bit_identical(&expected, &run(&ssp), "every.ssp");

    // The command line runs it and the overrides act.
    let csv = dir.join("short.csv");
    cli(&[
        Path::new("cosim"),
        &ssp,
        Path::new("--stop"),
        Path::new("0.5"),
        Path::new("--out"),
        &csv,
    ]);
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.lines().last().unwrap().starts_with("0.5,"), "{text}");
}

#[test]
fn an_unconnected_input_is_warned_about_on_the_command_line() {
    let dir = common::scratch("ssp", "unconnected");
    build_dahlquist(&dir, "Dahlquist.fmu", &Variant::default()).unwrap();
    let toml = dir.join("system.toml");
    std::fs::write(
        &toml,
        "[experiment]\nstop = 0.5\nstep = 0.1\n[[fmu]]\nname = \"a\"\npath = \"Dahlquist.fmu\"\n\
         [[fmu]]\nname = \"b\"\npath = \"Dahlquist.fmu\"\n[[connection]]\nfrom = \"a.y\"\nto = \"b.u\"\n",
    )
    .unwrap();
    let ssp = dir.join("s.ssp");
    write_ssp(&SystemFile::read(&toml).unwrap(), &ssp).unwrap();
    let bare = dir.join("bare");
    unzip(&ssp, &bare);
    // Declare a's input u as a connector that nothing drives.
    let ssd = bare.join("SystemStructure.ssd");
    let text = std::fs::read_to_string(&ssd).unwrap();
    let a = text.find("<ssd:Component name=\"a\"").unwrap();
    let at = a + text[a..].find("<ssd:Connectors>\n").unwrap() + "<ssd:Connectors>\n".len();
    let declared = format!(
        "{}<ssd:Connector name=\"u\" kind=\"input\"><ssc:Real/></ssd:Connector>\n{}",
        &text[..at],
        &text[at..]
    );
    std::fs::write(&ssd, declared).unwrap();
    let stderr = cli(&[
        Path::new("cosim"),
        &ssd,
        Path::new("--out"),
        &dir.join("r.csv"),
    ]);
    assert!(
        stderr.contains("warning: input 'a.u' is not connected; it keeps its start value"),
        "{stderr}"
    );
    assert!(!stderr.contains("'b.u'"), "{stderr}");
}
