//! What the sequence runner needs of an FMU instance, whatever the version: make a call, read
//! Real values for the judge, see the log.

use std::path::PathBuf;

use super::call::{Op, Outcome};
use super::plumbing::{Handle, States, messages_since};
use crate::import::FmiVersion;
use crate::import::log::LogSink;

/// Where a session's FMU lives and what it is given.
#[derive(Debug, Clone)]
pub struct Setup {
    pub binary: PathBuf,
    /// `file://` URI of resources/ (FMI 2.0).
    pub resource_uri: String,
    /// Path of resources/ with a trailing separator (FMI 3.0).
    pub resource_path: String,
    pub token: String,
    /// A state another FMU serialized, for the "foreign state" deserializations.
    pub foreign: Vec<u8>,
    /// Print the FMU's messages to stderr as they arrive.
    pub echo: bool,
    /// Float64 outputs and inputs and the step size, for the calls made from inside the FMI 3.0
    /// intermediate-update callback.
    pub outputs: Vec<u32>,
    pub inputs: Vec<u32>,
    pub step: f64,
}

/// One FMU binary loaded with at most one instance at a time, driven by raw calls. A version
/// provides its calls; the FMU-state calls, the log and the buffers are the same for both.
pub trait Session {
    /// The current instance, NULL when there is none.
    fn handle(&self) -> Handle;
    fn states(&self) -> &States;
    fn states_mut(&mut self) -> &mut States;
    fn sink(&self) -> &LogSink;
    /// Makes one of the version's calls (the FMU-state calls are made by [`Session::exec`]).
    fn version_call(&mut self, op: &Op) -> Outcome;
    /// fmi2GetReal / fmi3GetFloat64 of `vrs`: the raw status and the values.
    fn read_reals(&mut self, vrs: &[u32]) -> (i32, Vec<f64>);

    /// Makes the call (or reports why it was skipped).
    fn exec(&mut self, op: &Op) -> Outcome {
        let c = self.handle();
        if let Some(out) = self.states_mut().call(c, op) {
            return out;
        }
        self.version_call(op)
    }

    /// The log position, for [`Session::messages_since`].
    fn mark(&self) -> u64 {
        self.sink().mark()
    }

    fn messages_since(&self, mark: u64) -> Vec<String> {
        messages_since(self.sink(), mark)
    }

    /// The buffers serialized so far (the continuation check takes them to another instance).
    fn buffers(&self) -> &[Vec<u8>] {
        &self.states().buffers
    }

    /// Bytes to deserialize as [`super::call::Bytes::Own`] buffers (from another session).
    fn add_buffer(&mut self, bytes: Vec<u8>) {
        self.states_mut().buffers.push(bytes);
    }
}

/// Loads the FMU binary for `version`.
pub fn open(version: FmiVersion, setup: Setup) -> Result<Box<dyn Session>, String> {
    Ok(match version {
        FmiVersion::Fmi2 => Box::new(super::fmi2::Session2::open(setup)?),
        FmiVersion::Fmi3 => Box::new(super::fmi3::Session3::open(setup)?),
    })
}
