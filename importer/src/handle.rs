//! What an FMI 2.0 and an FMI 3.0 instance have in common, written once: the handle and its
//! log, the status check of every call, argument checks, the conversion of C strings and the
//! FMU-state functions (whose C signatures are the same in both versions; only the names in
//! the messages differ).

use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::ptr::NonNull;
use std::sync::Arc;

use crate::description::ModelDescription;
use crate::error::{ImportError, Result, Status};
use crate::log::{LogMessage, LogSink};

/// A saved FMU state; free it with [`crate::Instance::free_fmu_state`] (freeing the instance frees the
/// ones left over).
#[derive(Debug)]
#[must_use]
pub struct FmuState {
    pub(crate) ptr: NonNull<std::ffi::c_void>,
}

pub(crate) fn cstring(text: &str, what: &str, instance: &str) -> Result<CString> {
    CString::new(text).map_err(|_| ImportError::Usage {
        instance: instance.to_string(),
        message: format!("{what} contains a NUL character"),
    })
}

/// Start, stop and tolerance: fmi2SetupExperiment's, or fmi3EnterInitializationMode's.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Experiment {
    pub tolerance: Option<f64>,
    pub start: f64,
    pub stop: Option<f64>,
}

/// What a version's instance of either interface is made from.
pub(crate) struct Setup<'a, F> {
    /// The version's common function table.
    pub functions: F,
    pub description: Arc<ModelDescription>,
    pub name: &'a str,
    /// The unpacked resources/ directory: a `file://` URI (FMI 2.0) or an absolute path with
    /// a trailing separator (FMI 3.0).
    pub resources: &'a str,
    pub options: crate::slave::InstanceOptions,
}

/// The strings an instantiate function takes, kept alive across the call.
pub(crate) struct InstantiateStrings {
    pub name: CString,
    pub token: CString,
    pub resources: CString,
}

impl<F> Setup<'_, F> {
    /// The instance name, the token and the resources as C strings; `token` and `resources`
    /// are what the version calls them, for the error of a NUL character.
    pub fn strings(&self, token: &str, resources: &str) -> Result<InstantiateStrings> {
        let name = self.name;
        Ok(InstantiateStrings {
            name: cstring(name, "instance name", name)?,
            token: cstring(&self.description.guid, token, name)?,
            resources: cstring(self.resources, resources, name)?,
        })
    }

    /// The log of the new instance.
    pub fn sink(&self) -> Arc<LogSink> {
        Arc::new(LogSink::new(self.options.echo_log))
    }
}

/// `fmi2Component` / `fmi3Instance`.
pub(crate) type Handle = *mut c_void;
/// `fmi2FMUstate` / `fmi3FMUState`.
pub(crate) type StatePtr = *mut c_void;

/// The functions of a version's table that have the same C signature in FMI 2.0 and 3.0.
#[derive(Clone, Copy)]
pub(crate) struct SharedFunctions {
    pub free_instance: unsafe extern "C" fn(Handle),
    pub get_fmu_state: unsafe extern "C" fn(Handle, *mut StatePtr) -> c_int,
    pub set_fmu_state: unsafe extern "C" fn(Handle, StatePtr) -> c_int,
    pub free_fmu_state: unsafe extern "C" fn(Handle, *mut StatePtr) -> c_int,
    pub serialized_fmu_state_size: unsafe extern "C" fn(Handle, StatePtr, *mut usize) -> c_int,
    pub serialize_fmu_state: unsafe extern "C" fn(Handle, StatePtr, *mut u8, usize) -> c_int,
    pub deserialize_fmu_state:
        unsafe extern "C" fn(Handle, *const u8, usize, *mut StatePtr) -> c_int,
}

/// The C names errors quote; the versions spell them differently (`FMUstate`, `FMUState`).
pub(crate) struct Names {
    pub get_fmu_state: &'static str,
    pub set_fmu_state: &'static str,
    pub free_fmu_state: &'static str,
    pub serialized_fmu_state_size: &'static str,
    pub serialize_fmu_state: &'static str,
    pub deserialize_fmu_state: &'static str,
    pub can_get_and_set_fmu_state: &'static str,
    pub can_serialize_fmu_state: &'static str,
}

/// C strings built from Rust ones, kept alive with the array of pointers the FMU reads.
pub(crate) struct CStrings {
    _owned: Vec<CString>,
    ptrs: Vec<*const c_char>,
}

impl CStrings {
    /// Fails with a usage error naming `what` if a text contains a NUL character.
    pub fn new(texts: &[&str], what: &str, instance: &str) -> Result<CStrings> {
        let owned: Vec<CString> = texts
            .iter()
            .map(|t| cstring(t, what, instance))
            .collect::<Result<_>>()?;
        let ptrs = owned.iter().map(|c| c.as_ptr()).collect();
        Ok(CStrings {
            _owned: owned,
            ptrs,
        })
    }

    pub fn len(&self) -> usize {
        self.ptrs.len()
    }

    pub fn as_ptr(&self) -> *const *const c_char {
        self.ptrs.as_ptr()
    }
}

/// A live instance with its name, description and log. Dropping it frees the instance, so an
/// owner declares it before whatever the FMU may still use while being freed.
pub(crate) struct InstanceHandle {
    handle: NonNull<c_void>,
    name: String,
    description: Arc<ModelDescription>,
    sink: Arc<LogSink>,
    functions: SharedFunctions,
    names: &'static Names,
}

impl InstanceHandle {
    /// Takes over what an instantiate function returned; NULL is an
    /// [`ImportError::Instantiate`] with what the FMU logged.
    pub fn new(
        handle: Handle,
        function: &'static str,
        name: &str,
        description: Arc<ModelDescription>,
        sink: Arc<LogSink>,
        functions: SharedFunctions,
        names: &'static Names,
    ) -> Result<InstanceHandle> {
        let Some(handle) = NonNull::new(handle) else {
            return Err(ImportError::Instantiate {
                function,
                instance: name.to_string(),
                model: description.model_name.clone(),
                log: sink.messages(),
            });
        };
        Ok(InstanceHandle {
            handle,
            name: name.to_string(),
            description,
            sink,
            functions,
            names,
        })
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn description(&self) -> &ModelDescription {
        &self.description
    }

    /// The log sink, for [`super::Instance::free`].
    pub fn sink(&self) -> Arc<LogSink> {
        self.sink.clone()
    }

    /// All messages the FMU logged that are still kept (the most recent 200).
    pub fn log(&self) -> Vec<LogMessage> {
        self.sink.messages()
    }

    /// Messages kept, the most recent `n`.
    pub fn last_messages(&self, n: usize) -> Vec<LogMessage> {
        let messages = self.sink.messages();
        let skip = messages.len().saturating_sub(n);
        messages.into_iter().skip(skip).collect()
    }

    pub fn debug(&self, f: &mut std::fmt::Formatter<'_>, type_name: &str) -> std::fmt::Result {
        f.debug_struct(type_name)
            .field("name", &self.name)
            .field("model", &self.description.model_name)
            .finish()
    }

    pub fn usage(&self, message: impl Into<String>) -> ImportError {
        ImportError::Usage {
            instance: self.name.clone(),
            message: message.into(),
        }
    }

    /// Runs one FMI call on the handle and turns its status into a `Result`: OK and Warning
    /// are success, anything else an [`ImportError::Call`] with the messages of the call.
    pub fn call(&self, function: &'static str, f: impl FnOnce(Handle) -> c_int) -> Result<Status> {
        let mark = self.sink.mark();
        let status = Status::from_raw(f(self.handle.as_ptr()));
        match status {
            Status::Ok | Status::Warning => Ok(status),
            _ => Err(ImportError::Call {
                function,
                instance: self.name.clone(),
                status,
                log: self.sink.since(mark),
            }),
        }
    }

    /// A call that takes the instance only, e.g. fmi2Terminate / fmi3Terminate.
    pub fn call_plain(
        &self,
        function: &'static str,
        f: unsafe extern "C" fn(Handle) -> c_int,
    ) -> Result<()> {
        // SAFETY: a live instance, no other arguments.
        self.call(function, |c| unsafe { f(c) })?;
        Ok(())
    }

    /// fmi2SetDebugLogging / fmi3SetDebugLogging, with the version's Boolean `logging_on`; an
    /// empty `categories` means all categories.
    pub fn set_debug_logging<B>(
        &self,
        function: &'static str,
        f: unsafe extern "C" fn(Handle, B, usize, *const *const c_char) -> c_int,
        logging_on: B,
        categories: &[&str],
    ) -> Result<()> {
        let ptrs = self.c_strings(categories, "log category")?;
        // SAFETY: `ptrs` holds `ptrs.len()` valid C strings that outlive the call.
        self.call(function, |c| unsafe {
            f(c, logging_on, ptrs.len(), ptrs.as_ptr())
        })?;
        Ok(())
    }

    /// fmi2SetupExperiment / fmi3EnterInitializationMode with `e`, whether a value is
    /// defined given as the version's Boolean (`boolean`).
    pub fn call_with_experiment<B>(
        &self,
        function: &'static str,
        f: unsafe extern "C" fn(Handle, B, f64, f64, B, f64) -> c_int,
        boolean: fn(bool) -> B,
        e: Experiment,
    ) -> Result<()> {
        let (tolerance_defined, stop_defined) =
            (boolean(e.tolerance.is_some()), boolean(e.stop.is_some()));
        let (tolerance, stop) = (e.tolerance.unwrap_or(0.0), e.stop.unwrap_or(0.0));
        // SAFETY: scalar arguments on a live instance.
        self.call(function, |c| unsafe {
            f(c, tolerance_defined, tolerance, e.start, stop_defined, stop)
        })?;
        Ok(())
    }

    pub fn check_lengths(&self, function: &str, vrs: usize, values: usize) -> Result<()> {
        if vrs != values {
            return Err(self.usage(format!(
                "{function}: {vrs} value references but {values} values"
            )));
        }
        Ok(())
    }

    /// C strings for a call of this instance (log categories, string values).
    pub fn c_strings(&self, texts: &[&str], what: &str) -> Result<CStrings> {
        CStrings::new(texts, what, &self.name)
    }

    /// Copies the strings a get-string function returned; NULL for any of them is an error.
    pub fn copy_strings(
        &self,
        function: &str,
        vrs: &[u32],
        ptrs: Vec<*const c_char>,
    ) -> Result<Vec<String>> {
        let mut out = Vec::with_capacity(ptrs.len());
        for (vr, p) in vrs.iter().zip(ptrs) {
            if p.is_null() {
                return Err(
                    self.usage(format!("{function} returned NULL for value reference {vr}"))
                );
            }
            // SAFETY: the FMU returned a NUL-terminated string valid until its next call;
            // it is copied right away.
            out.push(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned());
        }
        Ok(out)
    }

    // ----- FMU state -----

    fn require_capability(&self, ok: bool, what: &str, flag: &str) -> Result<()> {
        if ok {
            Ok(())
        } else {
            Err(self.usage(format!(
                "model '{}' does not support {what} ({flag}=\"false\")",
                self.description.model_name
            )))
        }
    }

    fn can_get_set(&self) -> Result<()> {
        let ok = self
            .description
            .co_simulation
            .as_ref()
            .is_some_and(|c| c.can_get_and_set_fmu_state);
        let flag = self.names.can_get_and_set_fmu_state;
        self.require_capability(ok, "saving and restoring its state", flag)
    }

    fn can_serialize(&self) -> Result<()> {
        let ok = self
            .description
            .co_simulation
            .as_ref()
            .is_some_and(|c| c.can_serialize_fmu_state);
        let flag = self.names.can_serialize_fmu_state;
        self.require_capability(ok, "serializing its state", flag)
    }

    fn new_state(&self, ptr: StatePtr, function: &str) -> Result<FmuState> {
        NonNull::new(ptr)
            .map(|ptr| FmuState { ptr })
            .ok_or_else(|| self.usage(format!("{function} returned OK but no state")))
    }

    /// Saves the FMU's state into a new state.
    pub fn get_fmu_state(&mut self) -> Result<FmuState> {
        self.can_get_set()?;
        let function = self.names.get_fmu_state;
        let get = self.functions.get_fmu_state;
        let mut ptr: StatePtr = std::ptr::null_mut();
        // SAFETY: `ptr` is NULL, asking the FMU for a new state; the out pointer is valid.
        self.call(function, |c| unsafe { get(c, &mut ptr) })?;
        self.new_state(ptr, function)
    }

    /// Saves the FMU's state, overwriting an existing state.
    pub fn update_fmu_state(&mut self, state: &mut FmuState) -> Result<()> {
        self.can_get_set()?;
        let function = self.names.get_fmu_state;
        let get = self.functions.get_fmu_state;
        let mut ptr = state.ptr.as_ptr();
        // SAFETY: `ptr` is a state this instance created; the FMU may replace it.
        self.call(function, |c| unsafe { get(c, &mut ptr) })?;
        state.ptr = self.new_state(ptr, function)?.ptr;
        Ok(())
    }

    pub fn set_fmu_state(&mut self, state: &FmuState) -> Result<()> {
        self.can_get_set()?;
        let set = self.functions.set_fmu_state;
        // SAFETY: a state created by this instance and not yet freed.
        self.call(self.names.set_fmu_state, |c| unsafe {
            set(c, state.ptr.as_ptr())
        })?;
        Ok(())
    }

    pub fn free_fmu_state(&mut self, state: FmuState) -> Result<()> {
        let free = self.functions.free_fmu_state;
        let mut ptr = state.ptr.as_ptr();
        // SAFETY: a state created by this instance; it is consumed here, so never reused.
        self.call(self.names.free_fmu_state, |c| unsafe { free(c, &mut ptr) })?;
        Ok(())
    }

    /// The serialized form of `state` (the size call, then the serialize call).
    pub fn serialize_fmu_state(&mut self, state: &FmuState) -> Result<Vec<u8>> {
        self.can_serialize()?;
        let SharedFunctions {
            serialized_fmu_state_size: size_of,
            serialize_fmu_state: serialize,
            ..
        } = self.functions;
        let mut size = 0usize;
        // SAFETY: a live state of this instance; `size` is a valid out pointer.
        self.call(self.names.serialized_fmu_state_size, |c| unsafe {
            size_of(c, state.ptr.as_ptr(), &mut size)
        })?;
        let mut bytes = vec![0u8; size];
        // SAFETY: `bytes` has exactly `size` writable bytes.
        self.call(self.names.serialize_fmu_state, |c| unsafe {
            serialize(c, state.ptr.as_ptr(), bytes.as_mut_ptr(), size)
        })?;
        Ok(bytes)
    }

    /// A new state from serialized bytes.
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> Result<FmuState> {
        self.can_serialize()?;
        let function = self.names.deserialize_fmu_state;
        let deserialize = self.functions.deserialize_fmu_state;
        let mut ptr: StatePtr = std::ptr::null_mut();
        // SAFETY: `bytes` is readable for its length; `ptr` is NULL, asking for a new state.
        self.call(function, |c| unsafe {
            deserialize(c, bytes.as_ptr(), bytes.len(), &mut ptr)
        })?;
        self.new_state(ptr, function)
    }
}

impl Drop for InstanceHandle {
    fn drop(&mut self) {
        // SAFETY: the handle is live and freed exactly once, here; what the FMU may use while
        // being freed (callbacks, log environment, the library) is owned by fields of the
        // instance declared after this one, so it is dropped only after this body.
        unsafe { (self.functions.free_instance)(self.handle.as_ptr()) };
    }
}

/// Methods that make the calls of `NAMES` that take the instance only, on a type with fields
/// `handle` ([`InstanceHandle`]) and `functions` (the table `NAMES` names).
macro_rules! plain_calls {
    ($($name:ident),* $(,)?) => {
        $(
            pub fn $name(&mut self) -> $crate::error::Result<()> {
                self.handle
                    .call_plain(NAMES.$name, self.functions.$name)
            }
        )*
    };
}
pub(crate) use plain_calls;
