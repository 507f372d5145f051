//! Log categories, statuses and the filter chosen by the host (`loggingOn`, `fmi2SetDebugLogging`).
//!
//! Independent of the FMI version: the C-ABI layers provide a [`LogSink`] that forwards to the
//! host's logger callback.

/// Status of a call, the one the importer uses too (the FMUs return only the five codes of
/// both versions, never `Pending`).
pub use fmi_common::Status;

/// The log categories declared in every model description.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    Events,
    StatusWarning,
    StatusDiscard,
    StatusError,
    StatusFatal,
    All,
}

impl Category {
    pub const ALL: [Category; 6] = [
        Category::Events,
        Category::StatusWarning,
        Category::StatusDiscard,
        Category::StatusError,
        Category::StatusFatal,
        Category::All,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Category::Events => "logEvents",
            Category::StatusWarning => "logStatusWarning",
            Category::StatusDiscard => "logStatusDiscard",
            Category::StatusError => "logStatusError",
            Category::StatusFatal => "logStatusFatal",
            Category::All => "logAll",
        }
    }

    pub fn description(self) -> &'static str {
        match self {
            Category::Events => "Events: phase changes, switches, contact loss, located in time",
            Category::StatusWarning => "Calls that returned a warning",
            Category::StatusDiscard => "Calls that returned discard",
            Category::StatusError => "Calls that returned an error, with the reason",
            Category::StatusFatal => "Calls that returned fatal, with the reason",
            Category::All => "Every call with its arguments (verbose)",
        }
    }

    pub fn from_name(name: &str) -> Option<Category> {
        Category::ALL.into_iter().find(|c| c.name() == name)
    }

    /// The category a message of `status` is logged under.
    pub fn for_status(status: Status) -> Category {
        match status {
            Status::Ok => Category::All,
            Status::Warning => Category::StatusWarning,
            Status::Discard => Category::StatusDiscard,
            Status::Error => Category::StatusError,
            Status::Fatal => Category::StatusFatal,
            // Never returned by these FMUs; logged as the errors they would be to a host.
            Status::Pending | Status::Invalid(_) => Category::StatusError,
        }
    }

    fn bit(self) -> u8 {
        1 << (self as u8)
    }
}

/// Which categories the host asked for.
///
/// Errors and fatal errors are reported whatever the filter says: a host that switched debug
/// logging off still needs to know why a call failed. Everything else obeys `loggingOn` and the
/// per-category choices.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LogFilter {
    enabled: u8,
}

impl LogFilter {
    /// `loggingOn` of `fmi2Instantiate`: all categories, or none.
    pub fn new(logging_on: bool) -> Self {
        LogFilter {
            enabled: if logging_on { 0x3f } else { 0 },
        }
    }

    /// `fmi2SetDebugLogging`: no categories means all of them.
    pub fn set(&mut self, logging_on: bool, categories: &[Category]) {
        let mask = if categories.is_empty() {
            0x3f
        } else {
            categories.iter().fold(0, |m, c| m | c.bit())
        };
        if logging_on {
            self.enabled |= mask;
        } else {
            self.enabled &= !mask;
        }
    }

    pub fn enabled(&self, category: Category) -> bool {
        matches!(category, Category::StatusError | Category::StatusFatal)
            || self.enabled & category.bit() != 0
    }

    /// Whether per-call tracing is on (callers skip formatting otherwise).
    pub fn tracing(&self) -> bool {
        self.enabled & Category::All.bit() != 0
    }
}

/// Where an instance's messages go: the host's logger, behind the FMI layer.
pub trait LogSink: Send {
    fn emit(&mut self, status: Status, category: Category, message: &str);
}

/// A sink that keeps messages in memory (tests and in-process drivers).
#[derive(Debug, Default, Clone)]
pub struct MemorySink {
    pub messages: Vec<(Status, Category, String)>,
}

impl LogSink for MemorySink {
    fn emit(&mut self, status: Status, category: Category, message: &str) {
        self.messages.push((status, category, message.to_owned()));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filter_follows_logging_on_and_categories() {
        let mut f = LogFilter::new(false);
        assert!(!f.enabled(Category::Events));
        assert!(f.enabled(Category::StatusError), "errors always reported");
        f.set(true, &[Category::Events]);
        assert!(f.enabled(Category::Events));
        assert!(!f.enabled(Category::All));
        f.set(true, &[]);
        assert!(f.tracing());
        f.set(false, &[Category::All]);
        assert!(!f.tracing());
        assert!(f.enabled(Category::Events));
        f.set(false, &[]);
        assert!(!f.enabled(Category::StatusWarning));
    }

    #[test]
    fn category_names_round_trip() {
        for c in Category::ALL {
            assert_eq!(Category::from_name(c.name()), Some(c));
        }
        assert_eq!(Category::from_name("logNothing"), None);
    }
}
