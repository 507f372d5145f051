//! One generated FMI call, independent of the version: the generator builds it, the version's
//! raw layer ([`super::fmi2`], [`super::fmi3`]) makes it, the judge names it.

use std::fmt;

use crate::import::FmiVersion;

/// The variable types the fuzzer reads and writes (FMI 2.0: Real, Integer, Boolean, String).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ty {
    Float64,
    Float32,
    Int32,
    Int64,
    Boolean,
    String,
    Binary,
}

impl Ty {
    fn suffix(self, version: FmiVersion) -> &'static str {
        match (version, self) {
            (FmiVersion::Fmi2, Ty::Float64 | Ty::Float32) => "Real",
            (FmiVersion::Fmi2, Ty::Int32 | Ty::Int64) => "Integer",
            (_, Ty::Boolean) => "Boolean",
            (_, Ty::String) => "String",
            (FmiVersion::Fmi2, Ty::Binary) => "String",
            (FmiVersion::Fmi3, Ty::Float64) => "Float64",
            (FmiVersion::Fmi3, Ty::Float32) => "Float32",
            (FmiVersion::Fmi3, Ty::Int32) => "Int32",
            (FmiVersion::Fmi3, Ty::Int64) => "Int64",
            (FmiVersion::Fmi3, Ty::Binary) => "Binary",
        }
    }
}

/// The instantiation token passed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Token {
    Right,
    /// Another model's (the right one with its characters reversed).
    Wrong,
    Empty,
    Null,
}

/// A call the fuzzer makes from inside the FMI 3.0 intermediate-update callback.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reentry {
    DoStep,
    Terminate,
    Reset,
    GetFloat64,
    SetFloat64,
    EnterEventMode,
    GetFmuState,
}

impl Reentry {
    pub const ALL: [Reentry; 7] = [
        Reentry::DoStep,
        Reentry::Terminate,
        Reentry::Reset,
        Reentry::GetFloat64,
        Reentry::SetFloat64,
        Reentry::EnterEventMode,
        Reentry::GetFmuState,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Reentry::DoStep => "fmi3DoStep",
            Reentry::Terminate => "fmi3Terminate",
            Reentry::Reset => "fmi3Reset",
            Reentry::GetFloat64 => "fmi3GetFloat64",
            Reentry::SetFloat64 => "fmi3SetFloat64",
            Reentry::EnterEventMode => "fmi3EnterEventMode",
            Reentry::GetFmuState => "fmi3GetFMUState",
        }
    }
}

/// Where the bytes handed to a deserialize call come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Bytes {
    /// A buffer this sequence serialized.
    Own(usize),
    /// A state serialized by another FMU.
    Foreign,
    /// An own buffer with bytes XORed at relative positions (0..=u16::MAX of the length).
    Flipped(usize, Vec<(u16, u8)>),
    /// An own buffer cut to a fraction (of 256) of its length.
    Truncated(usize, u8),
    /// An own buffer with extra zero bytes appended.
    Extended(usize, usize),
    /// Random bytes of a length.
    Random(usize, u64),
}

/// One FMI call with its arguments.
#[derive(Debug, Clone, PartialEq)]
pub enum Op {
    Instantiate {
        model_exchange: bool,
        token: Token,
        visible: bool,
        logging_on: bool,
        /// FMI 3.0 Co-Simulation only.
        event_mode_used: bool,
        early_return_allowed: bool,
        reentry: Option<(Reentry, bool)>,
    },
    SetDebugLogging {
        on: bool,
        categories: Vec<String>,
    },
    SetupExperiment {
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    },
    /// FMI 3.0 passes the experiment here; FMI 2.0 ignores the arguments.
    EnterInitializationMode {
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    },
    ExitInitializationMode,
    EnterConfigurationMode,
    ExitConfigurationMode,
    Terminate,
    Reset,
    FreeInstance,
    Get {
        ty: Ty,
        vrs: Vec<u32>,
    },
    Set {
        ty: Ty,
        vrs: Vec<u32>,
        /// Numbers for every numeric type and Boolean (non-zero is true; FMI 2.0 passes the
        /// integer as is, so 2 and -1 reach the FMU).
        values: Vec<f64>,
        texts: Vec<String>,
    },
    DoStep {
        t: f64,
        h: f64,
        no_set_prior: bool,
    },
    CancelStep,
    /// FMI 2.0 fmi2Get{,Real,Integer,Boolean,String}Status.
    Status {
        function: &'static str,
        kind: i32,
    },
    GetFmuState(usize),
    SetFmuState(usize),
    FreeFmuState(usize),
    /// fmi2SerializedFMUstateSize then fmi2SerializeFMUstate of a slot into a new buffer.
    Serialize(usize),
    Deserialize {
        bytes: Bytes,
        slot: usize,
    },
    DirectionalDerivative {
        unknowns: Vec<u32>,
        knowns: Vec<u32>,
        seeds: Vec<f64>,
    },
    AdjointDerivative {
        unknowns: Vec<u32>,
        knowns: Vec<u32>,
        seeds: Vec<f64>,
    },
    SetRealInputDerivatives {
        vrs: Vec<u32>,
        orders: Vec<i32>,
        values: Vec<f64>,
    },
    GetOutputDerivatives {
        vrs: Vec<u32>,
        orders: Vec<i32>,
    },
    SetTime(f64),
    SetContinuousStates(Vec<f64>),
    GetDerivatives(usize),
    GetEventIndicators(usize),
    GetContinuousStates(usize),
    GetNominals(usize),
    EnterEventMode,
    /// fmi2NewDiscreteStates / fmi3UpdateDiscreteStates.
    UpdateDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep {
        no_set_prior: bool,
    },
    EnterStepMode,
}

impl Op {
    /// The standard's name of the function this op calls.
    pub fn name(&self, version: FmiVersion) -> &'static str {
        let v2 = version == FmiVersion::Fmi2;
        let pick = |a: &'static str, b: &'static str| if v2 { a } else { b };
        match self {
            Op::Instantiate {
                model_exchange: me, ..
            } => {
                if v2 {
                    "fmi2Instantiate"
                } else if *me {
                    "fmi3InstantiateModelExchange"
                } else {
                    "fmi3InstantiateCoSimulation"
                }
            }
            Op::SetDebugLogging { .. } => pick("fmi2SetDebugLogging", "fmi3SetDebugLogging"),
            Op::SetupExperiment { .. } => "fmi2SetupExperiment",
            Op::EnterInitializationMode { .. } => {
                pick("fmi2EnterInitializationMode", "fmi3EnterInitializationMode")
            }
            Op::ExitInitializationMode => {
                pick("fmi2ExitInitializationMode", "fmi3ExitInitializationMode")
            }
            Op::EnterConfigurationMode => "fmi3EnterConfigurationMode",
            Op::ExitConfigurationMode => "fmi3ExitConfigurationMode",
            Op::Terminate => pick("fmi2Terminate", "fmi3Terminate"),
            Op::Reset => pick("fmi2Reset", "fmi3Reset"),
            Op::FreeInstance => pick("fmi2FreeInstance", "fmi3FreeInstance"),
            Op::Get { ty, .. } => typed(version, "Get", *ty),
            Op::Set { ty, .. } => typed(version, "Set", *ty),
            Op::DoStep { .. } => pick("fmi2DoStep", "fmi3DoStep"),
            Op::CancelStep => "fmi2CancelStep",
            Op::Status { function, .. } => function,
            Op::GetFmuState(_) => pick("fmi2GetFMUstate", "fmi3GetFMUState"),
            Op::SetFmuState(_) => pick("fmi2SetFMUstate", "fmi3SetFMUState"),
            Op::FreeFmuState(_) => pick("fmi2FreeFMUstate", "fmi3FreeFMUState"),
            Op::Serialize(_) => pick("fmi2SerializeFMUstate", "fmi3SerializeFMUState"),
            Op::Deserialize { .. } => pick("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState"),
            Op::DirectionalDerivative { .. } => pick(
                "fmi2GetDirectionalDerivative",
                "fmi3GetDirectionalDerivative",
            ),
            Op::AdjointDerivative { .. } => "fmi3GetAdjointDerivative",
            Op::SetRealInputDerivatives { .. } => "fmi2SetRealInputDerivatives",
            Op::GetOutputDerivatives { .. } => {
                pick("fmi2GetRealOutputDerivatives", "fmi3GetOutputDerivatives")
            }
            Op::SetTime(_) => pick("fmi2SetTime", "fmi3SetTime"),
            Op::SetContinuousStates(_) => {
                pick("fmi2SetContinuousStates", "fmi3SetContinuousStates")
            }
            Op::GetDerivatives(_) => {
                pick("fmi2GetDerivatives", "fmi3GetContinuousStateDerivatives")
            }
            Op::GetEventIndicators(_) => pick("fmi2GetEventIndicators", "fmi3GetEventIndicators"),
            Op::GetContinuousStates(_) => {
                pick("fmi2GetContinuousStates", "fmi3GetContinuousStates")
            }
            Op::GetNominals(_) => pick(
                "fmi2GetNominalsOfContinuousStates",
                "fmi3GetNominalsOfContinuousStates",
            ),
            Op::EnterEventMode => pick("fmi2EnterEventMode", "fmi3EnterEventMode"),
            Op::UpdateDiscreteStates => pick("fmi2NewDiscreteStates", "fmi3UpdateDiscreteStates"),
            Op::EnterContinuousTimeMode => {
                pick("fmi2EnterContinuousTimeMode", "fmi3EnterContinuousTimeMode")
            }
            Op::CompletedIntegratorStep { .. } => {
                pick("fmi2CompletedIntegratorStep", "fmi3CompletedIntegratorStep")
            }
            Op::EnterStepMode => "fmi3EnterStepMode",
        }
    }

    /// The call as the trace shows it: name and arguments (floats in their shortest exact
    /// form).
    pub fn describe(&self, version: FmiVersion) -> String {
        format!("{}({})", self.name(version), Args(self))
    }
}

fn typed(version: FmiVersion, verb: &str, ty: Ty) -> &'static str {
    let suffix = ty.suffix(version);
    // The standard's own names, so that each is a &'static str the judge can match on.
    let (prefix, names): (&str, &'static [&'static str]) = match version {
        FmiVersion::Fmi2 => ("fmi2", &fmi_common::fmi2::COMMON_FUNCTIONS),
        FmiVersion::Fmi3 => ("fmi3", &fmi_common::fmi3::COMMON_FUNCTIONS),
    };
    names
        .iter()
        .find(|n| {
            n.strip_prefix(prefix)
                .and_then(|r| r.strip_prefix(verb))
                .is_some_and(|r| r == suffix)
        })
        .copied()
        .unwrap_or("fmi?Unknown")
}

/// Formats the arguments of an op.
struct Args<'a>(&'a Op);

fn floats(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
    format!("[{}]", items.join(", "))
}

impl fmt::Display for Args<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Op::Instantiate {
                model_exchange,
                token,
                visible,
                logging_on,
                event_mode_used,
                early_return_allowed,
                reentry,
            } => {
                write!(
                    f,
                    "{}, token={token:?}, visible={visible}, loggingOn={logging_on}",
                    if *model_exchange {
                        "ModelExchange"
                    } else {
                        "CoSimulation"
                    }
                )?;
                if *event_mode_used || *early_return_allowed || reentry.is_some() {
                    write!(
                        f,
                        ", eventModeUsed={event_mode_used}, earlyReturnAllowed={early_return_allowed}"
                    )?;
                }
                if let Some((r, early)) = reentry {
                    write!(
                        f,
                        ", intermediateUpdate=calls {}{}",
                        r.name(),
                        if *early {
                            " and requests early return"
                        } else {
                            ""
                        }
                    )?;
                }
                Ok(())
            }
            Op::SetDebugLogging { on, categories } => {
                write!(f, "loggingOn={on}, categories={categories:?}")
            }
            Op::SetupExperiment {
                tolerance,
                start,
                stop,
            }
            | Op::EnterInitializationMode {
                tolerance,
                start,
                stop,
            } => write!(f, "tolerance={tolerance:?}, start={start:?}, stop={stop:?}"),
            Op::Get { vrs, .. } => write!(f, "vr={vrs:?}, nvr={}", vrs.len()),
            Op::Set {
                ty,
                vrs,
                values,
                texts,
                ..
            } => {
                write!(f, "vr={vrs:?}, nvr={}, values=", vrs.len())?;
                match ty {
                    Ty::String | Ty::Binary => {
                        let shown: Vec<String> = texts
                            .iter()
                            .map(|t| {
                                if t.len() > 24 {
                                    format!("<{} bytes>", t.len())
                                } else {
                                    format!("{t:?}")
                                }
                            })
                            .collect();
                        write!(f, "[{}]", shown.join(", "))
                    }
                    _ => f.write_str(&floats(values)),
                }
            }
            Op::DoStep { t, h, no_set_prior } => write!(
                f,
                "t={t:?}, h={h:?}, noSetFMUStatePriorToCurrentPoint={no_set_prior}"
            ),
            Op::Status { kind, .. } => write!(f, "kind={kind}"),
            Op::GetFmuState(s) | Op::SetFmuState(s) | Op::FreeFmuState(s) | Op::Serialize(s) => {
                write!(f, "slot {s}")
            }
            Op::Deserialize { bytes, slot } => write!(f, "{bytes:?} into slot {slot}"),
            Op::DirectionalDerivative {
                unknowns,
                knowns,
                seeds,
            }
            | Op::AdjointDerivative {
                unknowns,
                knowns,
                seeds,
            } => write!(
                f,
                "unknowns={unknowns:?}, knowns={knowns:?}, seed={}",
                floats(seeds)
            ),
            Op::SetRealInputDerivatives {
                vrs,
                orders,
                values,
            } => write!(f, "vr={vrs:?}, order={orders:?}, values={}", floats(values)),
            Op::GetOutputDerivatives { vrs, orders } => write!(f, "vr={vrs:?}, order={orders:?}"),
            Op::SetTime(t) => write!(f, "{t:?}"),
            Op::SetContinuousStates(x) => write!(f, "{}, nx={}", floats(x), x.len()),
            Op::GetDerivatives(n)
            | Op::GetEventIndicators(n)
            | Op::GetContinuousStates(n)
            | Op::GetNominals(n) => write!(f, "n={n}"),
            Op::CompletedIntegratorStep { no_set_prior } => {
                write!(f, "noSetFMUStatePriorToCurrentPoint={no_set_prior}")
            }
            _ => Ok(()),
        }
    }
}

/// What a call returned.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Outcome {
    /// The raw status; `None` for a void function or an instantiation.
    pub status: Option<i32>,
    /// Instantiation: whether an instance came back.
    pub instance: Option<bool>,
    /// Real values the call wrote (reads, derivatives, event indicators, status values).
    pub reals: Vec<f64>,
    /// FMI 3.0 fmi3DoStep: lastSuccessfulTime and earlyReturn; FMI 2.0: the time of
    /// fmi2GetRealStatus.
    pub last_successful_time: Option<f64>,
    /// Calls made from inside the intermediate-update callback during this call.
    pub reentries: Vec<ReentryResult>,
    /// Call not made (no instance, an empty slot): why.
    pub skipped: Option<&'static str>,
}

/// A call made from inside the intermediate-update callback.
#[derive(Debug, Clone, PartialEq)]
pub struct ReentryResult {
    pub call: Reentry,
    pub status: i32,
    pub get_allowed: bool,
    pub set_requested: bool,
    pub time: f64,
}

/// The bytes `source` stands for. `None`: it names a buffer that does not exist.
pub fn materialize(source: &Bytes, buffers: &[Vec<u8>], foreign: &[u8]) -> Option<Vec<u8>> {
    let own = |i: usize| buffers.get(i).cloned();
    Some(match source {
        Bytes::Own(i) => own(*i)?,
        Bytes::Foreign => foreign.to_vec(),
        Bytes::Flipped(i, flips) => {
            let mut b = own(*i)?;
            if !b.is_empty() {
                for &(at, xor) in flips {
                    let pos = usize::from(at) * (b.len() - 1) / usize::from(u16::MAX);
                    b[pos] ^= xor.max(1);
                }
            }
            b
        }
        Bytes::Truncated(i, fraction) => {
            let mut b = own(*i)?;
            b.truncate(b.len() * usize::from(*fraction) / 256);
            b
        }
        Bytes::Extended(i, extra) => {
            let mut b = own(*i)?;
            b.resize(b.len() + extra, 0);
            b
        }
        Bytes::Random(len, seed) => {
            let mut rng = super::generator::Rng::new(*seed);
            (0..*len).map(|_| rng.next_u64() as u8).collect()
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typed_names_exist_for_every_type_of_each_version() {
        let v2 = FmiVersion::Fmi2;
        let v3 = FmiVersion::Fmi3;
        let get = |v, ty| Op::Get { ty, vrs: vec![] }.name(v);
        assert_eq!(get(v2, Ty::Float64), "fmi2GetReal");
        assert_eq!(get(v2, Ty::Int32), "fmi2GetInteger");
        assert_eq!(get(v3, Ty::Binary), "fmi3GetBinary");
        assert_eq!(get(v3, Ty::Int64), "fmi3GetInt64");
        for ty in [
            Ty::Float64,
            Ty::Float32,
            Ty::Int32,
            Ty::Int64,
            Ty::Boolean,
            Ty::String,
            Ty::Binary,
        ] {
            for v in [v2, v3] {
                assert_ne!(get(v, ty), "fmi?Unknown");
            }
        }
    }

    #[test]
    fn corrupted_bytes_differ_from_their_source_and_stay_in_bounds() {
        let buffers = vec![vec![7u8; 100]];
        let flipped = materialize(
            &Bytes::Flipped(0, vec![(0, 1), (u16::MAX, 0x80)]),
            &buffers,
            &[],
        )
        .unwrap();
        assert_eq!(flipped.len(), 100);
        assert_eq!(flipped[0], 6);
        assert_eq!(flipped[99], 0x87);
        assert_eq!(
            materialize(&Bytes::Truncated(0, 128), &buffers, &[])
                .unwrap()
                .len(),
            50
        );
        assert_eq!(
            materialize(&Bytes::Extended(0, 3), &buffers, &[])
                .unwrap()
                .len(),
            103
        );
        assert_eq!(materialize(&Bytes::Own(1), &buffers, &[]), None);
        assert_eq!(
            materialize(&Bytes::Random(10, 5), &buffers, &[]),
            materialize(&Bytes::Random(10, 5), &buffers, &[])
        );
    }
}
