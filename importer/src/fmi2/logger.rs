//! The FMI 2.0 logger: `fmi2CallbackLogger` is C-variadic, so the FMU calls the C shim in
//! `logger.c`, which formats the message and forwards the text to the instance's [`LogSink`].

use std::ffi::{c_char, c_int, c_void};

use super::ffi::{Fmi2CallbackFunctions, Fmi2CallbackLoggerFn};
use crate::log::{LogSink, text};

type ForwardFn =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

/// The `componentEnvironment` handed to the FMU; layout shared with `fmi_import_logger_env` in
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
    fn fmi_import_fmi2_logger(
        component_environment: *mut c_void,
        instance_name: *const c_char,
        status: c_int,
        category: *const c_char,
        message: *const c_char,
        ...
    );
    pub fn fmi_import_fmi2_allocate(nobj: usize, size: usize) -> *mut c_void;
    pub fn fmi_import_fmi2_free(obj: *mut c_void);
}

/// The variadic logger to put into `fmi2CallbackFunctions`.
pub fn host_logger() -> Fmi2CallbackLoggerFn {
    fmi_import_fmi2_logger
}

/// The callbacks an instance is given: the logger forwarding through `env`, the C allocator,
/// no asynchronous step. `env` must outlive the instance (both are kept beside it).
pub fn callbacks(env: &mut LoggerEnv) -> Box<Fmi2CallbackFunctions> {
    Box::new(Fmi2CallbackFunctions {
        logger: Some(host_logger()),
        allocate_memory: Some(fmi_import_fmi2_allocate),
        free_memory: Some(fmi_import_fmi2_free),
        step_finished: None,
        component_environment: (env as *mut LoggerEnv).cast(),
    })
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
    use crate::error::Status;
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
            fmi_import_fmi2_logger(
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
            fmi_import_fmi2_logger(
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
}
