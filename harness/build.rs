//! Builds the C shim that receives the FMU's variadic logger calls (Rust cannot define a
//! C-variadic function on stable).

fn main() {
    println!("cargo:rerun-if-changed=src/import/logger.c");
    cc::Build::new()
        .file("src/import/logger.c")
        .warnings(true)
        .extra_warnings(true)
        .compile("harness_fmi2_logger");
}
