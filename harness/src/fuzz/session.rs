//! What the sequence runner needs of an FMU instance, whatever the version: make a call, read
//! Real values for the judge, see the log.

use std::path::PathBuf;

use super::call::{Op, Outcome};
use crate::import::FmiVersion;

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

/// One FMU binary loaded with at most one instance at a time, driven by raw calls.
pub trait Session {
    /// Makes the call (or reports why it was skipped).
    fn exec(&mut self, op: &Op) -> Outcome;
    /// fmi2GetReal / fmi3GetFloat64 of `vrs`: the raw status and the values.
    fn read_reals(&mut self, vrs: &[u32]) -> (i32, Vec<f64>);
    /// The log position, for [`Session::messages_since`].
    fn mark(&self) -> u64;
    fn messages_since(&self, mark: u64) -> Vec<String>;
    /// The buffers serialized so far (the continuation check takes them to another instance).
    fn buffers(&self) -> &[Vec<u8>];
    /// Bytes to deserialize as [`super::call::Bytes::Own`] buffers (from another session).
    fn add_buffer(&mut self, bytes: Vec<u8>);
}

/// Loads the FMU binary for `version`.
pub fn open(version: FmiVersion, setup: Setup) -> Result<Box<dyn Session>, String> {
    Ok(match version {
        FmiVersion::Fmi2 => Box::new(super::fmi2::Session2::open(setup)?),
        FmiVersion::Fmi3 => Box::new(super::fmi3::Session3::open(setup)?),
    })
}
