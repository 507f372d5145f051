//! The host side of FMU logging: a per-instance buffer fed by the C shim in `logger.c`.

use std::collections::VecDeque;
use std::ffi::{CStr, c_char, c_int, c_void};
use std::fmt;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use super::error::Status;
use super::ffi::LoggerFn;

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

type ForwardFn =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

/// The `componentEnvironment` handed to the FMU; layout shared with `harness_logger_env` in
/// logger.c.
#[repr(C)]
pub struct LoggerEnv {
    forward: ForwardFn,
    sink: *const LogSink,
}

impl LoggerEnv {
    /// An environment forwarding to `sink`, which must outlive every use by the FMU.
    pub fn new(sink: *const LogSink) -> LoggerEnv {
        LoggerEnv {
            forward: forward_message,
            sink,
        }
    }
}

unsafe extern "C" {
    fn harness_fmi2_logger(
        component_environment: *mut c_void,
        instance_name: *const c_char,
        status: c_int,
        category: *const c_char,
        message: *const c_char,
        ...
    );
    pub fn harness_fmi2_allocate(nobj: usize, size: usize) -> *mut c_void;
    pub fn harness_fmi2_free(obj: *mut c_void);
}

/// The variadic logger to put into `fmi2CallbackFunctions`.
pub fn host_logger() -> LoggerFn {
    harness_fmi2_logger
}

/// Copies a C string the FMU passed; NULL becomes empty, invalid UTF-8 is replaced.
///
/// # Safety
/// `p` is NULL or points to a NUL-terminated string valid for the duration of the call.
unsafe fn text(p: *const c_char) -> String {
    if p.is_null() {
        return String::new();
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's contract.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

unsafe extern "C" fn forward_message(
    sink: *mut c_void,
    instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // A panic must not unwind into the FMU's C frames.
    let _ = std::panic::catch_unwind(|| {
        if sink.is_null() {
            return;
        }
        // SAFETY: `sink` comes from the instance's LoggerEnv, whose LogSink lives in an Arc held
        // by the instance until after fmi2FreeInstance returned.
        let sink = unsafe { &*(sink as *const LogSink) };
        // SAFETY: the C shim passes the strings it received from the FMU (valid during the
        // logger call) and the message it formatted itself.
        unsafe { sink.push_c(text(instance_name), status, category, message) };
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CString;

    #[test]
    fn the_c_shim_formats_varargs_and_forwards_them() {
        let sink = LogSink::new(false);
        let mut env = LoggerEnv::new(&sink);
        let name = CString::new("inst").unwrap();
        let cat = CString::new("logEvents").unwrap();
        let fmt = CString::new("k = %d, x = %.3f, s = %s, 100%%").unwrap();
        let s = CString::new("abc").unwrap();
        let mark = sink.mark();
        // SAFETY: the arguments match the format string; env outlives the call.
        unsafe {
            harness_fmi2_logger(
                (&mut env as *mut LoggerEnv).cast(),
                name.as_ptr(),
                1,
                cat.as_ptr(),
                fmt.as_ptr(),
                42 as c_int,
                1.5f64,
                s.as_ptr(),
            );
        }
        let got = sink.since(mark);
        assert_eq!(got.len(), 1);
        assert_eq!(got[0].message, "k = 42, x = 1.500, s = abc, 100%");
        assert_eq!(got[0].category, "logEvents");
        assert_eq!(got[0].instance, "inst");
        assert_eq!(got[0].status, Status::Warning);
    }

    #[test]
    fn long_messages_are_not_truncated() {
        let sink = LogSink::new(false);
        let mut env = LoggerEnv::new(&sink);
        let long = "x".repeat(5000);
        let arg = CString::new(long.clone()).unwrap();
        let fmt = CString::new("<%s>").unwrap();
        // SAFETY: one string argument for one %s; NULL instance and category are allowed.
        unsafe {
            harness_fmi2_logger(
                (&mut env as *mut LoggerEnv).cast(),
                std::ptr::null(),
                0,
                std::ptr::null(),
                fmt.as_ptr(),
                arg.as_ptr(),
            );
        }
        assert_eq!(sink.messages()[0].message, format!("<{long}>"));
    }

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
