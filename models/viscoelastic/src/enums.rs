//! The FMU enumeration shared by the joint and the excitation FMUs, so that a connected pair
//! agrees on what `source` means.

use crate::joint::Source;
use fmu::EnumType;

/// `source` of both FMUs: which motor model drives the joint (Table I).
pub static SOURCE: EnumType = EnumType {
    name: "MotorSource",
    description: "Motor model driving the joint: what the input u is",
    items: &[
        (
            "velocity",
            Source::Velocity as i32,
            "u is the motor velocity theta' [rad/s]",
        ),
        (
            "acceleration",
            Source::Acceleration as i32,
            "u is the motor acceleration theta'' [rad/s2]",
        ),
        (
            "torque",
            Source::Torque as i32,
            "u is the motor torque tau_m [N.m]",
        ),
    ],
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_source_is_an_item() {
        for s in Source::ALL {
            assert!(SOURCE.contains(s.value()));
        }
        assert!(!SOURCE.contains(0));
    }
}
