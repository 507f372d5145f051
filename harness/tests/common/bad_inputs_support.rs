//! Raw C-ABI calls for the bad-input catalogue: the arguments the importer's safe API cannot
//! express (NULL arrays, an `nValues` that differs from `nvr`, a wrong instantiation token,
//! Model Exchange calls on a Co-Simulation instance and the reverse). The FMU's binary is
//! opened a second time (the loader shares it with the importer's handle); messages go to a
//! per-instance buffer as in the importer.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::ffi::{CString, c_char, c_int, c_void};
use std::sync::Mutex;

use harness::import::{FmiVersion, Fmu, Status};
use libloading::Library;

/// What a raw instance's FMU logged, oldest first.
#[derive(Default)]
pub struct RawLog {
    messages: Mutex<Vec<String>>,
}

impl RawLog {
    fn push(&self, status: c_int, category: *const c_char, message: *const c_char) {
        // SAFETY: the FMU passes NULL or NUL-terminated strings valid during the callback.
        let (category, message) = unsafe { (text(category), text(message)) };
        let status = Status::from_raw(status).name();
        self.messages
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .push(format!("[{category}] ({status}): {message}"));
    }

    pub fn take(&self) -> Vec<String> {
        std::mem::take(&mut *self.messages.lock().unwrap_or_else(|p| p.into_inner()))
    }
}

/// # Safety
/// `p` is NULL or a NUL-terminated string valid for the call.
unsafe fn text(p: *const c_char) -> String {
    if p.is_null() {
        return String::new();
    }
    // SAFETY: per the contract.
    unsafe { std::ffi::CStr::from_ptr(p) }
        .to_string_lossy()
        .into_owned()
}

// The harness's C shim formats FMI 2.0's variadic logger calls (stable Rust cannot define a
// C-variadic function) and forwards them through the environment below.
unsafe extern "C" {
    fn fmi_import_fmi2_logger(
        component_environment: *mut c_void,
        instance_name: *const c_char,
        status: c_int,
        category: *const c_char,
        message: *const c_char,
        ...
    );
}

type Logger2 =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);
type Forward =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

/// The layout the C shim reads from `componentEnvironment`.
#[repr(C)]
struct Env2 {
    forward: Forward,
    sink: *const RawLog,
}

unsafe extern "C" fn forward2(
    sink: *mut c_void,
    _instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: `sink` is the instance's boxed RawLog, alive until after fmi2FreeInstance.
        unsafe { &*(sink as *const RawLog) }.push(status, category, message);
    });
}

unsafe extern "C" fn log3(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: `env` is the instance's boxed RawLog, alive until after fmi3FreeInstance.
        unsafe { &*(env as *const RawLog) }.push(status, category, message);
    });
}

/// `fmi2CallbackFunctions`.
#[repr(C)]
struct Callbacks2 {
    logger: Option<Logger2>,
    allocate: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    env: *mut c_void,
}

type Log3 = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

/// Instantiation arguments to spoil (the default spoils none).
#[derive(Debug, Clone, Copy, Default)]
pub struct Bend {
    pub name: Option<&'static std::ffi::CStr>,
    /// FMI 2.0's `fmuType`.
    pub fmu_type: Option<c_int>,
    /// No logger callback (NULL).
    pub no_logger: bool,
    /// The `loggingOn` argument (debug logging of every category).
    pub logging_on: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    CoSimulation,
    ModelExchange,
}

/// One FMU's binary, opened for raw calls.
pub struct RawFmu {
    library: Library,
    version: FmiVersion,
    token: String,
    /// fmi2Instantiate's `fmuResourceLocation` (a URI) or FMI 3.0's `resourcePath`.
    resources: CString,
    /// Number of continuous states (the description's derivatives).
    pub states: usize,
}

/// Resolves `$name` from the library as the function type `$ty`, or returns `Err` from the
/// enclosing function.
macro_rules! symbol {
    ($lib:expr, $name:literal, $ty:ty) => {{
        // SAFETY: the FMU's binary follows the header of its FMI version, so the symbol has
        // this signature.
        match unsafe { $lib.get::<$ty>(concat!($name, "\0").as_bytes()) } {
            Ok(f) => *f,
            Err(e) => return Err(format!("{}: {e}", $name)),
        }
    }};
}

type Handle = *mut c_void;

impl RawFmu {
    pub fn open(fmu: &Fmu) -> Result<RawFmu, String> {
        let path = fmu.binary_path();
        // SAFETY: loading the FMU's binary runs its initialisers, as the importer does.
        let library = unsafe { Library::new(&path) }
            .map_err(|e| format!("cannot load {}: {e}", path.display()))?;
        let version = fmu.fmi_version();
        let resources = match version {
            FmiVersion::Fmi2 => fmu.resource_uri(),
            FmiVersion::Fmi3 => fmu.resource_path(),
        };
        let states = harness::import::model_exchange::state_variables(fmu.description())?.len();
        Ok(RawFmu {
            library,
            version,
            token: fmu.description().guid.clone(),
            resources: CString::new(resources).map_err(|e| e.to_string())?,
            states,
        })
    }

    pub fn token(&self) -> &str {
        &self.token
    }

    /// Instantiates with `token`; NULL is `Err` with the messages logged.
    pub fn instantiate(
        &self,
        interface: Interface,
        token: &str,
    ) -> Result<Result<RawInstance<'_>, Vec<String>>, String> {
        self.instantiate_with(interface, token, &Bend::default())
    }

    /// As [`RawFmu::instantiate`] with the arguments `bend` spoils.
    pub fn instantiate_with(
        &self,
        interface: Interface,
        token: &str,
        bend: &Bend,
    ) -> Result<Result<RawInstance<'_>, Vec<String>>, String> {
        let name = bend.name.unwrap_or(c"raw");
        let c_token = CString::new(token).map_err(|e| e.to_string())?;
        let log = Box::new(RawLog::default());
        let sink: *const RawLog = &*log;
        let mut env2 = Box::new(Env2 {
            forward: forward2,
            sink,
        });
        let logger2: Logger2 = fmi_import_fmi2_logger;
        let callbacks = Box::new(Callbacks2 {
            logger: (!bend.no_logger).then_some(logger2),
            allocate: None,
            free: None,
            step_finished: None,
            env: (&mut *env2 as *mut Env2).cast(),
        });
        let handle = match self.version {
            FmiVersion::Fmi2 => {
                let f = symbol!(
                    self.library,
                    "fmi2Instantiate",
                    unsafe extern "C" fn(
                        *const c_char,
                        c_int,
                        *const c_char,
                        *const c_char,
                        *const Callbacks2,
                        c_int,
                        c_int,
                    ) -> Handle
                );
                let kind = bend.fmu_type.unwrap_or(match interface {
                    Interface::ModelExchange => 0,
                    Interface::CoSimulation => 1,
                });
                // SAFETY: NUL-terminated strings and boxed callbacks that outlive the instance.
                unsafe {
                    f(
                        name.as_ptr(),
                        kind,
                        c_token.as_ptr(),
                        self.resources.as_ptr(),
                        &*callbacks,
                        0,
                        c_int::from(bend.logging_on),
                    )
                }
            }
            FmiVersion::Fmi3 => match interface {
                Interface::CoSimulation => {
                    let f = symbol!(
                        self.library,
                        "fmi3InstantiateCoSimulation",
                        unsafe extern "C" fn(
                            *const c_char,
                            *const c_char,
                            *const c_char,
                            bool,
                            bool,
                            bool,
                            bool,
                            *const u32,
                            usize,
                            *mut c_void,
                            Option<Log3>,
                            *const c_void,
                        ) -> Handle
                    );
                    // SAFETY: NUL-terminated strings; the environment is the boxed log, which
                    // outlives the instance; no intermediate update callback.
                    unsafe {
                        f(
                            name.as_ptr(),
                            c_token.as_ptr(),
                            self.resources.as_ptr(),
                            false,
                            bend.logging_on,
                            false,
                            false,
                            std::ptr::null(),
                            0,
                            sink as *mut c_void,
                            (!bend.no_logger).then_some(log3 as Log3),
                            std::ptr::null(),
                        )
                    }
                }
                Interface::ModelExchange => {
                    let f = symbol!(
                        self.library,
                        "fmi3InstantiateModelExchange",
                        unsafe extern "C" fn(
                            *const c_char,
                            *const c_char,
                            *const c_char,
                            bool,
                            bool,
                            *mut c_void,
                            Option<Log3>,
                        ) -> Handle
                    );
                    // SAFETY: as above.
                    unsafe {
                        f(
                            name.as_ptr(),
                            c_token.as_ptr(),
                            self.resources.as_ptr(),
                            false,
                            bend.logging_on,
                            sink as *mut c_void,
                            (!bend.no_logger).then_some(log3 as Log3),
                        )
                    }
                }
            },
        };
        if handle.is_null() {
            return Ok(Err(log.take()));
        }
        Ok(Ok(RawInstance {
            fmu: self,
            handle,
            log,
            _env2: env2,
            _callbacks: callbacks,
        }))
    }
}

/// A live raw instance; dropping it frees it. Calls return the FMU's raw status.
pub struct RawInstance<'a> {
    fmu: &'a RawFmu,
    handle: Handle,
    // Declared after the handle: freed only once Drop has freed the instance.
    log: Box<RawLog>,
    _env2: Box<Env2>,
    _callbacks: Box<Callbacks2>,
}

impl Drop for RawInstance<'_> {
    fn drop(&mut self) {
        let free = match self.fmu.version {
            FmiVersion::Fmi2 => self.fmu.library.get_free(c"fmi2FreeInstance"),
            FmiVersion::Fmi3 => self.fmu.library.get_free(c"fmi3FreeInstance"),
        };
        if let Some(free) = free {
            // SAFETY: a live handle of this library, freed exactly once.
            unsafe { free(self.handle) };
        }
    }
}

trait GetFree {
    fn get_free(&self, name: &std::ffi::CStr) -> Option<unsafe extern "C" fn(Handle)>;
}

impl GetFree for Library {
    fn get_free(&self, name: &std::ffi::CStr) -> Option<unsafe extern "C" fn(Handle)> {
        // SAFETY: fmi2FreeInstance / fmi3FreeInstance take the instance and return nothing.
        unsafe { self.get::<unsafe extern "C" fn(Handle)>(name.to_bytes_with_nul()) }
            .ok()
            .map(|f| *f)
    }
}

type Vrs = *const u32;

/// A slice's pointer, or NULL for `None`.
fn ptr_or_null<T>(s: Option<&[T]>) -> *const T {
    s.map_or(std::ptr::null(), <[T]>::as_ptr)
}

fn mut_ptr_or_null<T>(s: Option<&mut [T]>) -> *mut T {
    s.map_or(std::ptr::null_mut(), <[T]>::as_mut_ptr)
}

impl RawInstance<'_> {
    /// Messages logged since the last call of this function.
    pub fn take_log(&self) -> Vec<String> {
        self.log.take()
    }

    fn fmi3(&self) -> bool {
        self.fmu.version == FmiVersion::Fmi3
    }

    /// Setup (FMI 2.0), enter and exit Initialization Mode; the first status that is not OK.
    pub fn initialize(&mut self) -> Result<i32, String> {
        let lib = &self.fmu.library;
        let c = self.handle;
        let statuses = if self.fmi3() {
            let enter = symbol!(
                lib,
                "fmi3EnterInitializationMode",
                unsafe extern "C" fn(Handle, bool, f64, f64, bool, f64) -> c_int
            );
            let exit = symbol!(
                lib,
                "fmi3ExitInitializationMode",
                unsafe extern "C" fn(Handle) -> c_int
            );
            // SAFETY: scalar arguments on a live instance.
            unsafe { [enter(c, false, 0.0, 0.0, false, 0.0), exit(c)] }.to_vec()
        } else {
            let setup = symbol!(
                lib,
                "fmi2SetupExperiment",
                unsafe extern "C" fn(Handle, c_int, f64, f64, c_int, f64) -> c_int
            );
            let enter = symbol!(
                lib,
                "fmi2EnterInitializationMode",
                unsafe extern "C" fn(Handle) -> c_int
            );
            let exit = symbol!(
                lib,
                "fmi2ExitInitializationMode",
                unsafe extern "C" fn(Handle) -> c_int
            );
            // SAFETY: scalar arguments on a live instance.
            unsafe { [setup(c, 0, 0.0, 0.0, 0, 0.0), enter(c), exit(c)] }.to_vec()
        };
        Ok(statuses.into_iter().find(|&s| s != 0).unwrap_or(0))
    }

    /// fmi2GetReal / fmi3GetFloat64 with the arrays as given (`None` passes NULL); `n_values`
    /// is FMI 3.0's `nValues` (ignored for FMI 2.0).
    pub fn get_real(
        &mut self,
        vrs: Option<&[u32]>,
        nvr: usize,
        out: Option<&mut [f64]>,
        n_values: usize,
    ) -> Result<i32, String> {
        let lib = &self.fmu.library;
        let (v, o) = (ptr_or_null(vrs), mut_ptr_or_null(out));
        Ok(if self.fmi3() {
            let f = symbol!(
                lib,
                "fmi3GetFloat64",
                unsafe extern "C" fn(Handle, Vrs, usize, *mut f64, usize) -> c_int
            );
            // SAFETY: the arrays are NULL or hold at least the counts the caller passes.
            unsafe { f(self.handle, v, nvr, o, n_values) }
        } else {
            let f = symbol!(
                lib,
                "fmi2GetReal",
                unsafe extern "C" fn(Handle, Vrs, usize, *mut f64) -> c_int
            );
            // SAFETY: as above.
            unsafe { f(self.handle, v, nvr, o) }
        })
    }

    /// fmi2SetReal / fmi3SetFloat64, as [`RawInstance::get_real`].
    pub fn set_real(
        &mut self,
        vrs: Option<&[u32]>,
        nvr: usize,
        values: Option<&[f64]>,
        n_values: usize,
    ) -> Result<i32, String> {
        let lib = &self.fmu.library;
        let (v, x) = (ptr_or_null(vrs), ptr_or_null(values));
        Ok(if self.fmi3() {
            let f = symbol!(
                lib,
                "fmi3SetFloat64",
                unsafe extern "C" fn(Handle, Vrs, usize, *const f64, usize) -> c_int
            );
            // SAFETY: the arrays are NULL or hold at least the counts the caller passes.
            unsafe { f(self.handle, v, nvr, x, n_values) }
        } else {
            let f = symbol!(
                lib,
                "fmi2SetReal",
                unsafe extern "C" fn(Handle, Vrs, usize, *const f64) -> c_int
            );
            // SAFETY: as above.
            unsafe { f(self.handle, v, nvr, x) }
        })
    }

    /// fmi2SetTime / fmi3SetTime (Model Exchange).
    pub fn set_time(&mut self, t: f64) -> Result<i32, String> {
        let lib = &self.fmu.library;
        let f = if self.fmi3() {
            symbol!(
                lib,
                "fmi3SetTime",
                unsafe extern "C" fn(Handle, f64) -> c_int
            )
        } else {
            symbol!(
                lib,
                "fmi2SetTime",
                unsafe extern "C" fn(Handle, f64) -> c_int
            )
        };
        // SAFETY: a scalar argument on a live instance.
        Ok(unsafe { f(self.handle, t) })
    }

    /// fmi2GetContinuousStates / fmi3GetContinuousStates into a buffer of the model's size.
    pub fn get_continuous_states(&mut self) -> Result<i32, String> {
        let lib = &self.fmu.library;
        let f = if self.fmi3() {
            symbol!(
                lib,
                "fmi3GetContinuousStates",
                unsafe extern "C" fn(Handle, *mut f64, usize) -> c_int
            )
        } else {
            symbol!(
                lib,
                "fmi2GetContinuousStates",
                unsafe extern "C" fn(Handle, *mut f64, usize) -> c_int
            )
        };
        let mut x = vec![0.0; self.fmu.states.max(1)];
        // SAFETY: `x` holds at least `states` values.
        Ok(unsafe { f(self.handle, x.as_mut_ptr(), self.fmu.states) })
    }

    /// fmi2GetNominalsOfContinuousStates / fmi3GetNominalsOfContinuousStates for all states.
    pub fn get_nominals(&mut self) -> Result<i32, String> {
        let lib = &self.fmu.library;
        let f = if self.fmi3() {
            symbol!(
                lib,
                "fmi3GetNominalsOfContinuousStates",
                unsafe extern "C" fn(Handle, *mut f64, usize) -> c_int
            )
        } else {
            symbol!(
                lib,
                "fmi2GetNominalsOfContinuousStates",
                unsafe extern "C" fn(Handle, *mut f64, usize) -> c_int
            )
        };
        let mut x = vec![0.0; self.fmu.states.max(1)];
        // SAFETY: `x` holds at least `states` values.
        Ok(unsafe { f(self.handle, x.as_mut_ptr(), self.fmu.states) })
    }

    /// fmi2Get{,Real,Integer,Boolean,String}Status (`function`) with `kind` into an 8-byte
    /// buffer (room for every value type).
    pub fn status_query(&mut self, function: &str, kind: c_int) -> Result<i32, String> {
        type Query = unsafe extern "C" fn(Handle, c_int, *mut c_void) -> c_int;
        let name = CString::new(function).map_err(|e| e.to_string())?;
        // SAFETY: every fmi2Get*Status function takes the instance, a kind and an out pointer.
        let f = unsafe { self.fmu.library.get::<Query>(name.as_bytes_with_nul()) }
            .map(|f| *f)
            .map_err(|e| format!("{function}: {e}"))?;
        let mut out = 0u64;
        // SAFETY: `out` has room for any of the value types.
        Ok(unsafe { f(self.handle, kind, (&mut out as *mut u64).cast()) })
    }

    /// fmi2SetRealInputDerivatives for one variable, order 1 (FMI 2.0).
    pub fn set_input_derivative(&mut self, vr: u32) -> Result<i32, String> {
        let lib = &self.fmu.library;
        let f = symbol!(
            lib,
            "fmi2SetRealInputDerivatives",
            unsafe extern "C" fn(Handle, Vrs, usize, *const c_int, *const f64) -> c_int
        );
        // SAFETY: one value reference, order and value.
        Ok(unsafe { f(self.handle, &vr, 1, &1, &1.0) })
    }

    /// fmi2GetRealOutputDerivatives / fmi3GetOutputDerivatives for one variable, order 1.
    pub fn get_output_derivative(&mut self, vr: u32) -> Result<i32, String> {
        let lib = &self.fmu.library;
        let mut out = 0.0;
        Ok(if self.fmi3() {
            let f = symbol!(
                lib,
                "fmi3GetOutputDerivatives",
                unsafe extern "C" fn(Handle, Vrs, usize, *const i32, *mut f64, usize) -> c_int
            );
            // SAFETY: one value reference, order and value.
            unsafe { f(self.handle, &vr, 1, &1, &mut out, 1) }
        } else {
            let f = symbol!(
                lib,
                "fmi2GetRealOutputDerivatives",
                unsafe extern "C" fn(Handle, Vrs, usize, *const c_int, *mut f64) -> c_int
            );
            // SAFETY: as above.
            unsafe { f(self.handle, &vr, 1, &1, &mut out) }
        })
    }

    /// fmi2GetDirectionalDerivative / fmi3GetDirectionalDerivative of `unknown` with respect
    /// to `known`, seed 1.
    pub fn directional_derivative(&mut self, unknown: u32, known: u32) -> Result<i32, String> {
        let lib = &self.fmu.library;
        let mut out = 0.0;
        Ok(if self.fmi3() {
            let f = symbol!(
                lib,
                "fmi3GetDirectionalDerivative",
                unsafe extern "C" fn(
                    Handle,
                    Vrs,
                    usize,
                    Vrs,
                    usize,
                    *const f64,
                    usize,
                    *mut f64,
                    usize,
                ) -> c_int
            );
            // SAFETY: one unknown, one known, one seed and one sensitivity.
            unsafe { f(self.handle, &unknown, 1, &known, 1, &1.0, 1, &mut out, 1) }
        } else {
            let f = symbol!(
                lib,
                "fmi2GetDirectionalDerivative",
                unsafe extern "C" fn(Handle, Vrs, usize, Vrs, usize, *const f64, *mut f64) -> c_int
            );
            // SAFETY: as above.
            unsafe { f(self.handle, &unknown, 1, &known, 1, &1.0, &mut out) }
        })
    }

    /// fmi3GetInt32 of one variable (FMI 3.0).
    pub fn get_int32(&mut self, vr: u32) -> Result<i32, String> {
        let lib = &self.fmu.library;
        let f = symbol!(
            lib,
            "fmi3GetInt32",
            unsafe extern "C" fn(Handle, Vrs, usize, *mut i32, usize) -> c_int
        );
        let mut out = 0;
        // SAFETY: one value reference and one value.
        Ok(unsafe { f(self.handle, &vr, 1, &mut out, 1) })
    }

    /// fmi3EnterEventMode (FMI 3.0).
    pub fn enter_event_mode(&mut self) -> Result<i32, String> {
        let lib = &self.fmu.library;
        let f = symbol!(
            lib,
            "fmi3EnterEventMode",
            unsafe extern "C" fn(Handle) -> c_int
        );
        // SAFETY: a live instance, no other arguments.
        Ok(unsafe { f(self.handle) })
    }

    /// Saves the FMU state and serializes it into a buffer `short` bytes smaller than the size
    /// the FMU asked for (announcing the smaller size): the serialize call's status.
    pub fn serialize_short(&mut self, short: usize) -> Result<i32, String> {
        let lib = &self.fmu.library;
        let c = self.handle;
        type Get = unsafe extern "C" fn(Handle, *mut Handle) -> c_int;
        type Free = unsafe extern "C" fn(Handle, *mut Handle) -> c_int;
        type Size = unsafe extern "C" fn(Handle, Handle, *mut usize) -> c_int;
        type Serialize = unsafe extern "C" fn(Handle, Handle, *mut u8, usize) -> c_int;
        let (get, free, size, serialize) = if self.fmi3() {
            (
                symbol!(lib, "fmi3GetFMUState", Get),
                symbol!(lib, "fmi3FreeFMUState", Free),
                symbol!(lib, "fmi3SerializedFMUStateSize", Size),
                symbol!(lib, "fmi3SerializeFMUState", Serialize),
            )
        } else {
            (
                symbol!(lib, "fmi2GetFMUstate", Get),
                symbol!(lib, "fmi2FreeFMUstate", Free),
                symbol!(lib, "fmi2SerializedFMUstateSize", Size),
                symbol!(lib, "fmi2SerializeFMUstate", Serialize),
            )
        };
        let mut state: Handle = std::ptr::null_mut();
        // SAFETY: `state` is NULL, asking for a new state; the out pointer is valid.
        if unsafe { get(c, &mut state) } != 0 || state.is_null() {
            return Err(format!("saving the state failed: {:?}", self.log.take()));
        }
        let mut n = 0usize;
        // SAFETY: a live state of this instance; `n` is a valid out pointer.
        let sized = unsafe { size(c, state, &mut n) };
        let status = if sized != 0 {
            Err(format!("the size call failed: {:?}", self.log.take()))
        } else {
            let n = n.saturating_sub(short);
            let mut buffer = vec![0u8; n.max(1)];
            // SAFETY: `buffer` holds at least `n` writable bytes, the size announced.
            Ok(unsafe { serialize(c, state, buffer.as_mut_ptr(), n) })
        };
        // SAFETY: the state created above, freed once.
        unsafe { free(c, &mut state) };
        status
    }

    /// fmi2DoStep / fmi3DoStep (Co-Simulation).
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<i32, String> {
        Ok(self.do_step_reporting(t, h)?.0)
    }

    /// fmi2DoStep / fmi3DoStep with FMI 3.0's `lastSuccessfulTime` (NaN for FMI 2.0).
    pub fn do_step_reporting(&mut self, t: f64, h: f64) -> Result<(i32, f64), String> {
        let lib = &self.fmu.library;
        Ok(if self.fmi3() {
            let f = symbol!(
                lib,
                "fmi3DoStep",
                unsafe extern "C" fn(
                    Handle,
                    f64,
                    f64,
                    bool,
                    *mut u8,
                    *mut u8,
                    *mut u8,
                    *mut f64,
                ) -> c_int
            );
            let (mut event, mut terminate, mut early, mut last) = (0u8, 0u8, 0u8, f64::NAN);
            // SAFETY: scalar arguments and out pointers valid for the call.
            let status = unsafe {
                f(
                    self.handle,
                    t,
                    h,
                    true,
                    &mut event,
                    &mut terminate,
                    &mut early,
                    &mut last,
                )
            };
            (status, last)
        } else {
            let f = symbol!(
                lib,
                "fmi2DoStep",
                unsafe extern "C" fn(Handle, f64, f64, c_int) -> c_int
            );
            // SAFETY: scalar arguments on a live instance.
            (unsafe { f(self.handle, t, h, 1) }, f64::NAN)
        })
    }
}
