//! The platform the importer runs on: how it loads a shared library and names a directory to
//! an FMU.

use std::any::Any;
use std::path::Path;
use std::sync::Arc;

use libloading::Library;

/// What an instance holds so that the library it calls stays loaded (the [`crate::Binary`]).
pub type KeepAlive = Arc<dyn Any + Send + Sync>;

/// Loads a shared library the way FMI importers do on its platform.
#[cfg(unix)]
pub fn open_library(path: &Path) -> std::result::Result<Library, libloading::Error> {
    // SAFETY: loading a shared library runs its initialisers; running the FMU's code is what
    // an importer is for. RTLD_NOW reports unresolved symbols here rather than mid-run.
    let library = unsafe {
        libloading::os::unix::Library::open(
            Some(path),
            libloading::os::unix::RTLD_NOW | libloading::os::unix::RTLD_LOCAL,
        )
    }?;
    Ok(library.into())
}

/// Loads a shared library the way FMI importers do on its platform.
#[cfg(windows)]
pub fn open_library(path: &Path) -> std::result::Result<Library, libloading::Error> {
    // SAFETY: as on Unix, loading runs the DLL's initialisers. LOAD_WITH_ALTERED_SEARCH_PATH
    // resolves the DLL's own dependencies from its folder first, as the FMI standard advises.
    let library = unsafe {
        libloading::os::windows::Library::load_with_flags(
            path,
            libloading::os::windows::LOAD_WITH_ALTERED_SEARCH_PATH,
        )
    }?;
    Ok(library.into())
}

/// The platform the importer was compiled for: its FMUs' binaries are the ones it loads.
pub const HOST: fmu::platform::Platform = match fmu::platform::host() {
    Some(p) => p,
    None => fmu::platform::X86_64_LINUX,
};

/// `file:///...` with the characters a URI cannot hold percent-encoded (on Windows,
/// `file:///C:/dir/...`).
pub fn file_uri(path: &Path) -> String {
    uri_of(&path.to_string_lossy(), cfg!(windows))
}

/// [`file_uri`] of a path's text; `windows`: `\\` separates, a drive letter starts it, and a
/// `\\?\` verbatim prefix is dropped.
fn uri_of(text: &str, windows: bool) -> String {
    let mut out = String::from("file://");
    let text = if windows {
        let t = text
            .strip_prefix(r"\\?\")
            .unwrap_or(text)
            .replace('\\', "/");
        if t.starts_with('/') {
            t
        } else {
            format!("/{t}")
        }
    } else {
        text.to_string()
    };
    for b in text.bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~:".contains(&b) {
            out.push(char::from(b));
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris_are_percent_encoded() {
        assert_eq!(
            file_uri(Path::new("/tmp/a b/ü")),
            "file:///tmp/a%20b/%C3%BC"
        );
        assert_eq!(
            uri_of(r"C:\Users\a b\resources", true),
            "file:///C:/Users/a%20b/resources"
        );
        assert_eq!(uri_of(r"\\?\C:\x", true), "file:///C:/x");
        assert_eq!(uri_of(r"/tmp/a\b", false), "file:///tmp/a%5Cb");
    }
}
