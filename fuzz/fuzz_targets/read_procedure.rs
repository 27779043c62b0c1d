//! Fuzz target for the procedure reader (`Procedure::from_toml_str`) and the trajectory it
//! builds (`Procedure::trajectory`: the B-spline, the speed schedule and their checks).
//!
//! The input is the text of a procedure file placed in `examples/`, so that a
//! `helicopter = "ec135.toml"` it names is the shipped helicopter file.
//!
//! Run: `cargo +nightly fuzz run read_procedure fuzz/corpus/read_procedure -- -runs=10000000`
//! from the crate root (`fuzz/corpus/read_procedure/` is seeded with the examples).
#![no_main]

use hemiprint::flight::Procedure;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let file = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/fuzz.toml"));
    if let Ok(procedure) = Procedure::from_toml_str(text, file) {
        let _ = procedure.trajectory();
    }
});
