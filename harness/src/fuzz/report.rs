//! Findings and the summary: one class per kind of defect, a table per class and FMU, and for
//! the first finding of each pair the calls that led to it and the command that replays it.

use std::collections::BTreeMap;
use std::fmt::Write;

/// The kinds of defect the judge reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Class {
    /// The process died by a signal or an abort during a call.
    Crash,
    /// A call did not return within the time limit.
    Hang,
    /// A call returned OK or Warning and left an inf or NaN in an output, derivative, event
    /// indicator or directional derivative.
    NonFinite,
    /// A call the standard does not allow in the current state returned OK or Warning.
    WrongState,
    /// A call returned OK or Warning after an error had put the instance in the error state
    /// (FMI 2.0) or Terminated (FMI 3.0), where the standard allows it no more.
    AfterError,
    /// fmi2Get*Status with a kind the standard does not define for that function returned OK.
    StatusKind,
    /// fmi2Get*Status in a state where it is not allowed returned OK.
    StatusWrongState,
    /// A call not allowed in Intermediate Update Mode, made from inside the callback, returned OK.
    CallbackReentry,
    /// A restored state continued differently from the original.
    ContinuationDiffers,
}

impl Class {
    pub const ALL: [Class; 9] = [
        Class::Crash,
        Class::Hang,
        Class::NonFinite,
        Class::WrongState,
        Class::AfterError,
        Class::StatusKind,
        Class::StatusWrongState,
        Class::CallbackReentry,
        Class::ContinuationDiffers,
    ];

    pub fn label(self) -> &'static str {
        match self {
            Class::Crash => "crash",
            Class::Hang => "hang",
            Class::NonFinite => "non-finite after OK",
            Class::WrongState => "accepted in wrong state",
            Class::AfterError => "accepted after an error",
            Class::StatusKind => "status kind",
            Class::StatusWrongState => "status in wrong state",
            Class::CallbackReentry => "callback re-entry accepted",
            Class::ContinuationDiffers => "continuation differs",
        }
    }

    pub fn from_label(text: &str) -> Option<Class> {
        Class::ALL.into_iter().find(|c| c.label() == text)
    }
}

/// One finding, with what is needed to replay it.
#[derive(Debug, Clone, PartialEq)]
pub struct Finding {
    pub class: Class,
    /// Model name and version, e.g. "Thrower FMI 2.0".
    pub fmu: String,
    /// What the sequence was (interface and options).
    pub what: String,
    pub seed: u64,
    /// The sequence index; `None` for the continuation check.
    pub index: Option<u64>,
    pub detail: String,
    /// The calls up to the finding, each with what it returned.
    pub calls: Vec<String>,
    /// The command that runs it again with a call trace.
    pub replay: String,
}

/// Calls of a finding shown in the report; the replay shows all.
const SHOWN_CALLS: usize = 40;

/// The summary table (findings per class and FMU) and the first finding of each pair in
/// full.
pub fn summary(findings: &[Finding]) -> String {
    let mut counts: BTreeMap<(&str, Class), (usize, &Finding)> = BTreeMap::new();
    for f in findings {
        counts
            .entry((f.fmu.as_str(), f.class))
            .and_modify(|(n, _)| *n += 1)
            .or_insert((1, f));
    }
    let mut s = String::new();
    if findings.is_empty() {
        s.push_str("no findings\n");
        return s;
    }
    let _ = writeln!(
        s,
        "{:<32} {:<28} {:>6}  first (seed/index)",
        "FMU", "class", "count"
    );
    for ((fmu, class), (n, first)) in &counts {
        let at = match first.index {
            Some(i) => format!("{}/{i}", first.seed),
            None => "continuation check".to_string(),
        };
        let _ = writeln!(s, "{fmu:<32} {:<28} {n:>6}  {at}", class.label());
    }
    for ((fmu, class), (_, f)) in &counts {
        let _ = writeln!(s, "\n== {} in {fmu}: {}", class.label(), f.detail);
        let _ = writeln!(s, "   sequence: {}", f.what);
        let skip = f.calls.len().saturating_sub(SHOWN_CALLS);
        if skip > 0 {
            let _ = writeln!(s, "   ... {skip} earlier calls (see the replay)");
        }
        for c in f.calls.iter().skip(skip) {
            let _ = writeln!(s, "   {c}");
        }
        let _ = writeln!(s, "   replay: {}", f.replay);
    }
    s
}

/// Every finding, one line each (class, FMU, seed/index, what).
pub fn list(findings: &[Finding]) -> String {
    let mut s = String::new();
    for f in findings {
        let at = f
            .index
            .map_or("continuation".to_string(), |i| format!("{}/{i}", f.seed));
        let _ = writeln!(
            s,
            "{:<28} {:<24} {at:<12} {}",
            f.class.label(),
            f.fmu,
            f.detail
        );
    }
    s
}

/// Counts per class, for the totals line.
pub fn totals(findings: &[Finding]) -> String {
    let parts: Vec<String> = Class::ALL
        .iter()
        .filter_map(|c| {
            let n = findings.iter().filter(|f| f.class == *c).count();
            (n > 0).then(|| format!("{} {n}", c.label()))
        })
        .collect();
    if parts.is_empty() {
        "no findings".into()
    } else {
        parts.join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_round_trip() {
        for c in Class::ALL {
            assert_eq!(Class::from_label(c.label()), Some(c));
        }
        assert_eq!(Class::from_label("nothing"), None);
    }

    #[test]
    fn the_summary_counts_per_class_and_fmu_and_shows_the_first() {
        let f = |fmu: &str, class, index| Finding {
            class,
            fmu: fmu.into(),
            what: "w".into(),
            seed: 3,
            index: Some(index),
            detail: format!("d{index}"),
            calls: (0..50).map(|i| format!("call {i}")).collect(),
            replay: format!("replay {index}"),
        };
        let all = vec![
            f("A", Class::Crash, 4),
            f("A", Class::Crash, 9),
            f("B", Class::Hang, 1),
        ];
        let s = summary(&all);
        assert!(s.contains("crash"), "{s}");
        assert!(
            s.lines()
                .any(|l| l.starts_with('A') && l.contains(" 2  3/4")),
            "{s}"
        );
        assert!(s.contains("d4") && !s.contains("d9"), "{s}");
        assert!(s.contains("10 earlier calls"), "{s}");
        assert!(s.contains("replay 1"));
        assert_eq!(totals(&all), "crash 2, hang 1");
        assert_eq!(summary(&[]), "no findings\n");
    }
}
