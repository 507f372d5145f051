//! `fmi2Status` / `fmi3Status` as a Rust enum.

use std::fmt;

/// A status code returned by an FMI function. The codes are the same in FMI 2.0 and 3.0
/// (`Pending` exists only in FMI 2.0's asynchronous Co-Simulation). Ordered as the codes are,
/// so that `s <= Status::Warning` says the call succeeded and `max` gives the worse of two.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
    Pending,
    /// A value outside the standard's enumeration (a broken FMU).
    Invalid(i32),
}

impl Status {
    /// The status a C function returned.
    pub fn from_raw(raw: i32) -> Status {
        match raw {
            0 => Status::Ok,
            1 => Status::Warning,
            2 => Status::Discard,
            3 => Status::Error,
            4 => Status::Fatal,
            5 => Status::Pending,
            other => Status::Invalid(other),
        }
    }

    /// OK or Warning: the call succeeded.
    pub const fn succeeded(self) -> bool {
        matches!(self, Status::Ok | Status::Warning)
    }

    /// The code a C function returns for this status (the inverse of [`Status::from_raw`]).
    pub const fn code(self) -> i32 {
        match self {
            Status::Ok => 0,
            Status::Warning => 1,
            Status::Discard => 2,
            Status::Error => 3,
            Status::Fatal => 4,
            Status::Pending => 5,
            Status::Invalid(v) => v,
        }
    }

    /// The FMI 2.0 C name, e.g. `fmi2Discard`.
    pub fn name(self) -> String {
        self.name_in("fmi2")
    }

    /// The status's C name with the given prefix (`fmi2` or `fmi3`).
    pub fn name_in(self, prefix: &str) -> String {
        match self {
            Status::Ok => format!("{prefix}OK"),
            Status::Warning => format!("{prefix}Warning"),
            Status::Discard => format!("{prefix}Discard"),
            Status::Error => format!("{prefix}Error"),
            Status::Fatal => format!("{prefix}Fatal"),
            Status::Pending => format!("{prefix}Pending"),
            Status::Invalid(v) => format!("invalid status {v}"),
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::Status;

    #[test]
    fn codes_follow_the_headers_enumeration() {
        // fmi2FunctionTypes.h: fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal,
        // fmi2Pending in this order, from 0.
        let names: Vec<String> = (0..6).map(|c| Status::from_raw(c).name()).collect();
        assert_eq!(
            names,
            [
                "fmi2OK",
                "fmi2Warning",
                "fmi2Discard",
                "fmi2Error",
                "fmi2Fatal",
                "fmi2Pending"
            ]
        );
        assert_eq!(Status::from_raw(-1), Status::Invalid(-1));
        for c in -1..7 {
            assert_eq!(Status::from_raw(c).code(), c);
        }
        assert!(Status::Warning < Status::Discard && Status::Error < Status::Fatal);
        assert_eq!(Status::Discard.name_in("fmi3"), "fmi3Discard");
    }
}
