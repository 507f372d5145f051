//! Running a command of this binary in a child process, so that an FMU that crashes (a
//! segmentation fault, an abort) ends the child, not the caller: an in-process importer cannot
//! catch that.

use std::ffi::OsString;
use std::path::Path;
use std::process::{Command, ExitStatus};

/// The signal that ended the process, on Unix.
#[cfg(unix)]
pub(crate) fn signal_of(status: &ExitStatus) -> Option<i32> {
    use std::os::unix::process::ExitStatusExt;
    status.signal()
}

/// Windows has no signals: a crash is an exception code in the exit status (e.g.
/// 0xC0000005 for an access violation), reported with the other failures.
#[cfg(not(unix))]
pub(crate) fn signal_of(_status: &ExitStatus) -> Option<i32> {
    None
}

/// Conventional names of the signals an FMU crash usually raises.
pub(crate) fn signal_name(signal: i32) -> &'static str {
    match signal {
        4 => "SIGILL",
        6 => "SIGABRT",
        7 => "SIGBUS",
        8 => "SIGFPE",
        9 => "SIGKILL",
        11 => "SIGSEGV",
        _ => "signal",
    }
}

/// Runs `exe args`, passing its stdout through. Err: the child's error output, or that it was
/// killed by a signal (with its last error lines).
pub fn run(exe: &Path, args: &[OsString], what: &str) -> Result<String, String> {
    let out = Command::new(exe)
        .args(args)
        .output()
        .map_err(|e| format!("cannot start {}: {e}", exe.display()))?;
    let stderr = String::from_utf8_lossy(&out.stderr);
    if out.status.success() {
        return Ok(String::from_utf8_lossy(&out.stdout).into_owned());
    }
    if let Some(sig) = signal_of(&out.status) {
        let tail: Vec<&str> = stderr.lines().rev().take(5).collect();
        let tail: Vec<&str> = tail.into_iter().rev().collect();
        return Err(format!(
            "the FMU crashed the process running {what} ({} {sig}){}",
            signal_name(sig),
            if tail.is_empty() {
                String::new()
            } else {
                format!("; its last messages:\n  {}", tail.join("\n  "))
            }
        ));
    }
    let message = stderr.trim();
    Err(message
        .strip_prefix("error: ")
        .unwrap_or(message)
        .to_string())
}
