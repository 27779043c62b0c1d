//! Reads a `hemiprint-campaign/1` folder (FORMAT.md) into a [`Campaign`].
//!
//! [`read_campaign`] reads `campaign.toml`, then the helicopter and microphone files it
//! names (paths relative to `campaign.toml`), then every folder of the flights folder in
//! the order of their names as text, in parallel over flights (rayon) with a result that
//! does not depend on the number of threads: the flights are sorted before they are read,
//! and when several are bad the error reported is that of the first in that order.
//!
//! ```
//! use hemiprint::campaign::{read_campaign, write_campaign, Campaign};
//! # use hemiprint::campaign::{Flight, Levels};
//! # use hemiprint::domain::{Atmosphere, Ground, Helicopter, Microphone, TrackSample, Wind};
//! # use hemiprint::acoustics::bands::BandGrid;
//! # let bands = BandGrid::from_nominal_hz(&[50.0, 63.0]).unwrap();
//! # let mut levels = Levels::new(2);
//! # levels.push(1.5, 0, &[60.25, f32::NAN]);
//! # let sample = |t_s: f64| TrackSample { t_s, position_m: [t_s, 0.0, 100.0],
//! #     velocity_m_s: [1.0, 0.0, 0.0], roll_deg: 0.0, pitch_deg: 2.5, heading_deg: 90.0,
//! #     rotor_speed_rad_s: None };
//! # let campaign = Campaign { name: "doc".into(), bands, frame_s: 0.5, background_db: 30.0,
//! #     helicopter: Helicopter::ec135_like(),
//! #     microphones: vec![Microphone { id: "M01".into(), x_m: 0.0, y_m: 0.0,
//! #         ground_z_m: 0.0, height_m: 1.2, ground: Ground::Grass }],
//! #     flights: vec![Flight { id: "F001".into(), description: "level".into(),
//! #         mass_kg: 2500.0, atmosphere: Atmosphere::default(), wind: Wind::default(),
//! #         track: vec![sample(0.0), sample(0.1)], levels }] };
//! let dir = tempfile::tempdir().unwrap();
//! write_campaign(&campaign, &dir.path().join("c")).unwrap();
//! let read = read_campaign(&dir.path().join("c")).unwrap();
//! assert!(read.warnings.is_empty());
//! assert_eq!(read.campaign.flights[0].levels.row(0)[0], 60.25);
//! assert!(read.campaign.flights[0].levels.row(0)[1].is_nan()); // empty field = missing
//! ```
//!
//! # What is checked
//!
//! Every problem is a [`CampaignError`] naming the file, the line and the column or key,
//! the value found and what was expected:
//!
//! - files: every file of the layout exists and is UTF-8 text; the flights folder holds
//!   at least one flight folder; a folder's `flight.toml` `id` equals its name;
//! - TOML: syntax (the toml crate's own message and position), required keys present,
//!   each key of the right type (integers are accepted for real numbers; `blades` must be
//!   an integer), every number finite; `format` is exactly `hemiprint-campaign/1`; bands
//!   are nominal IEC 61260-1 frequencies, strictly ascending; `frame_s` > 0; helicopter
//!   values possible ([`Helicopter::validate`]); mass > 0; temperature above absolute
//!   zero; relative humidity in 0..=100 %; pressure > 0; wind speed >= 0; wind reference
//!   height > 0; shear exponent >= 0;
//! - CSV: the header is exactly FORMAT.md's (for `levels.csv`, `t_s,mic` then one `L<nominal>`
//!   column per band of `[bands] nominal_hz` in that order, spelt as [`Band::column_name`]);
//!   every row has as many fields as the header; numbers are finite; microphone ids are
//!   unique and non-empty, heights >= 0, `ground` is `grass`, `concrete` or a flow
//!   resistivity > 0; `track.csv` times strictly increase; every `levels.csv` `mic` is in
//!   `microphones.csv`; `track.csv`, `levels.csv` and `microphones.csv` have data rows.
//!
//! # What is kept
//!
//! Everything FORMAT.md defines. Levels rows stay in file order (they need not be sorted);
//! an empty level field is `NaN` (missing); levels at or below the background are kept as
//! read. Track columns after `heading_deg` and microphone columns after `ground` are
//! ignored. Unknown keys of `helicopter.toml` are kept verbatim in [`Helicopter::extra`];
//! unknown keys of `campaign.toml` and `flight.toml` are ignored with a
//! [`CampaignWarning::UnknownKey`]; stray files in the flights folder with a
//! [`CampaignWarning::IgnoredEntry`]. A UTF-8 byte-order mark and CRLF line ends are
//! accepted; spaces around numbers are trimmed (ids are taken exactly as written).
//!
//! Beyond the format, the sanity rule of [`crate::campaign::sanity`] (plausible values): a
//! band level outside −20..=160 dB or two different rows for one `t_s` and `mic` are
//! errors, an identical duplicate row is dropped with a warning; a flyover whose track
//! fails a plausibility check (height, speed, position jump, attitude) is excluded and
//! listed in [`CampaignRead::excluded`] with its reason.
//!
//! Whether the track covers each level row's emission time is not checked here: that
//! belongs to ingest, which knows the propagation.
//!
//! The per-file parsers ([`parse_campaign_toml`], [`parse_helicopter_toml`],
//! [`parse_microphones`], [`parse_flight_toml`], [`parse_track`], [`parse_levels`]) are
//! public: they work on text or bytes with a path used only to label messages.
//!
//! Reference: `shared/FORMAT.md`, version 1.
use super::error::{CampaignError, CampaignWarning, Location};
use super::sanity::{
    ExcludedFlight, LEVEL_MAX_DB, LEVEL_MIN_DB, TrackLimits, all_excluded,
    repair_attitude_glitches, screen_track_at,
};
use crate::acoustics::bands::{Band, BandGrid};
use crate::campaign::model::{Campaign, FORMAT_NAME, Flight, Levels};
use crate::domain::atmosphere::{Atmosphere, Wind};
use crate::domain::helicopter::{
    DEFAULT_VRS_DESCENT_SPEED_M_S, DEFAULT_VRS_HORIZONTAL_SPEED_M_S, Helicopter,
};
use crate::domain::{Ground, Microphone, TrackSample};
use rayon::prelude::*;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// A campaign as read, with the warnings met on the way.
#[derive(Debug, Clone, PartialEq)]
pub struct CampaignRead {
    /// The campaign.
    pub campaign: Campaign,
    /// Things that were read but deserve attention, in the order met (campaign files
    /// first, then flights in id order).
    pub warnings: Vec<CampaignWarning>,
    /// Flyovers left out of [`CampaignRead::campaign`] because their track failed a
    /// plausibility check ([`crate::campaign::sanity`]), in id order, with the reason.
    pub excluded: Vec<ExcludedFlight>,
}

/// The content of `campaign.toml`.
#[derive(Debug, Clone, PartialEq)]
pub struct CampaignToml {
    /// Free-text name (empty when absent).
    pub name: String,
    /// `helicopter`: path of `helicopter.toml`, as written (relative to `campaign.toml`).
    pub helicopter: PathBuf,
    /// `microphones`: path of `microphones.csv`, as written.
    pub microphones: PathBuf,
    /// `flights`: the flights folder, as written.
    pub flights: PathBuf,
    /// `[bands] nominal_hz`.
    pub bands: BandGrid,
    /// `[measurement] frame_s`, s.
    pub frame_s: f64,
    /// `[measurement] background_db`, dB.
    pub background_db: f64,
}

/// The content of a `flight.toml`: a [`Flight`] without its track and levels.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightToml {
    /// `id`.
    pub id: String,
    /// `description` (empty when absent).
    pub description: String,
    /// `mass_kg`, kg.
    pub mass_kg: f64,
    /// `[atmosphere]`, with the optional lapse defaulting to 0 K/m.
    pub atmosphere: Atmosphere,
    /// `[wind]`, with the optional reference height (10 m) and shear exponent (0).
    pub wind: Wind,
}

/// Microphone id to index in [`Campaign::microphones`], for [`parse_levels`].
#[derive(Debug, Clone, Default)]
pub struct MicrophoneIndex {
    ids: HashMap<String, u32>,
    /// Where the ids come from, for messages.
    source: PathBuf,
}

impl MicrophoneIndex {
    /// The index of `microphones` read from `source` (the path is used in messages).
    pub fn new(microphones: &[Microphone], source: &Path) -> MicrophoneIndex {
        MicrophoneIndex {
            ids: microphones
                .iter()
                .enumerate()
                .map(|(i, m)| (m.id.clone(), i as u32))
                .collect(),
            source: source.to_path_buf(),
        }
    }

    /// Index of the microphone `id`.
    pub fn get(&self, id: &str) -> Option<u32> {
        self.ids.get(id).copied()
    }
}

/// Reads the campaign in `dir` (the folder holding `campaign.toml`), with the default
/// track limits.
///
/// See the module documentation for what is checked and kept. Errors name the file, line
/// and column or key.
pub fn read_campaign(dir: &Path) -> Result<CampaignRead, CampaignError> {
    read_campaign_with(dir, &TrackLimits::default())
}

/// As [`read_campaign`], with the track plausibility checks of `limits`.
pub fn read_campaign_with(dir: &Path, limits: &TrackLimits) -> Result<CampaignRead, CampaignError> {
    let mut warnings = Vec::new();
    let campaign_path = dir.join("campaign.toml");
    let text = read_text(&campaign_path, "the campaign description (campaign.toml)")?;
    let head = parse_campaign_toml(&text, &campaign_path, &mut warnings)?;

    let helicopter_path = dir.join(&head.helicopter);
    let text = read_text(&helicopter_path, "the helicopter description")?;
    let helicopter = parse_helicopter_toml(&text, &helicopter_path)?;

    let microphones_path = dir.join(&head.microphones);
    let bytes = read_bytes(&microphones_path, "the microphone list")?;
    let microphones = parse_microphones(&bytes, &microphones_path)?;
    let index = MicrophoneIndex::new(&microphones, &microphones_path);
    let ground_z_m = microphones
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), m| {
            (lo.min(m.ground_z_m), hi.max(m.ground_z_m))
        });

    let flights_dir = dir.join(&head.flights);
    let folders = flight_folders(&flights_dir, &mut warnings)?;
    let results: Vec<Result<FlightRead, CampaignError>> = folders
        .par_iter()
        .map(|name| {
            let folder = flights_dir.join(name);
            read_flight(&folder, name, &head.bands, &index, ground_z_m, limits)
        })
        .collect();
    let mut flights = Vec::with_capacity(results.len());
    let mut excluded = Vec::new();
    for result in results {
        let read = result?;
        warnings.extend(read.warnings);
        match read.excluded {
            Some(why) => excluded.push(why),
            None => flights.push(read.flight),
        }
    }
    if flights.is_empty() {
        return Err(all_excluded(&flights_dir, &excluded));
    }

    Ok(CampaignRead {
        campaign: Campaign {
            name: head.name,
            bands: head.bands,
            frame_s: head.frame_s,
            background_db: head.background_db,
            helicopter,
            microphones,
            flights,
        },
        warnings,
        excluded,
    })
}

/// The flight folder names of `flights_dir`, sorted as text; stray files are warned about.
fn flight_folders(
    flights_dir: &Path,
    warnings: &mut Vec<CampaignWarning>,
) -> Result<Vec<String>, CampaignError> {
    let io = |source| CampaignError::Io {
        at: Location::file(flights_dir),
        expected: "the flights folder".into(),
        source,
    };
    let mut names = Vec::new();
    for entry in std::fs::read_dir(flights_dir).map_err(io)? {
        let entry = entry.map_err(io)?;
        let path = entry.path();
        if !path.is_dir() {
            warnings.push(CampaignWarning::IgnoredEntry {
                at: Location::file(&path),
            });
            continue;
        }
        match entry.file_name().into_string() {
            Ok(name) => names.push(name),
            Err(_) => {
                return Err(CampaignError::Encoding {
                    at: Location::file(&path),
                    expected: "a flight folder name in UTF-8".into(),
                });
            }
        }
    }
    names.sort();
    // Names from one folder are unique; this guards file systems that fold names.
    for pair in names.windows(2) {
        if pair[0] == pair[1] {
            return Err(CampaignError::DuplicateFlight {
                at: Location::file(&flights_dir.join(&pair[1])),
                value: pair[1].clone(),
            });
        }
    }
    if names.is_empty() {
        return Err(CampaignError::Empty {
            at: Location::file(flights_dir),
            expected: "at least one flight folder".into(),
        });
    }
    Ok(names)
}

/// One flight folder as read: the flight, its warnings, and why it is excluded if its
/// track failed a plausibility check.
struct FlightRead {
    flight: Flight,
    warnings: Vec<CampaignWarning>,
    excluded: Option<ExcludedFlight>,
}

/// Reads one flight folder; `ground_z_m` is the microphones' lowest and highest ground.
fn read_flight(
    folder: &Path,
    name: &str,
    bands: &BandGrid,
    index: &MicrophoneIndex,
    ground_z_m: (f64, f64),
    limits: &TrackLimits,
) -> Result<FlightRead, CampaignError> {
    let mut warnings = Vec::new();
    let toml_path = folder.join("flight.toml");
    let text = read_text(&toml_path, "the flight description (flight.toml)")?;
    let head = parse_flight_toml(&text, &toml_path, Some(name), &mut warnings)?;
    let track_path = folder.join("track.csv");
    let (mut track, track_lines) = parse_track_with_lines(
        &read_bytes(&track_path, "the track (track.csv)")?,
        &track_path,
    )?;
    let levels_path = folder.join("levels.csv");
    let levels = parse_levels(
        &read_bytes(&levels_path, "the levels (levels.csv)")?,
        &levels_path,
        bands,
        index,
        &mut warnings,
    )?;
    let excluded = screen_track_at(
        &head.id,
        &track,
        &track_lines,
        &track_path,
        ground_z_m,
        limits,
    )
    .or_else(|| {
        repair_attitude_glitches(
            &head.id,
            &mut track,
            &track_lines,
            &track_path,
            &mut warnings,
        )
    });
    Ok(FlightRead {
        flight: Flight {
            id: head.id,
            description: head.description,
            mass_kg: head.mass_kg,
            atmosphere: head.atmosphere,
            wind: head.wind,
            track,
            levels,
        },
        warnings,
        excluded,
    })
}

fn read_bytes(path: &Path, expected: &str) -> Result<Vec<u8>, CampaignError> {
    crate::io::read_capped(path, crate::io::MAX_CAMPAIGN_FILE_BYTES).map_err(|source| {
        CampaignError::Io {
            at: Location::file(path),
            expected: expected.into(),
            source,
        }
    })
}

fn read_text(path: &Path, expected: &str) -> Result<String, CampaignError> {
    let bytes = read_bytes(path, expected)?;
    text_of(bytes, path)
}

/// The bytes as UTF-8 text, or an [`CampaignError::Encoding`] at the first bad byte.
fn text_of(bytes: Vec<u8>, path: &Path) -> Result<String, CampaignError> {
    String::from_utf8(bytes).map_err(|e| {
        let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = 1 + good.iter().filter(|&&b| b == b'\n').count();
        let column = 1 + good.iter().rev().take_while(|&&b| b != b'\n').count();
        CampaignError::Encoding {
            at: Location::line_column(path, line, column),
            expected: "UTF-8 text".into(),
        }
    })
}

// ---------------------------------------------------------------------------------------
// TOML
// ---------------------------------------------------------------------------------------

/// A parsed TOML document with its source, for located messages.
struct TomlDoc<'a> {
    text: &'a str,
    path: &'a Path,
}

type Entry<'i> = Spanned<DeValue<'i>>;

impl<'a> TomlDoc<'a> {
    /// 1-based line and character column of byte `offset`.
    fn line_column(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let mut start = offset;
        while !self.text.is_char_boundary(start) {
            start -= 1;
        }
        let before = &self.text[..start];
        let line = 1 + before.matches('\n').count();
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        (line, 1 + before[line_start..].chars().count())
    }

    fn at(&self, entry: &Entry<'_>, key: &str) -> Location {
        Location::key(self.path, Some(self.line_column(entry.span().start)), key)
    }

    /// The value as written, shortened for messages.
    fn source(&self, entry: &Entry<'_>) -> String {
        let raw = self.text.get(entry.span()).unwrap_or("").trim();
        shorten(raw)
    }

    fn wrong_type(&self, entry: &Entry<'_>, key: &str, expected: &str) -> CampaignError {
        CampaignError::WrongType {
            at: self.at(entry, key),
            found: entry.get_ref().type_str().to_string(),
            value: self.source(entry),
            expected: expected.into(),
        }
    }

    fn bad_value(&self, entry: &Entry<'_>, key: &str, expected: &str) -> CampaignError {
        CampaignError::BadValue {
            at: self.at(entry, key),
            value: self.source(entry),
            expected: expected.into(),
        }
    }

    fn missing(&self, table: &Table<'_, '_>, key: &str, expected: &str) -> CampaignError {
        CampaignError::MissingKey {
            at: Location::key(
                self.path,
                table.span_start.map(|s| self.line_column(s)),
                &table.dotted(key),
            ),
            expected: expected.into(),
        }
    }

    /// A number (TOML integer or float), finite.
    fn number(&self, entry: &Entry<'_>, key: &str) -> Result<f64, CampaignError> {
        let value = match entry.get_ref() {
            DeValue::Integer(i) => i64::from_str_radix(i.as_str(), i.radix())
                .ok()
                .map(|v| v as f64),
            DeValue::Float(f) => f.as_str().parse::<f64>().ok(),
            _ => return Err(self.wrong_type(entry, key, "a number")),
        };
        match value {
            Some(v) if v.is_finite() => Ok(v),
            _ => Err(self.bad_value(entry, key, "a finite number")),
        }
    }
}

/// A table of a [`TomlDoc`] and its dotted name.
struct Table<'t, 'i> {
    table: &'t DeTable<'i>,
    prefix: &'static str,
    span_start: Option<usize>,
}

impl<'t, 'i> Table<'t, 'i> {
    fn dotted(&self, key: &str) -> String {
        if self.prefix.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.prefix)
        }
    }

    fn get(&self, key: &str) -> Option<&'t Entry<'i>> {
        self.table.get(key)
    }
}

fn parse_toml<'i>(text: &'i str, path: &Path) -> Result<DeTable<'i>, CampaignError> {
    match DeTable::parse(text) {
        Ok(t) => Ok(t.into_inner()),
        Err(e) => {
            let doc = TomlDoc { text, path };
            let line_column = e.span().map(|s| doc.line_column(s.start));
            Err(CampaignError::Toml {
                at: match line_column {
                    Some((l, c)) => Location::line_column(path, l, c),
                    None => Location::file(path),
                },
                message: e.message().trim().to_string(),
            })
        }
    }
}

/// Readers of typed keys, all reporting with the key's dotted name and position.
impl TomlDoc<'_> {
    fn req_number(
        &self,
        t: &Table<'_, '_>,
        key: &str,
        check: impl Fn(f64) -> bool,
        expected: &str,
    ) -> Result<f64, CampaignError> {
        match t.get(key) {
            None => Err(self.missing(t, key, expected)),
            Some(e) => self.checked_number(e, &t.dotted(key), check, expected),
        }
    }

    fn opt_number(
        &self,
        t: &Table<'_, '_>,
        key: &str,
        default: f64,
        check: impl Fn(f64) -> bool,
        expected: &str,
    ) -> Result<f64, CampaignError> {
        match t.get(key) {
            None => Ok(default),
            Some(e) => self.checked_number(e, &t.dotted(key), check, expected),
        }
    }

    fn checked_number(
        &self,
        e: &Entry<'_>,
        key: &str,
        check: impl Fn(f64) -> bool,
        expected: &str,
    ) -> Result<f64, CampaignError> {
        let v = self.number(e, key)?;
        if check(v) {
            Ok(v)
        } else {
            Err(self.bad_value(e, key, expected))
        }
    }

    fn req_string(
        &self,
        t: &Table<'_, '_>,
        key: &str,
        expected: &str,
    ) -> Result<String, CampaignError> {
        match t.get(key) {
            None => Err(self.missing(t, key, expected)),
            Some(e) => self.string(e, &t.dotted(key), expected),
        }
    }

    fn opt_string(&self, t: &Table<'_, '_>, key: &str) -> Result<String, CampaignError> {
        match t.get(key) {
            None => Ok(String::new()),
            Some(e) => self.string(e, &t.dotted(key), "a string"),
        }
    }

    fn string(&self, e: &Entry<'_>, key: &str, expected: &str) -> Result<String, CampaignError> {
        match e.get_ref().as_str() {
            Some(s) => Ok(s.to_string()),
            None => Err(self.wrong_type(e, key, expected)),
        }
    }

    fn req_table<'t, 'i>(
        &self,
        t: &Table<'t, 'i>,
        key: &'static str,
        expected: &str,
    ) -> Result<Table<'t, 'i>, CampaignError> {
        match t.get(key) {
            None => Err(self.missing(t, key, expected)),
            Some(e) => match e.get_ref().as_table() {
                Some(table) => Ok(Table {
                    table,
                    prefix: key,
                    span_start: Some(e.span().start),
                }),
                None => Err(self.wrong_type(e, key, expected)),
            },
        }
    }

    /// Warns about every key of `t` not in `known`.
    fn warn_unknown(&self, t: &Table<'_, '_>, known: &[&str], warnings: &mut Vec<CampaignWarning>) {
        for (k, _) in t.table.iter() {
            if !known.contains(&k.get_ref().as_ref()) {
                warnings.push(CampaignWarning::UnknownKey {
                    at: Location::key(
                        self.path,
                        Some(self.line_column(k.span().start)),
                        &t.dotted(k.get_ref()),
                    ),
                });
            }
        }
    }
}

fn root<'t, 'i>(table: &'t DeTable<'i>) -> Table<'t, 'i> {
    Table {
        table,
        prefix: "",
        span_start: None,
    }
}

/// Parses `campaign.toml` (FORMAT.md); `path` labels messages. Unknown keys are pushed to
/// `warnings`.
pub fn parse_campaign_toml(
    text: &str,
    path: &Path,
    warnings: &mut Vec<CampaignWarning>,
) -> Result<CampaignToml, CampaignError> {
    let doc = TomlDoc { text, path };
    let table = parse_toml(text, path)?;
    let top = root(&table);
    let expected_format = format!("exactly \"{FORMAT_NAME}\"");
    let format = doc.req_string(&top, "format", &expected_format)?;
    if format != FORMAT_NAME {
        let e = top.get("format").expect("present");
        return Err(doc.bad_value(e, "format", &expected_format));
    }
    let name = doc.opt_string(&top, "name")?;
    let path_of = |key: &str| {
        doc.req_string(&top, key, "a path relative to campaign.toml")
            .map(PathBuf::from)
    };
    let helicopter = path_of("helicopter")?;
    let microphones = path_of("microphones")?;
    let flights = path_of("flights")?;

    let bands_table = doc.req_table(&top, "bands", "a [bands] table")?;
    let bands = parse_band_list(&doc, &bands_table)?;
    doc.warn_unknown(&bands_table, &["nominal_hz"], warnings);

    let m = doc.req_table(&top, "measurement", "a [measurement] table")?;
    let frame_s = doc.req_number(&m, "frame_s", |v| v > 0.0, "a frame length > 0 s")?;
    let background_db = doc.req_number(&m, "background_db", |_| true, "a level in dB")?;
    doc.warn_unknown(&m, &["frame_s", "background_db"], warnings);
    doc.warn_unknown(
        &top,
        &[
            "format",
            "name",
            "helicopter",
            "microphones",
            "flights",
            "bands",
            "measurement",
        ],
        warnings,
    );

    Ok(CampaignToml {
        name,
        helicopter,
        microphones,
        flights,
        bands,
        frame_s,
        background_db,
    })
}

fn parse_band_list(doc: &TomlDoc<'_>, t: &Table<'_, '_>) -> Result<BandGrid, CampaignError> {
    let expected = "an array of nominal one-third-octave mid-band frequencies in Hz, ascending";
    let entry = t
        .get("nominal_hz")
        .ok_or_else(|| doc.missing(t, "nominal_hz", expected))?;
    let key = t.dotted("nominal_hz");
    let array = entry
        .get_ref()
        .as_array()
        .ok_or_else(|| doc.wrong_type(entry, &key, expected))?;
    if array.is_empty() {
        return Err(doc.bad_value(entry, &key, "at least one band"));
    }
    let mut nominal = Vec::with_capacity(array.len());
    let mut last: Option<Band> = None;
    for (i, e) in array.iter().enumerate() {
        let elem_key = format!("{key}[{i}]");
        let hz = match e.get_ref() {
            DeValue::Integer(_) | DeValue::Float(_) => doc.number(e, &elem_key)?,
            _ => return Err(doc.wrong_type(e, &elem_key, "a frequency in Hz (a number)")),
        };
        let band = Band::from_nominal_hz(hz).ok_or_else(|| CampaignError::UnknownBand {
            at: doc.at(e, &elem_key),
            value: doc.source(e),
            expected: "a nominal IEC 61260-1 one-third-octave mid-band frequency, 10 Hz to 20 kHz"
                .into(),
        })?;
        if let Some(prev) = last
            && band <= prev
        {
            return Err(doc.bad_value(
                e,
                &elem_key,
                &format!(
                    "a band above the previous one ({} Hz): ascending",
                    prev.nominal_label()
                ),
            ));
        }
        last = Some(band);
        nominal.push(band.nominal_hz());
    }
    // Every element was checked above, so the grid cannot fail; map defensively anyway.
    BandGrid::from_nominal_hz(&nominal).map_err(|e| CampaignError::BadValue {
        at: doc.at(entry, &key),
        value: doc.source(entry),
        expected: e.to_string(),
    })
}

/// The keys of `helicopter.toml` that FORMAT.md defines (plus the optional vortex-ring
/// limits); any other key is kept in [`Helicopter::extra`].
pub const HELICOPTER_KEYS: [&str; 10] = [
    "name",
    "rotor_radius_m",
    "rotor_speed_rad_s",
    "blades",
    "blade_chord_m",
    "fuselage_drag_area_m2",
    "profile_drag_coefficient",
    "induced_power_factor",
    "vrs_horizontal_speed_m_s",
    "vrs_descent_speed_m_s",
];

/// Parses `helicopter.toml` (FORMAT.md); `path` labels messages. Impossible values
/// ([`Helicopter::validate`]) are [`CampaignError::BadValue`] at their key.
pub fn parse_helicopter_toml(text: &str, path: &Path) -> Result<Helicopter, CampaignError> {
    let doc = TomlDoc { text, path };
    let table = parse_toml(text, path)?;
    let top = root(&table);
    let any = |_: f64| true;
    let num = |key: &str, expected: &str| doc.req_number(&top, key, any, expected);
    let blades = match top.get("blades") {
        None => return Err(doc.missing(&top, "blades", "a number of blades (integer)")),
        Some(e) => match e.get_ref() {
            DeValue::Integer(i) => match i64::from_str_radix(i.as_str(), i.radix()) {
                Ok(n) if (1..=i64::from(u32::MAX)).contains(&n) => n as u32,
                _ => return Err(doc.bad_value(e, "blades", "at least 1 blade")),
            },
            _ => return Err(doc.wrong_type(e, "blades", "a number of blades (integer)")),
        },
    };
    if top.get("rotor_speed_schedule").is_some() {
        check_rotor_speed_schedule(&doc, &top)?;
    }
    let mut extra = BTreeMap::new();
    for (k, v) in table.iter() {
        let key: &str = k.get_ref();
        if !HELICOPTER_KEYS.contains(&key) {
            extra.insert(key.to_string(), extra_value_text(&doc, v));
        }
    }
    let helicopter = Helicopter {
        name: doc.opt_string(&top, "name")?,
        rotor_radius_m: num("rotor_radius_m", "a rotor radius in m")?,
        rotor_speed_rad_s: num("rotor_speed_rad_s", "a rotor angular speed in rad/s")?,
        blades,
        blade_chord_m: num("blade_chord_m", "a mean blade chord in m")?,
        fuselage_drag_area_m2: num("fuselage_drag_area_m2", "a drag area in m^2")?,
        profile_drag_coefficient: num("profile_drag_coefficient", "a drag coefficient")?,
        induced_power_factor: num("induced_power_factor", "an induced power factor")?,
        vrs_horizontal_speed_m_s: doc.opt_number(
            &top,
            "vrs_horizontal_speed_m_s",
            DEFAULT_VRS_HORIZONTAL_SPEED_M_S,
            any,
            "a speed in m/s",
        )?,
        vrs_descent_speed_m_s: doc.opt_number(
            &top,
            "vrs_descent_speed_m_s",
            DEFAULT_VRS_DESCENT_SPEED_M_S,
            any,
            "a speed in m/s",
        )?,
        extra,
    };
    helicopter.validate().map_err(|e| {
        let entry = top.get(e.key);
        CampaignError::BadValue {
            at: Location::key(
                path,
                entry.map(|en| doc.line_column(en.span().start)),
                e.key,
            ),
            value: entry.map_or_else(|| e.value.to_string(), |en| doc.source(en)),
            expected: e.expected.into(),
        }
    })?;
    Ok(helicopter)
}

/// Checks the optional `[rotor_speed_schedule]` of `helicopter.toml` (FORMAT.md): `variable`
/// `density_altitude_m` or `temperature_c`, `at` strictly increasing finite numbers, and
/// `rotor_speed_rad_s` as many positive finite speeds. The table is kept verbatim in
/// [`Helicopter::extra`] (it is written back as read).
fn check_rotor_speed_schedule(doc: &TomlDoc<'_>, top: &Table<'_, '_>) -> Result<(), CampaignError> {
    const EXPECTED: &str = "a table with variable, at and rotor_speed_rad_s";
    let t = doc.req_table(top, "rotor_speed_schedule", EXPECTED)?;
    let variable = doc.req_string(
        &t,
        "variable",
        "\"density_altitude_m\" or \"temperature_c\"",
    )?;
    if !matches!(variable.as_str(), "density_altitude_m" | "temperature_c") {
        let e = t.get("variable").expect("read above");
        return Err(doc.bad_value(
            e,
            &t.dotted("variable"),
            "\"density_altitude_m\" or \"temperature_c\"",
        ));
    }
    let numbers =
        |key: &str, expected: &str| -> Result<(Vec<f64>, Vec<&Entry<'_>>), CampaignError> {
            let entry = t.get(key).ok_or_else(|| doc.missing(&t, key, expected))?;
            let dotted = t.dotted(key);
            let array = entry
                .get_ref()
                .as_array()
                .ok_or_else(|| doc.wrong_type(entry, &dotted, expected))?;
            if array.is_empty() {
                return Err(doc.bad_value(entry, &dotted, "at least one point"));
            }
            let mut values = Vec::with_capacity(array.len());
            let mut entries = Vec::with_capacity(array.len());
            for (i, e) in array.iter().enumerate() {
                let elem = format!("{dotted}[{i}]");
                let x = match e.get_ref() {
                    DeValue::Integer(_) | DeValue::Float(_) => doc.number(e, &elem)?,
                    _ => return Err(doc.wrong_type(e, &elem, "a number")),
                };
                if !x.is_finite() {
                    return Err(doc.bad_value(e, &elem, "a finite number"));
                }
                values.push(x);
                entries.push(e);
            }
            Ok((values, entries))
        };
    let (at, at_entries) = numbers("at", "an array of strictly increasing numbers")?;
    for i in 1..at.len() {
        if at[i] <= at[i - 1] {
            return Err(doc.bad_value(
                at_entries[i],
                &format!("{}[{i}]", t.dotted("at")),
                &format!(
                    "a value above the previous one ({}): strictly increasing",
                    at[i - 1]
                ),
            ));
        }
    }
    let (speeds, speed_entries) = numbers(
        "rotor_speed_rad_s",
        "an array of rotor angular speeds in rad/s",
    )?;
    if speeds.len() != at.len() {
        let e = t.get("rotor_speed_rad_s").expect("read above");
        return Err(doc.bad_value(
            e,
            &t.dotted("rotor_speed_rad_s"),
            &format!("as many speeds as `at` has points ({})", at.len()),
        ));
    }
    for (i, (&w, e)) in speeds.iter().zip(&speed_entries).enumerate() {
        if w <= 0.0 {
            return Err(doc.bad_value(
                e,
                &format!("{}[{i}]", t.dotted("rotor_speed_rad_s")),
                "a positive rotor angular speed in rad/s",
            ));
        }
    }
    Ok(())
}

/// The TOML text of an extra helicopter value: the source text when it is a value on its
/// own (scalar, array, inline table), else (a `[table]` section or dotted keys) an inline
/// rendering of the parsed value.
fn extra_value_text(doc: &TomlDoc<'_>, v: &Entry<'_>) -> String {
    let raw = doc.text.get(v.span()).unwrap_or("").trim();
    if !raw.is_empty() && DeValue::parse(raw).is_ok() {
        return raw.to_string();
    }
    render_table_inline(v.get_ref())
}

/// An inline-TOML rendering of a parsed value (used for `[section]` extras only).
fn render_table_inline(v: &DeValue<'_>) -> String {
    match v {
        DeValue::String(s) => toml::Value::String(s.to_string()).to_string(),
        DeValue::Integer(i) => match i.radix() {
            10 => i.as_str().to_string(),
            _ => i.to_string(),
        },
        DeValue::Float(f) => f.as_str().to_string(),
        DeValue::Boolean(b) => b.to_string(),
        DeValue::Datetime(d) => d.to_string(),
        DeValue::Array(a) => {
            let items: Vec<String> = a.iter().map(|e| render_table_inline(e.get_ref())).collect();
            format!("[{}]", items.join(", "))
        }
        DeValue::Table(t) => {
            let items: Vec<String> = t
                .iter()
                .map(|(k, e)| {
                    format!(
                        "{} = {}",
                        toml_key(k.get_ref()),
                        render_table_inline(e.get_ref())
                    )
                })
                .collect();
            if items.is_empty() {
                "{}".into()
            } else {
                format!("{{ {} }}", items.join(", "))
            }
        }
    }
}

/// A TOML key, bare when it can be, quoted otherwise.
pub(crate) fn toml_key(key: &str) -> String {
    if !key.is_empty()
        && key
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-')
    {
        key.to_string()
    } else {
        toml::Value::String(key.to_string()).to_string()
    }
}

/// Parses a `flight.toml` (FORMAT.md); `path` labels messages. When `folder` is given, the
/// `id` must equal it ([`CampaignError::FlightIdMismatch`]). Unknown keys are pushed to
/// `warnings`.
pub fn parse_flight_toml(
    text: &str,
    path: &Path,
    folder: Option<&str>,
    warnings: &mut Vec<CampaignWarning>,
) -> Result<FlightToml, CampaignError> {
    let doc = TomlDoc { text, path };
    let table = parse_toml(text, path)?;
    let top = root(&table);
    let id = doc.req_string(
        &top,
        "id",
        "the flight id (a string equal to the folder name)",
    )?;
    if id.is_empty() {
        return Err(doc.bad_value(top.get("id").expect("present"), "id", "a non-empty id"));
    }
    if let Some(folder) = folder
        && id != folder
    {
        let e = top.get("id").expect("present");
        return Err(CampaignError::FlightIdMismatch {
            at: doc.at(e, "id"),
            value: id,
            folder: folder.to_string(),
        });
    }
    let description = doc.opt_string(&top, "description")?;
    let mass_kg = doc.req_number(&top, "mass_kg", |v| v > 0.0, "a mass > 0 kg")?;

    let a = doc.req_table(&top, "atmosphere", "an [atmosphere] table")?;
    let atmosphere = Atmosphere {
        temperature_c: doc.req_number(
            &a,
            "temperature_c",
            |v| v > -273.15,
            "a temperature above -273.15 °C",
        )?,
        relative_humidity_pct: doc.req_number(
            &a,
            "relative_humidity_pct",
            |v| (0.0..=100.0).contains(&v),
            "a relative humidity in 0..100 %",
        )?,
        pressure_kpa: doc.req_number(&a, "pressure_kpa", |v| v > 0.0, "a pressure > 0 kPa")?,
        temperature_lapse_k_per_m: doc.opt_number(
            &a,
            "temperature_lapse_k_per_m",
            0.0,
            |_| true,
            "a temperature gradient in K/m",
        )?,
    };
    doc.warn_unknown(
        &a,
        &[
            "temperature_c",
            "relative_humidity_pct",
            "pressure_kpa",
            "temperature_lapse_k_per_m",
        ],
        warnings,
    );

    let w = doc.req_table(&top, "wind", "a [wind] table")?;
    let wind = Wind {
        speed_m_s: doc.req_number(&w, "speed_m_s", |v| v >= 0.0, "a wind speed >= 0 m/s")?,
        from_deg: doc.req_number(&w, "from_deg", |_| true, "a direction in degrees")?,
        reference_height_m: doc.opt_number(
            &w,
            "reference_height_m",
            Wind::default().reference_height_m,
            |v| v > 0.0,
            "a reference height > 0 m",
        )?,
        shear_exponent: doc.opt_number(
            &w,
            "shear_exponent",
            0.0,
            |v| v >= 0.0,
            "a shear exponent >= 0",
        )?,
    };
    doc.warn_unknown(
        &w,
        &[
            "speed_m_s",
            "from_deg",
            "reference_height_m",
            "shear_exponent",
        ],
        warnings,
    );
    doc.warn_unknown(
        &top,
        &["id", "description", "mass_kg", "atmosphere", "wind"],
        warnings,
    );
    Ok(FlightToml {
        id,
        description,
        mass_kg,
        atmosphere,
        wind,
    })
}

// ---------------------------------------------------------------------------------------
// CSV
// ---------------------------------------------------------------------------------------

/// The header of `microphones.csv` (FORMAT.md); further columns are ignored.
pub const MICROPHONE_COLUMNS: [&str; 6] = ["id", "x_m", "y_m", "ground_z_m", "height_m", "ground"];

/// The header of `track.csv` (FORMAT.md); further columns are ignored except
/// [`ROTOR_SPEED_COLUMN`] right after them.
pub const TRACK_COLUMNS: [&str; 10] = [
    "t_s",
    "x_m",
    "y_m",
    "z_m",
    "vx_m_s",
    "vy_m_s",
    "vz_m_s",
    "roll_deg",
    "pitch_deg",
    "heading_deg",
];

/// The optional measured main-rotor speed column of `track.csv`, right after `heading_deg`
/// (FORMAT.md); any other further column is ignored.
pub const ROTOR_SPEED_COLUMN: &str = "rotor_speed_rad_s";

/// A CSV file read record by record, with its header checked.
struct Csv<'a> {
    reader: csv::Reader<&'a [u8]>,
    path: &'a Path,
    record: csv::ByteRecord,
    /// Header fields as read (trimmed), for column names in messages.
    header: Vec<String>,
}

impl<'a> Csv<'a> {
    /// Opens `bytes` (a BOM is skipped) and reads the header line.
    fn open(bytes: &'a [u8], path: &'a Path, expected: &str) -> Result<Csv<'a>, CampaignError> {
        let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
        let reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .from_reader(bytes);
        let mut csv = Csv {
            reader,
            path,
            record: csv::ByteRecord::new(),
            header: Vec::new(),
        };
        if !csv.next()? {
            return Err(CampaignError::Empty {
                at: Location::file(path),
                expected: format!("a header line `{expected}`"),
            });
        }
        csv.header = csv
            .record
            .iter()
            .map(|f| String::from_utf8_lossy(f).trim().to_string())
            .collect();
        Ok(csv)
    }

    /// Reads the next record; false at the end.
    fn next(&mut self) -> Result<bool, CampaignError> {
        self.reader
            .read_byte_record(&mut self.record)
            .map_err(|e| CampaignError::BadValue {
                at: Location::line(self.path, e.position().map_or(0, |p| p.line() as usize)),
                value: shorten(&e.to_string()),
                expected: "CSV text".into(),
            })
    }

    fn line(&self) -> usize {
        self.record.position().map_or(0, |p| p.line() as usize)
    }

    /// Checks the header starts with `names` exactly.
    fn expect_header(&self, names: &[&str]) -> Result<(), CampaignError> {
        for (i, name) in names.iter().enumerate() {
            let found = self.header.get(i).map_or("", String::as_str);
            if found != *name {
                return Err(CampaignError::Header {
                    at: Location::cell(self.path, 1, i + 1, name),
                    found: shorten(found),
                    expected: format!("`{name}` (header `{}`)", names.join(",")),
                });
            }
        }
        Ok(())
    }

    /// Checks the current record has `n` fields.
    fn expect_fields(&self, n: usize) -> Result<(), CampaignError> {
        if self.record.len() != n {
            return Err(CampaignError::FieldCount {
                at: Location::line(self.path, self.line()),
                found: self.record.len(),
                expected: format!("{n} fields, as in the header"),
            });
        }
        Ok(())
    }

    fn column_name(&self, i: usize) -> &str {
        self.header.get(i).map_or("", String::as_str)
    }

    fn number_error(&self, i: usize, expected: &str) -> CampaignError {
        CampaignError::Number {
            at: Location::cell(self.path, self.line(), i + 1, self.column_name(i)),
            value: shorten(&String::from_utf8_lossy(&self.record[i])),
            expected: expected.into(),
        }
    }

    /// Field `i` as a finite `f64`.
    fn f64(&self, i: usize) -> Result<f64, CampaignError> {
        match std::str::from_utf8(&self.record[i])
            .ok()
            .and_then(|s| s.trim().parse::<f64>().ok())
        {
            Some(v) if v.is_finite() => Ok(v),
            _ => Err(self.number_error(i, "a finite number")),
        }
    }

    /// Field `i` as text (not trimmed).
    fn text(&self, i: usize) -> Result<&str, CampaignError> {
        std::str::from_utf8(&self.record[i]).map_err(|_| CampaignError::Encoding {
            at: Location::cell(self.path, self.line(), i + 1, self.column_name(i)),
            expected: "UTF-8 text".into(),
        })
    }
}

/// Parses `microphones.csv` (FORMAT.md); `path` labels messages.
pub fn parse_microphones(bytes: &[u8], path: &Path) -> Result<Vec<Microphone>, CampaignError> {
    let mut csv = Csv::open(bytes, path, &MICROPHONE_COLUMNS.join(","))?;
    csv.expect_header(&MICROPHONE_COLUMNS)?;
    let n = csv.header.len();
    let mut microphones = Vec::new();
    let mut first_line: HashMap<String, usize> = HashMap::new();
    while csv.next()? {
        csv.expect_fields(n)?;
        let line = csv.line();
        let id = csv.text(0)?.to_string();
        if id.is_empty() {
            return Err(CampaignError::BadValue {
                at: Location::cell(path, line, 1, "id"),
                value: "``".into(),
                expected: "a non-empty microphone id".into(),
            });
        }
        if let Some(&first) = first_line.get(&id) {
            return Err(CampaignError::DuplicateMicrophone {
                at: Location::cell(path, line, 1, "id"),
                value: id,
                first_line: first,
            });
        }
        let height_m = csv.f64(4)?;
        if height_m < 0.0 {
            return Err(CampaignError::BadValue {
                at: Location::cell(path, line, 5, "height_m"),
                value: shorten(&String::from_utf8_lossy(&csv.record[4])),
                expected: "a height >= 0 m above the ground".into(),
            });
        }
        let ground_text = String::from_utf8_lossy(&csv.record[5]).trim().to_string();
        let Some(ground) = Ground::from_label(&ground_text) else {
            return Err(CampaignError::BadGround {
                at: Location::cell(path, line, 6, "ground"),
                value: shorten(&ground_text),
            });
        };
        first_line.insert(id.clone(), line);
        microphones.push(Microphone {
            id,
            x_m: csv.f64(1)?,
            y_m: csv.f64(2)?,
            ground_z_m: csv.f64(3)?,
            height_m,
            ground,
        });
    }
    if microphones.is_empty() {
        return Err(CampaignError::Empty {
            at: Location::file(path),
            expected: "at least one microphone row".into(),
        });
    }
    Ok(microphones)
}

/// Parses a `track.csv` (FORMAT.md); `path` labels messages.
pub fn parse_track(bytes: &[u8], path: &Path) -> Result<Vec<TrackSample>, CampaignError> {
    parse_track_with_lines(bytes, path).map(|(track, _)| track)
}

/// As [`parse_track`], with the file line of each row (blank lines are skipped, so row `i`
/// need not be on line `i + 2`).
pub fn parse_track_with_lines(
    bytes: &[u8],
    path: &Path,
) -> Result<(Vec<TrackSample>, Vec<usize>), CampaignError> {
    let mut lines = Vec::new();
    let mut csv = Csv::open(bytes, path, &TRACK_COLUMNS.join(","))?;
    csv.expect_header(&TRACK_COLUMNS)?;
    let n = csv.header.len();
    // The optional measured rotor speed right after heading_deg (FORMAT.md).
    let rotor_column = csv
        .header
        .get(TRACK_COLUMNS.len())
        .is_some_and(|h| h == ROTOR_SPEED_COLUMN);
    let mut track: Vec<TrackSample> = Vec::with_capacity(bytes.len() / 64);
    while csv.next()? {
        csv.expect_fields(n)?;
        let mut v = [0.0; 10];
        for (i, x) in v.iter_mut().enumerate() {
            *x = csv.f64(i)?;
        }
        let rotor_speed_rad_s = if rotor_column {
            let i = TRACK_COLUMNS.len();
            if csv.record[i].iter().all(u8::is_ascii_whitespace) {
                None
            } else {
                let w = csv.f64(i)?;
                if w <= 0.0 {
                    return Err(CampaignError::BadValue {
                        at: Location::cell(path, csv.line(), i + 1, ROTOR_SPEED_COLUMN),
                        value: shorten(&String::from_utf8_lossy(&csv.record[i])),
                        expected: "a positive main-rotor speed in rad/s (or an empty field)".into(),
                    });
                }
                Some(w)
            }
        } else {
            None
        };
        if let Some(prev) = track.last()
            && v[0] <= prev.t_s
        {
            return Err(CampaignError::TimeNotIncreasing {
                at: Location::cell(path, csv.line(), 1, "t_s"),
                value: shorten(&String::from_utf8_lossy(&csv.record[0])),
                previous: prev.t_s.to_string(),
            });
        }
        track.push(TrackSample {
            t_s: v[0],
            position_m: [v[1], v[2], v[3]],
            velocity_m_s: [v[4], v[5], v[6]],
            roll_deg: v[7],
            pitch_deg: v[8],
            heading_deg: v[9],
            rotor_speed_rad_s,
        });
        lines.push(csv.line());
    }
    if track.is_empty() {
        return Err(CampaignError::Empty {
            at: Location::file(path),
            expected: "at least one track sample".into(),
        });
    }
    Ok((track, lines))
}

/// Parses a `levels.csv` (FORMAT.md) whose band columns must be exactly `bands`, with
/// microphone ids looked up in `microphones`; `path` labels messages. Rows stay in file
/// order; an empty level field is `NaN`. A level outside −20..=160 dB, or a row with the
/// `t_s` and `mic` of an earlier one but other levels, is an error; a row identical to an
/// earlier one is dropped with a warning ([`crate::campaign::sanity`]).
pub fn parse_levels(
    bytes: &[u8],
    path: &Path,
    bands: &BandGrid,
    microphones: &MicrophoneIndex,
    warnings: &mut Vec<CampaignWarning>,
) -> Result<Levels, CampaignError> {
    let names: Vec<String> = ["t_s".to_string(), "mic".to_string()]
        .into_iter()
        .chain(bands.bands().iter().map(|b| b.column_name()))
        .collect();
    let mut csv = Csv::open(bytes, path, &names.join(","))?;
    check_levels_header(&csv, &names, bands)?;
    let nb = bands.len();
    let n = names.len();
    let mut levels = Levels::new(nb);
    let estimate = bytes.len() / (8 + 6 * nb.max(1));
    levels.t_s.reserve(estimate);
    levels.mic.reserve(estimate);
    levels.values.reserve(estimate * nb);
    let mut row = vec![0f32; nb];
    // Rows usually cycle through a few microphones: remember the last id looked up.
    let mut last_mic: (Vec<u8>, u32) = (Vec::new(), 0);
    // (t_s bits, mic) -> (row index, line) of the first row of each frame and microphone.
    let mut first_row: HashMap<(u64, u32), (usize, usize)> = HashMap::with_capacity(estimate);
    while csv.next()? {
        csv.expect_fields(n)?;
        let t_s = csv.f64(0)?;
        let id = &csv.record[1];
        let mic = if !last_mic.0.is_empty() && last_mic.0 == id {
            last_mic.1
        } else {
            let text = csv.text(1)?;
            let m = microphones
                .get(text)
                .ok_or_else(|| CampaignError::UnknownMicrophone {
                    at: Location::cell(path, csv.line(), 2, "mic"),
                    value: shorten(text),
                    microphones: microphones.source.clone(),
                })?;
            last_mic = (id.to_vec(), m);
            m
        };
        for (b, value) in row.iter_mut().enumerate() {
            let field = &csv.record[2 + b];
            *value = if field.is_empty() {
                f32::NAN
            } else {
                match std::str::from_utf8(field)
                    .ok()
                    .and_then(|s| s.trim().parse::<f32>().ok())
                {
                    Some(v) if (LEVEL_MIN_DB..=LEVEL_MAX_DB).contains(&(v as f64)) => v,
                    Some(v) if v.is_finite() => {
                        return Err(CampaignError::Implausible {
                            at: Location::cell(path, csv.line(), 3 + b, csv.column_name(2 + b)),
                            value: format!("{} dB", shorten(&String::from_utf8_lossy(field))),
                            expected: format!(
                                "a band level within {LEVEL_MIN_DB}..={LEVEL_MAX_DB} dB re 20 uPa, or an empty field for a missing value"
                            ),
                        });
                    }
                    _ if field.iter().all(u8::is_ascii_whitespace) => f32::NAN,
                    _ => {
                        return Err(csv.number_error(
                            2 + b,
                            "a finite band level in dB, or an empty field for a missing value",
                        ));
                    }
                }
            };
        }
        // 0.0 and -0.0 are one time.
        let key = ((t_s + 0.0).to_bits(), mic);
        let line = csv.line();
        if let Some(&(first, first_line)) = first_row.get(&key) {
            let same = |a: f32, b: f32| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
            match levels
                .row(first)
                .iter()
                .zip(&row)
                .position(|(&a, &b)| !same(a, b))
            {
                None => warnings.push(CampaignWarning::DuplicateRow {
                    at: Location::line(path, line),
                    first_line,
                }),
                Some(b) => {
                    return Err(CampaignError::ConflictingRow {
                        at: Location::cell(path, line, 3 + b, csv.column_name(2 + b)),
                        value: shorten(&String::from_utf8_lossy(&csv.record[2 + b])),
                        first_line,
                    });
                }
            }
            continue;
        }
        first_row.insert(key, (levels.len(), line));
        levels.push(t_s, mic, &row);
        levels.lines.push(u32::try_from(line).unwrap_or(u32::MAX));
    }
    if levels.is_empty() {
        return Err(CampaignError::Empty {
            at: Location::file(path),
            expected: "at least one levels row".into(),
        });
    }
    Ok(levels)
}

/// Checks the `levels.csv` header is `t_s,mic,L<band>...` with the campaign's bands in
/// order, naming what is wrong: an unknown band, a band out of order, missing or extra.
fn check_levels_header(
    csv: &Csv<'_>,
    names: &[String],
    bands: &BandGrid,
) -> Result<(), CampaignError> {
    let header = &csv.header;
    let band_list = || names[2..].join(",");
    for (i, want) in names.iter().enumerate() {
        let found = header.get(i).map_or("", String::as_str);
        if found == want {
            continue;
        }
        let at = Location::cell(csv.path, 1, i + 1, want);
        if i < 2 {
            return Err(CampaignError::Header {
                at,
                found: shorten(found),
                expected: format!("`{want}` (header `t_s,mic,{}`)", band_list()),
            });
        }
        if found.is_empty() && i >= header.len() {
            return Err(CampaignError::Header {
                at,
                found: String::new(),
                expected: format!("band column `{want}` (missing; bands {})", band_list()),
            });
        }
        return Err(match band_of_label(found) {
            Some(band) if bands.position(band).is_some() && band.column_name() == found => {
                CampaignError::Header {
                    at,
                    found: shorten(found),
                    expected: format!(
                        "band column `{want}` here: band columns out of order (expected {})",
                        band_list()
                    ),
                }
            }
            Some(band) if bands.position(band).is_some() => CampaignError::Header {
                at,
                found: shorten(found),
                expected: format!("`{want}` (band columns spelt `{}`)", band_list()),
            },
            _ if found.starts_with('L') => CampaignError::UnknownBand {
                at,
                value: shorten(found),
                expected: format!(
                    "a band of [bands] nominal_hz here, `{want}` (bands {})",
                    band_list()
                ),
            },
            _ => CampaignError::Header {
                at,
                found: shorten(found),
                expected: format!("band column `{want}` (bands {})", band_list()),
            },
        });
    }
    if header.len() > names.len() {
        let i = names.len();
        return Err(CampaignError::Header {
            at: Location::cell(csv.path, 1, i + 1, &header[i]),
            found: shorten(&header[i]),
            expected: format!(
                "no more columns after `{}` (bands {})",
                names[i - 1],
                band_list()
            ),
        });
    }
    Ok(())
}

/// The band named by a column label `L<nominal>`, if the label is one.
fn band_of_label(label: &str) -> Option<Band> {
    label
        .strip_prefix('L')
        .and_then(|s| s.parse::<f64>().ok())
        .and_then(Band::from_nominal_hz)
}

/// Limits a quoted value to 80 characters.
fn shorten(s: &str) -> String {
    if s.chars().count() <= 80 {
        s.to_string()
    } else {
        let head: String = s.chars().take(77).collect();
        format!("{head}...")
    }
}
