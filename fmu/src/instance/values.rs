//! Getting and setting values by value reference, with the outputs brought up to date first
//! and every result checked finite.

use super::{Call, Instance, Interface, Lifecycle, Logged, ValueType};
use crate::log::Status;
use crate::model::{Access, BaseType, Causality, Model, Var, Variability};

/// A scalar value read or written through the FMI get/set calls.
pub trait Scalar: Copy + std::fmt::Debug {
    const BASE: BaseType;
    /// The FMI 2.0 name of the type, in messages.
    const CALL: &'static str;
    /// The value type of its get and set calls.
    const TYPE: ValueType;
    fn read<M>(access: &Access<M>, m: &mut M) -> Option<Self>;
    fn write<M>(access: &Access<M>, m: &mut M, v: Self);
    /// Checks a value for the variable before anything is written.
    fn check<M>(access: &Access<M>, name: &str, v: Self) -> Result<(), String>;
    /// A computed Real (a state derivative) as this type, if it is Real.
    fn from_real(v: f64) -> Option<Self> {
        let _ = v;
        None
    }
    /// `values` as Reals, if this is the Real type.
    fn as_reals(values: &mut [Self]) -> Option<&mut [f64]> {
        let _ = values;
        None
    }
    /// Whether the value may be returned with OK (Reals must be finite).
    fn finite(self) -> bool {
        true
    }
}

/// `read` and `write` of a [`Scalar`] through the one `Access` variant of its type.
macro_rules! access_through {
    ($variant:ident) => {
        fn read<M>(access: &Access<M>, m: &mut M) -> Option<Self> {
            match access {
                Access::$variant(f) => Some(*f(m)),
                _ => None,
            }
        }
        fn write<M>(access: &Access<M>, m: &mut M, v: Self) {
            if let Access::$variant(f) = access {
                *f(m) = v;
            }
        }
    };
}

impl Scalar for f64 {
    const BASE: BaseType = BaseType::Real;
    const CALL: &'static str = "Real";
    const TYPE: ValueType = ValueType::Float64;
    access_through!(Real);
    fn from_real(v: f64) -> Option<Self> {
        Some(v)
    }
    fn as_reals(values: &mut [Self]) -> Option<&mut [f64]> {
        Some(values)
    }
    fn finite(self) -> bool {
        self.is_finite()
    }
    fn check<M>(_: &Access<M>, name: &str, v: Self) -> Result<(), String> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(format!("value {v} for {name} is not finite"))
        }
    }
}

impl Scalar for i32 {
    const BASE: BaseType = BaseType::Integer;
    const CALL: &'static str = "Integer";
    const TYPE: ValueType = ValueType::Int32;
    fn read<M>(access: &Access<M>, m: &mut M) -> Option<Self> {
        match access {
            Access::Integer(f) | Access::Enumeration(f, _) => Some(*f(m)),
            _ => None,
        }
    }
    fn write<M>(access: &Access<M>, m: &mut M, v: Self) {
        if let Access::Integer(f) | Access::Enumeration(f, _) = access {
            *f(m) = v;
        }
    }
    fn check<M>(access: &Access<M>, name: &str, v: Self) -> Result<(), String> {
        match access {
            Access::Enumeration(_, ty) if !ty.contains(v) => {
                let items: Vec<String> = ty
                    .items
                    .iter()
                    .map(|(n, val, _)| format!("{val} ({n})"))
                    .collect();
                Err(format!(
                    "value {v} for {name} is not an item of enumeration {}: allowed are {}",
                    ty.name,
                    items.join(", ")
                ))
            }
            _ => Ok(()),
        }
    }
}

impl Scalar for bool {
    const BASE: BaseType = BaseType::Boolean;
    const CALL: &'static str = "Boolean";
    const TYPE: ValueType = ValueType::Boolean;
    access_through!(Boolean);
    fn check<M>(_: &Access<M>, _: &str, _: Self) -> Result<(), String> {
        Ok(())
    }
}

impl<M: Model> Instance<M> {
    /// Brings outputs up to date before values are read.
    pub(super) fn refresh(&mut self) -> Result<(), String> {
        if self.core.lifecycle == Lifecycle::InitializationMode && !self.core.initialized {
            // Values read during initialization follow from the parameters set so far, checked
            // first as at fmi2ExitInitializationMode: an initialization with parameters outside
            // their ranges may need unbounded work or memory (the instance stays in
            // Initialization Mode, so the host can correct them).
            self.check_parameters()
                .map_err(|m| format!("invalid parameters: {m}"))?;
            let Logged { result, .. } = self.with_context(|c, ctx| {
                c.engine.system_changed();
                c.model.initialize(ctx)
            });
            result?;
            self.core.initialized = true;
            self.outputs_dirty = true;
        }
        if self.outputs_dirty {
            let t = self.core.time;
            self.core.model.outputs(t);
            self.outputs_dirty = false;
            self.find_bad_output();
        }
        Ok(())
    }

    /// The outputs after a step, computed now rather than at the next read: OK only with finite
    /// outputs. [`Instance::refresh`] without its initialization-mode part, and the model's own
    /// finite check first.
    #[inline]
    pub(super) fn refresh_after_step(&mut self) -> Result<(), String> {
        let t = self.core.time;
        self.core.model.outputs(t);
        self.outputs_dirty = false;
        self.find_bad_output();
        self.check_outputs()
    }

    /// Sets [`Instance::bad_output`] from the outputs just computed: the model's own check
    /// first, the outputs one by one when it has none or it failed.
    #[inline]
    fn find_bad_output(&mut self) {
        self.bad_output = None;
        if self.core.model.outputs_finite() == Some(true) {
            return;
        }
        for &(name, f) in &self.real_outputs {
            let x = *f(&mut self.core.model);
            if !x.is_finite() {
                self.bad_output = Some((name, x));
                break;
            }
        }
    }

    /// Whether every Real output is finite (after [`Instance::refresh`]); else what to say.
    pub(super) fn check_outputs(&self) -> Result<(), String> {
        match self.bad_output {
            None => Ok(()),
            Some((name, v)) => Err(format!(
                "output {name} = {v} is not finite at t = {}: the parameters, inputs or states \
                 are outside the range the model can compute with",
                self.core.time
            )),
        }
    }

    /// The status of a result that is not finite: Discard where the host's integrator set the
    /// states (Model Exchange in Continuous-Time Mode: retry with a smaller step), else Error.
    pub(super) fn non_finite_status(&self) -> Status {
        if self.core.interface == Interface::ModelExchange
            && self.core.lifecycle == Lifecycle::ContinuousTimeMode
        {
            Status::Discard
        } else {
            Status::Error
        }
    }

    /// Finds the variable of `vr` with base type `T`, or says why not.
    pub(super) fn lookup<T: Scalar>(&self, call: Call, vr: u32) -> Result<usize, String> {
        let i = vr as usize;
        let name = self.name_of(call);
        if self.layout.derivative_of(vr).is_some() {
            return if T::BASE == BaseType::Real {
                Ok(i)
            } else {
                Err(format!(
                    "{name}: value reference {vr} is a state derivative of type Real, not {}",
                    T::CALL
                ))
            };
        }
        match self.vars.get(i) {
            None if i < self.layout.n_total() => {
                Err(format!("{name}: unknown value reference {vr}"))
            }
            None => Err(format!(
                "{name}: unknown value reference {vr} (the model has {} variables)",
                self.layout.n_total()
            )),
            Some(v) if v.access.base_type() != T::BASE => Err(format!(
                "{name}: value reference {vr} is {} of type {:?}, not {}",
                v.name,
                v.access.base_type(),
                T::CALL
            )),
            Some(_) => Ok(i),
        }
    }

    /// The rules every get and set call starts with: the state, one value per value
    /// reference, the value type's access rules. Returns the call's name.
    fn begin_values(
        &mut self,
        call: Call,
        vrs: &[u32],
        n_values: usize,
    ) -> Result<&'static str, Status> {
        self.require(call)?;
        let name = self.name_of(call);
        if vrs.len() != n_values {
            let message = format!(
                "{name}: {} value references but {n_values} values",
                vrs.len()
            );
            return Err(self.fail(Status::Error, message));
        }
        self.check_access(call, vrs)?;
        Ok(name)
    }

    pub fn get<T: Scalar>(&mut self, vrs: &[u32], out: &mut [T]) -> Status {
        self.get_as(Call::Get(T::TYPE), vrs, out)
    }

    /// [`Instance::get`] as the call `call` (FMI 3.0 reads enumerations, stored as `i32`,
    /// with `fmi3GetInt64`).
    pub fn get_as<T: Scalar>(&mut self, call: Call, vrs: &[u32], out: &mut [T]) -> Status {
        let (id, call) = match self.begin_values(call, vrs, out.len()) {
            Ok(name) => (call, name),
            Err(s) => return s,
        };
        if self.names_added(vrs) {
            if let Some(reals) = T::as_reals(out) {
                return self.get_with_added(id, vrs, reals);
            }
        }
        // Value references are positions in the declaration list: check them all first.
        for &vr in vrs {
            if let Err(msg) = self.lookup::<T>(id, vr) {
                return self.fail(Status::Error, msg);
            }
        }
        if let Err(msg) = self.refresh() {
            return self.fail(
                Status::Error,
                format!("{call}: cannot compute values: {msg}"),
            );
        }
        if let Err(msg) = self.check_outputs() {
            let status = self.non_finite_status();
            return self.fail(status, format!("{call}: {msg}"));
        }
        let mut dx: Vec<f64> = Vec::new();
        for (o, &vr) in out.iter_mut().zip(vrs) {
            if let Some(i) = self.layout.derivative_of(vr) {
                if dx.is_empty() {
                    dx = self.current_derivatives();
                }
                if let Some(v) = T::from_real(dx[i]) {
                    *o = v;
                }
            } else if let Some(v) = T::read(&self.vars[vr as usize].access, &mut self.core.model) {
                *o = v;
            }
        }
        if let Some(k) = out.iter().position(|v| !v.finite()) {
            let status = self.non_finite_status();
            return self.fail(
                status,
                format!(
                    "{call}: {} = {:?} is not finite at t = {}: the parameters, inputs or \
                     states are outside the range the model can compute with",
                    self.var_name(vrs[k]),
                    out[k],
                    self.core.time
                ),
            );
        }
        self.trace_values(call, vrs, out);
        Status::Ok
    }

    /// Whether `var` may be set now, or the reason it may not.
    pub(super) fn settable(&self, call: &str, var: &Var<M>) -> Result<(), String> {
        use Lifecycle as L;
        let lc = self.core.lifecycle;
        if lc == L::ContinuousTimeMode
            && !(var.causality == Causality::Input && var.variability == Variability::Continuous)
        {
            return Err(format!(
                "{call}: {} cannot be set in continuous-time mode (only continuous Real inputs can; enter event mode first)",
                var.name
            ));
        }
        match var.causality {
            Causality::Output | Causality::CalculatedParameter | Causality::Local => {
                return Err(format!(
                    "{call}: {} is {}; it is computed by the model and cannot be set",
                    var.name,
                    match var.causality {
                        Causality::Output => "an output",
                        Causality::CalculatedParameter => "a calculated parameter",
                        _ => "a local variable",
                    }
                ));
            }
            // The description check refuses both, so no instance has such a variable.
            Causality::StructuralParameter | Causality::Independent => {
                return Err(format!(
                    "{call}: {} has causality {}, which this FMU does not support",
                    var.name, var.causality
                ));
            }
            Causality::Parameter | Causality::Input => {}
        }
        match (lc, var.causality) {
            (L::Instantiated | L::InitializationMode, _) => Ok(()),
            (L::StepComplete | L::EventMode | L::ContinuousTimeMode, Causality::Input) => Ok(()),
            (L::StepComplete | L::EventMode, Causality::Parameter)
                if var.variability == Variability::Tunable =>
            {
                Ok(())
            }
            (L::StepComplete | L::EventMode, _) => Err(format!(
                "{call}: parameter {} is fixed; it can only be set before {}",
                var.name,
                self.name_of(Call::ExitInitializationMode)
            )),
            (other, _) => Err(format!(
                "{call} is not allowed in state {} (setting {})",
                other.describe(),
                var.name
            )),
        }
    }

    pub fn set<T: Scalar>(&mut self, vrs: &[u32], values: &[T]) -> Status {
        self.set_as(Call::Set(T::TYPE), vrs, values)
    }

    /// [`Instance::set`] as the call `call` (see [`Instance::get_as`]).
    pub fn set_as<T: Scalar>(&mut self, call: Call, vrs: &[u32], values: &[T]) -> Status {
        let (id, call) = match self.begin_values(call, vrs, values.len()) {
            Ok(name) => (call, name),
            Err(s) => return s,
        };
        // Check everything first, so that a rejected call changes nothing.
        for (&vr, &value) in vrs.iter().zip(values) {
            let checked = self.lookup::<T>(id, vr).and_then(|i| {
                let Some(var) = self.vars.get(i) else {
                    return Err(format!(
                        "{call}: {} is a state derivative; it is computed by the model and cannot be set",
                        self.var_name(vr)
                    ));
                };
                self.settable(call, var)?;
                T::check(&var.access, var.name, value).map_err(|m| format!("{call}: {m}"))
            });
            if let Err(msg) = checked {
                return self.fail(Status::Error, msg);
            }
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            T::write(&self.vars[vr as usize].access, &mut self.core.model, value);
        }
        // What the engine keeps of the model's system may depend on any set value.
        self.core.engine.system_changed();
        self.trace_values(call, vrs, values);
        if !vrs.is_empty() {
            if self.core.lifecycle == Lifecycle::InitializationMode {
                self.core.initialized = false;
            }
            self.outputs_dirty = true;
        }
        Status::Ok
    }
}
