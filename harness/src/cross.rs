//! Building for every platform from this Linux machine: which toolchain builds which target,
//! and where cargo leaves the result.
//!
//! - x86_64 Linux: the default (rustup) toolchain, linked by zig against glibc 2.17 through
//!   `cargo-zigbuild` (target `x86_64-unknown-linux-gnu.2.17`), so the `.so` loads on old
//!   clusters; without `--all-platforms`, a plain native build (needs this machine's glibc).
//! - Windows x86_64 (`x86_64-pc-windows-gnu`) and aarch64 Linux: the rustup toolchain has no
//!   standard library for them and none can be downloaded, so Debian's Rust (`rustc-web`,
//!   `cargo-web`, `rust-web-src`) builds std from source (`-Zbuild-std`, with
//!   `RUSTC_BOOTSTRAP=1`), linked by MinGW-w64 (win32 threads: no `libwinpthread-1.dll`) and
//!   by zig (glibc 2.17) respectively. Debian's tools are called through a private `bin/`
//!   folder first on that build's `PATH` only, so the rustup toolchain stays the default.
//!
//! Each toolchain has its own target directory, in which std is built once per target and
//! reused by every crate and by later builds.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;

use fmu::platform::{AARCH64_LINUX, Platform, X86_64_LINUX, X86_64_WINDOWS};

/// Debian's cross-capable Rust (overridable for other machines).
const CROSS_RUSTC: &str = "ELASTIC_FMU_CROSS_RUSTC";
const CROSS_CARGO: &str = "ELASTIC_FMU_CROSS_CARGO";
/// The MinGW-w64 C compiler that links the Windows binaries.
pub const MINGW_GCC: &str = "x86_64-w64-mingw32-gcc-win32";
/// The oldest glibc the Linux binaries of `--all-platforms` need.
pub const GLIBC_FLOOR: &str = "2.17";

/// How a build is made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Route {
    /// `cargo build` with the default toolchain for this machine (its glibc).
    Native,
    /// The portable build of [`Platform`] (see the module documentation).
    Portable(Platform),
}

impl Route {
    /// The platform the binaries run on.
    pub fn platform(self) -> Platform {
        match self {
            Route::Native => X86_64_LINUX,
            Route::Portable(p) => p,
        }
    }

    /// Where `cargo build --release` leaves this route's artifacts under `target_root`
    /// (`target/`).
    pub fn artifact_dir(self, target_root: &Path) -> PathBuf {
        match self {
            Route::Native => target_root.join("fmu-build").join("release"),
            Route::Portable(p) => target_root
                .join("cross")
                .join(toolchain_dir(p))
                .join(p.triple)
                .join("release"),
        }
    }

    /// A cargo command (without the subcommand's own arguments such as `-p`) that builds for
    /// this route in release mode; `target_dir` defaults to this route's.
    pub fn cargo(self, root: &Path, target_dir: Option<&Path>) -> Result<Command, String> {
        let target_root = root.join("target");
        let dir = match (target_dir, self) {
            (Some(d), _) => d.to_path_buf(),
            (None, Route::Native) => target_root.join("fmu-build"),
            (None, Route::Portable(p)) => target_root.join("cross").join(toolchain_dir(p)),
        };
        let mut cmd = match self {
            Route::Native => {
                let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
                let mut c = Command::new(cargo);
                c.arg("build");
                c
            }
            Route::Portable(p) if p == X86_64_LINUX => {
                let mut c = Command::new("cargo-zigbuild");
                c.arg("zigbuild")
                    .arg("--target")
                    .arg(format!("{}.{GLIBC_FLOOR}", p.triple));
                c.env("PATH", path_with(&zig_dirs()));
                c
            }
            Route::Portable(p) => {
                let bin = debian_bin(root)?;
                let mut dirs = vec![bin];
                dirs.extend(zig_dirs());
                let mut c = if p == AARCH64_LINUX {
                    let mut c = Command::new("cargo-zigbuild");
                    c.arg("zigbuild")
                        .arg("--target")
                        .arg(format!("{}.{GLIBC_FLOOR}", p.triple));
                    c
                } else {
                    let mut c = Command::new(cross_tool(CROSS_CARGO, "/usr/bin/cargo"));
                    c.arg("build").arg("--target").arg(p.triple);
                    c
                };
                // Without std's `backtrace` feature: its gimli, object and addr2line sit on
                // the build's critical path, and no FMU prints a backtrace.
                c.arg("-Zbuild-std=std,panic_unwind")
                    .arg("-Zbuild-std-features=panic-unwind")
                    .env("PATH", path_with(&dirs))
                    .env("RUSTC", cross_tool(CROSS_RUSTC, "/usr/bin/rustc"))
                    .env("RUSTC_BOOTSTRAP", "1")
                    .env_remove("RUSTUP_TOOLCHAIN")
                    .env_remove("CARGO");
                if p == X86_64_WINDOWS {
                    c.env("CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER", MINGW_GCC)
                        .env("CC_x86_64_pc_windows_gnu", MINGW_GCC)
                        .env("AR_x86_64_pc_windows_gnu", "x86_64-w64-mingw32-ar");
                }
                c
            }
        };
        cmd.current_dir(root)
            .arg("--release")
            .arg("--target-dir")
            .arg(dir);
        Ok(cmd)
    }
}

/// The file cargo writes for `package`'s cdylib on `platform`.
pub fn cdylib_name(package: &str, platform: Platform) -> String {
    if platform == X86_64_WINDOWS {
        format!("{package}.dll")
    } else {
        format!("lib{package}.so")
    }
}

/// The file cargo writes for the executable `name` on `platform`.
pub fn executable_name(name: &str, platform: Platform) -> String {
    if platform == X86_64_WINDOWS {
        format!("{name}.exe")
    } else {
        name.to_string()
    }
}

/// Each toolchain its own target directory, so their artifacts never invalidate each other.
fn toolchain_dir(p: Platform) -> &'static str {
    if p == X86_64_LINUX {
        "rustup"
    } else {
        "debian"
    }
}

fn cross_tool(var: &str, default: &str) -> OsString {
    std::env::var_os(var).unwrap_or_else(|| default.into())
}

/// `target/cross/bin` with `cargo` and `rustc` linked to Debian's, for tools (cargo-zigbuild)
/// that call `cargo` by name.
fn debian_bin(root: &Path) -> Result<PathBuf, String> {
    let bin = root.join("target").join("cross").join("bin");
    std::fs::create_dir_all(&bin).map_err(|e| format!("cannot create {}: {e}", bin.display()))?;
    for (name, var, default) in [
        ("cargo", CROSS_CARGO, "/usr/bin/cargo"),
        ("rustc", CROSS_RUSTC, "/usr/bin/rustc"),
    ] {
        let tool = PathBuf::from(cross_tool(var, default));
        if !tool.is_file() {
            return Err(format!(
                "{} is missing: the Windows and aarch64 builds need Debian's rustc-web, \
                 cargo-web and rust-web-src (or set {var})",
                tool.display()
            ));
        }
        let link = bin.join(name);
        let _ = std::fs::remove_file(&link);
        link_to(&tool, &link)?;
    }
    Ok(bin)
}

#[cfg(unix)]
fn link_to(tool: &Path, link: &Path) -> Result<(), String> {
    std::os::unix::fs::symlink(tool, link)
        .map_err(|e| format!("cannot link {} to {}: {e}", link.display(), tool.display()))
}

#[cfg(not(unix))]
fn link_to(_tool: &Path, _link: &Path) -> Result<(), String> {
    Err("cross builds run on Linux".into())
}

/// Whether the glibc 2.17 build of x86_64 Linux can run here: `cargo-zigbuild` starts and
/// zig is found (checked once per process).
pub fn zig_available() -> bool {
    static AVAILABLE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *AVAILABLE.get_or_init(|| {
        let zigbuild = Command::new("cargo-zigbuild")
            .arg("--version")
            .env("PATH", path_with(&zig_dirs()))
            .output()
            .is_ok_and(|o| o.status.success());
        let zig = Command::new("zig")
            .arg("version")
            .env("PATH", path_with(&zig_dirs()))
            .output()
            .is_ok_and(|o| o.status.success());
        zigbuild && zig
    })
}

/// Folders that hold `zig`: `$ZIG_DIR`, or the `ziglang` Python package's.
fn zig_dirs() -> Vec<PathBuf> {
    if let Some(dir) = std::env::var_os("ZIG_DIR") {
        return vec![PathBuf::from(dir)];
    }
    let python = std::env::var("PYTHON").unwrap_or_else(|_| "python3".to_string());
    let out = Command::new(python)
        .args([
            "-c",
            "import ziglang, os; print(os.path.dirname(ziglang.__file__))",
        ])
        .output();
    match out {
        Ok(o) if o.status.success() => {
            let dir = String::from_utf8_lossy(&o.stdout).trim().to_string();
            if dir.is_empty() {
                Vec::new()
            } else {
                vec![PathBuf::from(dir)]
            }
        }
        _ => Vec::new(),
    }
}

/// `$PATH` with `dirs` in front.
fn path_with(dirs: &[PathBuf]) -> OsString {
    let mut all: Vec<PathBuf> = dirs.to_vec();
    if let Some(path) = std::env::var_os("PATH") {
        all.extend(std::env::split_paths(&path));
    }
    std::env::join_paths(all).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn artifacts_are_where_cargo_writes_them() {
        let t = Path::new("/r/target");
        assert_eq!(
            Route::Native.artifact_dir(t),
            Path::new("/r/target/fmu-build/release")
        );
        assert_eq!(
            Route::Portable(X86_64_LINUX).artifact_dir(t),
            Path::new("/r/target/cross/rustup/x86_64-unknown-linux-gnu/release")
        );
        assert_eq!(
            Route::Portable(X86_64_WINDOWS).artifact_dir(t),
            Path::new("/r/target/cross/debian/x86_64-pc-windows-gnu/release")
        );
        assert_eq!(cdylib_name("thrower", X86_64_WINDOWS), "thrower.dll");
        assert_eq!(cdylib_name("thrower", AARCH64_LINUX), "libthrower.so");
        assert_eq!(executable_name("harness", X86_64_WINDOWS), "harness.exe");
    }

    #[test]
    fn path_with_puts_the_folders_first() {
        let p = path_with(&[PathBuf::from("/first")]);
        let parts: Vec<PathBuf> = std::env::split_paths(&p).collect();
        assert_eq!(parts[0], Path::new("/first"));
    }
}
