//! The ECAC Doc 32 / NORAH2 hemisphere method against phonometry, an independent clean-room
//! implementation validated against the NORAH2 reference implementation: reference values
//! in `tests/data/doc32/reference.json`, made once by `tests/data/doc32/make_reference.py`
//! (its docstring has the command and the versions).

mod cross_check;
mod jobs;

use serde_json::Value;
use std::sync::OnceLock;

/// The reference values.
pub(crate) fn reference() -> &'static Value {
    static REFERENCE: OnceLock<Value> = OnceLock::new();
    REFERENCE.get_or_init(|| {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data/doc32/reference.json"
        );
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
    })
}

/// A JSON array of numbers (null = NaN).
pub(crate) fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap_or(f64::NAN))
        .collect()
}
