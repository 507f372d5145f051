//! The sequence generator: a seeded PRNG of its own (splitmix64 seeding xoshiro256**, so that
//! a seed means the same sequence on every platform and release) and the choice of the next
//! call from the judged phase. Mostly legal calls, so that deep states are reached, with
//! occasional calls the phase does not allow; values biased towards the start values of the
//! model description, with extreme perturbations.

use super::call::{Bytes, Op, Outcome, Reentry, Token, Ty};
use super::judge::Phase;
use crate::import::{
    Causality, Fmi3Type, FmiVersion, Initial, ModelDescription, Variability, VariableType,
};

/// One step of splitmix64 (Steele, Lea, Flood): advances `x`, returns the mixed value.
pub fn splitmix64(x: &mut u64) -> u64 {
    *x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *x;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// xoshiro256** (Blackman, Vigna), seeded by splitmix64.
#[derive(Debug, Clone)]
pub struct Rng {
    s: [u64; 4],
}

impl Rng {
    pub fn new(seed: u64) -> Rng {
        let mut x = seed;
        Rng {
            s: [
                splitmix64(&mut x),
                splitmix64(&mut x),
                splitmix64(&mut x),
                splitmix64(&mut x),
            ],
        }
    }

    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in `0..n` (0 for n = 0).
    pub fn below(&mut self, n: usize) -> usize {
        ((u128::from(self.next_u64()) * n as u128) >> 64) as usize
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }

    /// An element of a non-empty slice (`fallback` for an empty one).
    pub fn pick<T: Copy>(&mut self, items: &[T], fallback: T) -> T {
        if items.is_empty() {
            fallback
        } else {
            items[self.below(items.len())]
        }
    }
}

/// The seed of sequence `index` of a run with `seed`: each sequence can be re-run alone.
pub fn sequence_seed(seed: u64, index: u64) -> u64 {
    let mut x = seed;
    let a = splitmix64(&mut x);
    let mut y = a ^ index.wrapping_mul(0xd1b5_4a32_d192_ed03);
    splitmix64(&mut y)
}

/// Values that break arithmetic: zeros, subnormals, the largest finite numbers, infinities,
/// NaN, and magnitudes far outside any physical range.
pub const EXTREMES: &[f64] = &[
    0.0,
    -0.0,
    5e-324,
    -5e-324,
    2.2250738585072014e-308,
    -2.2250738585072014e-308,
    1e-300,
    1e300,
    -1e300,
    1.7e308,
    -1.7e308,
    f64::MAX,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::NAN,
    1e9,
    -1e9,
    1e20,
    -1e20,
    1e6,
    -1.0,
];

/// A variable of the model description, as the generator uses it.
#[derive(Debug, Clone, PartialEq)]
pub struct Var {
    pub vr: u32,
    pub name: String,
    pub ty: Ty,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub start: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

/// What the fuzzer knows of a model: from its modelDescription.xml only.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelInfo {
    pub version: FmiVersion,
    pub model: String,
    pub token: String,
    pub vars: Vec<Var>,
    pub model_exchange: bool,
    pub n_states: usize,
    pub n_indicators: usize,
    /// Value references of the state derivatives, in state order.
    pub derivative_vrs: Vec<u32>,
    pub state_vrs: Vec<u32>,
    pub step: f64,
    pub stop: f64,
    pub has_event_mode: bool,
    pub early_return: bool,
    pub intermediate_update: bool,
    pub structural_parameters: bool,
    pub categories: Vec<String>,
}

impl ModelInfo {
    pub fn from_description(d: &ModelDescription) -> ModelInfo {
        let vars = d
            .variables
            .iter()
            .filter(|v| v.alias_of.is_none())
            .filter_map(|v| {
                let ty = match (d.fmi, v.fmi3_type) {
                    (FmiVersion::Fmi3, Some(t)) => match t {
                        Fmi3Type::Float64 => Ty::Float64,
                        Fmi3Type::Float32 => Ty::Float32,
                        Fmi3Type::Int32 => Ty::Int32,
                        Fmi3Type::Int64 | Fmi3Type::Enumeration => Ty::Int64,
                        Fmi3Type::Boolean => Ty::Boolean,
                        Fmi3Type::String => Ty::String,
                        _ => return None,
                    },
                    _ => match v.ty {
                        VariableType::Real => Ty::Float64,
                        VariableType::Integer | VariableType::Enumeration => Ty::Int32,
                        VariableType::Boolean => Ty::Boolean,
                        VariableType::String => Ty::String,
                    },
                };
                Some(Var {
                    vr: v.value_reference,
                    name: v.name.clone(),
                    ty,
                    causality: v.causality,
                    variability: v.variability,
                    initial: v.initial,
                    start: v.start.as_ref().and_then(|s| s.as_f64()),
                    min: v.min,
                    max: v.max,
                })
            })
            .collect();
        let vr_of = |i: usize| d.variables.get(i).map(|v| v.value_reference);
        let derivative_vrs: Vec<u32> = d
            .derivatives
            .iter()
            .filter_map(|u| vr_of(u.variable))
            .collect();
        let state_vrs: Vec<u32> = d
            .derivatives
            .iter()
            .filter_map(|u| d.variables.get(u.variable).and_then(|v| v.derivative))
            .filter_map(vr_of)
            .collect();
        let cs = d.co_simulation.as_ref();
        ModelInfo {
            version: d.fmi,
            model: d.model_name.clone(),
            token: d.guid.clone(),
            vars,
            model_exchange: d.model_exchange_identifier.is_some(),
            n_states: d.derivatives.len(),
            n_indicators: d.number_of_event_indicators as usize,
            derivative_vrs,
            state_vrs,
            step: d
                .default_experiment
                .step_size
                .filter(|h| h.is_finite() && *h > 0.0)
                .unwrap_or(1e-3),
            stop: d
                .default_experiment
                .stop_time
                .filter(|t| t.is_finite())
                .unwrap_or(1.0),
            has_event_mode: cs.is_some_and(|c| c.has_event_mode),
            early_return: cs.is_some_and(|c| c.might_return_early_from_do_step),
            intermediate_update: cs.is_some_and(|c| c.provides_intermediate_update),
            structural_parameters: d
                .variables
                .iter()
                .any(|v| v.causality == Causality::StructuralParameter),
            categories: d.log_categories.iter().map(|c| c.name.clone()).collect(),
        }
    }

    pub fn of(&self, ty: Ty) -> impl Iterator<Item = &Var> {
        self.vars.iter().filter(move |v| v.ty == ty)
    }

    /// Value references of the Real (Float64) outputs, read after every successful call.
    pub fn real_outputs(&self) -> Vec<u32> {
        self.of(Ty::Float64)
            .filter(|v| v.causality == Causality::Output)
            .map(|v| v.vr)
            .collect()
    }

    /// Value references of the Real variables that change during a run (not parameters or
    /// constants): what the continuation check compares.
    pub fn real_variables(&self) -> Vec<u32> {
        self.of(Ty::Float64)
            .filter(|v| {
                !matches!(
                    v.causality,
                    Causality::Parameter
                        | Causality::CalculatedParameter
                        | Causality::StructuralParameter
                        | Causality::Independent
                ) && v.variability != Variability::Constant
            })
            .map(|v| v.vr)
            .collect()
    }

    pub fn types(&self) -> Vec<Ty> {
        match self.version {
            FmiVersion::Fmi2 => vec![Ty::Float64, Ty::Int32, Ty::Boolean, Ty::String],
            FmiVersion::Fmi3 => vec![
                Ty::Float64,
                Ty::Float32,
                Ty::Int32,
                Ty::Int64,
                Ty::Boolean,
                Ty::String,
                Ty::Binary,
            ],
        }
    }
}

/// Kinds of calls, to choose among before building the arguments.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum K {
    Instantiate,
    DebugLogging,
    Setup,
    EnterInit,
    ExitInit,
    EnterConfig,
    ExitConfig,
    Terminate,
    Reset,
    Free,
    Get,
    SetStart,
    SetInput,
    DoStep,
    CancelStep,
    Status,
    GetState,
    SetState,
    FreeState,
    Serialize,
    Deserialize,
    DirDeriv,
    Adjoint,
    InputDerivs,
    OutputDerivs,
    SetTime,
    SetStates,
    GetDerivs,
    GetIndicators,
    GetStates,
    Nominals,
    EnterEvent,
    UpdateDiscrete,
    EnterCt,
    Completed,
    EnterStep,
}

/// Every kind a version and interface has (the pool of deliberately illegal calls).
fn all_kinds(v3: bool, me: bool) -> Vec<K> {
    use K::*;
    let mut k = vec![
        DebugLogging,
        EnterInit,
        ExitInit,
        Terminate,
        Reset,
        Get,
        SetStart,
        SetInput,
        GetState,
        SetState,
        FreeState,
        Serialize,
        Deserialize,
        DirDeriv,
    ];
    if v3 {
        k.extend([EnterConfig, ExitConfig, Adjoint, UpdateDiscrete, EnterEvent]);
    } else {
        k.push(Setup);
    }
    if me {
        k.extend([
            SetTime,
            SetStates,
            GetDerivs,
            GetIndicators,
            GetStates,
            Nominals,
            EnterEvent,
            EnterCt,
            Completed,
            UpdateDiscrete,
        ]);
    } else {
        k.extend([DoStep, OutputDerivs]);
        if v3 {
            k.push(EnterStep);
        } else {
            k.extend([Status, CancelStep, InputDerivs]);
        }
    }
    k
}

/// The generator of one sequence.
#[derive(Debug)]
pub struct Generator<'a> {
    rng: Rng,
    model: &'a ModelInfo,
    pub model_exchange: bool,
    pub event_mode_used: bool,
    pub early_return_allowed: bool,
    pub reentry: Option<(Reentry, bool)>,
    /// Number of calls of the sequence.
    pub length: usize,
    t: f64,
    states: Vec<f64>,
    derivatives: Vec<f64>,
    slots_used: [bool; 3],
    /// Slots that hold a pointer of a freed instance (kept, as a careless host keeps them).
    dangling: [bool; 3],
    /// Whether the current instance has issued an FMU state. Until it has, a dangling pointer
    /// is refused whatever its address; after, the allocator may have handed that address to
    /// one of its states, and the call's outcome would depend on the allocator, so that a
    /// replay could differ from the run: dangling slots are then left alone.
    issued: bool,
    buffers: usize,
}

/// How often a call the phase does not allow is made.
const ILLEGAL: f64 = 0.06;

impl<'a> Generator<'a> {
    pub fn new(model: &'a ModelInfo, seed: u64) -> Generator<'a> {
        let mut rng = Rng::new(seed);
        let length = if rng.chance(0.5) {
            5 + rng.below(36)
        } else {
            5 + rng.below(196)
        };
        let model_exchange = model.model_exchange && rng.chance(0.35);
        let v3_cs = model.version == FmiVersion::Fmi3 && !model_exchange;
        let early_return_allowed = v3_cs && model.early_return && rng.chance(0.5);
        let reentry = if early_return_allowed && model.intermediate_update && rng.chance(0.6) {
            Some((rng.pick(&Reentry::ALL, Reentry::DoStep), rng.chance(0.2)))
        } else {
            None
        };
        let event_mode_used = v3_cs && model.has_event_mode && rng.chance(0.3);
        Generator {
            rng,
            model,
            model_exchange,
            event_mode_used,
            early_return_allowed,
            reentry,
            length,
            t: 0.0,
            states: vec![0.0; model.n_states],
            derivatives: vec![0.0; model.n_states],
            slots_used: [false; 3],
            dangling: [false; 3],
            issued: false,
            buffers: 0,
        }
    }

    /// The next call in `phase`.
    pub fn next(&mut self, phase: Phase) -> Op {
        let v3 = self.model.version == FmiVersion::Fmi3;
        let kind = if phase == Phase::NoInstance {
            K::Instantiate
        } else if phase == Phase::Unknown || self.rng.chance(ILLEGAL) {
            if self.rng.chance(0.4) {
                return self.probe(v3);
            }
            let all = all_kinds(v3, self.model_exchange);
            self.rng.pick(&all, K::Reset)
        } else {
            let menu = self.menu(phase, v3);
            let total: u32 = menu.iter().map(|(w, _)| w).sum();
            let mut r = self.rng.below(total as usize) as u32;
            let mut chosen = K::Reset;
            for &(w, k) in &menu {
                if r < w {
                    chosen = k;
                    break;
                }
                r -= w;
            }
            chosen
        };
        self.build(kind, phase)
    }

    /// A call that does nothing but ask for the state: a get or set of any type with no
    /// value reference, or (FMI 2.0 Co-Simulation) a status query. Wrong states must be
    /// refused at any size.
    fn probe(&mut self, v3: bool) -> Op {
        let types = self.model.types();
        let ty = self.rng.pick(&types, Ty::String);
        match self.rng.below(3) {
            0 => Op::Get {
                ty,
                vrs: Vec::new(),
            },
            1 => Op::Set {
                ty,
                vrs: Vec::new(),
                values: Vec::new(),
                texts: Vec::new(),
            },
            _ if !v3 && !self.model_exchange => self.build(K::Status, Phase::Unknown),
            _ => Op::Get {
                ty,
                vrs: Vec::new(),
            },
        }
    }

    /// Weighted legal calls of a phase.
    fn menu(&self, phase: Phase, v3: bool) -> Vec<(u32, K)> {
        use K::*;
        let me = self.model_exchange;
        let mut m: Vec<(u32, K)> = match phase {
            Phase::NoInstance => vec![(1, Instantiate)],
            Phase::Instantiated => {
                let mut m = vec![
                    (4, SetStart),
                    (5, EnterInit),
                    (1, GetState),
                    (1, SetState),
                    (1, Serialize),
                    (1, Deserialize),
                    (1, DebugLogging),
                    (1, Reset),
                    (1, Free),
                ];
                if !v3 {
                    m.push((2, Setup));
                }
                m
            }
            Phase::Configuration => vec![(3, ExitConfig), (1, Reset)],
            Phase::Initialization => {
                let mut m = vec![
                    (5, SetStart),
                    (2, SetInput),
                    (3, Get),
                    (6, ExitInit),
                    (1, DirDeriv),
                    (1, GetState),
                    (1, Serialize),
                    (1, Reset),
                ];
                if v3 && me {
                    m.extend([(1, GetDerivs), (1, GetIndicators), (1, GetStates)]);
                }
                m
            }
            Phase::Stepping => {
                let mut m = vec![
                    (14, DoStep),
                    (4, SetInput),
                    (2, Get),
                    (1, SetStart),
                    (1, GetState),
                    (1, SetState),
                    (1, Serialize),
                    (1, Deserialize),
                    (1, DirDeriv),
                    (1, OutputDerivs),
                    (1, Terminate),
                    (1, Reset),
                ];
                if v3 {
                    m.push((1, Adjoint));
                    if self.event_mode_used {
                        m.push((1, EnterEvent));
                    }
                } else {
                    m.extend([(2, Status), (1, InputDerivs)]);
                }
                m
            }
            Phase::StepInProgress => vec![(2, Status), (1, CancelStep)],
            Phase::StepFailed => vec![
                (5, Status),
                (2, Get),
                (2, Terminate),
                (2, Reset),
                (1, SetState),
                (1, Free),
            ],
            Phase::EventMode if !me => vec![
                (6, EnterStep),
                (2, UpdateDiscrete),
                (1, Get),
                (1, SetInput),
                (1, Terminate),
            ],
            Phase::EventMode => vec![
                (5, UpdateDiscrete),
                (6, EnterCt),
                (2, Get),
                (1, SetInput),
                (1, GetDerivs),
                (1, GetIndicators),
                (1, GetStates),
                (1, GetState),
                (1, Serialize),
                (1, Terminate),
            ],
            Phase::ContinuousTime => vec![
                (6, SetTime),
                (6, SetStates),
                (5, GetDerivs),
                (3, GetIndicators),
                (4, Completed),
                (2, EnterEvent),
                (2, Get),
                (2, SetInput),
                (1, GetStates),
                (1, Nominals),
                (1, DirDeriv),
                (1, GetState),
                (1, SetState),
                (1, Terminate),
            ],
            Phase::Terminated => vec![
                (2, Get),
                (4, Reset),
                (2, Free),
                (1, GetState),
                (1, SetState),
                (1, Serialize),
            ],
            Phase::Error => vec![(4, Reset), (2, SetState), (2, Get), (2, Free)],
            Phase::Fatal | Phase::Unknown => vec![(1, Reset)],
        };
        if phase == Phase::Stepping && self.model_exchange {
            // A Model Exchange instance has no step: only its reads apply.
            m.retain(|(_, k)| !matches!(k, DoStep | Status | OutputDerivs | InputDerivs));
        }
        m
    }

    fn build(&mut self, kind: K, phase: Phase) -> Op {
        let v3 = self.model.version == FmiVersion::Fmi3;
        match kind {
            K::Instantiate => {
                let token = match self.rng.below(100) {
                    0..=91 => Token::Right,
                    92..=94 => Token::Wrong,
                    95..=97 => Token::Empty,
                    _ => Token::Null,
                };
                Op::Instantiate {
                    model_exchange: self.model_exchange,
                    token,
                    visible: self.rng.chance(0.1),
                    logging_on: self.rng.chance(0.3),
                    event_mode_used: self.event_mode_used,
                    early_return_allowed: self.early_return_allowed,
                    reentry: self.reentry,
                }
            }
            K::DebugLogging => {
                let mut categories = Vec::new();
                match self.rng.below(3) {
                    0 => {}
                    1 => {
                        for _ in 0..1 + self.rng.below(3) {
                            let n = self.model.categories.len();
                            if n > 0 {
                                categories.push(self.model.categories[self.rng.below(n)].clone());
                            }
                        }
                    }
                    _ => categories.push("noSuchCategory".into()),
                }
                Op::SetDebugLogging {
                    on: self.rng.chance(0.6),
                    categories,
                }
            }
            K::Setup | K::EnterInit => {
                let tolerance = match self.rng.below(6) {
                    0..=2 => None,
                    3 | 4 => Some(1e-6),
                    _ => Some(self.extreme()),
                };
                let start = if self.rng.chance(0.9) {
                    0.0
                } else {
                    self.rng
                        .pick(&[1.0, -1.0, 1e300, f64::NAN, f64::INFINITY, 1e-300], 0.0)
                };
                let stop = match self.rng.below(6) {
                    0..=2 => None,
                    3 | 4 => Some(self.model.stop),
                    _ => Some(start - 1.0),
                };
                if kind == K::Setup {
                    Op::SetupExperiment {
                        tolerance,
                        start,
                        stop,
                    }
                } else {
                    Op::EnterInitializationMode {
                        tolerance,
                        start,
                        stop,
                    }
                }
            }
            K::ExitInit => Op::ExitInitializationMode,
            K::EnterConfig => Op::EnterConfigurationMode,
            K::ExitConfig => Op::ExitConfigurationMode,
            K::Terminate => Op::Terminate,
            K::Reset => Op::Reset,
            K::Free => Op::FreeInstance,
            K::Get => {
                let ty = self.pick_type();
                let vrs = self.pick_vrs(ty, phase, None);
                Op::Get { ty, vrs }
            }
            K::SetStart | K::SetInput => {
                let ty = self.pick_type();
                let settable = |v: &Var| match kind {
                    K::SetInput => {
                        v.causality == Causality::Input
                            || (v.causality == Causality::Parameter
                                && v.variability == Variability::Tunable)
                    }
                    _ => {
                        v.variability != Variability::Constant
                            && matches!(
                                v.initial,
                                Some(Initial::Exact) | Some(Initial::Approx) | None
                            )
                            && matches!(v.causality, Causality::Parameter | Causality::Input)
                    }
                };
                let vrs = self.pick_vrs(ty, phase, Some(&settable));
                let vars: Vec<Var> = vrs
                    .iter()
                    .map(|vr| {
                        self.model
                            .of(ty)
                            .find(|v| v.vr == *vr)
                            .cloned()
                            .unwrap_or(Var {
                                vr: *vr,
                                name: String::new(),
                                ty,
                                causality: Causality::Local,
                                variability: Variability::Continuous,
                                initial: None,
                                start: None,
                                min: None,
                                max: None,
                            })
                    })
                    .collect();
                let values = vars.iter().map(|v| self.value(v, v3)).collect();
                let texts = vars.iter().map(|_| self.text(ty)).collect();
                Op::Set {
                    ty,
                    vrs,
                    values,
                    texts,
                }
            }
            K::DoStep => {
                let (t, h) = self.step();
                Op::DoStep {
                    t,
                    h,
                    no_set_prior: self.rng.chance(0.8),
                }
            }
            K::CancelStep => Op::CancelStep,
            K::Status => {
                const FUNCTIONS: [(&str, i32); 5] = [
                    ("fmi2GetStatus", 0),
                    ("fmi2GetRealStatus", 2),
                    ("fmi2GetIntegerStatus", 0),
                    ("fmi2GetBooleanStatus", 3),
                    ("fmi2GetStringStatus", 1),
                ];
                let (function, kind) = self.rng.pick(&FUNCTIONS, FUNCTIONS[1]);
                let kind = if self.rng.chance(0.7) {
                    kind
                } else {
                    self.rng.pick(&[0, 1, 2, 3, -1, 7, i32::MAX], 0)
                };
                Op::Status { function, kind }
            }
            K::GetState => {
                let s = self.rng.below(3);
                Op::GetFmuState(self.settled(s))
            }
            K::SetState => Op::SetFmuState(self.used_slot()),
            K::FreeState => Op::FreeFmuState(self.used_slot()),
            K::Serialize => Op::Serialize(self.used_slot()),
            K::Deserialize => {
                let own = self.buffers.saturating_sub(1 + self.rng.below(2));
                let bytes = match self.rng.below(100) {
                    _ if self.buffers == 0 => {
                        if self.rng.chance(0.5) {
                            Bytes::Foreign
                        } else {
                            Bytes::Random(self.rng.below(300), self.rng.next_u64())
                        }
                    }
                    0..=54 => Bytes::Own(own),
                    55..=69 => Bytes::Foreign,
                    70..=81 => {
                        let flips = (0..1 + self.rng.below(4))
                            .map(|_| (self.rng.next_u64() as u16, self.rng.next_u64() as u8))
                            .collect();
                        Bytes::Flipped(own, flips)
                    }
                    82..=89 => Bytes::Truncated(own, self.rng.next_u64() as u8),
                    90..=94 => Bytes::Extended(own, 1 + self.rng.below(64)),
                    _ => Bytes::Random(self.rng.below(4096), self.rng.next_u64()),
                };
                let slot = self.rng.below(3);
                Op::Deserialize {
                    bytes,
                    slot: self.settled(slot),
                }
            }
            K::DirDeriv | K::Adjoint => {
                let unknowns: Vec<u32> =
                    if self.model.derivative_vrs.is_empty() || self.rng.chance(0.5) {
                        self.model.real_outputs()
                    } else {
                        self.model.derivative_vrs.clone()
                    };
                let knowns: Vec<u32> = if !self.model.state_vrs.is_empty() && self.rng.chance(0.6) {
                    self.model.state_vrs.clone()
                } else {
                    self.model
                        .of(Ty::Float64)
                        .filter(|v| matches!(v.causality, Causality::Input | Causality::Parameter))
                        .map(|v| v.vr)
                        .take(3)
                        .collect()
                };
                let unknowns = self.subset(unknowns);
                let knowns = self.subset(knowns);
                let n = if kind == K::Adjoint {
                    unknowns.len()
                } else {
                    knowns.len()
                };
                let seeds = (0..n)
                    .map(|_| {
                        if self.rng.chance(0.6) {
                            1.0
                        } else {
                            self.extreme()
                        }
                    })
                    .collect();
                if kind == K::Adjoint {
                    Op::AdjointDerivative {
                        unknowns,
                        knowns,
                        seeds,
                    }
                } else {
                    Op::DirectionalDerivative {
                        unknowns,
                        knowns,
                        seeds,
                    }
                }
            }
            K::InputDerivs => {
                let vrs: Vec<u32> = self
                    .model
                    .of(Ty::Float64)
                    .filter(|v| v.causality == Causality::Input)
                    .map(|v| v.vr)
                    .collect();
                let vrs = self.subset(vrs);
                let orders = vrs.iter().map(|_| self.order()).collect();
                let values = vrs
                    .iter()
                    .map(|_| {
                        if self.rng.chance(0.6) {
                            self.rng.unit() - 0.5
                        } else {
                            self.extreme()
                        }
                    })
                    .collect();
                Op::SetRealInputDerivatives {
                    vrs,
                    orders,
                    values,
                }
            }
            K::OutputDerivs => {
                let vrs = self.subset(self.model.real_outputs());
                let orders = vrs.iter().map(|_| self.order()).collect();
                Op::GetOutputDerivatives { vrs, orders }
            }
            K::SetTime => {
                let h = self.me_step();
                Op::SetTime(self.t + h)
            }
            K::SetStates => {
                let n = self.count(self.model.n_states);
                let h = self.model.step;
                let mut x: Vec<f64> = (0..n)
                    .map(|i| {
                        let x = self.states.get(i).copied().unwrap_or(0.0);
                        x + h * self.derivatives.get(i).copied().unwrap_or(0.0)
                    })
                    .collect();
                if !x.is_empty() && self.rng.chance(0.2) {
                    let i = self.rng.below(x.len());
                    x[i] = if self.rng.chance(0.5) {
                        self.rng
                            .pick(&[1e300, -1e300, 1.7e308, 1e20, -1e20, 1e150], 1e300)
                    } else {
                        self.extreme()
                    };
                }
                Op::SetContinuousStates(x)
            }
            K::GetDerivs => Op::GetDerivatives(self.count(self.model.n_states)),
            K::GetIndicators => Op::GetEventIndicators(self.count(self.model.n_indicators)),
            K::GetStates => Op::GetContinuousStates(self.count(self.model.n_states)),
            K::Nominals => Op::GetNominals(self.count(self.model.n_states)),
            K::EnterEvent => Op::EnterEventMode,
            K::UpdateDiscrete => Op::UpdateDiscreteStates,
            K::EnterCt => Op::EnterContinuousTimeMode,
            K::Completed => Op::CompletedIntegratorStep {
                no_set_prior: self.rng.chance(0.9),
            },
            K::EnterStep => Op::EnterStepMode,
        }
    }

    /// Updates what the generator knows (time, states, FMU-state slots) from a call's result.
    pub fn observe(&mut self, op: &Op, outcome: &Outcome, succeeded: bool) {
        match op {
            // FMI 2.0 takes the start time from fmi2SetupExperiment, FMI 3.0 from
            // fmi3EnterInitializationMode.
            Op::SetupExperiment { start, .. } | Op::EnterInitializationMode { start, .. }
                if succeeded
                    && (self.model.version == FmiVersion::Fmi3
                        || matches!(op, Op::SetupExperiment { .. })) =>
            {
                self.t = *start;
            }
            Op::Reset | Op::Instantiate { .. } if succeeded || outcome.instance == Some(true) => {
                self.t = 0.0;
                if matches!(op, Op::Instantiate { .. }) {
                    self.issued = false;
                }
            }
            Op::DoStep { h, .. } => {
                if let Some(t) = outcome.last_successful_time.filter(|t| t.is_finite()) {
                    self.t = t;
                } else if succeeded {
                    self.t += h;
                }
            }
            Op::Status { .. } if succeeded => {
                if let Some(t) = outcome.last_successful_time.filter(|t| t.is_finite()) {
                    self.t = t;
                }
            }
            Op::SetTime(t) if succeeded => self.t = *t,
            Op::GetContinuousStates(_) if succeeded => self.states = outcome.reals.clone(),
            Op::GetDerivatives(_) if succeeded => self.derivatives = outcome.reals.clone(),
            Op::SetContinuousStates(x) if succeeded => self.states = x.clone(),
            Op::GetFmuState(s) | Op::Deserialize { slot: s, .. } if succeeded => {
                self.slots_used[*s] = true;
                self.dangling[*s] = false;
                self.issued = true;
            }
            Op::FreeFmuState(s) if succeeded => {
                self.slots_used[*s] = false;
                self.dangling[*s] = false;
            }
            Op::FreeInstance => {
                for s in 0..3 {
                    self.dangling[s] |= self.slots_used[s];
                }
            }
            Op::Serialize(_) if succeeded => self.buffers += 1,
            _ => {}
        }
    }

    fn extreme(&mut self) -> f64 {
        self.rng.pick(EXTREMES, f64::NAN)
    }

    fn used_slot(&mut self) -> usize {
        let used: Vec<usize> = (0..3).filter(|&s| self.slots_used[s]).collect();
        let s = if used.is_empty() || self.rng.chance(0.1) {
            self.rng.below(3)
        } else {
            self.rng.pick(&used, 0)
        };
        self.settled(s)
    }

    /// `s`, or the next slot that does not dangle where the current instance has issued a
    /// state ([`Generator::issued`]); the same random draws either way, so that sequences
    /// that never meet the case are unchanged.
    fn settled(&self, s: usize) -> usize {
        if !(self.issued && self.dangling[s]) {
            return s;
        }
        (1..3)
            .map(|k| (s + k) % 3)
            .find(|&o| !self.dangling[o])
            .unwrap_or(s)
    }

    fn pick_type(&mut self) -> Ty {
        if self.rng.chance(0.75) && self.model.of(Ty::Float64).next().is_some() {
            Ty::Float64
        } else {
            let types = self.model.types();
            self.rng.pick(&types, Ty::Float64)
        }
    }

    /// Value references for a get or set: declared ones (of the filter when given), all of the
    /// type, none (`nvr = 0`), or references the model does not have.
    fn pick_vrs(
        &mut self,
        ty: Ty,
        phase: Phase,
        filter: Option<&dyn Fn(&Var) -> bool>,
    ) -> Vec<u32> {
        let mut pool: Vec<u32> = self
            .model
            .of(ty)
            .filter(|v| filter.is_none_or(|f| f(v)))
            .map(|v| v.vr)
            .collect();
        if pool.is_empty() {
            pool = self.model.of(ty).map(|v| v.vr).collect();
        }
        let empty = if matches!(
            phase,
            Phase::Instantiated | Phase::Terminated | Phase::Error
        ) {
            0.3
        } else {
            0.1
        };
        let r = self.rng.unit();
        if pool.is_empty() || r < empty {
            return Vec::new();
        }
        if r < empty + 0.05 {
            let other = self
                .model
                .vars
                .iter()
                .find(|v| v.ty != ty)
                .map_or(7, |v| v.vr);
            return vec![self.rng.pick(&[u32::MAX, 1_000_000, other], u32::MAX)];
        }
        if r < empty + 0.15 {
            return pool;
        }
        let n = 1 + self.rng.below(3.min(pool.len()));
        (0..n).map(|_| self.rng.pick(&pool, 0)).collect()
    }

    fn subset(&mut self, vrs: Vec<u32>) -> Vec<u32> {
        if vrs.is_empty() || self.rng.chance(0.5) {
            return vrs;
        }
        let n = 1 + self.rng.below(vrs.len());
        (0..n).map(|_| self.rng.pick(&vrs, 0)).collect()
    }

    /// A numeric value for `var`: its start value, a perturbation of it (also of a zero
    /// start), a declared bound, or an extreme.
    fn value(&mut self, var: &Var, v3: bool) -> f64 {
        let start = var.start.unwrap_or(0.0);
        match var.ty {
            Ty::Float64 | Ty::Float32 => {
                let r = self.rng.unit();
                if r < 0.35 {
                    start
                } else if r < 0.62 {
                    start * (0.5 + self.rng.unit()) + (self.rng.unit() - 0.5) * 0.2
                } else if r < 0.70 {
                    let bounds: Vec<f64> = [var.min, var.max].into_iter().flatten().collect();
                    self.rng.pick(&bounds, -start)
                } else {
                    self.extreme()
                }
            }
            Ty::Boolean => {
                if v3 || self.rng.chance(0.9) {
                    self.rng.below(2) as f64
                } else {
                    self.rng.pick(&[2.0, -1.0], 2.0)
                }
            }
            _ => {
                if self.rng.chance(0.5) {
                    start
                } else if self.rng.chance(0.4) {
                    start + self.rng.pick(&[-1.0, 1.0], 1.0)
                } else {
                    self.rng.pick(
                        &[
                            0.0,
                            -1.0,
                            999.0,
                            f64::from(i32::MAX),
                            f64::from(i32::MIN),
                            9.2e18,
                            -9.2e18,
                        ],
                        0.0,
                    )
                }
            }
        }
    }

    fn text(&mut self, ty: Ty) -> String {
        if !matches!(ty, Ty::String | Ty::Binary) {
            return String::new();
        }
        match self.rng.below(6) {
            0 => String::new(),
            1 => "x".into(),
            2 => "a".repeat(4096),
            3 => "\u{e9}\u{1F600}\u{7f}".into(),
            4 => "%s%n%d%%".into(),
            _ => "0".into(),
        }
    }

    /// (currentCommunicationPoint, communicationStepSize) of a step.
    fn step(&mut self) -> (f64, f64) {
        let h0 = self.model.step;
        let t = self.t;
        let long = self.reentry.is_some();
        let r = self.rng.unit();
        if r < if long { 0.55 } else { 0.72 } {
            (t, h0 * self.rng.pick(&[1.0, 1.0, 1.0, 0.5, 2.0, 10.0], 1.0))
        } else if r < 0.82 {
            (t, self.rng.pick(&[0.05, 0.1, 0.5, 1.0, 5.0], 0.1))
        } else if r < 0.94 {
            let tiny = if t > 0.0 { t * 1e-17 } else { 1e-300 };
            let h = self.rng.pick(
                &[
                    0.0,
                    -h0,
                    f64::NAN,
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                    1e300,
                    1e6,
                    tiny,
                    5e-324,
                    f64::MAX,
                    1.7e308,
                ],
                0.0,
            );
            (t, h)
        } else {
            let wrong = self.rng.pick(
                &[t + 1.0, t - h0, f64::NAN, f64::INFINITY, -1.0, 1e300],
                f64::NAN,
            );
            (wrong, h0)
        }
    }

    /// A time increment for fmi2SetTime / fmi3SetTime.
    fn me_step(&mut self) -> f64 {
        let h0 = self.model.step;
        if self.rng.chance(0.85) {
            h0 * self.rng.pick(&[1.0, 1.0, 0.5, 2.0, 10.0], 1.0)
        } else {
            self.rng
                .pick(&[-h0, 0.0, f64::NAN, f64::INFINITY, 1e300, 1e6], 0.0)
        }
    }

    /// An array length: `n` mostly, one more or none sometimes.
    fn count(&mut self, n: usize) -> usize {
        match self.rng.below(20) {
            0 => n + 1,
            1 => 0,
            _ => n,
        }
    }

    fn order(&mut self) -> i32 {
        if self.rng.chance(0.8) {
            1
        } else {
            self.rng.pick(&[0, 2, 5, -1, i32::MAX], 0)
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    #[test]
    fn splitmix64_matches_the_reference_outputs() {
        // The first outputs of splitmix64 from state 0, as computed by its reference code.
        let mut x = 0u64;
        assert_eq!(splitmix64(&mut x), 0xe220_a839_7b1d_cdaf);
        assert_eq!(splitmix64(&mut x), 0x6e78_9e6a_a1b9_65f4);
        assert_eq!(splitmix64(&mut x), 0x06c4_5d18_8009_454f);
    }

    #[test]
    fn xoshiro_matches_the_reference_outputs() {
        // xoshiro256** seeded with four splitmix64 outputs from 42 (reference algorithm).
        let mut r = Rng::new(42);
        assert_eq!(r.next_u64(), 0x1578_0b2e_0c2e_c716);
        assert_eq!(r.next_u64(), 0x6104_d986_6d11_3a7e);
        assert_eq!(r.next_u64(), 0xae17_5332_39e4_99a1);
    }

    #[test]
    fn the_prng_is_deterministic_and_bounded() {
        let mut a = Rng::new(7);
        let mut b = Rng::new(7);
        let mut c = Rng::new(8);
        let xs: Vec<u64> = (0..100).map(|_| a.next_u64()).collect();
        let ys: Vec<u64> = (0..100).map(|_| b.next_u64()).collect();
        let zs: Vec<u64> = (0..100).map(|_| c.next_u64()).collect();
        assert_eq!(xs, ys);
        assert_ne!(xs, zs);
        let mut r = Rng::new(1);
        let mut seen = [false; 7];
        for _ in 0..10_000 {
            let k = r.below(7);
            assert!(k < 7);
            seen[k] = true;
            let u = r.unit();
            assert!((0.0..1.0).contains(&u));
        }
        assert!(seen.iter().all(|s| *s));
        assert_eq!(r.below(0), 0);
        assert_ne!(sequence_seed(1, 0), sequence_seed(1, 1));
        assert_ne!(sequence_seed(1, 0), sequence_seed(2, 0));
    }

    pub(crate) fn model() -> ModelInfo {
        let var = |vr, name: &str, causality, start| Var {
            vr,
            name: name.into(),
            ty: Ty::Float64,
            causality,
            variability: if causality == Causality::Parameter {
                Variability::Fixed
            } else {
                Variability::Continuous
            },
            initial: None,
            start,
            min: Some(0.0),
            max: Some(10.0),
        };
        ModelInfo {
            version: FmiVersion::Fmi2,
            model: "M".into(),
            token: "{t}".into(),
            vars: vec![
                var(0, "k", Causality::Parameter, Some(2.0)),
                var(1, "u", Causality::Input, Some(0.0)),
                var(2, "y", Causality::Output, None),
            ],
            model_exchange: true,
            n_states: 2,
            n_indicators: 1,
            derivative_vrs: vec![3, 4],
            state_vrs: vec![5, 6],
            step: 1e-3,
            stop: 1.0,
            has_event_mode: false,
            early_return: false,
            intermediate_update: false,
            structural_parameters: false,
            categories: vec!["logEvents".into()],
        }
    }

    #[test]
    fn the_generator_stays_within_its_bounds_and_repeats_itself() {
        let m = model();
        let phases = [
            Phase::NoInstance,
            Phase::Instantiated,
            Phase::Initialization,
            Phase::Stepping,
            Phase::StepFailed,
            Phase::EventMode,
            Phase::ContinuousTime,
            Phase::Terminated,
            Phase::Error,
            Phase::Unknown,
        ];
        for seed in 0..200 {
            let mut g = Generator::new(&m, seed);
            let mut h = Generator::new(&m, seed);
            assert!((5..=200).contains(&g.length), "{}", g.length);
            for i in 0..50 {
                let phase = phases[(seed as usize + i) % phases.len()];
                let op = g.next(phase);
                // Debug text, since NaN arguments are not equal to themselves.
                assert_eq!(
                    format!("{op:?}"),
                    format!("{:?}", h.next(phase)),
                    "seed {seed} call {i}"
                );
                if phase == Phase::NoInstance {
                    assert!(matches!(op, Op::Instantiate { .. }));
                }
                match &op {
                    Op::Set {
                        vrs, values, texts, ..
                    } => {
                        assert_eq!(vrs.len(), values.len());
                        assert_eq!(vrs.len(), texts.len());
                    }
                    Op::GetFmuState(s) | Op::SetFmuState(s) | Op::FreeFmuState(s) => {
                        assert!(*s < 3)
                    }
                    Op::SetContinuousStates(x) => assert!(x.len() <= m.n_states + 1),
                    Op::GetDerivatives(n) => assert!(*n <= m.n_states + 1),
                    Op::DirectionalDerivative { knowns, seeds, .. } => {
                        assert_eq!(knowns.len(), seeds.len())
                    }
                    _ => {}
                }
                assert!(!op.name(m.version).contains('?'), "{op:?}");
            }
        }
    }

    #[test]
    fn a_dangling_slot_is_left_alone_once_the_instance_has_issued_a_state() {
        let m = model();
        let mut g = Generator::new(&m, 3);
        let ok = Outcome::default();
        let made = Outcome {
            instance: Some(true),
            ..Outcome::default()
        };
        // Slots 0 and 2 hold pointers of an instance that is then freed.
        g.observe(&Op::GetFmuState(0), &ok, true);
        g.observe(&Op::GetFmuState(2), &ok, true);
        g.observe(&Op::FreeInstance, &ok, true);
        let instantiate = g.next(Phase::NoInstance);
        g.observe(&instantiate, &made, true);
        assert_eq!(g.dangling, [true, false, true]);
        // Until the new instance issues a state, every slot may be used: the FMU refuses the
        // dangling pointers whatever their addresses.
        assert!(!g.issued);
        assert_eq!((g.settled(0), g.settled(2)), (0, 2));
        // After, only slot 1, which does not dangle.
        g.observe(&Op::GetFmuState(1), &ok, true);
        assert!(g.issued);
        for _ in 0..500 {
            match g.next(Phase::Stepping) {
                Op::GetFmuState(s)
                | Op::SetFmuState(s)
                | Op::FreeFmuState(s)
                | Op::Serialize(s)
                | Op::Deserialize { slot: s, .. } => assert_eq!(s, 1),
                _ => {}
            }
        }
        // A new instance makes them usable again.
        g.observe(&Op::FreeInstance, &ok, true);
        let instantiate = g.next(Phase::NoInstance);
        g.observe(&instantiate, &made, true);
        assert!(!g.issued);
        assert_eq!(g.dangling, [true, true, true]);
    }

    #[test]
    fn most_calls_are_legal_in_their_phase() {
        use super::super::judge::{Context3, allowed, s2};
        let m = model();
        let mut legal = 0;
        let mut total = 0;
        for seed in 0..100 {
            let mut g = Generator::new(&m, seed);
            for _ in 0..100 {
                let op = g.next(Phase::Initialization);
                total += 1;
                if allowed(
                    FmiVersion::Fmi2,
                    op.name(FmiVersion::Fmi2),
                    s2::INITIALIZATION_MODE,
                    &Context3::default(),
                ) {
                    legal += 1;
                }
            }
        }
        assert!(legal * 100 >= total * 90, "{legal} of {total}");
        assert!(legal < total, "some calls must be illegal");
    }
}
