//! Unpacking an FMU (or an SSP package) into a private temporary directory that is removed on
//! drop.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};

use super::error::{ImportError, Result};

/// A directory holding one unpacked FMU; deleted when dropped.
#[derive(Debug)]
pub struct ExtractedDir {
    path: PathBuf,
}

static COUNTER: AtomicU64 = AtomicU64::new(0);

impl ExtractedDir {
    /// Unzips `fmu` into a fresh directory under the system's temporary directory.
    pub fn unpack(fmu: &Path) -> Result<ExtractedDir> {
        ExtractedDir::unpack_archive(fmu, "FMU")
    }

    /// Unzips `fmu`, a `what` (named in the error), like [`ExtractedDir::unpack`].
    pub fn unpack_archive(fmu: &Path, what: &str) -> Result<ExtractedDir> {
        let file = File::open(fmu).map_err(|source| ImportError::Io {
            action: format!("cannot open {what}"),
            path: fmu.to_path_buf(),
            source,
        })?;
        let mut archive = zip::ZipArchive::new(file).map_err(|e| ImportError::Archive {
            path: fmu.to_path_buf(),
            message: e.to_string(),
        })?;
        let dir = ExtractedDir::create()?;
        // `extract` refuses entries that would escape the directory (`..`, absolute paths).
        archive
            .extract(&dir.path)
            .map_err(|e| ImportError::Archive {
                path: fmu.to_path_buf(),
                message: format!("cannot unpack: {e}"),
            })?;
        Ok(dir)
    }

    fn create() -> Result<ExtractedDir> {
        let nanos = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map(|d| d.as_nanos())
            .unwrap_or(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let path =
            std::env::temp_dir().join(format!("harness-fmu-{}-{nanos}-{n}", std::process::id()));
        std::fs::create_dir_all(&path).map_err(|source| ImportError::Io {
            action: "cannot create temporary directory".into(),
            path: path.clone(),
            source,
        })?;
        Ok(ExtractedDir { path })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for ExtractedDir {
    fn drop(&mut self) {
        // Best effort: a leftover temporary directory is not worth a failure.
        let _ = std::fs::remove_dir_all(&self.path);
    }
}
