//! Lists of function names built from their parts at compile time.

/// The concatenation of `parts`; `N` must be their total length (checked when compiling).
pub const fn concat<const N: usize>(parts: &[&[&'static str]]) -> [&'static str; N] {
    let mut out = [""; N];
    let mut at = 0;
    let mut p = 0;
    while p < parts.len() {
        let part = parts[p];
        let mut i = 0;
        while i < part.len() {
            assert!(at < N, "the parts are longer than the list");
            out[at] = part[i];
            at += 1;
            i += 1;
        }
        p += 1;
    }
    assert!(at == N, "the parts are shorter than the list");
    out
}

#[cfg(test)]
mod tests {
    use crate::{fmi2, fmi3};
    use std::collections::HashSet;

    fn distinct(names: &[&str], prefix: &str) {
        let set: HashSet<_> = names.iter().collect();
        assert_eq!(set.len(), names.len(), "a name is listed twice");
        assert!(names.iter().all(|n| n.starts_with(prefix)));
    }

    #[test]
    fn every_function_is_listed_once_in_its_version() {
        distinct(&fmi2::FUNCTIONS, "fmi2");
        distinct(&fmi3::FUNCTIONS, "fmi3");
        assert_eq!(fmi2::FUNCTIONS[25], fmi2::MODEL_EXCHANGE_FUNCTIONS[0]);
        assert_eq!(fmi3::FUNCTIONS[74], "fmi3ActivateModelPartition");
    }
}
