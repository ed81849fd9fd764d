//! Links `foresight` as a position-dependent executable on Linux: a PIE's loader first
//! applies some 17,000 relative relocations, page-faulting in a quarter megabyte, which on
//! the small planning problems was a tenth of a `foresight plan` run (docs/BENCHMARKS.md).
//! The code stays position-independent; only the final link changes.
fn main() {
    let target = std::env::var("TARGET").unwrap_or_default();
    if target.contains("linux") && target.starts_with("x86_64") {
        println!("cargo:rustc-link-arg-bins=-no-pie");
    }
}
