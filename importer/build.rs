//! Builds the C shim that receives an FMI 2.0 FMU's variadic logger calls (Rust cannot define a
//! C-variadic function on stable).

fn main() {
    println!("cargo:rerun-if-changed=src/fmi2/logger.c");
    cc::Build::new()
        .file("src/fmi2/logger.c")
        .warnings(true)
        .extra_warnings(true)
        .compile("fmi_import_fmi2_logger");
}
