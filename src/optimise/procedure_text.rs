//! The optimised procedure as a procedure file: the original text with the moved control
//! points' values replaced in place (comments, layout and the `[optimise]` table kept), and
//! its relative paths made absolute so that the file works from any folder.

use super::spec::{Coordinate, OptimiseSpec};
use crate::flight::procedure::{ProcedureError, parse_toml};
use serde::Deserialize;
use std::ops::Range;
use std::path::Path;
use toml::Spanned;

#[derive(Deserialize)]
struct EditFile {
    helicopter: Spanned<toml::Value>,
    control_points: Vec<EditPoint>,
    carpet: EditCarpet,
    optimise: Option<EditOptimise>,
}

#[derive(Deserialize)]
struct EditPoint {
    x_m: Spanned<f64>,
    y_m: Spanned<f64>,
    z_m: Spanned<f64>,
    v_m_s: Spanned<f64>,
}

#[derive(Deserialize)]
struct EditCarpet {
    path: Option<Spanned<String>>,
}

#[derive(Deserialize)]
struct EditOptimise {
    objective: Option<EditObjective>,
    second_objective: Option<EditObjective>,
}

#[derive(Deserialize)]
struct EditObjective {
    raster: Option<Spanned<String>>,
}

/// A number as TOML writes a float: the shortest text that reads back to the same `f64`,
/// with a decimal point.
fn float_text(v: f64) -> String {
    format!("{v:?}")
}

/// The procedure file `text` (read from `file`) with the free coordinates of `spec` set to
/// `x`, relative paths made absolute, and `header` (comment lines) in front.
pub fn optimised_procedure_text(
    text: &str,
    file: &Path,
    spec: &OptimiseSpec,
    x: &[f64],
    header: &str,
) -> Result<String, ProcedureError> {
    let raw: EditFile = parse_toml(text, file)?;
    let base = file.parent().unwrap_or(Path::new("."));
    let mut edits: Vec<(Range<usize>, String)> = Vec::new();
    for (f, &v) in spec.free.iter().zip(x) {
        let Some(p) = raw.control_points.get(f.point) else {
            continue;
        };
        let span = match f.coordinate {
            Coordinate::X => p.x_m.span(),
            Coordinate::Y => p.y_m.span(),
            Coordinate::Z => p.z_m.span(),
            Coordinate::V => p.v_m_s.span(),
        };
        edits.push((span, float_text(v)));
    }
    let absolute = |rel: &Spanned<String>, edits: &mut Vec<(Range<usize>, String)>| {
        let joined = base.join(rel.get_ref());
        let full = std::fs::canonicalize(&joined)
            .or_else(|_| std::path::absolute(&joined))
            .unwrap_or(joined);
        edits.push((
            rel.span(),
            toml::Value::String(full.display().to_string()).to_string(),
        ));
    };
    if let toml::Value::String(h) = raw.helicopter.get_ref() {
        let spanned = Spanned::new(raw.helicopter.span(), h.clone());
        absolute(&spanned, &mut edits);
    }
    if let Some(p) = &raw.carpet.path {
        absolute(p, &mut edits);
    }
    if let Some(o) = &raw.optimise {
        for r in [&o.objective, &o.second_objective]
            .into_iter()
            .flatten()
            .filter_map(|o| o.raster.as_ref())
        {
            absolute(r, &mut edits);
        }
    }
    edits.sort_by_key(|e| std::cmp::Reverse(e.0.start));
    let mut out = text.to_string();
    for (span, value) in edits {
        if span.end <= out.len()
            && out.is_char_boundary(span.start)
            && out.is_char_boundary(span.end)
        {
            out.replace_range(span, &value);
        }
    }
    Ok(format!("{header}{out}"))
}

#[cfg(test)]
mod tests {
    #[test]
    fn floats_read_back_exactly_and_look_like_floats() {
        for v in [400.0, -3124.56789, 0.1, 21.000000000000004] {
            let t = super::float_text(v);
            assert!(t.contains('.') || t.contains('e'), "{t}");
            assert_eq!(t.parse::<f64>().unwrap(), v);
        }
    }
}
