//! The FMI 3.0 log callback. `fmi3LogMessageCallback` receives a finished message (it is not
//! variadic), so it is a plain Rust `extern "C"` function; the instance environment tells it
//! which instance's buffer to fill.

use std::ffi::c_char;

use super::ffi::{Fmi3InstanceEnvironment, Fmi3LogMessageCallbackFn, Fmi3Status};
use crate::log::LogSink;

/// The `instanceEnvironment` handed to the FMU. FMI 3.0 does not pass the instance name to the
/// callback, so it is kept here.
#[derive(Debug)]
pub struct LogEnv {
    sink: *const LogSink,
    instance: String,
}

impl LogEnv {
    /// An environment forwarding to `sink`, which must outlive every use by the FMU.
    pub fn new(sink: *const LogSink, instance: &str) -> LogEnv {
        LogEnv {
            sink,
            instance: instance.to_string(),
        }
    }
}

/// The callback to pass to fmi3InstantiateCoSimulation.
pub fn callback() -> Fmi3LogMessageCallbackFn {
    log_message
}

unsafe extern "C" fn log_message(
    env: Fmi3InstanceEnvironment,
    status: Fmi3Status,
    category: *const c_char,
    message: *const c_char,
) {
    // A panic must not unwind into the FMU's C frames.
    let _ = std::panic::catch_unwind(|| {
        if env.is_null() {
            return;
        }
        // SAFETY: `env` is the boxed LogEnv of the instance, alive until after fmi3FreeInstance
        // returned; its sink lives in an Arc the instance holds as long.
        let env = unsafe { &*(env as *const LogEnv) };
        if env.sink.is_null() {
            return;
        }
        // SAFETY: see above; the sink outlives the instance.
        let sink = unsafe { &*env.sink };
        // SAFETY: the FMU passes NUL-terminated strings (or NULL) valid during the callback.
        unsafe { sink.push_c(env.instance.clone(), status, category, message) };
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Status;
    use std::ffi::CString;

    #[test]
    fn messages_reach_the_sink_with_the_instance_name() {
        let sink = LogSink::new(false);
        let mut env = LogEnv::new(&sink, "inst3");
        let cat = CString::new("logEvents").unwrap();
        let msg = CString::new("event at t = 0.5 (100%)").unwrap();
        // SAFETY: env and the strings outlive the call.
        unsafe {
            callback()(
                (&mut env as *mut LogEnv).cast(),
                3,
                cat.as_ptr(),
                msg.as_ptr(),
            )
        };
        // SAFETY: NULL strings are allowed by the callback.
        unsafe {
            callback()(
                (&mut env as *mut LogEnv).cast(),
                0,
                std::ptr::null(),
                std::ptr::null(),
            )
        };
        // SAFETY: a NULL environment is ignored.
        unsafe { callback()(std::ptr::null_mut(), 0, cat.as_ptr(), msg.as_ptr()) };
        let got = sink.messages();
        assert_eq!(got.len(), 2);
        assert_eq!(got[0].instance, "inst3");
        assert_eq!(got[0].category, "logEvents");
        assert_eq!(got[0].message, "event at t = 0.5 (100%)");
        assert_eq!(got[0].status, Status::Error);
        assert_eq!(got[1].message, "");
    }
}
