//! What an FMI 3.0 Co-Simulation and Model Exchange instance share: the instance with its log
//! environment, the calls of the common table (initialization, Event Mode, discrete-state
//! updates, termination) and the values ([`Values`]), each variable read with the getter of its
//! exact type. [`super::Fmi3Slave`] and [`super::model_exchange::Fmi3Model`] add their
//! interface's calls on top.

use std::collections::HashMap;
use std::ffi::{c_char, c_int, c_void};
use std::sync::Arc;

use super::ffi::common::{Functions, NAMES};
use super::ffi::{Fmi3String, OutBool};
use super::logger::LogEnv;
use crate::ValueReference;
use crate::description::Fmi3Type;
use crate::error::{ImportError, Result, Status};
use crate::handle::{self, Experiment, Handle, InstanceHandle, Names, plain_calls};
use crate::slave::DiscreteStates;
use crate::values::Values;

/// The FMI 3.0 spelling of the FMU-state names in messages.
static STATE_NAMES: Names = Names {
    get_fmu_state: "fmi3GetFMUState",
    set_fmu_state: "fmi3SetFMUState",
    free_fmu_state: "fmi3FreeFMUState",
    serialized_fmu_state_size: "fmi3SerializedFMUStateSize",
    serialize_fmu_state: "fmi3SerializeFMUState",
    deserialize_fmu_state: "fmi3DeserializeFMUState",
    can_get_and_set_fmu_state: "canGetAndSetFMUState",
    can_serialize_fmu_state: "canSerializeFMUState",
};

/// What an interface's instantiate function is given besides its own settings; every pointer
/// stays valid during the call.
pub(crate) struct Instantiation {
    pub name: *const c_char,
    pub token: *const c_char,
    pub resource_path: *const c_char,
    pub visible: bool,
    pub logging_on: bool,
    /// The log environment, boxed and kept by the instance for its whole life.
    pub environment: *mut c_void,
}

/// Calls an instantiate function `$f` with the [`Instantiation`] `$i`'s first five arguments
/// (the ones both interfaces take first), then `$rest`.
macro_rules! instantiate {
    ($f:expr, $i:expr; $($rest:expr),* $(,)?) => {{
        let i = &$i;
        ($f)(i.name, i.token, i.resource_path, i.visible, i.logging_on, $($rest),*)
    }};
}
pub(crate) use instantiate;

/// What an interface's instantiate function needs besides its own arguments.
pub(crate) type Setup<'a> = handle::Setup<'a, Functions>;

/// One FMI 3.0 instance of either interface. Dropping it calls fmi3FreeInstance.
pub(crate) struct Fmi3Instance {
    // First, so that fmi3FreeInstance runs while the log environment exists.
    handle: InstanceHandle,
    functions: Functions,
    /// The exact type of every value reference the description declares.
    types: HashMap<ValueReference, Fmi3Type>,
    /// No Float32 variable: every Real access is one fmi3GetFloat64/SetFloat64 call.
    reals_are_float64: bool,
    /// No integer variable other than Int32: every Integer access is one Int32 call.
    integers_are_int32: bool,
    // Must outlive the instance: the FMU keeps a pointer to it.
    _env: Box<LogEnv>,
}

// SAFETY: an FMI 3.0 instance may be used from any thread as long as calls are not concurrent;
// `&mut self` on every call guarantees that, and the log sink is behind a Mutex.
unsafe impl Send for Fmi3Instance {}

pub(crate) fn flag(b: OutBool) -> bool {
    b != 0
}

impl Fmi3Instance {
    /// Instantiates with `instantiate`, the interface's function called `function`.
    pub fn new(
        setup: Setup<'_>,
        function: &'static str,
        instantiate: impl FnOnce(Instantiation) -> Handle,
    ) -> Result<Fmi3Instance> {
        let strings = setup.strings("instantiation token", "resource path")?;
        let sink = setup.sink();
        let Setup {
            functions,
            description,
            name,
            options,
            ..
        } = setup;
        let mut env = Box::new(LogEnv::new(Arc::as_ptr(&sink), name));
        let instance = instantiate(Instantiation {
            name: strings.name.as_ptr(),
            token: strings.token.as_ptr(),
            resource_path: strings.resources.as_ptr(),
            visible: options.visible,
            logging_on: options.logging_on,
            environment: (&mut *env as *mut LogEnv).cast(),
        });
        let handle = InstanceHandle::new(
            instance,
            function,
            name,
            description.clone(),
            sink,
            functions.shared(),
            &STATE_NAMES,
        )?;
        let mut types = HashMap::with_capacity(description.variables.len());
        for v in &description.variables {
            if let Some(t) = v.fmi3_type {
                types.insert(v.value_reference, t);
            }
        }
        let reals_are_float64 = !types.values().any(|t| *t == Fmi3Type::Float32);
        let integers_are_int32 = !types.values().any(|t| {
            matches!(
                t,
                Fmi3Type::Int8
                    | Fmi3Type::UInt8
                    | Fmi3Type::Int16
                    | Fmi3Type::UInt16
                    | Fmi3Type::UInt32
                    | Fmi3Type::Int64
                    | Fmi3Type::UInt64
                    | Fmi3Type::Enumeration
            )
        });
        Ok(Fmi3Instance {
            handle,
            functions,
            types,
            reals_are_float64,
            integers_are_int32,
            _env: env,
        })
    }

    pub fn handle(&self) -> &InstanceHandle {
        &self.handle
    }

    pub fn handle_mut(&mut self) -> &mut InstanceHandle {
        &mut self.handle
    }

    pub fn usage(&self, message: impl Into<String>) -> ImportError {
        self.handle.usage(message)
    }

    /// Runs one FMI call and turns its status into a `Result`.
    pub fn call(
        &self,
        function: &'static str,
        f: impl FnOnce(&Functions, Handle) -> c_int,
    ) -> Result<Status> {
        let functions = &self.functions;
        self.handle.call(function, |c| f(functions, c))
    }

    fn check_lengths(&self, function: &str, vrs: usize, values: usize) -> Result<()> {
        self.handle.check_lengths(function, vrs, values)
    }

    pub fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> Result<()> {
        let f = self.functions.set_debug_logging;
        self.handle
            .set_debug_logging(NAMES.set_debug_logging, f, logging_on, categories)
    }

    /// fmi3EnterInitializationMode with the experiment (FMI 3.0 has no separate set-up call).
    pub fn enter_initialization_mode(&mut self, experiment: Experiment) -> Result<()> {
        let f = self.functions.enter_initialization_mode;
        let name = NAMES.enter_initialization_mode;
        self.handle.call_with_experiment(name, f, |b| b, experiment)
    }

    plain_calls!(exit_initialization_mode, enter_event_mode, terminate, reset);

    /// One fmi3UpdateDiscreteStates call.
    pub fn update_discrete_states(&mut self) -> Result<DiscreteStates> {
        let (mut again, mut terminate, mut nominals, mut values, mut defined) =
            (0u8, 0u8, 0u8, 0u8, 0u8);
        let mut next = 0.0;
        self.call(NAMES.update_discrete_states, |f, c| {
            // SAFETY: six out pointers valid for the call.
            unsafe {
                (f.update_discrete_states)(
                    c,
                    &mut again,
                    &mut terminate,
                    &mut nominals,
                    &mut values,
                    &mut defined,
                    &mut next,
                )
            }
        })?;
        Ok(DiscreteStates {
            discrete_states_need_update: flag(again),
            terminate_simulation: flag(terminate),
            nominals_of_continuous_states_changed: flag(nominals),
            values_of_continuous_states_changed: flag(values),
            next_event_time: flag(defined).then_some(next),
        })
    }

    // ----- values by value reference -----

    fn type_of(&self, vr: ValueReference, default: Fmi3Type) -> Fmi3Type {
        self.types.get(&vr).copied().unwrap_or(default)
    }

    /// Positions in `vrs` grouped by exact type (unknown references get `default`); one group
    /// of `default` when the model is known to have no other type of the family.
    fn group(
        &self,
        vrs: &[ValueReference],
        default: Fmi3Type,
        all_default: bool,
    ) -> Vec<(Fmi3Type, Vec<usize>)> {
        if all_default {
            return vec![(default, (0..vrs.len()).collect())];
        }
        let mut groups: Vec<(Fmi3Type, Vec<usize>)> = Vec::new();
        for (i, &vr) in vrs.iter().enumerate() {
            let t = self.type_of(vr, default);
            match groups.iter_mut().find(|(g, _)| *g == t) {
                Some((_, list)) => list.push(i),
                None => groups.push((t, vec![i])),
            }
        }
        groups
    }

    fn get_float64_raw(&mut self, vrs: &[ValueReference], out: &mut [f64]) -> Result<()> {
        self.call("fmi3GetFloat64", |f, c| {
            // SAFETY: both slices have `vrs.len()` elements (scalars: nValues = nvr).
            unsafe { (f.get_float64)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) }
        })?;
        Ok(())
    }

    fn get_float32_raw(&mut self, vrs: &[ValueReference]) -> Result<Vec<f32>> {
        let mut out = vec![0f32; vrs.len()];
        self.call("fmi3GetFloat32", |f, c| {
            // SAFETY: both buffers have `vrs.len()` elements; `out` is writable.
            unsafe { (f.get_float32)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) }
        })?;
        Ok(out)
    }

    fn wrong_family(&self, vrs: &[ValueReference], t: Fmi3Type, family: &str) -> ImportError {
        self.usage(format!(
            "value reference(s) {vrs:?} are {t} variables, not {family}"
        ))
    }
}

/// Dispatches on an integer type `$t`: `$action!(getter, setter, Rust type, $args)` with the
/// table's fields for it, `$fallback` for the other types (bound to `$other`).
macro_rules! by_integer_type {
    ($t:expr, $action:ident($($args:tt)*), $other:ident => $fallback:expr) => {
        match $t {
            Fmi3Type::Int8 => $action!(get_int8, set_int8, i8, $($args)*),
            Fmi3Type::UInt8 => $action!(get_uint8, set_uint8, u8, $($args)*),
            Fmi3Type::Int16 => $action!(get_int16, set_int16, i16, $($args)*),
            Fmi3Type::UInt16 => $action!(get_uint16, set_uint16, u16, $($args)*),
            Fmi3Type::Int32 => $action!(get_int32, set_int32, i32, $($args)*),
            Fmi3Type::UInt32 => $action!(get_uint32, set_uint32, u32, $($args)*),
            Fmi3Type::Int64 | Fmi3Type::Enumeration => {
                $action!(get_int64, set_int64, i64, $($args)*)
            }
            Fmi3Type::UInt64 => $action!(get_uint64, set_uint64, u64, $($args)*),
            $other => $fallback,
        }
    };
}

impl Values for Fmi3Instance {
    /// Float64 (and Float32) values into `out`; no allocation when the model has no Float32.
    fn get_real_into(&mut self, vrs: &[ValueReference], out: &mut [f64]) -> Result<()> {
        self.check_lengths("fmi3GetFloat64", vrs.len(), out.len())?;
        if self.reals_are_float64 {
            return self.get_float64_raw(vrs, out);
        }
        for (t, positions) in self.group(vrs, Fmi3Type::Float64, false) {
            let sub: Vec<ValueReference> = positions.iter().map(|&i| vrs[i]).collect();
            match t {
                Fmi3Type::Float32 => {
                    let values = self.get_float32_raw(&sub)?;
                    for (&i, v) in positions.iter().zip(values) {
                        out[i] = f64::from(v);
                    }
                }
                Fmi3Type::Float64 => {
                    let mut values = vec![0.0; sub.len()];
                    self.get_float64_raw(&sub, &mut values)?;
                    for (&i, v) in positions.iter().zip(values) {
                        out[i] = v;
                    }
                }
                other => return Err(self.wrong_family(&sub, other, "Real")),
            }
        }
        Ok(())
    }

    fn set_real(&mut self, vrs: &[ValueReference], values: &[f64]) -> Result<()> {
        self.check_lengths("fmi3SetFloat64", vrs.len(), values.len())?;
        let groups = self.group(vrs, Fmi3Type::Float64, self.reals_are_float64);
        for (t, positions) in groups {
            let sub: Vec<ValueReference> = positions.iter().map(|&i| vrs[i]).collect();
            match t {
                Fmi3Type::Float64 => {
                    let v: Vec<f64> = positions.iter().map(|&i| values[i]).collect();
                    self.call("fmi3SetFloat64", |f, c| {
                        // SAFETY: both slices have `sub.len()` elements.
                        unsafe { (f.set_float64)(c, sub.as_ptr(), sub.len(), v.as_ptr(), v.len()) }
                    })?;
                }
                Fmi3Type::Float32 => {
                    let v: Vec<f32> = positions.iter().map(|&i| values[i] as f32).collect();
                    self.call("fmi3SetFloat32", |f, c| {
                        // SAFETY: both slices have `sub.len()` elements.
                        unsafe { (f.set_float32)(c, sub.as_ptr(), sub.len(), v.as_ptr(), v.len()) }
                    })?;
                }
                other => return Err(self.wrong_family(&sub, other, "Real")),
            }
        }
        Ok(())
    }

    fn get_integer(&mut self, vrs: &[ValueReference]) -> Result<Vec<i32>> {
        let mut out = vec![0i32; vrs.len()];
        let groups = self.group(vrs, Fmi3Type::Int32, self.integers_are_int32);
        macro_rules! get_as {
            ($getter:ident, $setter:ident, $t:ty, $sub:expr, $positions:expr) => {{
                let sub: &Vec<ValueReference> = $sub;
                let mut values: Vec<$t> = vec![Default::default(); sub.len()];
                self.call(NAMES.$getter, |f, c| {
                    // SAFETY: both buffers have `sub.len()` elements; `values` is writable.
                    unsafe {
                        (f.$getter)(c, sub.as_ptr(), sub.len(), values.as_mut_ptr(), values.len())
                    }
                })?;
                for ((&i, v), vr) in $positions.iter().zip(values).zip(sub) {
                    out[i] = i32::try_from(v).map_err(|_| {
                        self.usage(format!(
                            "value reference {vr} holds {v}, outside the 32-bit range of get_integer"
                        ))
                    })?;
                }
            }};
        }
        for (t, positions) in groups {
            let sub: Vec<ValueReference> = positions.iter().map(|&i| vrs[i]).collect();
            by_integer_type!(t, get_as(&sub, positions), other => {
                return Err(self.wrong_family(&sub, other, "Integer"))
            });
        }
        Ok(out)
    }

    fn set_integer(&mut self, vrs: &[ValueReference], values: &[i32]) -> Result<()> {
        self.check_lengths("fmi3SetInt32", vrs.len(), values.len())?;
        let groups = self.group(vrs, Fmi3Type::Int32, self.integers_are_int32);
        macro_rules! set_as {
            ($getter:ident, $setter:ident, $t:ty, $sub:expr, $positions:expr) => {{
                let sub: &Vec<ValueReference> = $sub;
                let mut v: Vec<$t> = Vec::with_capacity(sub.len());
                for (&i, vr) in $positions.iter().zip(sub) {
                    v.push(<$t>::try_from(values[i]).map_err(|_| {
                        self.usage(format!(
                            "value {} does not fit value reference {vr} ({})",
                            values[i],
                            stringify!($t)
                        ))
                    })?);
                }
                self.call(NAMES.$setter, |f, c| {
                    // SAFETY: both slices have `sub.len()` elements.
                    unsafe { (f.$setter)(c, sub.as_ptr(), sub.len(), v.as_ptr(), v.len()) }
                })?;
            }};
        }
        for (t, positions) in groups {
            let sub: Vec<ValueReference> = positions.iter().map(|&i| vrs[i]).collect();
            by_integer_type!(t, set_as(&sub, positions), other => {
                return Err(self.wrong_family(&sub, other, "Integer"))
            });
        }
        Ok(())
    }

    fn get_boolean(&mut self, vrs: &[ValueReference]) -> Result<Vec<bool>> {
        let mut out: Vec<OutBool> = vec![0; vrs.len()];
        self.call("fmi3GetBoolean", |f, c| {
            // SAFETY: both buffers have `vrs.len()` elements; `out` is writable bytes, the size
            // and alignment of C bool.
            unsafe { (f.get_boolean)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) }
        })?;
        Ok(out.into_iter().map(flag).collect())
    }

    fn set_boolean(&mut self, vrs: &[ValueReference], values: &[bool]) -> Result<()> {
        self.check_lengths("fmi3SetBoolean", vrs.len(), values.len())?;
        self.call("fmi3SetBoolean", |f, c| {
            // SAFETY: both slices have `vrs.len()` elements; Rust bool is C bool.
            unsafe { (f.set_boolean)(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len()) }
        })?;
        Ok(())
    }

    fn get_string(&mut self, vrs: &[ValueReference]) -> Result<Vec<String>> {
        let mut ptrs: Vec<Fmi3String> = vec![std::ptr::null(); vrs.len()];
        self.call("fmi3GetString", |f, c| {
            // SAFETY: both buffers have `vrs.len()` elements; `ptrs` is writable.
            unsafe { (f.get_string)(c, vrs.as_ptr(), vrs.len(), ptrs.as_mut_ptr(), ptrs.len()) }
        })?;
        self.handle.copy_strings("fmi3GetString", vrs, ptrs)
    }

    fn set_string(&mut self, vrs: &[ValueReference], values: &[&str]) -> Result<()> {
        self.check_lengths("fmi3SetString", vrs.len(), values.len())?;
        let ptrs = self.handle.c_strings(values, "string value")?;
        self.call("fmi3SetString", |f, c| {
            // SAFETY: `ptrs` holds `vrs.len()` C strings that outlive the call.
            unsafe { (f.set_string)(c, vrs.as_ptr(), vrs.len(), ptrs.as_ptr(), ptrs.len()) }
        })?;
        Ok(())
    }
}
