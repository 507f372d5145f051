//! Helpers the integration tests share: a log sink that keeps the messages, and look-ups in the
//! test model's declaration.
// Each test crate compiles this module and uses a part of it.
#![allow(dead_code, clippy::unwrap_used)]

use fmu::Model;
use fmu::log::{Category, LogSink, Status};
use oscillator::Oscillator;
use std::sync::{Arc, Mutex};

/// The messages an instance logged: `(status, category, message)`.
pub type Log = Arc<Mutex<Vec<(Status, Category, String)>>>;

/// A [`LogSink`] appending to a [`Log`] the test keeps a handle of.
pub struct Shared(pub Log);

impl LogSink for Shared {
    fn emit(&mut self, status: Status, category: Category, message: &str) {
        self.0
            .lock()
            .unwrap()
            .push((status, category, message.to_owned()));
    }
}

/// The last message of a log of `(status, category, message)` entries ("" if none).
pub fn last<S, C>(log: &Mutex<Vec<(S, C, String)>>) -> String {
    log.lock()
        .unwrap()
        .last()
        .map(|m| m.2.clone())
        .unwrap_or_default()
}

/// The value reference of the test model's variable `name`.
pub fn vr(name: &str) -> u32 {
    Oscillator::variables()
        .iter()
        .position(|v| v.name == name)
        .unwrap() as u32
}
