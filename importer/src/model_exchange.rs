//! A Model Exchange importer for FMI 2.0 and FMI 3.0: one ME instance behind a safe API that is
//! the same for both versions ([`MeInstance`]).
//!
//! It exists so that one FMU's binaries for several platforms (native, Windows under wine,
//! aarch64 under qemu) can be run through the same host loop (the harness's `me_loop`) and
//! their results compared; the Co-Simulation importer ([`crate::Instance`]) never calls the ME
//! functions. The binary is loaded here, not through [`Fmu::load`], because that table holds
//! the common and Co-Simulation functions.
//!
//! The layers, as for Co-Simulation: the [`ModelExchange`] trait holds what differs between
//! the versions ([`crate::fmi2::model_exchange::Fmi2Model`],
//! [`crate::fmi3::model_exchange::Fmi3Model`]); the calls whose C signatures are the same in
//! both ([`SharedCalls`]) and the checks of the arrays' lengths are written once, here.
//!
//! Every call checks its status: OK and Warning are success (as in the Co-Simulation importer),
//! anything else is an [`ImportError::Call`] naming the function, the instance, the status and
//! the messages the FMU logged during the call.

use std::ffi::{c_char, c_int};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use libloading::Library;

use crate::archive::ExtractedDir;
use crate::binary::{checked_version, resolved};
use crate::description::{BaseType, FmiVersion, ModelDescription, ScalarVariable, Value};
use crate::error::{ImportError, Result};
use crate::fmi2::model_exchange::{self as me2, Fmi2Model};
use crate::fmi3::model_exchange::{self as me3, Fmi3Model};
use crate::fmu_file::Fmu;
use crate::handle::{Experiment, Handle, InstanceHandle};
use crate::log::LogMessage;
use crate::slave::{DiscreteStates, InstanceOptions};
use crate::values::Values;

/// The C signatures of the functions a Model Exchange instance of version `fmi` resolves, for
/// the comparison with the standard's headers.
pub fn function_signatures(fmi: FmiVersion) -> Vec<fmi_common::c_type::Signature> {
    match fmi {
        FmiVersion::Fmi2 => me2::Functions::signatures(),
        FmiVersion::Fmi3 => me3::Functions::signatures(),
    }
}

/// What fmi2CompletedIntegratorStep / fmi3CompletedIntegratorStep reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct IntegratorStep {
    /// The FMU asks for Event Mode now (a step event).
    pub enter_event_mode: bool,
    pub terminate_simulation: bool,
}

/// A function of a version's table with its C name, for the messages.
#[derive(Clone, Copy)]
pub(crate) struct Named<F> {
    pub name: &'static str,
    pub f: F,
}

type Plain = unsafe extern "C" fn(Handle) -> c_int;
type ArrayOut = unsafe extern "C" fn(Handle, *mut f64, usize) -> c_int;

/// The Model Exchange calls whose C signatures are the same in FMI 2.0 and 3.0 (only their
/// names differ), so that [`MeInstance`] makes them for both versions.
#[derive(Clone, Copy)]
pub(crate) struct SharedCalls {
    pub exit_initialization_mode: Named<Plain>,
    pub enter_event_mode: Named<Plain>,
    pub enter_continuous_time_mode: Named<Plain>,
    pub terminate: Named<Plain>,
    pub set_time: Named<unsafe extern "C" fn(Handle, f64) -> c_int>,
    pub set_continuous_states: Named<unsafe extern "C" fn(Handle, *const f64, usize) -> c_int>,
    pub get_continuous_states: Named<ArrayOut>,
    pub get_derivatives: Named<ArrayOut>,
    pub get_event_indicators: Named<ArrayOut>,
}

/// The [`SharedCalls`] of a version's Model Exchange table `$f` with its `NAMES`; `$derivatives`
/// is the field of the derivatives function, the one the versions name differently.
macro_rules! shared_calls {
    ($f:expr, $names:expr, $derivatives:ident) => {{
        use $crate::model_exchange::Named;
        let (f, n) = (&$f, &$names);
        $crate::model_exchange::SharedCalls {
            exit_initialization_mode: Named {
                name: n.exit_initialization_mode,
                f: f.exit_initialization_mode,
            },
            enter_event_mode: Named {
                name: n.enter_event_mode,
                f: f.enter_event_mode,
            },
            enter_continuous_time_mode: Named {
                name: n.enter_continuous_time_mode,
                f: f.enter_continuous_time_mode,
            },
            terminate: Named {
                name: n.terminate,
                f: f.terminate,
            },
            set_time: Named {
                name: n.set_time,
                f: f.set_time,
            },
            set_continuous_states: Named {
                name: n.set_continuous_states,
                f: f.set_continuous_states,
            },
            get_continuous_states: Named {
                name: n.get_continuous_states,
                f: f.get_continuous_states,
            },
            get_derivatives: Named {
                name: n.$derivatives,
                f: f.$derivatives,
            },
            get_event_indicators: Named {
                name: n.get_event_indicators,
                f: f.get_event_indicators,
            },
        }
    }};
}
pub(crate) use shared_calls;

/// fmi2CompletedIntegratorStep / fmi3CompletedIntegratorStep, the same call with the version's
/// Boolean types (`no_set_fmu_state_prior` given as the version's).
pub(crate) fn completed_integrator_step<In, Out: Default + PartialEq>(
    handle: &InstanceHandle,
    name: &'static str,
    f: unsafe extern "C" fn(Handle, In, *mut Out, *mut Out) -> c_int,
    no_set_fmu_state_prior: In,
) -> Result<IntegratorStep> {
    let (mut event, mut terminate) = (Out::default(), Out::default());
    // SAFETY: two out pointers valid for the call.
    handle.call(name, |c| unsafe {
        f(c, no_set_fmu_state_prior, &mut event, &mut terminate)
    })?;
    Ok(IntegratorStep {
        enter_event_mode: event != Out::default(),
        terminate_simulation: terminate != Out::default(),
    })
}

/// What a version's Model Exchange instance is made from.
pub(crate) struct Loading<'a> {
    pub library: &'a Library,
    /// The binary, for messages.
    pub path: &'a Path,
    pub fmu: &'a Fmu,
    pub name: &'a str,
    pub options: InstanceOptions,
}

impl Loading<'_> {
    /// The resolved table `table`, once its GetVersion function (`get_version`) returned the
    /// FMU's version.
    pub fn checked<T>(
        &self,
        table: std::result::Result<T, Vec<String>>,
        get_version: impl FnOnce(&T) -> unsafe extern "C" fn() -> *const c_char,
    ) -> Result<T> {
        let fmi = self.fmu.fmi_version();
        let standard = match fmi {
            FmiVersion::Fmi2 => "FMI 2.0",
            FmiVersion::Fmi3 => "FMI 3.0",
        };
        let table = resolved(table, self.path, standard)?;
        checked_version(get_version(&table), fmi).map_err(|message| ImportError::Binary {
            path: self.fmu.source().to_path_buf(),
            message,
        })?;
        Ok(table)
    }
}

/// What the versions' Model Exchange instances do differently: the set-up of initialization,
/// the event update, the integrator step and how the sizes are reported. Every call checks its
/// status (OK and Warning are success).
pub(crate) trait ModelExchange: Send {
    /// The handle, name, log and FMU-state calls.
    fn handle(&self) -> &InstanceHandle;
    /// The values by value reference, read as the version's Co-Simulation instances do.
    fn values(&mut self) -> &mut dyn Values;
    /// The calls made the same way for both versions.
    fn shared_calls(&self) -> SharedCalls;
    /// fmi2SetupExperiment + fmi2EnterInitializationMode, or fmi3EnterInitializationMode with
    /// the same experiment.
    fn enter_initialization_mode(&mut self, experiment: Experiment) -> Result<()>;
    /// One fmi2NewDiscreteStates / fmi3UpdateDiscreteStates call.
    fn update_discrete_states(&mut self) -> Result<DiscreteStates>;
    fn completed_integrator_step(&mut self, no_set_fmu_state_prior: bool)
    -> Result<IntegratorStep>;
    /// The numbers of continuous states and event indicators the FMU reports, `None` for a
    /// version without such calls.
    fn reported_sizes(&mut self) -> Result<Option<(usize, usize)>>;
}

/// One Model Exchange instance of an FMI 2.0 or 3.0 FMU. Dropping it frees it
/// (fmi2FreeInstance / fmi3FreeInstance).
pub struct MeInstance {
    // First, so that the free function runs while the library still exists.
    model: Box<dyn ModelExchange>,
    calls: SharedCalls,
    n_states: usize,
    n_indicators: usize,
    /// Positions in the description's `variables` of the continuous states, in state order.
    states: Vec<usize>,
    // Keeps the code loaded while the instance exists, then the unpacked files.
    _library: Library,
    _dir: Arc<ExtractedDir>,
}

impl std::fmt::Debug for MeInstance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.handle().debug(f, "MeInstance")
    }
}

/// Positions (in `d.variables`) of the continuous states, in the order of `<Derivatives>`,
/// which is the order of the state vector in both versions.
pub fn state_variables(d: &ModelDescription) -> std::result::Result<Vec<usize>, String> {
    d.derivatives
        .iter()
        .map(|u| {
            let der = d.variables.get(u.variable).ok_or_else(|| {
                format!(
                    "ModelStructure/Derivatives names variable {} of {}",
                    u.variable,
                    d.variables.len()
                )
            })?;
            der.derivative.ok_or_else(|| {
                format!(
                    "derivative '{}' has no 'derivative' attribute naming its state",
                    der.name
                )
            })
        })
        .collect()
}

/// The binary of the ME interface for this platform: the Co-Simulation path with the ME
/// `modelIdentifier` (they may differ).
fn me_binary_path(fmu: &Fmu) -> Result<PathBuf> {
    let description_error = |message: String| ImportError::Description {
        path: fmu.source().to_path_buf(),
        message,
    };
    let Some(id) = fmu.description().model_exchange_identifier.as_deref() else {
        return Err(description_error(
            "the FMU does not provide Model Exchange (no <ModelExchange> element)".into(),
        ));
    };
    let cs = fmu.binary_path();
    let ext = cs
        .extension()
        .map(|e| e.to_string_lossy().into_owned())
        .unwrap_or_default();
    Ok(cs.with_file_name(format!("{id}.{ext}")))
}

impl MeInstance {
    /// Loads the FMU's Model Exchange binary for this platform and instantiates it with default
    /// options (not visible, no debug logging, messages kept but not printed).
    pub fn new(fmu: &Fmu, name: &str) -> Result<MeInstance> {
        MeInstance::with_options(fmu, name, InstanceOptions::default())
    }

    /// As [`MeInstance::new`] with `visible`, `loggingOn` and echoing of the log chosen.
    pub fn with_options(fmu: &Fmu, name: &str, options: InstanceOptions) -> Result<MeInstance> {
        let path = me_binary_path(fmu)?;
        let source = fmu.source().to_path_buf();
        let binary_error = |message: String| ImportError::Binary {
            path: source.clone(),
            message,
        };
        if !path.is_file() {
            return Err(binary_error(format!(
                "the Model Exchange binary {} is not in the archive",
                path.display()
            )));
        }
        let library = super::open_library(&path)
            .map_err(|e| binary_error(format!("cannot load {}: {e}", path.display())))?;
        let description = fmu.description();
        let states = state_variables(description).map_err(|message| ImportError::Description {
            path: source.clone(),
            message,
        })?;
        let n_states = states.len();
        let n_indicators = usize::try_from(description.number_of_event_indicators)
            .map_err(|_| binary_error("numberOfEventIndicators does not fit usize".into()))?;
        let loading = Loading {
            library: &library,
            path: &path,
            fmu,
            name,
            options,
        };
        let model: Box<dyn ModelExchange> = match description.fmi {
            // SAFETY: the description says FMI 2.0, so the library follows fmi2Functions.h.
            FmiVersion::Fmi2 => Box::new(unsafe { Fmi2Model::new(loading) }?),
            // SAFETY: the description says FMI 3.0, so the library follows fmi3Functions.h.
            FmiVersion::Fmi3 => Box::new(unsafe { Fmi3Model::new(loading) }?),
        };
        let mut instance = MeInstance {
            calls: model.shared_calls(),
            model,
            n_states,
            n_indicators,
            states,
            _library: library,
            _dir: fmu.dir.clone(),
        };
        instance.check_sizes()?;
        Ok(instance)
    }

    /// The sizes the FMU reports (FMI 3.0) must match the description, or the arrays this host
    /// passes would have the wrong length.
    fn check_sizes(&mut self) -> Result<()> {
        let Some((nx, nz)) = self.model.reported_sizes()? else {
            return Ok(());
        };
        if nx != self.n_states || nz != self.n_indicators {
            return Err(self.usage(format!(
                "the FMU reports {nx} continuous states and {nz} event indicators, the model \
                 description {} and {}",
                self.n_states, self.n_indicators
            )));
        }
        Ok(())
    }

    fn handle(&self) -> &InstanceHandle {
        self.model.handle()
    }

    pub fn name(&self) -> &str {
        self.handle().name()
    }

    pub fn description(&self) -> &ModelDescription {
        self.handle().description()
    }

    pub fn fmi_version(&self) -> FmiVersion {
        self.description().fmi
    }

    /// Length of the state vector (and of the derivative vector).
    pub fn number_of_states(&self) -> usize {
        self.n_states
    }

    pub fn number_of_event_indicators(&self) -> usize {
        self.n_indicators
    }

    /// Positions in the description's `variables` of the continuous states, in state order.
    pub fn state_variables(&self) -> &[usize] {
        &self.states
    }

    /// All messages the FMU logged that are still kept (the most recent 200).
    pub fn log(&self) -> Vec<LogMessage> {
        self.handle().log()
    }

    /// The most recent `n` messages, for errors raised by the host rather than by a call.
    pub fn last_messages(&self, n: usize) -> Vec<LogMessage> {
        self.handle().last_messages(n)
    }

    /// A usage error of this instance (a request the host cannot make of this FMU).
    pub fn usage(&self, message: impl Into<String>) -> ImportError {
        self.handle().usage(message)
    }

    fn check_len(&self, function: &str, what: &str, got: usize, want: usize) -> Result<()> {
        if got == want {
            Ok(())
        } else {
            Err(self.usage(format!(
                "{function}: {got} {what} passed, the model has {want}"
            )))
        }
    }

    /// An array out of the FMU, `out` of `want` values.
    fn array_out(
        &self,
        call: Named<ArrayOut>,
        what: &str,
        out: &mut [f64],
        want: usize,
    ) -> Result<()> {
        self.check_len(call.name, what, out.len(), want)?;
        // SAFETY: `out` is writable for `out.len()` values.
        self.handle().call(call.name, |c| unsafe {
            (call.f)(c, out.as_mut_ptr(), out.len())
        })?;
        Ok(())
    }

    // ----- life cycle -----

    /// fmi2SetupExperiment + fmi2EnterInitializationMode, or fmi3EnterInitializationMode with
    /// the same experiment (FMI 3.0 has no separate setup call).
    pub fn enter_initialization_mode(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<()> {
        self.model.enter_initialization_mode(Experiment {
            tolerance,
            start: start_time,
            stop: stop_time,
        })
    }

    /// Leaves Initialization Mode; the instance is then in Event Mode (both versions).
    pub fn exit_initialization_mode(&mut self) -> Result<()> {
        let Named { name, f } = self.calls.exit_initialization_mode;
        self.handle().call_plain(name, f)
    }

    pub fn enter_event_mode(&mut self) -> Result<()> {
        let Named { name, f } = self.calls.enter_event_mode;
        self.handle().call_plain(name, f)
    }

    /// One fmi2NewDiscreteStates / fmi3UpdateDiscreteStates call (FMI 2.0's
    /// `newDiscreteStatesNeeded` is `discrete_states_need_update`).
    pub fn update_discrete_states(&mut self) -> Result<DiscreteStates> {
        self.model.update_discrete_states()
    }

    pub fn enter_continuous_time_mode(&mut self) -> Result<()> {
        let Named { name, f } = self.calls.enter_continuous_time_mode;
        self.handle().call_plain(name, f)
    }

    /// Tells the FMU an integrator step was accepted; it may ask for Event Mode or the end.
    pub fn completed_integrator_step(
        &mut self,
        no_set_fmu_state_prior: bool,
    ) -> Result<IntegratorStep> {
        self.model.completed_integrator_step(no_set_fmu_state_prior)
    }

    pub fn terminate(&mut self) -> Result<()> {
        let Named { name, f } = self.calls.terminate;
        self.handle().call_plain(name, f)
    }

    // ----- continuous part -----

    pub fn set_time(&mut self, t: f64) -> Result<()> {
        let Named { name, f } = self.calls.set_time;
        // SAFETY: a scalar argument on a live instance.
        self.handle().call(name, |c| unsafe { f(c, t) })?;
        Ok(())
    }

    /// `x` must have [`MeInstance::number_of_states`] elements.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<()> {
        let Named { name, f } = self.calls.set_continuous_states;
        self.check_len(name, "states", x.len(), self.n_states)?;
        // SAFETY: `x` is readable for `x.len()` values.
        self.handle()
            .call(name, |c| unsafe { f(c, x.as_ptr(), x.len()) })?;
        Ok(())
    }

    /// `out` must have [`MeInstance::number_of_states`] elements.
    pub fn get_continuous_states(&mut self, out: &mut [f64]) -> Result<()> {
        self.array_out(
            self.calls.get_continuous_states,
            "states",
            out,
            self.n_states,
        )
    }

    /// The state derivatives at the current time and states; `out` has one per state.
    pub fn get_derivatives(&mut self, out: &mut [f64]) -> Result<()> {
        self.array_out(
            self.calls.get_derivatives,
            "derivatives",
            out,
            self.n_states,
        )
    }

    /// `out` must have [`MeInstance::number_of_event_indicators`] elements.
    pub fn get_event_indicators(&mut self, out: &mut [f64]) -> Result<()> {
        let n = self.n_indicators;
        self.array_out(self.calls.get_event_indicators, "event indicators", out, n)
    }

    // ----- values by value reference, as the Co-Simulation instance reads them -----

    /// Real values (FMI 3.0: Float64 and Float32) into `out`.
    pub fn get_real_into(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<()> {
        self.model.values().get_real_into(vrs, out)
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        self.model.values().set_real(vrs, values)
    }

    /// Integer and Enumeration values (FMI 3.0: every integer type; a value outside the `i32`
    /// range is an error).
    pub fn get_integer(&mut self, vrs: &[u32]) -> Result<Vec<i32>> {
        self.model.values().get_integer(vrs)
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        self.model.values().set_integer(vrs, values)
    }

    pub fn get_boolean(&mut self, vrs: &[u32]) -> Result<Vec<bool>> {
        self.model.values().get_boolean(vrs)
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<()> {
        self.model.values().set_boolean(vrs, values)
    }

    /// Writes one variable; the value must match its type (an Integer may set a Real). Strings
    /// are not supported by this host.
    pub fn set_value(&mut self, var: &ScalarVariable, value: &Value) -> Result<()> {
        let vr = [var.value_reference];
        match (var.ty.base(), value) {
            (BaseType::Real, Value::Real(x)) => self.set_real(&vr, &[*x]),
            (BaseType::Real, Value::Integer(i)) => self.set_real(&vr, &[f64::from(*i)]),
            (BaseType::Integer, Value::Integer(i)) => self.set_integer(&vr, &[*i]),
            (BaseType::Boolean, Value::Boolean(b)) => self.set_boolean(&vr, &[*b]),
            _ => Err(self.usage(format!(
                "variable '{}' is {}; this host cannot set it to {value:?}",
                var.name, var.ty
            ))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi2::ffi::Fmi2EventInfo;

    #[test]
    fn the_tables_list_every_model_exchange_function() {
        // Every ME function of the FMI 2.0 header except the nominals is resolved.
        for name in &crate::fmi2::MODEL_EXCHANGE_FUNCTIONS {
            if *name != "fmi2GetNominalsOfContinuousStates" {
                assert!(me2::REQUIRED_FUNCTIONS.contains(name), "{name}");
            }
        }
        for name in &crate::fmi3::OTHER_INTERFACE_FUNCTIONS {
            let wanted = !matches!(
                *name,
                "fmi3InstantiateScheduledExecution"
                    | "fmi3ActivateModelPartition"
                    | "fmi3GetNominalsOfContinuousStates"
            );
            assert_eq!(me3::REQUIRED_FUNCTIONS.contains(name), wanted, "{name}");
        }
        let mut all: Vec<&str> = me2::REQUIRED_FUNCTIONS
            .iter()
            .chain(me3::REQUIRED_FUNCTIONS)
            .copied()
            .collect();
        let n = all.len();
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), n, "a function is listed twice");
    }

    #[test]
    fn the_tables_hold_the_common_functions() {
        for name in crate::fmi2::ffi::common::REQUIRED_FUNCTIONS {
            assert!(me2::REQUIRED_FUNCTIONS.contains(name), "{name}");
        }
        for name in crate::fmi3::ffi::common::REQUIRED_FUNCTIONS {
            assert!(me3::REQUIRED_FUNCTIONS.contains(name), "{name}");
        }
        assert!(!me3::REQUIRED_FUNCTIONS.contains(&"fmi3InstantiateCoSimulation"));
    }

    #[test]
    fn event_info_has_the_c_layout() {
        // Five fmi2Boolean (int) then a double, aligned to 8.
        assert_eq!(std::mem::size_of::<Fmi2EventInfo>(), 5 * 4 + 4 + 8);
        assert_eq!(std::mem::offset_of!(Fmi2EventInfo, next_event_time), 24);
    }

    #[test]
    fn a_library_without_the_functions_is_reported_by_name() {
        // The test process itself exports no FMI function.
        let library: Library = libloading::os::unix::Library::this().into();
        // SAFETY: only looked up; nothing is found, so nothing is called.
        let missing = unsafe { me2::Functions::resolve(&library) }.err().unwrap();
        assert_eq!(missing.len(), me2::REQUIRED_FUNCTIONS.len());
        assert_eq!(missing[0], "fmi2GetTypesPlatform");
    }
}
