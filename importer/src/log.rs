//! The host side of FMU logging: a per-instance buffer of the messages an FMU logged, fed by
//! each version's logger (`fmi2::logger`, `fmi3::logger`).

use std::collections::VecDeque;
use std::ffi::{CStr, c_char, c_int};
use std::fmt;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use crate::error::Status;

/// One message logged by an FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct LogMessage {
    pub instance: String,
    pub status: Status,
    pub category: String,
    pub message: String,
}

impl fmt::Display for LogMessage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "[{}] {} ({}): {}",
            self.category, self.instance, self.status, self.message
        )
    }
}

/// How many messages an instance keeps; older ones are dropped.
const CAPACITY: usize = 200;

/// Messages of one instance, with a running sequence number so that a failed call can report
/// exactly what was logged during it.
#[derive(Debug, Default)]
pub struct LogSink {
    inner: Mutex<Buffer>,
    echo: AtomicBool,
    /// `Buffer::total`, readable without the lock: every FMI call takes a mark.
    total: AtomicU64,
}

#[derive(Debug, Default)]
struct Buffer {
    messages: VecDeque<LogMessage>,
    /// Number of messages ever received.
    total: u64,
}

impl LogSink {
    pub fn new(echo: bool) -> LogSink {
        LogSink {
            inner: Mutex::default(),
            echo: AtomicBool::new(echo),
            total: AtomicU64::new(0),
        }
    }

    /// Whether messages are also printed to stderr as they arrive.
    pub fn set_echo(&self, echo: bool) {
        self.echo.store(echo, Ordering::Relaxed);
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Buffer> {
        // A poisoned buffer still holds valid messages.
        self.inner.lock().unwrap_or_else(|p| p.into_inner())
    }

    pub fn push(&self, m: LogMessage) {
        if self.echo.load(Ordering::Relaxed) {
            eprintln!("{m}");
        }
        let mut b = self.lock();
        if b.messages.len() == CAPACITY {
            b.messages.pop_front();
        }
        b.messages.push_back(m);
        b.total += 1;
        self.total.store(b.total, Ordering::Release);
    }

    /// Sequence mark to pass to [`LogSink::since`].
    pub fn mark(&self) -> u64 {
        self.total.load(Ordering::Acquire)
    }

    /// Messages received after `mark` (as many as are still kept).
    pub fn since(&self, mark: u64) -> Vec<LogMessage> {
        let b = self.lock();
        let new = usize::try_from(b.total.saturating_sub(mark)).unwrap_or(usize::MAX);
        let skip = b.messages.len().saturating_sub(new);
        b.messages.iter().skip(skip).cloned().collect()
    }

    /// All messages still kept, oldest first.
    pub fn messages(&self) -> Vec<LogMessage> {
        self.lock().messages.iter().cloned().collect()
    }

    pub fn clear(&self) {
        self.lock().messages.clear();
    }

    /// Stores a message whose category and text the FMU passed as C strings, as both the
    /// FMI 2.0 shim and the FMI 3.0 callback receive them.
    ///
    /// # Safety
    /// `category` and `message` are NULL or NUL-terminated strings valid during the call.
    pub(crate) unsafe fn push_c(
        &self,
        instance: String,
        status: c_int,
        category: *const c_char,
        message: *const c_char,
    ) {
        // SAFETY: by the caller's contract.
        let (category, message) = unsafe { (text(category), text(message)) };
        self.push(LogMessage {
            instance,
            status: Status::from_raw(status),
            category,
            message,
        });
    }
}

/// Copies a C string the FMU passed; NULL becomes empty, invalid UTF-8 is replaced.
///
/// # Safety
/// `p` is NULL or points to a NUL-terminated string valid for the duration of the call.
pub(crate) unsafe fn text(p: *const c_char) -> String {
    if p.is_null() {
        return String::new();
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's contract.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn since_returns_only_new_messages_and_capacity_is_bounded() {
        let sink = LogSink::new(false);
        let msg = |i: usize| LogMessage {
            instance: "i".into(),
            status: Status::Ok,
            category: "c".into(),
            message: i.to_string(),
        };
        for i in 0..3 {
            sink.push(msg(i));
        }
        let mark = sink.mark();
        sink.push(msg(3));
        assert_eq!(sink.since(mark).len(), 1);
        assert_eq!(sink.since(mark)[0].message, "3");
        for i in 4..(CAPACITY + 10) {
            sink.push(msg(i));
        }
        assert_eq!(sink.messages().len(), CAPACITY);
        assert_eq!(sink.since(0).len(), CAPACITY);
    }
}
