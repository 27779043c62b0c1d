//! Reading `helicopter.toml` (FORMAT.md) into a [`Helicopter`], with errors that name the
//! file, the line and the key; and the optional keys the flight mechanics reads from the
//! helicopter's extra properties.
//!
//! ```
//! use hemiprint::domain::Helicopter;
//! let text = r#"
//! name = "EC135-like"
//! rotor_radius_m = 5.1
//! rotor_speed_rad_s = 41.36
//! blades = 4
//! blade_chord_m = 0.288
//! fuselage_drag_area_m2 = 1.1
//! profile_drag_coefficient = 0.008
//! induced_power_factor = 1.15
//! shaft_tilt_deg = 4.0
//! "#;
//! let h = Helicopter::from_toml_str(text, "helicopter.toml".as_ref()).unwrap();
//! assert_eq!(h.blades, 4);
//! assert_eq!(h.shaft_tilt_deg(), 4.0);
//! ```

use crate::campaign::error::CampaignError;
use crate::domain::helicopter::Helicopter;
use std::path::{Path, PathBuf};

/// Forward tilt of the main-rotor shaft relative to the fuselage H3 axis used when the
/// helicopter file has no `shaft_tilt_deg` key, degrees. A typical value for light
/// helicopters (an assumption, not an EC135 datum).
pub const DEFAULT_SHAFT_TILT_DEG: f64 = 5.0;

/// A problem with a helicopter file.
#[derive(Debug, thiserror::Error)]
pub enum HelicopterFileError {
    /// The file could not be read: check the path (relative paths are relative to the file
    /// that names it).
    #[error("{}: cannot read the helicopter file: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Not valid TOML, a missing key or a value of the wrong type (`message` is the
    /// campaign reader's located message: file:line:column [key]: what was expected).
    #[error("{message}")]
    Syntax {
        /// The file.
        file: PathBuf,
        /// 1-based line (0 when unknown).
        line: usize,
        /// 1-based column (0 when unknown).
        column: usize,
        /// The parser's message.
        message: String,
    },
    /// A key with an impossible value (FORMAT.md: radius ≤ 0, blades < 1, ...).
    #[error("{}:{line}: key `{key}` = {value}: expected {expected}", file.display())]
    Value {
        /// The file.
        file: PathBuf,
        /// 1-based line of the value.
        line: usize,
        /// The key.
        key: String,
        /// The value found.
        value: f64,
        /// What was expected.
        expected: String,
    },
}

impl Helicopter {
    /// Reads and validates a `helicopter.toml` file.
    pub fn from_toml_file(path: &Path) -> Result<Helicopter, HelicopterFileError> {
        let text = crate::io::read_text_capped(path, crate::io::MAX_TEXT_FILE_BYTES).map_err(
            |source| HelicopterFileError::Io {
                file: path.to_path_buf(),
                source,
            },
        )?;
        Helicopter::from_toml_str(&text, path)
    }

    /// Parses and validates the text of a `helicopter.toml` with the campaign reader's
    /// parser ([`crate::campaign::reader::parse_helicopter_toml`], one home for the format);
    /// `file` names it in errors. Adds the flight mechanics' own check of `shaft_tilt_deg`.
    pub fn from_toml_str(text: &str, file: &Path) -> Result<Helicopter, HelicopterFileError> {
        let h = crate::campaign::reader::parse_helicopter_toml(text, file)
            .map_err(|e| helicopter_file_error(&e, file))?;
        let tilt = h.shaft_tilt_deg_checked();
        if let Err(value) = tilt {
            return Err(HelicopterFileError::Value {
                file: file.to_path_buf(),
                line: text
                    .lines()
                    .position(|l| l.trim_start().starts_with("shaft_tilt_deg"))
                    .map_or(0, |i| i + 1),
                key: "shaft_tilt_deg".into(),
                value,
                expected: "a finite angle in [-30, 30] degrees".into(),
            });
        }
        Ok(h)
    }

    /// Forward tilt of the main-rotor shaft `i_s` relative to the fuselage, degrees: the
    /// optional extra key `shaft_tilt_deg`, else [`DEFAULT_SHAFT_TILT_DEG`] (also when the
    /// extra value is not a number within ±30°).
    pub fn shaft_tilt_deg(&self) -> f64 {
        self.shaft_tilt_deg_checked()
            .unwrap_or(DEFAULT_SHAFT_TILT_DEG)
    }

    /// The shaft tilt, or the offending value when `shaft_tilt_deg` is present but not a
    /// finite number within ±30°.
    fn shaft_tilt_deg_checked(&self) -> Result<f64, f64> {
        match self.extra.get("shaft_tilt_deg") {
            None => Ok(DEFAULT_SHAFT_TILT_DEG),
            Some(text) => match text.trim().parse::<f64>() {
                Ok(v) if v.is_finite() && v.abs() <= 30.0 => Ok(v),
                Ok(v) => Err(v),
                Err(_) => Err(f64::NAN),
            },
        }
    }
}

/// The campaign reader's error as a helicopter-file error: an impossible value keeps its
/// key and line, anything else (syntax, missing key, wrong type) its full located message.
fn helicopter_file_error(e: &CampaignError, file: &Path) -> HelicopterFileError {
    let at = e.location();
    match e {
        CampaignError::BadValue {
            value, expected, ..
        } => HelicopterFileError::Value {
            file: file.to_path_buf(),
            line: at.line.unwrap_or(0),
            key: at.key.clone().unwrap_or_default(),
            value: value.trim().parse().unwrap_or(f64::NAN),
            expected: expected.clone(),
        },
        other => HelicopterFileError::Syntax {
            file: file.to_path_buf(),
            line: at.line.unwrap_or(0),
            column: at.column.unwrap_or(0),
            message: other.to_string(),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "name = \"x\"\nrotor_radius_m = 5.1\nrotor_speed_rad_s = 41.36\nblades = 4\nblade_chord_m = 0.288\nfuselage_drag_area_m2 = 1.1\nprofile_drag_coefficient = 0.008\ninduced_power_factor = 1.15\n";

    #[test]
    fn reads_format_example_and_keeps_extras() {
        let text = format!("{GOOD}tail_rotor_radius_m = 0.98\n");
        let h = Helicopter::from_toml_str(&text, Path::new("h.toml")).unwrap();
        assert_eq!(h.rotor_radius_m, 5.1);
        assert_eq!(h.vrs_descent_speed_m_s, 4.0);
        assert_eq!(
            h.extra.get("tail_rotor_radius_m").map(String::as_str),
            Some("0.98")
        );
        assert_eq!(h.shaft_tilt_deg(), DEFAULT_SHAFT_TILT_DEG);
    }

    #[test]
    fn impossible_value_names_file_line_and_key() {
        let text = GOOD.replace("rotor_radius_m = 5.1", "rotor_radius_m = -1.0");
        let e = Helicopter::from_toml_str(&text, Path::new("h.toml")).unwrap_err();
        match e {
            HelicopterFileError::Value { line, key, .. } => {
                assert_eq!(line, 2);
                assert_eq!(key, "rotor_radius_m");
            }
            other => panic!("{other}"),
        }
        let text = GOOD.replace("blades = 4", "blades = 0");
        let msg = Helicopter::from_toml_str(&text, Path::new("h.toml"))
            .unwrap_err()
            .to_string();
        assert!(msg.contains("h.toml:4") && msg.contains("blades"), "{msg}");
    }

    #[test]
    fn wrong_type_and_missing_key_are_syntax_errors_with_a_line() {
        let text = GOOD.replace("blades = 4", "blades = \"four\"");
        let msg = Helicopter::from_toml_str(&text, Path::new("h.toml"))
            .unwrap_err()
            .to_string();
        assert!(msg.starts_with("h.toml:4:"), "{msg}");
        let text = GOOD.replace("blade_chord_m = 0.288\n", "");
        let msg = Helicopter::from_toml_str(&text, Path::new("h.toml"))
            .unwrap_err()
            .to_string();
        assert!(msg.contains("blade_chord_m"), "{msg}");
    }
}
