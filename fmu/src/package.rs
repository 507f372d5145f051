//! Packaging an FMU: a zip with modelDescription.xml, one binary per platform under the
//! modelIdentifier's name, and the generated documentation.
//!
//! Cargo writes a model's cdylib as `lib<crate>.so` (or `<crate>.dll`); FMI requires
//! `binaries/<platform>/<modelIdentifier>.<ext>`, and no validator opens the binary, so the name
//! is fixed here, once, from `M::INFO.name` and [`Platform`]. Entries are stamped with the
//! generation time (`SOURCE_DATE_EPOCH` if set), so a reproducible build gives a byte-identical
//! FMU.

use crate::description::{self, date};
use crate::documentation;
use crate::model::Model;
use crate::platform::Platform;
use std::fs;
use std::io::Write;
use std::path::Path;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// One platform's build of a model's shared library.
#[derive(Debug, Clone, Copy)]
pub struct Binary<'a> {
    pub platform: Platform,
    /// The built cdylib (`lib<crate>.so`, `<crate>.dll`).
    pub path: &'a Path,
}

/// What differs between the FMI 2.0 and the FMI 3.0 archive of a model.
struct Flavour {
    /// FMI 3.0 (its platform folder names) rather than 2.0.
    fmi3: bool,
    /// The modelDescription.xml at a generation time.
    xml: fn(i64) -> Result<String, String>,
    /// The generated `documentation/index.html`, listing the platforms.
    index_html: fn(&[Platform]) -> String,
}

/// Writes the FMI 2.0 FMU of model `M` to `out`: the declarations are checked first, each of
/// `binaries` becomes `binaries/<platform>/<INFO.name>.<ext>` (`linux64`, `win64`,
/// `aarch64-linux`), and each `(name, bytes)` of `extra_docs` becomes `documentation/<name>`
/// next to the generated `index.html`.
///
/// The file is written next to `out` and renamed into place, so `out` is never half-written.
pub fn write_fmu<M: Model>(
    binaries: &[Binary],
    out: &Path,
    extra_docs: &[(&str, Vec<u8>)],
) -> Result<(), String> {
    write_flavour::<M>(&fmi2::<M>(), binaries, out, extra_docs)
}

/// Writes the FMI 3.0 FMU of model `M` to `out`, like [`write_fmu`]: the FMI 3.0
/// modelDescription.xml (Model Exchange and Co-Simulation), the binaries under the FMI 3.0
/// platform tuples (`x86_64-linux`, `x86_64-windows`, `aarch64-linux`) and the documentation.
///
/// The same shared objects serve both FMUs when the model exports both ABIs
/// ([`crate::export_fmi!`]).
pub fn write_fmu3<M: Model>(
    binaries: &[Binary],
    out: &Path,
    extra_docs: &[(&str, Vec<u8>)],
) -> Result<(), String> {
    let fmi3 = Flavour {
        fmi3: true,
        xml: description::fmi3_xml_at::<M>,
        index_html: documentation::html3::<M>,
    };
    write_flavour::<M>(&fmi3, binaries, out, extra_docs)
}

fn fmi2<M: Model>() -> Flavour {
    Flavour {
        fmi3: false,
        xml: description::fmi2_xml_at::<M>,
        index_html: documentation::html::<M>,
    }
}

/// The checks and the writing both versions share.
fn write_flavour<M: Model>(
    flavour: &Flavour,
    binaries: &[Binary],
    out: &Path,
    extra_docs: &[(&str, Vec<u8>)],
) -> Result<(), String> {
    description::check::<M>()?;
    for (name, _) in extra_docs {
        doc_name_ok(name)?;
    }
    if binaries.is_empty() {
        return Err("an FMU needs at least one binary".into());
    }
    for (i, b) in binaries.iter().enumerate() {
        if binaries[..i].iter().any(|a| a.platform == b.platform) {
            return Err(format!("two binaries for {}", b.platform.triple));
        }
    }
    let secs = date::generation_time()?;
    let xml = (flavour.xml)(secs)?;
    let mut files = Vec::with_capacity(binaries.len());
    for b in binaries {
        let bytes = fs::read(b.path)
            .map_err(|e| format!("cannot read the binary {}: {e}", b.path.display()))?;
        files.push((b.platform, bytes));
    }
    let bytes = zip_flavour::<M>(flavour, secs, &xml, &files, extra_docs)
        .map_err(|e| format!("cannot write the FMU {}: {e}", out.display()))?;
    write_atomically(out, &bytes)
}

/// Writes `bytes` next to `out` and renames the file into place.
fn write_atomically(out: &Path, bytes: &[u8]) -> Result<(), String> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create the directory {}: {e}", dir.display()))?;
    }
    let mut tmp = out.as_os_str().to_owned();
    tmp.push(format!(".tmp{}", std::process::id()));
    let tmp = Path::new(&tmp);
    fs::write(tmp, bytes)
        .and_then(|()| fs::rename(tmp, out))
        .map_err(|e| {
            let _ = fs::remove_file(tmp);
            format!("cannot write the FMU {}: {e}", out.display())
        })
}

/// Documentation file names: relative, `/`-separated, no `..`, not the generated index.
fn doc_name_ok(name: &str) -> Result<(), String> {
    let bad = name.is_empty()
        || name.starts_with('/')
        || name.contains('\\')
        || name
            .split('/')
            .any(|part| part.is_empty() || part == "." || part == "..")
        || name == "index.html";
    if bad {
        Err(format!(
            "invalid documentation file name {name:?}: use a relative path with '/' \
             separators, without '..', other than index.html"
        ))
    } else {
        Ok(())
    }
}

/// The zip's timestamp: the generation time, within the range the zip format can hold.
fn zip_time(secs: i64) -> DateTime {
    let c = date::Civil::from_unix(secs);
    let year = u16::try_from(c.year.clamp(1980, 2107)).unwrap_or(1980);
    let in_range = (1980..=2107).contains(&c.year);
    let (month, day, hour, minute, second) = if in_range {
        (c.month, c.day, c.hour, c.minute, c.second)
    } else if c.year < 1980 {
        (1, 1, 0, 0, 0)
    } else {
        (12, 31, 23, 59, 58)
    };
    let narrow = |x: u32| u8::try_from(x).unwrap_or(0);
    DateTime::from_date_and_time(
        year,
        narrow(month),
        narrow(day),
        narrow(hour),
        narrow(minute),
        narrow(second),
    )
    .unwrap_or_default()
}

/// The FMI 2.0 archive's bytes.
#[cfg(test)]
fn zip_bytes<M: Model>(
    secs: i64,
    xml: &str,
    binary: &[u8],
    extra_docs: &[(&str, Vec<u8>)],
) -> zip::result::ZipResult<Vec<u8>> {
    let files = [(crate::platform::X86_64_LINUX, binary.to_vec())];
    zip_flavour::<M>(&fmi2::<M>(), secs, xml, &files, extra_docs)
}

fn zip_flavour<M: Model>(
    flavour: &Flavour,
    secs: i64,
    xml: &str,
    binaries: &[(Platform, Vec<u8>)],
    extra_docs: &[(&str, Vec<u8>)],
) -> zip::result::ZipResult<Vec<u8>> {
    let file = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(zip_time(secs))
        .unix_permissions(0o644);
    let dir = file.unix_permissions(0o755);
    let executable = file.unix_permissions(0o755);
    let mut zip = ZipWriter::new(std::io::Cursor::new(Vec::new()));
    zip.start_file("modelDescription.xml", file)?;
    zip.write_all(xml.as_bytes())?;
    zip.add_directory("binaries/", dir)?;
    for (platform, bytes) in binaries {
        zip.add_directory(format!("binaries/{}/", platform.dir(flavour.fmi3)), dir)?;
        zip.start_file(
            platform.binary_entry(flavour.fmi3, M::INFO.name),
            executable,
        )?;
        zip.write_all(bytes)?;
    }
    let platforms: Vec<Platform> = binaries.iter().map(|(p, _)| *p).collect();
    zip.add_directory("documentation/", dir)?;
    zip.start_file("documentation/index.html", file)?;
    zip.write_all((flavour.index_html)(&platforms).as_bytes())?;
    for (name, bytes) in extra_docs {
        zip.start_file(format!("documentation/{name}"), file)?;
        zip.write_all(bytes)?;
    }
    Ok(zip.finish()?.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::description::test_model::Demo;
    use crate::platform::{AARCH64_LINUX, X86_64_LINUX, X86_64_WINDOWS};
    use std::io::Read;
    use std::path::PathBuf;
    use std::process::Command;

    fn scratch(tag: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("elastic-fmu-package-{}-{tag}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn native(path: &Path) -> Binary<'_> {
        Binary {
            platform: X86_64_LINUX,
            path,
        }
    }

    /// Writes Demo.fmu with a stand-in binary; returns the FMU's path.
    fn demo_fmu(dir: &Path, binary: &[u8]) -> PathBuf {
        let so = dir.join("libdemo.so");
        fs::write(&so, binary).unwrap();
        let out = dir.join("fmus").join("Demo.fmu");
        write_fmu::<Demo>(
            &[native(&so)],
            &out,
            &[
                ("notes.txt", b"hello".to_vec()),
                ("figures/plot.svg", b"<svg/>".to_vec()),
            ],
        )
        .unwrap();
        out
    }

    /// The archive's entry names, sorted, separated by spaces.
    fn entries(zip: &zip::ZipArchive<fs::File>) -> String {
        let mut names: Vec<String> = zip.file_names().map(|n| n.unwrap().to_string()).collect();
        names.sort_unstable();
        names.join(" ")
    }

    fn read(zip: &mut zip::ZipArchive<fs::File>, name: &str) -> Vec<u8> {
        let mut f = zip.by_name(name).unwrap();
        let mut v = Vec::new();
        f.read_to_end(&mut v).unwrap();
        v
    }

    #[test]
    fn fmu_has_the_standard_layout() {
        let dir = scratch("layout");
        let out = demo_fmu(&dir, b"\x7fELF stand-in");
        let mut zip = zip::ZipArchive::new(fs::File::open(&out).unwrap()).unwrap();
        assert_eq!(
            entries(&zip),
            "binaries/ binaries/linux64/ binaries/linux64/Demo.so documentation/ documentation/figures/plot.svg documentation/index.html documentation/notes.txt modelDescription.xml"
        );
        assert_eq!(
            read(&mut zip, "binaries/linux64/Demo.so"),
            b"\x7fELF stand-in"
        );
        assert_eq!(read(&mut zip, "documentation/notes.txt"), b"hello");
        assert_eq!(
            zip.by_name("binaries/linux64/Demo.so")
                .unwrap()
                .unix_mode()
                .map(|m| m & 0o777),
            Some(0o755)
        );
        assert_eq!(
            zip.by_name("modelDescription.xml").unwrap().compression(),
            CompressionMethod::Deflated
        );
        let xml = String::from_utf8(read(&mut zip, "modelDescription.xml")).unwrap();
        let root = crate::description::tests::parse(&xml);
        assert_eq!(
            root.attr("guid"),
            Some(description::token::<Demo>().as_str())
        );
        let html = String::from_utf8(read(&mut zip, "documentation/index.html")).unwrap();
        assert_eq!(html, documentation::html::<Demo>(&[X86_64_LINUX]));
        // No temporary file is left behind.
        assert_eq!(fs::read_dir(out.parent().unwrap()).unwrap().count(), 1);
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn fmi3_fmu_has_the_fmi3_layout() {
        let dir = scratch("layout3");
        let so = dir.join("libdemo.so");
        fs::write(&so, b"\x7fELF both ABIs").unwrap();
        let out = dir.join("fmi3").join("Demo.fmu");
        write_fmu3::<Demo>(&[native(&so)], &out, &[("notes.txt", b"hi".to_vec())]).unwrap();
        let mut zip = zip::ZipArchive::new(fs::File::open(&out).unwrap()).unwrap();
        assert_eq!(
            entries(&zip),
            "binaries/ binaries/x86_64-linux/ binaries/x86_64-linux/Demo.so documentation/ documentation/index.html documentation/notes.txt modelDescription.xml"
        );
        assert_eq!(
            read(&mut zip, "binaries/x86_64-linux/Demo.so"),
            b"\x7fELF both ABIs"
        );
        let xml = String::from_utf8(read(&mut zip, "modelDescription.xml")).unwrap();
        let root = crate::description::tests::parse(&xml);
        assert_eq!(root.attr("fmiVersion"), Some("3.0"));
        assert_eq!(
            root.attr("instantiationToken"),
            Some(description::token::<Demo>().as_str())
        );
        let html = String::from_utf8(read(&mut zip, "documentation/index.html")).unwrap();
        assert!(html.contains("binaries/x86_64-linux/Demo.so"), "{html}");
        assert!(!html.contains("linux64"));
        assert!(
            html.contains("<tr><th>FMI version</th><td>3.0, Model Exchange and Co-Simulation</td>"),
            "{html}"
        );
        assert_eq!(fs::read_dir(out.parent().unwrap()).unwrap().count(), 1);
        let _ = fs::remove_dir_all(&dir);
    }

    /// One archive carries every platform's binary under both versions' folder names, with
    /// the same description.
    #[test]
    fn every_platform_has_its_folder() {
        let dir = scratch("platforms");
        let (so, dll, arm) = (dir.join("a.so"), dir.join("a.dll"), dir.join("arm.so"));
        fs::write(&so, b"x86_64 elf").unwrap();
        fs::write(&dll, b"MZ pe").unwrap();
        fs::write(&arm, b"aarch64 elf").unwrap();
        let all = [
            native(&so),
            Binary {
                platform: X86_64_WINDOWS,
                path: &dll,
            },
            Binary {
                platform: AARCH64_LINUX,
                path: &arm,
            },
        ];
        let (out2, out3) = (
            dir.join("2").join("Demo.fmu"),
            dir.join("3").join("Demo.fmu"),
        );
        write_fmu::<Demo>(&all, &out2, &[]).unwrap();
        write_fmu3::<Demo>(&all, &out3, &[]).unwrap();
        let mut z2 = zip::ZipArchive::new(fs::File::open(&out2).unwrap()).unwrap();
        let mut z3 = zip::ZipArchive::new(fs::File::open(&out3).unwrap()).unwrap();
        for (entry, bytes) in [
            ("binaries/linux64/Demo.so", &b"x86_64 elf"[..]),
            ("binaries/win64/Demo.dll", b"MZ pe"),
            ("binaries/aarch64-linux/Demo.so", b"aarch64 elf"),
        ] {
            assert_eq!(read(&mut z2, entry), bytes, "{entry}");
        }
        for (entry, bytes) in [
            ("binaries/x86_64-linux/Demo.so", &b"x86_64 elf"[..]),
            ("binaries/x86_64-windows/Demo.dll", b"MZ pe"),
            ("binaries/aarch64-linux/Demo.so", b"aarch64 elf"),
        ] {
            assert_eq!(read(&mut z3, entry), bytes, "{entry}");
        }
        let html = String::from_utf8(read(&mut z2, "documentation/index.html")).unwrap();
        assert!(html.contains("binaries/win64/Demo.dll"), "{html}");
        let xml = String::from_utf8(read(&mut z2, "modelDescription.xml")).unwrap();
        assert!(xml.contains(&description::token::<Demo>()));
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn errors_name_the_problem() {
        let dir = scratch("errors");
        let missing = dir.join("nothing.so");
        let err = write_fmu::<Demo>(&[native(&missing)], &dir.join("x.fmu"), &[]).unwrap_err();
        assert!(err.contains("nothing.so"), "{err}");
        let so = dir.join("lib.so");
        fs::write(&so, b"").unwrap();
        let err = write_fmu::<Demo>(&[], &dir.join("x.fmu"), &[]).unwrap_err();
        assert!(err.contains("at least one binary"), "{err}");
        let err =
            write_fmu::<Demo>(&[native(&so), native(&so)], &dir.join("x.fmu"), &[]).unwrap_err();
        assert!(
            err.contains("two binaries for x86_64-unknown-linux-gnu"),
            "{err}"
        );
        for bad in ["../x", "/etc/passwd", "a\\b", "index.html", "a//b", ""] {
            let err = write_fmu::<Demo>(&[native(&so)], &dir.join("x.fmu"), &[(bad, vec![])])
                .unwrap_err();
            assert!(
                err.contains("invalid documentation file name"),
                "{bad}: {err}"
            );
        }
        assert!(!dir.join("x.fmu").exists());
        let _ = fs::remove_dir_all(&dir);
    }

    /// With the same generation time the FMU is byte-identical (reproducible builds).
    #[test]
    fn same_time_same_bytes() {
        let make = |secs| {
            let xml = description::fmi2_xml_at::<Demo>(secs).unwrap();
            zip_bytes::<Demo>(secs, &xml, b"binary", &[("a.txt", b"a".to_vec())]).unwrap()
        };
        assert_eq!(make(1_700_000_000), make(1_700_000_000));
        assert_ne!(make(1_700_000_000), make(1_700_000_002));
    }

    #[test]
    fn zip_time_range() {
        // 2023-11-14T22:13:20Z; the zip format stores seconds in steps of two.
        let t = zip_time(1_700_000_000);
        assert_eq!(
            (
                t.year(),
                t.month(),
                t.day(),
                t.hour(),
                t.minute(),
                t.second()
            ),
            (2023, 11, 14, 22, 13, 20)
        );
        assert_eq!(zip_time(0).year(), 1980);
    }

    /// With `FMPY` (the fmpy executable) and/or `FMUTOOL` set, the packaged FMU is checked by
    /// those independent validators; skipped otherwise.
    #[test]
    fn external_validators_find_nothing() {
        let fmpy = std::env::var("FMPY").ok();
        let fmutool = std::env::var("FMUTOOL").ok();
        if fmpy.is_none() && fmutool.is_none() {
            eprintln!("note: FMPY/FMUTOOL not set, external validation skipped");
            return;
        }
        let dir = scratch("validators");
        let out = demo_fmu(&dir, b"");
        if let Some(fmpy) = fmpy {
            let r = Command::new(fmpy)
                .arg("validate")
                .arg(&out)
                .output()
                .unwrap();
            let text = String::from_utf8_lossy(&r.stdout).to_string()
                + &String::from_utf8_lossy(&r.stderr);
            assert!(r.status.success(), "fmpy validate:\n{text}");
        }
        if let Some(fmutool) = fmutool {
            let r = Command::new(fmutool)
                .arg("-input")
                .arg(&out)
                .arg("-check")
                .output()
                .unwrap();
            let text = String::from_utf8_lossy(&r.stdout).to_string()
                + &String::from_utf8_lossy(&r.stderr);
            assert!(r.status.success(), "fmutool -check:\n{text}");
            let findings = text.lines().filter(|l| {
                let level = l.split('|').next().unwrap_or("").trim();
                level == "ERROR" || level == "WARNING"
            });
            assert_eq!(findings.count(), 0, "fmutool -check:\n{text}");
        }
        let _ = fs::remove_dir_all(&dir);
    }
}
