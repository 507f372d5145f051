//! The platforms an FMU carries binaries for, and where each binary sits in the archive.
//!
//! FMI 2.0 names `linux64` and `win64`; for other platforms FMI 2.0.4 lets an FMU use the
//! FMI 3.0 tuple (`aarch64-linux`). FMI 3.0 names every platform `<arch>-<os>` (section
//! 2.5.1.1). Exporter and importer both take the folder names from here, so they cannot
//! disagree.

/// One platform: the Rust target that builds its binary and the binary's place in the FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Platform {
    /// The Rust target triple of the binary.
    pub triple: &'static str,
    /// The folder below `binaries/` in an FMI 2.0 FMU.
    pub fmi2_dir: &'static str,
    /// The folder below `binaries/` in an FMI 3.0 FMU.
    pub fmi3_dir: &'static str,
    /// The shared library's file extension (`so`, `dll`).
    pub extension: &'static str,
    /// How the documentation names it.
    pub label: &'static str,
}

impl Platform {
    /// The folder below `binaries/` for FMI version `fmi3` (false: FMI 2.0).
    pub fn dir(&self, fmi3: bool) -> &'static str {
        if fmi3 { self.fmi3_dir } else { self.fmi2_dir }
    }

    /// `binaries/<dir>/<model_identifier>.<extension>`.
    pub fn binary_entry(&self, fmi3: bool, model_identifier: &str) -> String {
        format!(
            "binaries/{}/{model_identifier}.{}",
            self.dir(fmi3),
            self.extension
        )
    }

    /// Whether this platform's binaries are ELF shared objects (checked for their glibc floor).
    pub fn is_linux(&self) -> bool {
        self.triple.ends_with("-linux-gnu")
    }
}

/// 64-bit x86 Linux (glibc).
pub const X86_64_LINUX: Platform = Platform {
    triple: "x86_64-unknown-linux-gnu",
    fmi2_dir: "linux64",
    fmi3_dir: "x86_64-linux",
    extension: "so",
    label: "Linux x86_64 (glibc >= 2.17 when built with --all-platforms)",
};

/// 64-bit x86 Windows.
pub const X86_64_WINDOWS: Platform = Platform {
    triple: "x86_64-pc-windows-gnu",
    fmi2_dir: "win64",
    fmi3_dir: "x86_64-windows",
    extension: "dll",
    label: "Windows x86_64",
};

/// 64-bit Arm Linux (glibc).
pub const AARCH64_LINUX: Platform = Platform {
    triple: "aarch64-unknown-linux-gnu",
    fmi2_dir: "aarch64-linux",
    fmi3_dir: "aarch64-linux",
    extension: "so",
    label: "Linux aarch64 (glibc >= 2.17)",
};

/// Every platform `harness package --all-platforms` builds, the native one first.
pub const ALL: [Platform; 3] = [X86_64_LINUX, X86_64_WINDOWS, AARCH64_LINUX];

/// The platform this code was compiled for, if it is one of [`ALL`].
pub const fn host() -> Option<Platform> {
    if cfg!(all(target_arch = "x86_64", target_os = "linux")) {
        Some(X86_64_LINUX)
    } else if cfg!(all(target_arch = "x86_64", target_os = "windows")) {
        Some(X86_64_WINDOWS)
    } else if cfg!(all(target_arch = "aarch64", target_os = "linux")) {
        Some(AARCH64_LINUX)
    } else {
        None
    }
}

/// The platform of a Rust target triple.
pub fn by_triple(triple: &str) -> Option<Platform> {
    ALL.into_iter().find(|p| p.triple == triple)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folders_follow_the_standards() {
        assert_eq!(
            X86_64_LINUX.binary_entry(false, "M"),
            "binaries/linux64/M.so"
        );
        assert_eq!(
            X86_64_WINDOWS.binary_entry(true, "M"),
            "binaries/x86_64-windows/M.dll"
        );
        assert_eq!(
            X86_64_WINDOWS.binary_entry(false, "M"),
            "binaries/win64/M.dll"
        );
        assert_eq!(
            AARCH64_LINUX.binary_entry(false, "M"),
            "binaries/aarch64-linux/M.so"
        );
        assert!(X86_64_LINUX.is_linux() && AARCH64_LINUX.is_linux());
        assert!(!X86_64_WINDOWS.is_linux());
    }

    #[test]
    fn the_host_is_known_and_triples_are_unique() {
        let host = host().expect("built for a supported platform");
        assert_eq!(by_triple(host.triple), Some(host));
        for (i, a) in ALL.iter().enumerate() {
            for b in &ALL[i + 1..] {
                assert_ne!(a.triple, b.triple);
                assert_ne!(a.fmi2_dir, b.fmi2_dir);
                assert_ne!(a.fmi3_dir, b.fmi3_dir);
            }
        }
        assert_eq!(by_triple("riscv64gc-unknown-linux-gnu"), None);
    }
}
