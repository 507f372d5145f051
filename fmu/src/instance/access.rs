//! Which value references a get or set call of one value type may name, and the variables an
//! FMI 3.0 description declares beyond the model's own: the independent variable `time` and
//! one Float64 variable per event indicator.
//!
//! FMI 2.0 instances have no such variables and their calls name the model's value types
//! directly, so only FMI 3.0 calls meet the rules here: enumerations are accessed as Int64
//! (stored as `i32` in the model), `time` and the indicators are read with Float64 getters and
//! never set.

use super::{Call, Instance, Lifecycle, ValueType};
use crate::description::{self, Phase, type_name3};
use crate::log::Status;
use crate::model::{Access, Model};

impl<M: Model> Instance<M> {
    /// What value reference `vr` is, for messages: `"m (value reference 0, Float64)"`.
    pub fn describe(&self, vr: u32) -> String {
        let layout = &self.layout;
        if let Some(v) = self.vars.get(vr as usize) {
            return format!(
                "{} (value reference {vr}, {})",
                v.name,
                type_name3(&v.access)
            );
        }
        if let Some(i) = layout.derivative_of(vr) {
            let state = self
                .vars
                .get(layout.state_vrs[i] as usize)
                .map_or("?", |v| v.name);
            return format!("der({state}) (value reference {vr}, Float64)");
        }
        match &self.added {
            Some(a) if vr == a.time_vr => {
                format!("{} (value reference {vr}, Float64)", a.time_name)
            }
            Some(a) => match a.indicator_of(vr) {
                Some(i) => format!("{} (value reference {vr}, Float64)", a.indicator_names[i]),
                None => format!(
                    "value reference {vr}, which is unknown (the model has {} variables)",
                    a.n_total()
                ),
            },
            None => format!(
                "value reference {vr}, which is unknown (the model has {} variables)",
                layout.n_total()
            ),
        }
    }

    /// The rules of the value type of `call` on the value references it names, after the state
    /// rule and before any value is read or written.
    pub(super) fn check_access(&mut self, call: Call, vrs: &[u32]) -> Result<(), Status> {
        if self.added.is_none() {
            return Ok(());
        }
        match call {
            Call::Get(ValueType::Int32) | Call::Set(ValueType::Int32) => {
                self.check_declared(call, vrs)?;
                self.check_not_enumeration(call, vrs)
            }
            Call::Get(ValueType::Int64) | Call::Set(ValueType::Int64) => {
                self.check_declared(call, vrs)?;
                self.check_enumeration(call, vrs)
            }
            Call::Set(ValueType::Float64) => self.check_settable_real(call, vrs),
            Call::Get(ValueType::Float64) => Ok(()),
            _ => self.check_declared(call, vrs),
        }
    }

    /// Rejects value references that are not variables of the model at all, or that FMI 3.0
    /// adds (time, event indicators) for calls that do not serve those.
    fn check_declared(&mut self, call: Call, vrs: &[u32]) -> Result<(), Status> {
        let limit = self.layout.n_total();
        let Some(&vr) = vrs.iter().find(|&&vr| vr as usize >= limit) else {
            return Ok(());
        };
        let what = self.describe(vr);
        let name = self.name_of(call);
        let n_total = self.added.as_ref().map_or(limit, |a| a.n_total());
        let msg = if (vr as usize) < n_total {
            format!("{name}: {what} cannot be accessed with this function")
        } else {
            format!("{name}: {what}")
        };
        Err(self.fail(Status::Error, msg))
    }

    fn is_enumeration(&self, vr: u32) -> bool {
        matches!(
            self.vars.get(vr as usize).map(|v| &v.access),
            Some(Access::Enumeration(..))
        )
    }

    /// Integer (not enumeration) variables only: FMI 3.0 accesses enumerations as Int64.
    fn check_not_enumeration(&mut self, call: Call, vrs: &[u32]) -> Result<(), Status> {
        let Some(&vr) = vrs.iter().find(|&&vr| self.is_enumeration(vr)) else {
            return Ok(());
        };
        let int64 = match call {
            Call::Set(_) => Call::Set(ValueType::Int64),
            _ => Call::Get(ValueType::Int64),
        };
        let msg = format!(
            "{}: {} is an enumeration; FMI 3.0 accesses enumerations with {}",
            self.name_of(call),
            self.describe(vr),
            self.name_of(int64)
        );
        Err(self.fail(Status::Error, msg))
    }

    /// Enumeration variables only: the only Int64 variables of this FMU.
    fn check_enumeration(&mut self, call: Call, vrs: &[u32]) -> Result<(), Status> {
        let Some(&vr) = vrs.iter().find(|&&vr| !self.is_enumeration(vr)) else {
            return Ok(());
        };
        let msg = format!(
            "{}: {} is not an Enumeration; this FMU's only Int64-accessed variables are its enumerations",
            self.name_of(call),
            self.describe(vr)
        );
        Err(self.fail(Status::Error, msg))
    }

    /// `time` and the event indicators are never set.
    fn check_settable_real(&mut self, call: Call, vrs: &[u32]) -> Result<(), Status> {
        let Some(a) = &self.added else {
            return Ok(());
        };
        let limit = self.layout.n_total();
        let Some(&vr) = vrs.iter().find(|&&vr| vr as usize >= limit) else {
            return Ok(());
        };
        let (is_time, is_indicator) = (vr == a.time_vr, a.indicator_of(vr).is_some());
        let name = self.name_of(call);
        let what = self.describe(vr);
        let msg = if is_time {
            format!(
                "{name}: {what} is the independent variable; time is set with {} (Model Exchange) or advanced by {}",
                self.name_of(Call::SetTime),
                self.name_of(Call::DoStep)
            )
        } else if is_indicator {
            format!(
                "{name}: {what} is an event indicator; it is computed by the model and cannot be set"
            )
        } else {
            format!("{name}: {what}")
        };
        Err(self.fail(Status::Error, msg))
    }

    /// Whether a Float64 read names variables beyond the model's own (time, indicators).
    pub(super) fn names_added(&self, vrs: &[u32]) -> bool {
        self.added.is_some() && vrs.iter().any(|&v| v as usize >= self.layout.n_total())
    }

    /// A Float64 read naming `time` or event indicators among the model's variables (the
    /// state rule already checked): each part from where it is computed.
    pub(super) fn get_with_added(&mut self, call: Call, vrs: &[u32], out: &mut [f64]) -> Status {
        let Some(a) = &self.added else {
            return Status::Ok;
        };
        let (time_vr, n_indicators, n_total) = (a.time_vr, a.n_indicators, a.n_total());
        if let Some(&bad) = vrs.iter().find(|&&v| v as usize >= n_total) {
            let msg = format!("{}: {}", self.name_of(call), self.describe(bad));
            return self.fail(Status::Error, msg);
        }
        let limit = self.layout.n_total();
        let (own, own_idx): (Vec<u32>, Vec<usize>) = vrs
            .iter()
            .enumerate()
            .filter(|(_, v)| (**v as usize) < limit)
            .map(|(i, v)| (*v, i))
            .unzip();
        let mut own_out = vec![0.0; own.len()];
        let s = self.get_as(call, &own, &mut own_out);
        if s > Status::Warning {
            return s;
        }
        let indicator = |this: &Self, v: u32| this.added.as_ref().and_then(|a| a.indicator_of(v));
        let mut z = Vec::new();
        if vrs.iter().any(|&v| indicator(self, v).is_some()) {
            z = vec![0.0; n_indicators];
            let si = self.read_event_indicators(call, &mut z);
            if si > Status::Warning {
                return si;
            }
        }
        for (i, &k) in own_idx.iter().enumerate() {
            out[k] = own_out[i];
        }
        for (o, &v) in out.iter_mut().zip(vrs) {
            if v == time_vr {
                *o = self.core.time;
            } else if let Some(i) = indicator(self, v) {
                *o = z[i];
            }
        }
        s
    }

    /// FMI 3.0 `fmi3GetInt64`: the enumerations, widened from the model's `i32`.
    pub fn get_int64(&mut self, vrs: &[u32], out: &mut [i64]) -> Status {
        let mut narrow = vec![0i32; vrs.len()];
        let s = self.get_as(Call::Get(ValueType::Int64), vrs, &mut narrow);
        if s <= Status::Warning {
            for (o, &v) in out.iter_mut().zip(&narrow) {
                *o = i64::from(v);
            }
        }
        s
    }

    /// FMI 3.0 `fmi3SetInt64`: the enumerations, narrowed to the model's `i32` after the state
    /// and access rules (then [`Instance::set_as`] checks the value against the items).
    pub fn set_int64(&mut self, vrs: &[u32], values: &[i64]) -> Status {
        let call = Call::Set(ValueType::Int64);
        if let Err(s) = self
            .require(call)
            .and_then(|()| self.check_access(call, vrs))
        {
            return s;
        }
        let mut narrow = Vec::with_capacity(values.len());
        for (&v, &r) in values.iter().zip(vrs) {
            match i32::try_from(v) {
                Ok(x) => narrow.push(x),
                Err(_) => {
                    let items = match self.vars.get(r as usize).map(|v| &v.access) {
                        Some(Access::Enumeration(_, ty)) => ty
                            .items
                            .iter()
                            .map(|(n, val, _)| format!("{val} ({n})"))
                            .collect::<Vec<_>>()
                            .join(", "),
                        _ => String::new(),
                    };
                    let msg = format!(
                        "{}: value {v} for {} is not an item of its enumeration: allowed are {items}",
                        self.name_of(call),
                        self.describe(r)
                    );
                    return self.fail(Status::Error, msg);
                }
            }
        }
        self.set_as(call, vrs, &narrow)
    }

    /// Getters and setters of value types the model has no variables of: nothing to do for an
    /// empty call (after the state rule), otherwise an error naming what each value reference
    /// is. `vrs` is `None` for a NULL array with `n` elements announced.
    pub fn values_of_absent_type(
        &mut self,
        call: Call,
        type_label: &str,
        vrs: Option<&[u32]>,
        n: usize,
    ) -> Status {
        if let Err(s) = self.require(call) {
            return s;
        }
        let name = self.name_of(call);
        match vrs {
            None => self.fail(
                Status::Error,
                format!("{name}: valueReferences is NULL but {n} values were announced"),
            ),
            Some([]) => Status::Ok,
            Some(vrs) => {
                let what: Vec<String> = vrs.iter().map(|&v| self.describe(v)).collect();
                let msg = format!(
                    "{name}: {} has no {type_label} variables; asked for {}",
                    M::INFO.name,
                    what.join(", ")
                );
                self.fail(Status::Error, msg)
            }
        }
    }

    /// The dependencies of the unknown `vr` in the current phase (Initialization Mode or
    /// after), as the FMI 3.0 description lists them.
    pub fn variable_dependencies(&mut self, call: Call, vr: u32) -> Result<Vec<u32>, Status> {
        self.require(call)?;
        let phase = match self.core.lifecycle {
            Lifecycle::Instantiated | Lifecycle::InitializationMode => Phase::Initialization,
            _ => Phase::Simulation,
        };
        if let Some((deps, _)) = description::fmi3_dependencies::<M>(vr, phase) {
            return Ok(deps);
        }
        let list = match phase {
            Phase::Initialization => "an <InitialUnknown> (the unknowns in Initialization Mode)",
            Phase::Simulation => {
                "an <Output>, <ContinuousStateDerivative> or <EventIndicator> (the unknowns after initialization)"
            }
        };
        let msg = format!(
            "{}: {} is not {list}, so it has no dependencies",
            self.name_of(call),
            self.describe(vr)
        );
        Err(self.fail(Status::Error, msg))
    }
}
