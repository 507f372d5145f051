//! Solvers: exact propagation of affine modes ([`linear`], its exponentials from [`expm`], trial
//! times inside a step from the flow's series [`flow`]), Dormand–Prince 5(4) with dense output
//! for nonlinear ones ([`dopri`]), event location ([`roots`], [`events`]) and the hybrid stepping
//! loop that combines them ([`Engine`]).
//!
//! What a caller can rely on:
//! - While `Model::linear` returns true, states move by the exact solution of `x' = A x + b`
//!   (`b` constant between events), so results do not depend on the communication step beyond
//!   rounding (about 1e-15 relative per step).
//! - Otherwise DOPRI5 with `rtol = atol = tolerance` (norm in [`dopri`]); the step size carries
//!   over between calls.
//! - State events are located to a bracket of `1e-13 · max(1, |t|)`; the model sees the states
//!   at the bracket's right end, where the crossed indicators have their new sign. Zero values
//!   follow the convention in [`events`]. Time events are hit exactly.
//! - Results depend only on the model value, the engine's serialized fields (step size control
//!   and indicator reference signs), `t`, `t_end` and the tolerance: caches never change a bit,
//!   so a restored FMU state continues bit-identically.

pub mod dopri;
mod engine;
pub mod events;
pub mod expm;
pub mod extrema;
pub mod flow;
pub mod linear;
pub mod roots;

pub use engine::{CHECK_FRACTION, Engine, MAX_EVENTS_PER_INSTANT, MAX_SUB_INTERVALS, WORK_BUDGET};

/// The interval and settings of one [`Engine::advance_tracked`] call.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span {
    pub t: f64,
    pub t_end: f64,
    /// DOPRI5's relative and absolute tolerance.
    pub tolerance: f64,
    /// Return right after the first event.
    pub early_return: bool,
}

/// Result of [`Engine::advance`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Advance {
    /// Time reached (`t_end`, or the event instant on early return).
    pub time: f64,
    /// Whether an event was handled at `time` (only meaningful with early return).
    pub event: bool,
    /// Whether the call stopped at `time`, before `t_end`, because its work budget
    /// ([`WORK_BUDGET`]) ran out: the states are consistent there and a later call continues.
    pub exhausted: bool,
}

#[cfg(test)]
mod tests;
