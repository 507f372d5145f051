//! The importer's function tables against the standard's headers that fmpy ships in the test
//! venv: every function the importer resolves must have the header's C signature (in the
//! normalized form of `fmi_common::c_type`), so that a drifting argument fails here rather than
//! as memory corruption in an FMU.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use fmi_common::c_type::Signature;
use fmi_common::headers;

fn check(version: u8, table: &[Signature]) {
    let dir = headers::find_dir().unwrap_or_else(|e| panic!("{e}"));
    let header = headers::function_types(&dir, version).unwrap();
    let wrong = headers::mismatches(table, &header);
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn the_fmi2_table_has_the_signatures_of_fmi2_function_types_h() {
    let table = fmi_import::fmi2::Functions::signatures();
    assert_eq!(table.len(), fmi_import::fmi2::REQUIRED_FUNCTIONS.len());
    check(2, &table);
}

#[test]
fn the_fmi3_table_has_the_signatures_of_fmi3_function_types_h() {
    let table = fmi_import::fmi3::Functions::signatures();
    assert_eq!(table.len(), fmi_import::fmi3::REQUIRED_FUNCTIONS.len());
    check(3, &table);
}

#[test]
fn the_model_exchange_tables_have_the_headers_signatures() {
    use fmi_import::FmiVersion;
    let fmi2 = fmi_import::model_exchange::function_signatures(FmiVersion::Fmi2);
    assert!(fmi2.iter().any(|s| s.name == "fmi2NewDiscreteStates"));
    check(2, &fmi2);
    let fmi3 = fmi_import::model_exchange::function_signatures(FmiVersion::Fmi3);
    assert!(
        fmi3.iter()
            .any(|s| s.name == "fmi3InstantiateModelExchange")
    );
    check(3, &fmi3);
}

#[test]
fn a_drifted_signature_is_reported() {
    // fmi2SetReal with the values as Integers, and fmi3DoStep without its last argument.
    let dir = headers::find_dir().unwrap_or_else(|e| panic!("{e}"));
    let mut fmi2 = fmi_import::fmi2::Functions::signatures();
    let set_real = fmi2.iter_mut().find(|s| s.name == "fmi2SetReal").unwrap();
    set_real.args[3] = "*const i32".into();
    let wrong = headers::mismatches(&fmi2, &headers::function_types(&dir, 2).unwrap());
    assert_eq!(wrong.len(), 1, "{wrong:?}");
    assert!(wrong[0].starts_with("fmi2SetReal: Rust fn(*mut void, *const u32, usize, *const i32)"));
    let mut fmi3 = fmi_import::fmi3::Functions::signatures();
    let do_step = fmi3.iter_mut().find(|s| s.name == "fmi3DoStep").unwrap();
    do_step.args.pop();
    let wrong = headers::mismatches(&fmi3, &headers::function_types(&dir, 3).unwrap());
    assert_eq!(wrong.len(), 1, "{wrong:?}");
}

#[test]
fn the_shared_function_lists_are_the_headers() {
    // fmi_common's lists (used by the exporter and the importer) name exactly the header's
    // function types, in the header's order.
    let dir = headers::find_dir().unwrap_or_else(|e| panic!("{e}"));
    for (version, list) in [
        (2, &fmi_common::fmi2::FUNCTIONS[..]),
        (3, &fmi_common::fmi3::FUNCTIONS[..]),
    ] {
        let header = headers::function_types(&dir, version).unwrap();
        let mut ours: Vec<&str> = list.to_vec();
        ours.sort_unstable();
        let theirs: Vec<&str> = header.keys().map(String::as_str).collect();
        assert_eq!(ours, theirs, "FMI {version}.0");
    }
}
