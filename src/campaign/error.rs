//! Errors and warnings of the campaign reader and writer.
//!
//! Every error carries a [`Location`]: the file, and where known the line, the column (a
//! 1-based character column for TOML, a 1-based field number and the column's header name
//! for CSV) and the TOML key; plus the offending value and what was expected. The message
//! reads like a compiler diagnostic:
//!
//! ```text
//! flights/F001/flight.toml:3:11 [mass_kg]: -1.0 is not valid: expected a mass > 0 kg
//! ```

use std::fmt;
use std::path::{Path, PathBuf};

/// Where in the campaign a problem is: file, line, column and key, as far as known.
///
/// A boxed [`Place`] (fields reachable through `Deref`), so that a `Result<_, CampaignError>`
/// stays small.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location(Box<Place>);

/// The content of a [`Location`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Place {
    /// The file (or folder) concerned.
    pub path: PathBuf,
    /// 1-based line number, if the problem is on one line.
    pub line: Option<usize>,
    /// 1-based column: a character column in TOML, a field number in CSV.
    pub column: Option<usize>,
    /// The TOML key (dotted, `atmosphere.temperature_c`) or the CSV column header.
    pub key: Option<String>,
}

impl std::ops::Deref for Location {
    type Target = Place;
    fn deref(&self) -> &Place {
        &self.0
    }
}

impl std::ops::DerefMut for Location {
    fn deref_mut(&mut self) -> &mut Place {
        &mut self.0
    }
}

impl Location {
    /// A location from its parts.
    pub fn new(place: Place) -> Location {
        Location(Box::new(place))
    }

    /// A whole file or folder.
    pub fn file(path: &Path) -> Location {
        Location::new(Place {
            path: path.to_path_buf(),
            line: None,
            column: None,
            key: None,
        })
    }

    /// A line of a file.
    pub fn line(path: &Path, line: usize) -> Location {
        let mut at = Location::file(path);
        at.line = Some(line);
        at
    }

    /// A line and column of a file (no key).
    pub fn line_column(path: &Path, line: usize, column: usize) -> Location {
        let mut at = Location::line(path, line);
        at.column = Some(column);
        at
    }

    /// A cell of a CSV file: line, 1-based field number and the column's name.
    pub fn cell(path: &Path, line: usize, column: usize, name: &str) -> Location {
        Location::new(Place {
            path: path.to_path_buf(),
            line: Some(line),
            column: Some(column),
            key: Some(name.to_string()),
        })
    }

    /// A TOML key, with its line and column when the key is present in the file.
    pub fn key(path: &Path, line_column: Option<(usize, usize)>, key: &str) -> Location {
        Location::new(Place {
            path: path.to_path_buf(),
            line: line_column.map(|(l, _)| l),
            column: line_column.map(|(_, c)| c),
            key: Some(key.to_string()),
        })
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(column) = self.column {
                write!(f, ":{column}")?;
            }
        }
        if let Some(key) = &self.key {
            write!(f, " [{key}]")?;
        }
        Ok(())
    }
}

/// Why a campaign could not be read or written.
///
/// Each variant names where the problem is ([`Location`]), the offending value and what was
/// expected. Fix the file at that place; nothing was read or written.
#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    /// A file or folder of the layout is missing or cannot be read. Check the path in
    /// `campaign.toml` and the file's permissions.
    #[error("{at}: cannot read {expected}: {source}")]
    Io {
        /// The file.
        at: Location,
        /// What the file should have been.
        expected: String,
        /// The operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// A file that must be text is not valid UTF-8 at the given place.
    #[error("{at}: invalid UTF-8 text: expected {expected}")]
    Encoding {
        /// First invalid byte.
        at: Location,
        /// What was expected there.
        expected: String,
    },
    /// A TOML file does not parse (syntax error, duplicate key, ...).
    #[error("{at}: TOML syntax error: {message}")]
    Toml {
        /// Where the parser stopped.
        at: Location,
        /// The TOML parser's explanation.
        message: String,
    },
    /// A required TOML key is absent.
    #[error("{at}: missing key: expected {expected}")]
    MissingKey {
        /// File and key (the line of the enclosing table when it exists).
        at: Location,
        /// What the key should hold.
        expected: String,
    },
    /// A TOML key holds a value of the wrong type (a string for a number, ...).
    #[error("{at}: {found} `{value}` has the wrong type: expected {expected}")]
    WrongType {
        /// File, line, column and key.
        at: Location,
        /// The TOML type found (`string`, `integer`, ...).
        found: String,
        /// The value as written.
        value: String,
        /// The type expected.
        expected: String,
    },
    /// A value is of the right type but impossible or not allowed: a wrong `format`
    /// string, a radius <= 0, a non-positive mass, humidity outside 0..100, a negative
    /// microphone height, bands not ascending, ...
    #[error("{at}: {value} is not valid: expected {expected}")]
    BadValue {
        /// File, line, column and key (or CSV column).
        at: Location,
        /// The value as written.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// A frequency that is not one of the campaign's nominal one-third-octave bands, in
    /// `campaign.toml` `[bands] nominal_hz` or as a `levels.csv` column.
    #[error("{at}: unknown band `{value}`: expected {expected}")]
    UnknownBand {
        /// File, line and column (or array element).
        at: Location,
        /// The band label as written.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// A header of a CSV file is not the one FORMAT.md prescribes: a column missing,
    /// renamed, out of order or extra (for `levels.csv`: the band columns must be exactly
    /// `[bands] nominal_hz`, in that order).
    #[error("{at}: header field `{found}`: expected {expected}")]
    Header {
        /// File, line 1 and the 1-based field number.
        at: Location,
        /// The header field found (empty when the header is too short).
        found: String,
        /// What was expected there.
        expected: String,
    },
    /// A CSV row has the wrong number of fields.
    #[error("{at}: {found} fields: expected {expected}")]
    FieldCount {
        /// File and line.
        at: Location,
        /// Number of fields found.
        found: usize,
        /// What was expected.
        expected: String,
    },
    /// A CSV field is not a number, or not a finite one.
    #[error("{at}: `{value}` is not valid: expected {expected}")]
    Number {
        /// File, line, field number and column name.
        at: Location,
        /// The field as written.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// A `levels.csv` row names a microphone that is not in `microphones.csv`.
    #[error("{at}: unknown microphone `{value}`: expected an id from {microphones}")]
    UnknownMicrophone {
        /// File, line and column.
        at: Location,
        /// The id found.
        value: String,
        /// The microphones file.
        microphones: PathBuf,
    },
    /// Two rows of `microphones.csv` have the same id.
    #[error(
        "{at}: duplicate microphone id `{value}` (first on line {first_line}): expected unique ids"
    )]
    DuplicateMicrophone {
        /// File, line and column of the second occurrence.
        at: Location,
        /// The id.
        value: String,
        /// Line of the first occurrence.
        first_line: usize,
    },
    /// Two flyovers have the same id (the writer's input, or folders that differ only in
    /// a way the file system keeps but the id does not).
    #[error("{at}: duplicate flight id `{value}`: expected unique ids")]
    DuplicateFlight {
        /// The second flight's folder.
        at: Location,
        /// The id.
        value: String,
    },
    /// `track.csv` times are not strictly increasing.
    #[error(
        "{at}: time {value} s is not after the previous sample's {previous} s: expected strictly increasing times"
    )]
    TimeNotIncreasing {
        /// File, line and column of the offending time.
        at: Location,
        /// The time as written.
        value: String,
        /// The previous time as written.
        previous: String,
    },
    /// A flight folder's `flight.toml` `id` differs from the folder name.
    #[error("{at}: id `{value}` differs from its folder name: expected `{folder}`")]
    FlightIdMismatch {
        /// `flight.toml`, with the line and column of the `id` value.
        at: Location,
        /// The id in the file.
        value: String,
        /// The folder name.
        folder: String,
    },
    /// A `microphones.csv` `ground` field is neither `grass`, `concrete` nor a positive
    /// finite flow resistivity.
    #[error(
        "{at}: ground `{value}` is not valid: expected `grass`, `concrete` or a flow resistivity > 0 in kPa s m^-2"
    )]
    BadGround {
        /// File, line and column.
        at: Location,
        /// The field as written.
        value: String,
    },
    /// `track.csv`, `levels.csv` or `microphones.csv` has a header but no data rows, or
    /// the flights folder holds no flight.
    #[error("{at}: no data: expected {expected}")]
    Empty {
        /// The file or folder.
        at: Location,
        /// What should have been there.
        expected: String,
    },
    /// The writer was given a campaign that cannot be written as a valid
    /// `hemiprint-campaign/1` layout (an id with a comma, levels of the wrong shape, a
    /// non-finite value, times that collide once rounded, ...). Nothing was written.
    #[error("{at}: cannot write {value}: expected {expected}")]
    Unwritable {
        /// The file that would have held it.
        at: Location,
        /// The offending value.
        value: String,
        /// What the format needs.
        expected: String,
    },
    /// A `levels.csv` band level outside the plausible range (module
    /// [`crate::campaign::sanity`]): a missing-value code, a unit error or a corrupted
    /// export. Correct the value, or write an empty field for a missing one.
    #[error("{at}: {value} is not plausible: expected {expected}")]
    Implausible {
        /// File, line, field number and column name.
        at: Location,
        /// The value as written.
        value: String,
        /// The plausible range.
        expected: String,
    },
    /// Two `levels.csv` rows with the same `t_s` and `mic` but different levels: which
    /// one is the measurement cannot be told. Remove the wrong row.
    #[error(
        "{at}: `{value}` differs from the row with the same t_s and mic on line {first_line}: expected one spectrum per frame and microphone"
    )]
    ConflictingRow {
        /// File, line, field number and column name of the first differing value.
        at: Location,
        /// The value as written.
        value: String,
        /// Line of the first row with that `t_s` and `mic`.
        first_line: usize,
    },
    /// Every flyover of the campaign failed a track check (module
    /// [`crate::campaign::sanity`]); nothing is left to ingest or validate. Fix the tracks,
    /// or widen the track limits if they are wrong for this campaign.
    #[error(
        "{at}: all {count} flyovers were excluded by the track checks (the first: {first}): expected at least one flyover with a plausible track"
    )]
    AllExcluded {
        /// The flights folder.
        at: Location,
        /// Number of flyovers excluded.
        count: usize,
        /// The first exclusion, with its file, line, column, value and limit.
        first: String,
    },
    /// The writer's destination already exists and is not an empty folder; it is never
    /// overwritten. Choose a new folder or remove the old one.
    #[error("{at}: destination exists and is not an empty folder: expected a new or empty folder")]
    DestinationExists {
        /// The destination.
        at: Location,
    },
}

/// The `at` of every variant (one list for both accessors).
macro_rules! location_of {
    ($error:expr) => {
        match $error {
            CampaignError::Io { at, .. }
            | CampaignError::Encoding { at, .. }
            | CampaignError::Toml { at, .. }
            | CampaignError::MissingKey { at, .. }
            | CampaignError::WrongType { at, .. }
            | CampaignError::BadValue { at, .. }
            | CampaignError::UnknownBand { at, .. }
            | CampaignError::Header { at, .. }
            | CampaignError::FieldCount { at, .. }
            | CampaignError::Number { at, .. }
            | CampaignError::UnknownMicrophone { at, .. }
            | CampaignError::DuplicateMicrophone { at, .. }
            | CampaignError::DuplicateFlight { at, .. }
            | CampaignError::TimeNotIncreasing { at, .. }
            | CampaignError::FlightIdMismatch { at, .. }
            | CampaignError::BadGround { at, .. }
            | CampaignError::Empty { at, .. }
            | CampaignError::Unwritable { at, .. }
            | CampaignError::Implausible { at, .. }
            | CampaignError::ConflictingRow { at, .. }
            | CampaignError::AllExcluded { at, .. }
            | CampaignError::DestinationExists { at } => at,
        }
    };
}

impl CampaignError {
    /// Where the problem is, for re-locating an error (the writer's read-back check).
    pub(crate) fn location_mut(&mut self) -> &mut Location {
        location_of!(self)
    }

    /// Where the problem is.
    pub fn location(&self) -> &Location {
        location_of!(self)
    }

    /// The file (or folder) the problem is in.
    pub fn path(&self) -> &Path {
        &self.location().path
    }
}

/// Something in a campaign that was read but deserves attention; reading went on.
#[derive(Debug, Clone, PartialEq)]
pub enum CampaignWarning {
    /// A key of `campaign.toml` or `flight.toml` that FORMAT.md does not define; it was
    /// ignored (a misspelt optional key would silently take its default). Extra keys of
    /// `helicopter.toml` are not warned about: they are kept in `Helicopter::extra`.
    UnknownKey {
        /// File, line, column and key.
        at: Location,
    },
    /// An entry of the flights folder that is not a folder (a stray file); it was ignored.
    IgnoredEntry {
        /// The entry.
        at: Location,
    },
    /// A `levels.csv` row identical to an earlier one (same `t_s`, `mic` and levels, as a
    /// concatenated export writes it); it was dropped.
    DuplicateRow {
        /// File and line of the duplicate.
        at: Location,
        /// Line of the first occurrence.
        first_line: usize,
    },
    /// A run of `track.csv` rows whose attitude turns faster than any helicopter can and
    /// back (`campaign::sanity`, "Attitude glitches"); its attitudes were replaced by the
    /// interpolation between the rows before and after it.
    AttitudeGlitch {
        /// File, first line of the run and the roll column.
        at: Location,
        /// Last line of the run.
        last_line: usize,
        /// The rotation that enters the run, deg.
        change_deg: f64,
        /// Its rate, deg/s.
        rate_deg_s: f64,
        /// The rows interpolated between: lines before and after the run.
        from_line: usize,
        /// See `from_line`.
        to_line: usize,
    },
}

impl fmt::Display for CampaignWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CampaignWarning::UnknownKey { at } => {
                write!(f, "{at}: unknown key ignored")
            }
            CampaignWarning::IgnoredEntry { at } => {
                write!(f, "{at}: not a flight folder, ignored")
            }
            CampaignWarning::DuplicateRow { at, first_line } => {
                write!(
                    f,
                    "{at}: same t_s, mic and levels as line {first_line}; duplicate dropped"
                )
            }
            CampaignWarning::AttitudeGlitch {
                at,
                last_line,
                change_deg,
                rate_deg_s,
                from_line,
                to_line,
            } => write!(
                f,
                "{at}: the attitude turns {change_deg:.1} deg in one step ({rate_deg_s:.0} deg/s, \
                 beyond the {} deg/s a helicopter can) and back by line {}; the attitudes of \
                 lines {}..={last_line} are replaced by the interpolation between lines \
                 {from_line} and {to_line}",
                super::sanity::MAX_ATTITUDE_RATE_DEG_S,
                to_line,
                at.line.unwrap_or(0),
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_stay_small_and_messages_read_like_diagnostics() {
        // Small enough for clippy's result_large_err (128 bytes) in callers' closures.
        assert!(std::mem::size_of::<CampaignError>() <= 96);
        let e = CampaignError::BadValue {
            at: Location::key(Path::new("f/flight.toml"), Some((3, 11)), "mass_kg"),
            value: "-1.0".into(),
            expected: "a mass > 0 kg".into(),
        };
        assert_eq!(
            e.to_string(),
            "f/flight.toml:3:11 [mass_kg]: -1.0 is not valid: expected a mass > 0 kg"
        );
        assert_eq!(e.path(), Path::new("f/flight.toml"));
    }
}
