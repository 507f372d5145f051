//! One sequence: generate a call, make it, judge it against the standard's state machine and
//! the project's rules, derive the next state; and the dedicated continuation check.

use super::call::{Bytes, Op, Outcome, Reentry, Token, Ty};
use super::generator::{Generator, ModelInfo};
use super::judge::{self, Context3, Phase, State, Status, UNKNOWN, allowed, s2, s3};
use super::report::Class;
use super::session::Session;
use crate::import::{Causality, FmiVersion, Initial, Variability};

/// A line of the trace a sequence writes as it goes (so that a crash leaves the calls up to
/// it behind).
#[derive(Debug, Clone, PartialEq)]
pub enum Line {
    /// What the sequence is (interface, options).
    Info(String),
    /// A call about to be made.
    Call(String),
    /// What the last call returned.
    Ret(String),
    /// A read the judge makes after a successful call, with its result.
    Check(String),
    /// A message the FMU logged.
    Log(String),
    Finding(Class, String),
}

/// The first finding of a run, if any.
pub type Verdict = Option<(Class, String)>;

/// The findings of a sequence: the first of each class, each written to the trace when found
/// (the sequence goes on, so that one defect does not hide the others).
#[derive(Debug, Default)]
struct Found(Vec<(Class, String)>);

impl Found {
    fn add(&mut self, class: Class, detail: String, out: &mut dyn FnMut(Line)) {
        if !self.0.iter().any(|(c, _)| *c == class) {
            out(Line::Finding(class, detail.clone()));
            self.0.push((class, detail));
        }
    }
}

/// The state-machine part of the judge for one sequence.
struct Machine<'m> {
    model: &'m ModelInfo,
    version: FmiVersion,
    state: State,
    ctx: Context3,
    /// The judged state each FMU-state slot was taken in (restoring it restores that state).
    captured: [Option<State>; 3],
    /// Same for the serialized buffers, in order.
    serialized: Vec<State>,
    /// Which slots hold a pointer (the session keeps them over `FreeInstance`, as a careless
    /// host would, and only `FreeFmuState` sets them to NULL).
    filled: [bool; 3],
    /// Which slots hold a pointer of a freed instance. The FMU refuses such a pointer unless
    /// the allocator has handed the same address to a state of the current instance; then the
    /// call acts on that state, of another slot, and what each slot holds is unknown (the
    /// host's use of a freed pointer, not the FMU's fault).
    dangling: [bool; 3],
    /// An error was returned since the last reset: values are for debugging only.
    errored: bool,
}

fn start_state(version: FmiVersion) -> State {
    match version {
        FmiVersion::Fmi2 => s2::START,
        FmiVersion::Fmi3 => s3::START,
    }
}

fn instantiated(version: FmiVersion) -> State {
    match version {
        FmiVersion::Fmi2 => s2::INSTANTIATED,
        FmiVersion::Fmi3 => s3::INSTANTIATED,
    }
}

/// Whether values read in `state` must be finite (not in the error states, where the
/// standard says they are for debugging only).
fn values_count(version: FmiVersion, state: State) -> bool {
    match version {
        FmiVersion::Fmi2 => {
            state
                & (s2::INITIALIZATION_MODE
                    | s2::STEP_COMPLETE
                    | s2::EVENT_MODE
                    | s2::CONTINUOUS_TIME_MODE
                    | s2::TERMINATED)
                != 0
        }
        FmiVersion::Fmi3 => {
            state
                & (s3::INITIALIZATION_MODE
                    | s3::EVENT_MODE
                    | s3::CONTINUOUS_TIME_MODE
                    | s3::STEP_MODE
                    | s3::TERMINATED)
                != 0
        }
    }
}

/// Calls after which the judge reads the outputs (and in ME the derivatives and indicators).
fn changes_values(op: &Op) -> bool {
    matches!(
        op,
        Op::Set { .. }
            | Op::DoStep { .. }
            | Op::ExitInitializationMode
            | Op::EnterInitializationMode { .. }
            | Op::SetTime(_)
            | Op::SetContinuousStates(_)
            | Op::SetFmuState(_)
            | Op::CompletedIntegratorStep { .. }
            | Op::UpdateDiscreteStates
            | Op::EnterEventMode
            | Op::EnterContinuousTimeMode
            | Op::EnterStepMode
            | Op::Terminate
    )
}

/// Calls whose returned Reals must be finite when they succeed.
fn returns_reals(op: &Op) -> bool {
    matches!(
        op,
        Op::Get {
            ty: Ty::Float64 | Ty::Float32,
            ..
        } | Op::DirectionalDerivative { .. }
            | Op::AdjointDerivative { .. }
            | Op::GetDerivatives(_)
            | Op::GetEventIndicators(_)
            | Op::GetContinuousStates(_)
            | Op::GetNominals(_)
            | Op::GetOutputDerivatives { .. }
            | Op::Status { .. }
    )
}

fn status_text(raw: i32) -> String {
    match judge::status_of(raw) {
        Some(s) => format!("{s:?}"),
        None => format!("status {raw} (not an FMI status)"),
    }
}

fn floats(v: &[f64]) -> String {
    const SHOWN: usize = 8;
    let mut items: Vec<String> = v.iter().take(SHOWN).map(|x| format!("{x:?}")).collect();
    if v.len() > SHOWN {
        items.push(format!("... {} more", v.len() - SHOWN));
    }
    format!("[{}]", items.join(", "))
}

/// What a call returned, as the trace shows it.
pub fn describe(outcome: &Outcome) -> String {
    if let Some(why) = outcome.skipped {
        return format!("not called: {why}");
    }
    let mut s = match (outcome.instance, outcome.status) {
        (Some(true), _) => "instance".to_string(),
        (Some(false), _) => "NULL".to_string(),
        (None, Some(raw)) => status_text(raw),
        (None, None) => "(void)".to_string(),
    };
    if !outcome.reals.is_empty() {
        s.push_str(&format!(" {}", floats(&outcome.reals)));
    }
    if let Some(t) = outcome.last_successful_time {
        s.push_str(&format!(" lastSuccessfulTime={t:?}"));
    }
    for r in &outcome.reentries {
        s.push_str(&format!(
            "; from the callback at t={:?} (intermediateVariableGetAllowed={}, intermediateVariableSetRequested={}): {} -> {}",
            r.time,
            r.get_allowed,
            r.set_requested,
            r.call.name(),
            status_text(r.status)
        ));
    }
    s
}

impl Machine<'_> {
    fn name_of(&self, ty: Ty, vr: u32) -> String {
        self.model
            .of(ty)
            .find(|v| v.vr == vr)
            .map_or_else(|| format!("vr {vr}"), |v| v.name.clone())
    }

    fn non_finite(&self, op: &Op, reals: &[f64]) -> Option<String> {
        let bad: Vec<usize> = (0..reals.len())
            .filter(|&i| !reals[i].is_finite())
            .collect();
        if bad.is_empty() {
            return None;
        }
        let what: Vec<String> = bad
            .iter()
            .take(4)
            .map(|&i| {
                let label = match op {
                    Op::Get { ty, vrs } => vrs.get(i).map(|vr| self.name_of(*ty, *vr)),
                    Op::GetDerivatives(_) => Some(format!("derivative {i}")),
                    Op::GetEventIndicators(_) => Some(format!("event indicator {i}")),
                    _ => None,
                }
                .unwrap_or_else(|| format!("value {i}"));
                format!("{label} = {:?}", reals[i])
            })
            .collect();
        Some(what.join(", "))
    }

    fn next(&self, op: &Op, outcome: &Outcome, status: Option<Status>) -> State {
        let succeeded = outcome
            .instance
            .unwrap_or(status.is_none_or(Status::succeeded));
        match op {
            Op::Instantiate { .. } => {
                return if succeeded {
                    instantiated(self.version)
                } else {
                    self.state
                };
            }
            Op::FreeInstance => return start_state(self.version),
            Op::SetFmuState(slot) if succeeded => {
                return self.captured[*slot].unwrap_or(UNKNOWN);
            }
            Op::Reset if succeeded => return instantiated(self.version),
            _ => {}
        }
        if self.state == UNKNOWN {
            return UNKNOWN;
        }
        let name = op.name(self.version);
        judge::next_state(
            self.version,
            name,
            status.unwrap_or(Status::Ok),
            self.state,
            &self.ctx,
        )
    }

    /// Bookkeeping of the FMU states and error flag after a call.
    fn remember(&mut self, op: &Op, succeeded: bool, status: Option<Status>) {
        if status == Some(Status::Error) {
            self.errored = true;
        }
        let slot = match op {
            Op::GetFmuState(s) | Op::SetFmuState(s) | Op::FreeFmuState(s) | Op::Serialize(s) => {
                Some(*s)
            }
            Op::Deserialize { slot, .. } => Some(*slot),
            _ => None,
        };
        if let Some(s) = slot.filter(|&s| succeeded && self.dangling[s]) {
            // A freed instance's pointer was taken for a live state (an address reused): that
            // state belongs to another slot too, so no slot's content is known any more.
            self.captured = [Some(UNKNOWN); 3];
            if matches!(op, Op::FreeFmuState(_)) {
                // It freed the live state of some other slot, whose pointer now dangles.
                self.dangling = self.filled;
                self.filled[s] = false;
                self.dangling[s] = false;
            }
            if let Op::Serialize(_) = op {
                self.serialized.push(UNKNOWN);
            }
            if let Op::SetFmuState(_) | Op::Instantiate { .. } | Op::Reset = op {
                self.errored = false;
            }
            return;
        }
        match op {
            Op::Instantiate { .. } | Op::Reset | Op::SetFmuState(_) if succeeded => {
                self.errored = false
            }
            Op::GetFmuState(s) if succeeded => {
                self.captured[*s] = Some(self.state);
                self.filled[*s] = true;
            }
            Op::Deserialize { bytes, slot } if succeeded => {
                self.captured[*slot] = match bytes {
                    Bytes::Own(i) => self.serialized.get(*i).copied(),
                    _ => None,
                };
                self.filled[*slot] = true;
            }
            Op::Serialize(s) if succeeded => {
                self.serialized.push(self.captured[*s].unwrap_or(UNKNOWN))
            }
            Op::FreeFmuState(s) if succeeded => {
                // The FMU sets the slot to NULL.
                self.captured[*s] = None;
                self.filled[*s] = false;
            }
            // The FMU states of a freed instance are foreign to the next one, and their
            // pointers, still in the slots, dangle.
            Op::FreeInstance => {
                self.captured = [None; 3];
                for s in 0..3 {
                    self.dangling[s] |= self.filled[s];
                }
            }
            _ => {}
        }
    }
}

/// Runs sequence `seed` of `model` on `session`, writing the trace (findings included) to
/// `out`; returns the findings, the first of each class.
pub fn run_sequence(
    model: &ModelInfo,
    session: &mut dyn Session,
    seed: u64,
    out: &mut dyn FnMut(Line),
) -> Vec<(Class, String)> {
    let version = model.version;
    let mut found = Found::default();
    let mut generator = Generator::new(model, seed);
    let mut m = Machine {
        model,
        version,
        state: start_state(version),
        ctx: Context3 {
            co_simulation: !generator.model_exchange,
            event_mode_used: generator.event_mode_used,
            structural_parameters: model.structural_parameters,
            get_allowed: false,
            set_requested: false,
        },
        captured: [None; 3],
        serialized: Vec::new(),
        filled: [false; 3],
        dangling: [false; 3],
        errored: false,
    };
    out(Line::Info(format!(
        "{} {}, {} calls{}{}",
        model.model,
        if generator.model_exchange {
            "Model Exchange"
        } else {
            "Co-Simulation"
        },
        generator.length,
        if generator.event_mode_used {
            ", event mode"
        } else {
            ""
        },
        match generator.reentry {
            Some((r, _)) => format!(", intermediate update calling {}", r.name()),
            None if generator.early_return_allowed => ", early return".to_string(),
            None => String::new(),
        }
    )));
    for _ in 0..generator.length {
        let phase = judge::phase(version, m.state);
        if phase == Phase::Fatal {
            break;
        }
        let op = generator.next(phase);
        let name = op.name(version);
        let legal = allowed(version, name, m.state, &m.ctx);
        out(Line::Call(op.describe(version)));
        let mark = session.mark();
        let outcome = session.exec(&op);
        for message in session.messages_since(mark) {
            out(Line::Log(message));
        }
        out(Line::Ret(describe(&outcome)));
        if outcome.skipped.is_some() {
            continue;
        }
        let status = outcome.status.and_then(judge::status_of);
        let succeeded = outcome
            .instance
            .unwrap_or(status.is_none_or(Status::succeeded));
        let state_name = judge::state_name(version, m.state);
        if !legal && outcome.status.is_some() && succeeded {
            let after_error = m.errored
                && match version {
                    FmiVersion::Fmi2 => m.state == s2::ERROR,
                    FmiVersion::Fmi3 => m.state == s3::TERMINATED,
                };
            let class = if after_error {
                Class::AfterError
            } else if matches!(op, Op::Status { .. }) {
                Class::StatusWrongState
            } else {
                Class::WrongState
            };
            found.add(
                class,
                format!(
                    "{name} returned {} in {state_name}, where the standard does not allow it",
                    describe(&outcome)
                ),
                out,
            );
        }
        if let Op::Status { function, kind } = &op {
            if succeeded && !judge::status_kind_defined(function, *kind) {
                found.add(
                    Class::StatusKind,
                    format!("{function}(kind={kind}) returned {}: the standard defines no such status for it", describe(&outcome)),
                    out,
                );
            }
        }
        for r in &outcome.reentries {
            let ctx = Context3 {
                get_allowed: r.get_allowed,
                set_requested: r.set_requested,
                ..m.ctx
            };
            let accepted = judge::status_of(r.status).is_some_and(Status::succeeded);
            if accepted && !allowed(version, r.call.name(), s3::INTERMEDIATE_UPDATE_MODE, &ctx) {
                found.add(
                    Class::CallbackReentry,
                    format!(
                        "{} called from inside the intermediate-update callback (intermediateVariableGetAllowed={}, intermediateVariableSetRequested={}) returned {}",
                        r.call.name(),
                        r.get_allowed,
                        r.set_requested,
                        status_text(r.status)
                    ),
                    out,
                );
            }
        }
        if succeeded && returns_reals(&op) && values_count(version, m.state) && !m.errored {
            if let Some(what) = m.non_finite(&op, &outcome.reals) {
                found.add(
                    Class::NonFinite,
                    format!("{name} returned {} with {what}", describe(&outcome)),
                    out,
                );
            }
        }
        let next = m.next(&op, &outcome, status);
        m.remember(&op, succeeded, status);
        generator.observe(&op, &outcome, succeeded);
        let accepted_reentry = outcome
            .reentries
            .iter()
            .any(|r| judge::status_of(r.status).is_some_and(Status::succeeded));
        m.state = if accepted_reentry { UNKNOWN } else { next };
        if succeeded && changes_values(&op) {
            if let Some((class, detail)) =
                check_reads(&mut m, session, generator.model_exchange, out)
            {
                found.add(class, detail, out);
            }
        }
    }
    found.0
}

/// After a successful call: read every Real output (and in ME the derivatives and event
/// indicators) where the state allows it; an OK read with a non-finite value is a finding.
fn check_reads(
    m: &mut Machine<'_>,
    session: &mut dyn Session,
    model_exchange: bool,
    out: &mut dyn FnMut(Line),
) -> Verdict {
    if !values_count(m.version, m.state) || m.errored {
        return None;
    }
    let outputs = m.model.real_outputs();
    let mut reads = Vec::new();
    if !outputs.is_empty() {
        reads.push(Op::Get {
            ty: Ty::Float64,
            vrs: outputs,
        });
    }
    if model_exchange {
        if m.model.n_states > 0 {
            reads.push(Op::GetDerivatives(m.model.n_states));
        }
        if m.model.n_indicators > 0 {
            reads.push(Op::GetEventIndicators(m.model.n_indicators));
        }
    }
    for op in reads {
        if !allowed(m.version, op.name(m.version), m.state, &m.ctx) {
            continue;
        }
        let outcome = session.exec(&op);
        out(Line::Check(format!(
            "{} -> {}",
            op.describe(m.version),
            describe(&outcome)
        )));
        let status = outcome.status.and_then(judge::status_of);
        if status.is_some_and(Status::succeeded) {
            if let Some(what) = m.non_finite(&op, &outcome.reals) {
                return Some((
                    Class::NonFinite,
                    format!(
                        "{} returned {} with {what}",
                        op.name(m.version),
                        describe(&outcome)
                    ),
                ));
            }
        } else {
            let next = m.next(&op, &outcome, status);
            m.remember(&op, false, status);
            m.state = next;
            return None;
        }
    }
    None
}

/// The dedicated continuation check: a state serialized after `STEPS` steps and stepped
/// `STEPS` more times, in the instance that took it, deserialized into a fresh instance and
/// into one with another history, must give an uninterrupted run's values bit for bit.
pub fn continuation(
    model: &ModelInfo,
    open: &dyn Fn() -> Result<Box<dyn Session>, String>,
    out: &mut dyn FnMut(Line),
) -> Result<(Verdict, Exchange), String> {
    // At the start values, and away from rest: inputs and the exact start values of the
    // continuous variables moved (a model at rest may continue identically by chance).
    let moved: Vec<(u32, f64)> = model
        .of(Ty::Float64)
        .filter(|v| {
            v.causality == Causality::Input
                || (v.initial == Some(Initial::Exact)
                    && v.variability == Variability::Continuous
                    && v.causality != Causality::Parameter)
        })
        .map(|v| {
            let x = v.start.unwrap_or(0.0);
            (v.vr, x * 1.1 + 0.05)
        })
        .collect();
    let mut exchange = Exchange::default();
    for start in [Vec::new(), moved] {
        let (verdict, state, expected) = continuation_from(model, open, &start, out)?;
        if verdict.is_some() {
            return Ok((verdict, Exchange::default()));
        }
        exchange.0.push((state, expected));
    }
    Ok((None, exchange))
}

/// What a restore in a fresh process needs: per start, the serialized state and the values an
/// uninterrupted run has after each of the following steps.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Exchange(pub Vec<(Vec<u8>, Vec<Vec<f64>>)>);

impl Exchange {
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut b = Vec::new();
        let n = |x: usize, b: &mut Vec<u8>| b.extend((x as u64).to_le_bytes());
        n(self.0.len(), &mut b);
        for (state, rows) in &self.0 {
            n(state.len(), &mut b);
            b.extend(state);
            n(rows.len(), &mut b);
            n(rows.first().map_or(0, Vec::len), &mut b);
            for x in rows.iter().flatten() {
                b.extend(x.to_bits().to_le_bytes());
            }
        }
        b
    }

    pub fn from_bytes(b: &[u8]) -> Option<Exchange> {
        let mut r = Reader { b, at: 0 };
        let mut out = Exchange::default();
        for _ in 0..r.word()? {
            let len = usize::try_from(r.word()?).ok()?;
            let state = r.take(len)?.to_vec();
            let rows = r.word()?;
            let cols = r.word()?;
            let mut data = Vec::new();
            for _ in 0..rows {
                let mut row = Vec::new();
                for _ in 0..cols {
                    row.push(f64::from_bits(r.word()?));
                }
                data.push(row);
            }
            out.0.push((state, data));
        }
        Some(out)
    }
}

/// Little-endian words and byte runs of an exchange file.
struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let part = self.b.get(self.at..self.at.checked_add(n)?)?;
        self.at += n;
        Some(part)
    }

    fn word(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
}

/// The restore of [`continuation`]'s states in a fresh instance of a fresh process (whose
/// caches nothing has filled), compared bit for bit with the uninterrupted runs.
pub fn resume(
    model: &ModelInfo,
    session: &mut dyn Session,
    exchange: &Exchange,
    out: &mut dyn FnMut(Line),
) -> Result<Verdict, String> {
    let vars = model.real_variables();
    let h = model.step;
    for (n, (state, expected)) in exchange.0.iter().enumerate() {
        let steps = expected.len();
        out(Line::Info(format!(
            "{} restored in a fresh process (start {n}), {steps} steps of {h:?}",
            model.model
        )));
        if n > 0 {
            call(session, &Op::FreeInstance, model.version, out)?;
        }
        call(session, &instantiate(), model.version, out)?;
        session.add_buffer(state.clone());
        // A slot of its own: the one before holds a state of the freed instance.
        let slot = n.min(2);
        let restore = Op::Deserialize {
            bytes: Bytes::Own(session.buffers().len() - 1),
            slot,
        };
        call(session, &restore, model.version, out)?;
        call(session, &Op::SetFmuState(slot), model.version, out)?;
        let got = record(model, session, &vars, steps, h, out)?;
        let from = if n == 0 {
            "the start values"
        } else {
            "inputs and start values moved"
        };
        if let Some(v) = first_difference(
            model,
            &vars,
            expected,
            &got,
            "a fresh process",
            steps,
            h,
            from,
        ) {
            return Ok(Some(v));
        }
    }
    Ok(None)
}

/// The first value of `got` whose bits differ from `expected`'s, as a finding.
#[allow(clippy::too_many_arguments)]
fn first_difference(
    model: &ModelInfo,
    vars: &[u32],
    expected: &[Vec<f64>],
    got: &[Vec<f64>],
    what: &str,
    steps: usize,
    h: f64,
    from: &str,
) -> Verdict {
    for (k, (e, g)) in expected.iter().zip(got).enumerate() {
        for (i, (a, b)) in e.iter().zip(g).enumerate() {
            if a.to_bits() != b.to_bits() {
                let name = vars.get(i).map_or(String::new(), |vr| {
                    model
                        .of(Ty::Float64)
                        .find(|v| v.vr == *vr)
                        .map_or(format!("vr {vr}"), |v| v.name.clone())
                });
                return Some((
                    Class::ContinuationDiffers,
                    format!(
                        "from {from}, a state serialized after {steps} steps, continued in {what}: {} steps later (t = {:?}) {name} = {b:?}, an uninterrupted run has {a:?}",
                        k + 1,
                        (steps + k + 1) as f64 * h
                    ),
                ));
            }
        }
    }
    None
}

/// A continuation check's verdict, the state it serialized and the uninterrupted run's values.
type Continued = (Verdict, Vec<u8>, Vec<Vec<f64>>);

/// One continuation check from the start values `start` (set before initialization).
fn continuation_from(
    model: &ModelInfo,
    open: &dyn Fn() -> Result<Box<dyn Session>, String>,
    start: &[(u32, f64)],
    out: &mut dyn FnMut(Line),
) -> Result<Continued, String> {
    const STEPS: usize = 100;
    let h = model.step;
    let vars = model.real_variables();
    let from = if start.is_empty() {
        "the start values".to_string()
    } else {
        format!("{} inputs and start values moved", start.len())
    };
    out(Line::Info(format!(
        "{} continuation from {from}: {STEPS} steps of {h:?}, state serialized, {STEPS} more in the same, a fresh and a reused instance, against an uninterrupted run",
        model.model
    )));
    // The reference: an instance that never gives its state away.
    let mut uninterrupted = open()?;
    initialize(model, uninterrupted.as_mut(), start, out)?;
    for k in 0..STEPS {
        step(uninterrupted.as_mut(), k, h, out)?;
    }
    let expected = record(model, uninterrupted.as_mut(), &vars, STEPS, h, out)?;
    let mut original = open()?;
    initialize(model, original.as_mut(), start, out)?;
    for k in 0..STEPS {
        step(original.as_mut(), k, h, out)?;
    }
    call(original.as_mut(), &Op::GetFmuState(0), model.version, out)?;
    call(original.as_mut(), &Op::Serialize(0), model.version, out)?;
    let bytes = original
        .buffers()
        .last()
        .cloned()
        .ok_or("the serialization returned no bytes")?;
    let mut runs = vec![(
        "the instance that serialized it",
        record(model, original.as_mut(), &vars, STEPS, h, out)?,
    )];
    for (what, history) in [
        ("a fresh instance", 0usize),
        ("an instance with another history", 7),
    ] {
        let mut other = open()?;
        if history == 0 {
            call(other.as_mut(), &instantiate(), model.version, out)?;
        } else {
            // Steps of another size, so that whatever a step leaves behind (cached
            // exponentials, step-size history) differs; an FMU that takes only whole multiples
            // of its sampling period (1.7 periods is none) gets another number of them instead.
            initialize(model, other.as_mut(), start, out)?;
            if step(other.as_mut(), 0, h * 1.7, out).is_err() {
                other = open()?;
                initialize(model, other.as_mut(), start, out)?;
                for k in 0..history {
                    step(other.as_mut(), k, h, out)?;
                }
            } else {
                for k in 1..history {
                    step(other.as_mut(), k, h * 1.7, out)?;
                }
            }
        }
        other.add_buffer(bytes.clone());
        let restore = Op::Deserialize {
            bytes: Bytes::Own(other.buffers().len() - 1),
            slot: 0,
        };
        call(other.as_mut(), &restore, model.version, out)?;
        call(other.as_mut(), &Op::SetFmuState(0), model.version, out)?;
        runs.push((what, record(model, other.as_mut(), &vars, STEPS, h, out)?));
    }
    for (what, got) in &runs {
        if let Some(v) = first_difference(model, &vars, &expected, got, what, STEPS, h, &from) {
            return Ok((Some(v), bytes, expected));
        }
    }
    Ok((None, bytes, expected))
}

fn instantiate() -> Op {
    Op::Instantiate {
        model_exchange: false,
        token: Token::Right,
        visible: false,
        logging_on: false,
        event_mode_used: false,
        early_return_allowed: false,
        reentry: None::<(Reentry, bool)>,
    }
}

/// Makes a call the check needs; anything but OK or Warning ends the check with an error.
fn call(
    session: &mut dyn Session,
    op: &Op,
    version: FmiVersion,
    out: &mut dyn FnMut(Line),
) -> Result<Outcome, String> {
    out(Line::Call(op.describe(version)));
    let outcome = session.exec(op);
    out(Line::Ret(describe(&outcome)));
    let ok = outcome.skipped.is_none()
        && outcome.instance.unwrap_or(
            outcome
                .status
                .and_then(judge::status_of)
                .is_none_or(Status::succeeded),
        );
    if ok {
        Ok(outcome)
    } else {
        Err(format!(
            "{} returned {}",
            op.name(version),
            describe(&outcome)
        ))
    }
}

fn initialize(
    model: &ModelInfo,
    session: &mut dyn Session,
    start: &[(u32, f64)],
    out: &mut dyn FnMut(Line),
) -> Result<(), String> {
    let v = model.version;
    call(session, &instantiate(), v, out)?;
    if !start.is_empty() {
        let set = Op::Set {
            ty: Ty::Float64,
            vrs: start.iter().map(|(vr, _)| *vr).collect(),
            values: start.iter().map(|(_, x)| *x).collect(),
            texts: vec![String::new(); start.len()],
        };
        call(session, &set, v, out)?;
    }
    if v == FmiVersion::Fmi2 {
        let setup = Op::SetupExperiment {
            tolerance: None,
            start: 0.0,
            stop: None,
        };
        call(session, &setup, v, out)?;
    }
    let enter = Op::EnterInitializationMode {
        tolerance: None,
        start: 0.0,
        stop: None,
    };
    call(session, &enter, v, out)?;
    call(session, &Op::ExitInitializationMode, v, out)?;
    Ok(())
}

fn step(
    session: &mut dyn Session,
    k: usize,
    h: f64,
    out: &mut dyn FnMut(Line),
) -> Result<(), String> {
    let op = Op::DoStep {
        t: k as f64 * h,
        h,
        no_set_prior: true,
    };
    // The version only names the call in the trace; both step alike.
    let outcome = session.exec(&op);
    let status = outcome.status.and_then(judge::status_of);
    if status.is_some_and(Status::succeeded) {
        Ok(())
    } else {
        out(Line::Ret(describe(&outcome)));
        Err(format!("step {k} returned {}", describe(&outcome)))
    }
}

/// Steps `n` times from step `STEPS` on and reads `vars` after each.
fn record(
    model: &ModelInfo,
    session: &mut dyn Session,
    vars: &[u32],
    first: usize,
    h: f64,
    out: &mut dyn FnMut(Line),
) -> Result<Vec<Vec<f64>>, String> {
    let mut rows = Vec::new();
    for k in first..2 * first {
        step(session, k, h, out)?;
        let (s, values) = session.read_reals(vars);
        if !judge::status_of(s).is_some_and(Status::succeeded) {
            return Err(format!(
                "reading the Real variables of {} returned {}",
                model.model,
                status_text(s)
            ));
        }
        rows.push(values);
    }
    Ok(rows)
}

/// A state serialized after initialization and ten steps: what the other FMUs of a run get as
/// a foreign state.
pub fn emit_state(model: &ModelInfo, session: &mut dyn Session) -> Result<Vec<u8>, String> {
    let mut quiet = |_line: Line| {};
    initialize(model, session, &[], &mut quiet)?;
    for k in 0..10 {
        step(session, k, model.step, &mut quiet)?;
    }
    call(session, &Op::GetFmuState(0), model.version, &mut quiet)?;
    call(session, &Op::Serialize(0), model.version, &mut quiet)?;
    session
        .buffers()
        .last()
        .cloned()
        .ok_or_else(|| "the serialization returned no bytes".to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_exchange_reads_back_bit_for_bit() {
        let e = Exchange(vec![
            (vec![1, 2, 3], vec![vec![0.1, f64::NAN], vec![-0.0, 5e-324]]),
            (Vec::new(), Vec::new()),
        ]);
        let back = Exchange::from_bytes(&e.to_bytes()).unwrap();
        assert_eq!(back.0.len(), 2);
        assert_eq!(back.0[0].0, vec![1, 2, 3]);
        let bits = |x: &Exchange| -> Vec<u64> {
            x.0.iter()
                .flat_map(|(_, r)| r.iter().flatten().map(|v| v.to_bits()))
                .collect()
        };
        assert_eq!(bits(&back), bits(&e));
        let bytes = e.to_bytes();
        assert!(Exchange::from_bytes(&bytes[..bytes.len() - 1]).is_none());
    }

    fn machine(model: &ModelInfo) -> Machine<'_> {
        Machine {
            model,
            version: FmiVersion::Fmi2,
            state: s2::INSTANTIATED,
            ctx: Context3::default(),
            captured: [None; 3],
            serialized: Vec::new(),
            filled: [false; 3],
            dangling: [false; 3],
            errored: false,
        }
    }

    #[test]
    fn a_freed_instances_pointer_taken_for_a_live_state_leaves_every_slot_unknown() {
        let model = crate::fuzz::generator::tests::model();
        let ok = Some(Status::Ok);
        let done = Outcome::default();
        let mut m = machine(&model);
        m.remember(&Op::GetFmuState(1), true, ok);
        m.remember(&Op::FreeInstance, true, None);
        // The next instance: slot 0 gets a fresh state, slot 1 still holds the freed pointer.
        m.remember(&Op::GetFmuState(0), true, ok);
        assert_eq!(m.captured[0], Some(s2::INSTANTIATED));
        assert_eq!(m.next(&Op::SetFmuState(0), &done, ok), s2::INSTANTIATED);
        // Refused, as it should be: nothing changes.
        m.remember(&Op::GetFmuState(1), false, Some(Status::Error));
        assert_eq!(m.next(&Op::SetFmuState(0), &done, ok), s2::INSTANTIATED);
        // Accepted: the address was reused for slot 0's state, which now holds another one.
        m.remember(&Op::GetFmuState(1), true, ok);
        assert_eq!(m.next(&Op::SetFmuState(0), &done, ok), UNKNOWN);
        assert_eq!(m.next(&Op::SetFmuState(1), &done, ok), UNKNOWN);
    }

    #[test]
    fn a_freed_state_is_no_longer_restorable() {
        let model = crate::fuzz::generator::tests::model();
        let ok = Some(Status::Ok);
        let mut m = machine(&model);
        m.remember(&Op::GetFmuState(2), true, ok);
        m.remember(&Op::FreeFmuState(2), true, ok);
        assert_eq!(m.captured[2], None);
        // Set to NULL by the FMU: no pointer of it dangles after the instance is freed.
        m.remember(&Op::FreeInstance, true, None);
        assert_eq!(m.dangling, [false; 3]);
    }
}
