//! What the FMI 2.0 and FMI 3.0 raw sessions share: symbol lookup, the strings an instance is
//! given, the outcomes, and the calls whose C signatures are the same in both versions (the
//! FMU-state functions and the continuous-time Model Exchange functions). Both versions'
//! instance handles, states and statuses are `void*`, `void*` and `int`.

use std::ffi::{CString, c_char, c_int, c_void};

use libloading::Library;

use super::call::{Op, Outcome, Token, materialize};
use crate::import::FmiVersion;
use crate::import::log::LogSink;

/// An `fmi2Component` or `fmi3Instance`.
pub type Handle = *mut c_void;
type Arr = unsafe extern "C" fn(Handle, *mut f64, usize) -> c_int;
type StateOut = unsafe extern "C" fn(Handle, *mut *mut c_void) -> c_int;

/// Looks a function up by name.
///
/// # Safety
/// `T` must be the function type the standard's header gives the symbol.
pub unsafe fn symbol<T: Copy>(library: &Library, name: &str) -> Option<T> {
    let name = format!("{name}\0");
    // SAFETY: the caller guarantees `T` is the symbol's type.
    unsafe { library.get::<T>(name.as_bytes()) }
        .ok()
        .map(|s| *s)
}

pub fn cstring(text: &str) -> CString {
    CString::new(text.replace('\0', " ")).unwrap_or_default()
}

pub fn status(raw: c_int) -> Outcome {
    Outcome {
        status: Some(raw),
        ..Outcome::default()
    }
}

pub fn with_reals(raw: c_int, reals: Vec<f64>) -> Outcome {
    Outcome {
        status: Some(raw),
        reals,
        ..Outcome::default()
    }
}

pub fn skipped(why: &'static str) -> Outcome {
    Outcome {
        skipped: Some(why),
        ..Outcome::default()
    }
}

/// The log's messages after `mark`, as text.
pub fn messages_since(sink: &LogSink, mark: u64) -> Vec<String> {
    sink.since(mark).iter().map(|m| m.to_string()).collect()
}

/// The instance name and the tokens the generator chooses from; they live in the session,
/// which outlives every instance.
pub struct Names {
    pub name: CString,
    token: CString,
    wrong_token: CString,
    empty: CString,
}

impl Names {
    pub fn new(token: &str) -> Names {
        let wrong: String = token.chars().rev().collect();
        Names {
            name: cstring("fuzz"),
            token: cstring(token),
            wrong_token: cstring(&wrong),
            empty: cstring(""),
        }
    }

    /// The token to instantiate with (NULL for [`Token::Null`]).
    pub fn token(&self, token: &Token) -> *const c_char {
        match token {
            Token::Right => self.token.as_ptr(),
            Token::Wrong => self.wrong_token.as_ptr(),
            Token::Empty => self.empty.as_ptr(),
            Token::Null => std::ptr::null(),
        }
    }
}

/// The FMU-state functions.
#[derive(Clone, Copy)]
pub struct StateFns {
    pub get: StateOut,
    pub set: unsafe extern "C" fn(Handle, *mut c_void) -> c_int,
    pub free: StateOut,
    pub size: unsafe extern "C" fn(Handle, *mut c_void, *mut usize) -> c_int,
    pub serialize: unsafe extern "C" fn(Handle, *mut c_void, *mut u8, usize) -> c_int,
    pub deserialize: unsafe extern "C" fn(Handle, *const u8, usize, *mut *mut c_void) -> c_int,
}

/// The [`StateFns`] of a version's function table (both name the fields alike).
macro_rules! state_fns {
    ($f:expr) => {
        $crate::fuzz::plumbing::StateFns {
            get: $f.get_fmu_state,
            set: $f.set_fmu_state,
            free: $f.free_fmu_state,
            size: $f.serialized_fmu_state_size,
            serialize: $f.serialize_fmu_state,
            deserialize: $f.deserialize_fmu_state,
        }
    };
}
pub(super) use state_fns;

/// The states the FMU issued (by slot), the buffers serialized so far and a state another FMU
/// serialized.
pub struct States {
    fns: StateFns,
    slots: [*mut c_void; 3],
    pub buffers: Vec<Vec<u8>>,
    foreign: Vec<u8>,
}

impl States {
    pub fn new(fns: StateFns, foreign: Vec<u8>) -> States {
        States {
            fns,
            slots: [std::ptr::null_mut(); 3],
            buffers: Vec::new(),
            foreign,
        }
    }

    /// The outcome of `op` where no version-specific code is needed: skipped without an
    /// instance (instantiate aside), and the FMU-state calls; `None` for the other operations.
    pub fn call(&mut self, c: Handle, op: &Op) -> Option<Outcome> {
        if c.is_null() && !matches!(op, Op::Instantiate { .. }) {
            return Some(skipped("no instance"));
        }
        let f = self.fns;
        Some(match op {
            Op::GetFmuState(slot) => {
                // SAFETY: the slot is the FMU's own state pointer (or NULL) to update.
                status(unsafe { (f.get)(c, &mut self.slots[*slot]) })
            }
            Op::SetFmuState(slot) => {
                // SAFETY: a pointer the FMU issued (maybe freed or of another instance, which
                // the FMU must detect) or NULL.
                status(unsafe { (f.set)(c, self.slots[*slot]) })
            }
            Op::FreeFmuState(slot) => {
                // SAFETY: as above.
                status(unsafe { (f.free)(c, &mut self.slots[*slot]) })
            }
            Op::Serialize(slot) => {
                let state = self.slots[*slot];
                let mut size = 0usize;
                // SAFETY: `size` is a local the FMU writes.
                let s = unsafe { (f.size)(c, state, &mut size) };
                if s > 1 || size > (64 << 20) {
                    return Some(status(s));
                }
                let mut buffer = vec![0u8; size];
                // SAFETY: `buffer` holds `size` bytes.
                let s2 = unsafe { (f.serialize)(c, state, buffer.as_mut_ptr(), size) };
                if s2 <= 1 {
                    self.buffers.push(buffer);
                }
                status(s.max(s2))
            }
            Op::Deserialize { bytes, slot } => {
                let Some(data) = materialize(bytes, &self.buffers, &self.foreign) else {
                    return Some(skipped("no such buffer"));
                };
                // SAFETY: `data` holds `data.len()` bytes; the slot receives the new state.
                status(unsafe {
                    (f.deserialize)(c, data.as_ptr(), data.len(), &mut self.slots[*slot])
                })
            }
            _ => return None,
        })
    }
}

/// The part of `fmi_common`'s list of the version's Model Exchange functions that both versions
/// order alike: enter continuous-time mode, completed integrator step, set time, set states,
/// derivatives, event indicators, states, nominals.
pub fn continuous_names(version: FmiVersion) -> &'static [&'static str] {
    match version {
        FmiVersion::Fmi2 => &fmi_common::fmi2::MODEL_EXCHANGE_FUNCTIONS[2..],
        FmiVersion::Fmi3 => &fmi_common::fmi3::MODEL_EXCHANGE_FUNCTIONS[..8],
    }
}

/// The continuous-time Model Exchange functions.
#[derive(Clone, Copy)]
pub struct Continuous {
    enter_continuous_time_mode: unsafe extern "C" fn(Handle) -> c_int,
    set_time: unsafe extern "C" fn(Handle, f64) -> c_int,
    set_continuous_states: unsafe extern "C" fn(Handle, *const f64, usize) -> c_int,
    get_derivatives: Arr,
    get_event_indicators: Arr,
    get_continuous_states: Arr,
    get_nominals: Arr,
}

impl Continuous {
    /// Resolved by the names of `fmi_common`'s list of the version's Model Exchange functions
    /// from its enter-continuous-time-mode on ([`continuous_names`]).
    ///
    /// # Safety
    /// The library follows the standard's header of the version the names are of.
    pub unsafe fn resolve(l: &Library, names: &[&str]) -> Option<Continuous> {
        let [
            enter,
            _completed,
            time,
            set_states,
            derivatives,
            indicators,
            states,
            nominals,
            ..,
        ] = names
        else {
            return None;
        };
        // SAFETY: each type below is the one the standard's header gives the symbol.
        unsafe {
            Some(Continuous {
                enter_continuous_time_mode: symbol(l, enter)?,
                set_time: symbol(l, time)?,
                set_continuous_states: symbol(l, set_states)?,
                get_derivatives: symbol(l, derivatives)?,
                get_event_indicators: symbol(l, indicators)?,
                get_continuous_states: symbol(l, states)?,
                get_nominals: symbol(l, nominals)?,
            })
        }
    }

    /// The continuous-time calls; `None` for the other operations.
    pub fn call(&self, c: Handle, op: &Op) -> Option<Outcome> {
        let arr = |g: Arr, n: usize| {
            let mut out = vec![0.0; n];
            // SAFETY: `out` holds the `n` values passed as its length.
            let s = unsafe { g(c, out.as_mut_ptr(), n) };
            with_reals(s, out)
        };
        Some(match op {
            // SAFETY: the instance handle only.
            Op::EnterContinuousTimeMode => status(unsafe { (self.enter_continuous_time_mode)(c) }),
            // SAFETY: the instance handle and a plain value.
            Op::SetTime(t) => status(unsafe { (self.set_time)(c, *t) }),
            Op::SetContinuousStates(x) => {
                // SAFETY: `x` holds the `x.len()` values passed.
                status(unsafe { (self.set_continuous_states)(c, x.as_ptr(), x.len()) })
            }
            Op::GetDerivatives(n) => arr(self.get_derivatives, *n),
            Op::GetEventIndicators(n) => arr(self.get_event_indicators, *n),
            Op::GetContinuousStates(n) => arr(self.get_continuous_states, *n),
            Op::GetNominals(n) => arr(self.get_nominals, *n),
            _ => return None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_versions_list_the_continuous_time_functions_in_the_same_order() {
        let (two, three) = (
            continuous_names(FmiVersion::Fmi2),
            continuous_names(FmiVersion::Fmi3),
        );
        assert_eq!(two[0], "fmi2EnterContinuousTimeMode");
        assert_eq!(two[1], "fmi2CompletedIntegratorStep");
        assert_eq!(two.len(), 8);
        // The other names the sessions take from the lists by position.
        assert_eq!(
            fmi_common::fmi2::MODEL_EXCHANGE_FUNCTIONS[..2],
            ["fmi2EnterEventMode", "fmi2NewDiscreteStates"]
        );
        assert_eq!(
            fmi_common::fmi3::COMMON_FUNCTIONS[2],
            "fmi3InstantiateModelExchange"
        );
        for (a, b) in two.iter().zip(three) {
            let b = b.replace("fmi3", "fmi2");
            assert!(
                *a == b || (*a == "fmi2GetDerivatives" && b == "fmi2GetContinuousStateDerivatives"),
                "{a} ~ {b}"
            );
        }
    }
}
