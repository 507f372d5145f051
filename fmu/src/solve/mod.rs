//! Solvers (stub; being written).
use crate::model::{Context, Model, ModelResult};
use serde::{Deserialize, Serialize};

/// Result of [`Engine::advance`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Advance {
    /// Time reached (`t_end`, or the event instant on early return).
    pub time: f64,
    /// Whether an event was handled at `time` (only meaningful with early return).
    pub event: bool,
}

/// Advances a model in time with exact propagation or adaptive Runge-Kutta and event location.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Engine {}

impl Engine {
    pub fn new<M: Model>() -> Self {
        Engine {}
    }
    /// Parameters, inputs or the mode changed outside `advance`: re-query the dynamics.
    pub fn invalidate(&mut self) {}
    /// Advances `model` from `t` to `t_end`, locating and handling every state and time event.
    pub fn advance<M: Model>(
        &mut self,
        model: &mut M,
        t: f64,
        t_end: f64,
        tolerance: f64,
        early_return: bool,
        ctx: &mut Context,
    ) -> ModelResult<Advance> {
        let _ = (model, t, t_end, tolerance, early_return, ctx);
        Err("solver not available".into())
    }
}
