//! Residual samples at every grain, with the candidate explanatory variables of each
//! (DESIGN.md "Diagnosis"), and their summary statistics.
//!
//! A residual is `error = predicted - measured`, dB. The grains are:
//! - [`Grain::Sel`] and [`Grain::Lamax`]: one sample per (flyover, microphone);
//! - [`Grain::La`]: one per (flyover, microphone, measured frame);
//! - [`Grain::Band`]: one per (flyover, microphone, measured frame, band).
//!
//! Every sample carries one value per [`VariableColumn`] of its [`ResidualTable`]
//! (`NaN` = not defined for that sample, e.g. the band of a LA sample). Categorical
//! variables (microphone, ground type, band, outside-hull flag) are stored as their
//! category index.
//!
//! ```
//! use hemiprint::validation::{error_statistics, ErrorStatistics};
//! let s = error_statistics(&[1.0, -1.0, 1.0, -1.0]);
//! assert_eq!(s.count, 4);
//! assert!((s.mean_db - 0.0).abs() < 1e-12 && (s.rms_db - 1.0).abs() < 1e-12);
//! assert!((s.p95_abs_db - 1.0).abs() < 1e-12);
//! ```

use crate::effects::Variable;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::Arc;

/// The grain of a residual sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Grain {
    /// Sound exposure level per (flyover, microphone).
    Sel,
    /// Maximum A-weighted level per (flyover, microphone).
    Lamax,
    /// A-weighted level per (flyover, microphone, frame).
    La,
    /// Band level per (flyover, microphone, frame, band).
    Band,
}

impl Grain {
    /// Every grain, coarsest first.
    pub const ALL: [Grain; 4] = [Grain::Sel, Grain::Lamax, Grain::La, Grain::Band];

    /// The grain's name as reports print it.
    pub fn name(self) -> &'static str {
        match self {
            Grain::Sel => "sel",
            Grain::Lamax => "lamax",
            Grain::La => "la",
            Grain::Band => "band",
        }
    }
}

/// Whether a variable is continuous (fitted by binned means) or categorical (group means).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum VariableKind {
    /// A real number.
    Continuous,
    /// A category index into [`VariableColumn::labels`].
    Categorical,
}

/// One candidate explanatory variable of a residual table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VariableColumn {
    /// Which variable.
    pub variable: Variable,
    /// Continuous or categorical.
    pub kind: VariableKind,
    /// Unit of a continuous variable (empty for categorical ones).
    pub unit: String,
    /// Category names of a categorical variable (the sample value is the index).
    pub labels: Vec<String>,
}

impl VariableColumn {
    /// A continuous column.
    pub fn continuous(variable: Variable, unit: &str) -> VariableColumn {
        VariableColumn {
            variable,
            kind: VariableKind::Continuous,
            unit: unit.into(),
            labels: Vec::new(),
        }
    }

    /// A categorical column with its category names.
    pub fn categorical(variable: Variable, labels: Vec<String>) -> VariableColumn {
        VariableColumn {
            variable,
            kind: VariableKind::Categorical,
            unit: String::new(),
            labels,
        }
    }
}

/// The variables of DESIGN.md "Diagnosis" that every table built by validation carries, in
/// column order, with their kind and unit (labels of categorical columns are filled by the
/// builder).
pub fn standard_columns() -> Vec<VariableColumn> {
    use Variable::*;
    let c = VariableColumn::continuous;
    vec![
        c(AlphaTpp, "deg"),
        c(ThrustCoefficient, "-"),
        c(AdvanceRatio, "-"),
        c(Airspeed, "m/s"),
        c(FlightPathAngle, "deg"),
        c(Acceleration, "m/s2"),
        c(LoadFactor, "g"),
        c(PitchRate, "deg/s"),
        c(RollRate, "deg/s"),
        c(YawRate, "deg/s"),
        c(AlphaTppRate, "deg/s"),
        c(Sideslip, "deg"),
        c(Mass, "kg"),
        c(Temperature, "degC"),
        c(Humidity, "%"),
        c(WindSpeed, "m/s"),
        c(WindAlongPath, "m/s"),
        c(Crosswind, "m/s"),
        c(Headwind, "m/s"),
        c(Distance, "m"),
        c(ElevationAngle, "deg"),
        c(Theta3, "deg"),
        c(Phi3, "deg"),
        c(DopplerFactor, "-"),
        VariableColumn::categorical(Microphone, Vec::new()),
        VariableColumn::categorical(GroundType, Vec::new()),
        c(MicrophoneHeight, "m"),
        VariableColumn::categorical(Band, Vec::new()),
        c(KeyDistance, "normalised key units"),
        VariableColumn::categorical(OutsideHull, vec!["inside".into(), "outside".into()]),
        c(AtmosphericAttenuation, "dB"),
        c(SideslipToMicrophone, "deg"),
        c(TimeInRecording, "-"),
        c(DirectionOutside, "deg"),
        c(SupportFlyovers, "flyovers"),
        c(KeyDensity, "flyovers"),
        c(KeySpan, "normalised key units"),
        c(KeyOffsetAlpha, "normalised key units"),
        c(KeyOffsetThrust, "normalised key units"),
        c(KeyOffsetAdvance, "normalised key units"),
        c(LapseRate, "K/m"),
        c(Pressure, "kPa"),
        c(DensityAltitude, "m"),
        c(PitchAttitude, "deg"),
        c(RollAttitude, "deg"),
        c(TipMach, "-"),
        c(MissDistance, "R"),
        c(HighBandAttenuation, "dB"),
        c(TiltVsSupportForeAft, "deg"),
        c(RaySag, "-"),
    ]
}

/// A flyover of a residual table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlyoverInfo {
    /// Flyover id.
    pub id: String,
    /// Its description.
    pub description: String,
    /// The origin of its samples' reception times ([`ResidualSample::t_rel_s`]), s, on the
    /// campaign's clock: the first frame of its levels.
    #[serde(default)]
    pub t0_s: f64,
    /// Flight type: the description's first word, lower case (`level`, `descent`, ...).
    pub flight_type: String,
}

/// The flight type of a description: its first word, lower case (`"other"` if empty).
pub fn flight_type_of(description: &str) -> String {
    description
        .split_whitespace()
        .next()
        .map(|w| {
            w.trim_matches(|c: char| !c.is_alphanumeric())
                .to_lowercase()
        })
        .filter(|w| !w.is_empty())
        .unwrap_or_else(|| "other".into())
}

/// A microphone of a residual table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MicrophoneInfo {
    /// Microphone id.
    pub id: String,
    /// Ground label (`grass`, `concrete` or the flow resistivity).
    pub ground: String,
    /// Position east, m.
    pub x_m: f64,
    /// Position north, m.
    pub y_m: f64,
}

/// The candidate-variable values of one frame, one per [`ResidualTable::variables`]
/// column, shared by the frame's samples ([`ResidualSample::values`]). Held in `f32` (seven
/// significant digits: finer than any variable is known, a thrust coefficient to 1e-9)
/// behind a thin pointer: the default campaign's leave-one-out holds 3.8·10⁵ of them and
/// 8·10⁶ samples pointing at them.
pub type SharedValues = Arc<Vec<f32>>;

/// `values` shared for the samples of one frame ([`SharedValues`]).
pub fn share_values(values: &[f64]) -> SharedValues {
    Arc::new(values.iter().map(|&v| v as f32).collect())
}

/// One residual sample.
///
/// Held compactly (32 bytes; the default campaign's leave-one-out holds 9·10⁶ of them):
/// levels, the reception time and the band sample's own value in `f32` (the campaign's
/// levels are `f32`, a level's rounding is below 1e-5 dB; the time is counted from its
/// flyover's [`FlyoverInfo::t0_s`], so that `f32` resolves 0.1 ms over a recording of
/// 10 minutes on any clock), the band as `u8` with [`NO_BAND`], the flyover and the
/// microphone as `u16` ([`MAX_TABLE_INDEX`]), the frame's values behind one thin shared
/// pointer; the position within the recording is the
/// [`Variable::TimeInRecording`] column of `values`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResidualSample {
    /// Its grain.
    pub grain: Grain,
    /// Band index into the campaign's band grid (band grain only; [`NO_BAND`] otherwise;
    /// a grid holds at most the 34 nominal one-third-octave bands of IEC 61260-1).
    pub band: u8,
    /// The columns a band sample holds itself instead of reading `values`: `[0]` reads the
    /// band index, `[1]` reads `own_value` (the band's atmospheric attenuation);
    /// [`NO_COLUMN`] replaces nothing.
    pub own_columns: [u8; 2],
    /// Index into [`ResidualTable::flyovers`] (at most [`MAX_TABLE_INDEX`]).
    pub flyover: u16,
    /// Index into [`ResidualTable::microphones`] (at most [`MAX_TABLE_INDEX`]).
    pub mic: u16,
    /// Reception time (frame centre; for SEL and LAmax the time of the measured LAmax), s,
    /// after the flyover's [`FlyoverInfo::t0_s`] ([`ResidualTable::reception_s`]).
    pub t_rel_s: f32,
    /// Measured level, dB.
    pub measured_db: f32,
    /// Predicted level, dB.
    pub predicted_db: f32,
    /// The value of `own_columns[1]`.
    pub own_value: f32,
    /// One value per [`ResidualTable::variables`] column; `NaN` = not defined. Shared
    /// ([`SharedValues`]) by the samples of one frame: its band samples differ from its LA
    /// sample in at most two columns ([`ResidualSample::own_columns`]). Read a value with
    /// [`ResidualSample::value`], which applies them.
    pub values: SharedValues,
}

/// [`ResidualSample::band`] of a sample that is not of the band grain.
pub const NO_BAND: u8 = u8::MAX;
/// The most flyovers, and the most microphones, a residual table indexes (the samples hold
/// 16-bit indices: 32 bytes a sample, 10^7 samples for 200 flyovers of 40 microphones).
pub const MAX_TABLE_INDEX: usize = u16::MAX as usize;
/// An unused entry of [`ResidualSample::own_columns`].
pub const NO_COLUMN: u8 = u8::MAX;

impl ResidualSample {
    /// A sample with no band and no columns of its own; `t_rel_s` the reception time after
    /// its flyover's [`FlyoverInfo::t0_s`].
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        grain: Grain,
        flyover: u16,
        mic: u16,
        t_rel_s: f64,
        measured_db: f64,
        predicted_db: f64,
        values: SharedValues,
    ) -> ResidualSample {
        ResidualSample {
            grain,
            band: NO_BAND,
            own_columns: [NO_COLUMN; 2],
            flyover,
            mic,
            t_rel_s: t_rel_s as f32,
            measured_db: measured_db as f32,
            predicted_db: predicted_db as f32,
            own_value: f32::NAN,
            values,
        }
    }

    /// This sample as a band sample of band `band`: column `band_column` reads the band
    /// index and `own.0` reads `own.1`, instead of the shared values (`None` replaces
    /// nothing; a column beyond `u8` range is written into a copy of the values instead).
    pub fn with_band(
        mut self,
        band: u8,
        band_column: Option<usize>,
        own: (Option<usize>, f64),
    ) -> ResidualSample {
        self.band = band;
        for (k, (column, value)) in [(band_column, f64::from(band)), own]
            .into_iter()
            .enumerate()
        {
            let Some(column) = column else { continue };
            match u8::try_from(column).ok().filter(|&c| c != NO_COLUMN) {
                Some(c) => self.own_columns[k] = c,
                None => {
                    if let Some(v) = Arc::make_mut(&mut self.values).get_mut(column) {
                        *v = value as f32;
                    }
                }
            }
            if k == 1 {
                self.own_value = value as f32;
            }
        }
        self
    }

    /// The band index, for a band sample.
    pub fn band_index(&self) -> Option<usize> {
        (self.band != NO_BAND).then_some(self.band as usize)
    }

    /// Measured level, dB.
    pub fn measured(&self) -> f64 {
        f64::from(self.measured_db)
    }

    /// Predicted level, dB.
    pub fn predicted(&self) -> f64 {
        f64::from(self.predicted_db)
    }

    /// Which own column `column` is (0: the band's, 1: `own_value`'s).
    fn own(&self, column: usize) -> Option<usize> {
        self.own_columns
            .iter()
            .position(|&c| c != NO_COLUMN && c as usize == column)
    }

    /// The sample's value in column `column` (`NaN` beyond the table's columns).
    pub fn value(&self, column: usize) -> f64 {
        match self.own(column) {
            Some(0) => f64::from(self.band),
            Some(_) => f64::from(self.own_value),
            None => self.values.get(column).map_or(f64::NAN, |&v| f64::from(v)),
        }
    }

    /// Sets the sample's value in column `column` (within the table's columns), copying the
    /// shared values first if another sample holds them.
    pub fn set_value(&mut self, column: usize, value: f64) {
        match self.own(column) {
            Some(1) => {
                self.own_value = value as f32;
                return;
            }
            // The band column reads the band index: the value goes to the sample's own copy.
            Some(_) => self.own_columns[0] = NO_COLUMN,
            None => {}
        }
        if let Some(v) = Arc::make_mut(&mut self.values).get_mut(column) {
            *v = value as f32;
        }
    }

    /// The residual `predicted - measured`, dB.
    pub fn error_db(&self) -> f64 {
        self.predicted() - self.measured()
    }
}

#[cfg(test)]
mod sample_tests {
    use super::*;

    #[test]
    fn a_sample_is_32_bytes_and_its_own_columns_override_the_shared_ones() {
        assert_eq!(std::mem::size_of::<ResidualSample>(), 32);
        let shared = share_values(&[1.0, 2.0, 3.0]);
        let la = ResidualSample::new(Grain::La, 0, 0, 1.5, 70.0, 71.0, shared.clone());
        let mut band = la.clone().with_band(4, Some(0), (Some(1), 4.0));
        assert_eq!((la.band_index(), band.band_index()), (None, Some(4)));
        assert_eq!(
            [band.value(0), band.value(1), band.value(2)],
            [4.0, 4.0, 3.0]
        );
        assert!(band.value(3).is_nan());
        band.set_value(1, 5.0);
        band.set_value(2, 6.0);
        assert_eq!([band.value(1), band.value(2), la.value(2)], [5.0, 6.0, 3.0]);
        band.set_value(0, 9.0);
        assert_eq!([band.value(0), la.value(0)], [9.0, 1.0]);
        assert_eq!(la.error_db(), 1.0);
        // A column beyond u8 range is written into the sample's own copy of the values.
        let wide = share_values(&vec![0.0; 300]);
        let far = ResidualSample::new(Grain::La, 0, 0, 0.0, 0.0, 0.0, wide.clone()).with_band(
            2,
            Some(299),
            (Some(280), 7.5),
        );
        assert_eq!(
            [far.value(299), far.value(280), wide[280] as f64],
            [2.0, 7.5, 0.0]
        );
    }
}

/// Residual samples with the variables they carry.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ResidualTable {
    /// The flyovers.
    pub flyovers: Vec<FlyoverInfo>,
    /// The microphones.
    pub microphones: Vec<MicrophoneInfo>,
    /// Band names (nominal frequency labels) of the band grain.
    pub bands: Vec<String>,
    /// The candidate variables, in the order of [`ResidualSample::values`].
    pub variables: Vec<VariableColumn>,
    /// The samples, every grain.
    pub samples: Vec<ResidualSample>,
    /// The effects of the list the predictions were made with (an effect written outside
    /// the crate among them), so that the diagnosis names it when a variable it acts
    /// through explains the residual.
    #[serde(default)]
    pub effects: Vec<crate::effects::EffectInfo>,
}

impl ResidualTable {
    /// The effects that act through `variable`: the built-in catalog's, then those of the
    /// table's own list that the catalog does not hold.
    pub fn effects_acting_through(&self, variable: Variable) -> Vec<String> {
        let mut names = crate::effects::effects_acting_through(variable);
        for e in &self.effects {
            if e.acts_through.contains(&variable) && !names.contains(&e.name) {
                names.push(e.name.clone());
            }
        }
        names
    }

    /// The column index of `variable`, if the table carries it.
    pub fn column(&self, variable: Variable) -> Option<usize> {
        self.variables.iter().position(|c| c.variable == variable)
    }

    /// The reception time of sample `s` on the campaign's clock, s.
    pub fn reception_s(&self, s: &ResidualSample) -> f64 {
        self.flyovers
            .get(s.flyover as usize)
            .map_or(0.0, |f| f.t0_s)
            + f64::from(s.t_rel_s)
    }

    /// The samples of one grain.
    pub fn grain(&self, grain: Grain) -> impl Iterator<Item = &ResidualSample> {
        self.samples.iter().filter(move |s| s.grain == grain)
    }
}

/// Mean, rms and 95th percentile of |error| of a set of residuals.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ErrorStatistics {
    /// Number of finite residuals.
    pub count: usize,
    /// Mean error (bias), dB.
    pub mean_db: f64,
    /// Root-mean-square error, dB.
    pub rms_db: f64,
    /// 95th percentile of |error|, dB (nearest-rank definition: the smallest value with at
    /// least 95 % of the samples at or below it).
    pub p95_abs_db: f64,
}

/// The statistics of `errors_db` (non-finite values skipped; `NaN` statistics and count 0
/// when none is left).
pub fn error_statistics(errors_db: &[f64]) -> ErrorStatistics {
    let mut abs: Vec<f64> = errors_db
        .iter()
        .copied()
        .filter(|e| e.is_finite())
        .map(f64::abs)
        .collect();
    let n = abs.len();
    if n == 0 {
        return ErrorStatistics {
            count: 0,
            mean_db: f64::NAN,
            rms_db: f64::NAN,
            p95_abs_db: f64::NAN,
        };
    }
    let finite = errors_db.iter().copied().filter(|e| e.is_finite());
    let mean = finite.clone().sum::<f64>() / n as f64;
    let rms = (finite.map(|e| e * e).sum::<f64>() / n as f64).sqrt();
    let rank = ((0.95 * n as f64).ceil() as usize).clamp(1, n);
    // The rank-th smallest |error|: the same value a full sort would put there.
    let (_, p95, _) = abs.select_nth_unstable_by(rank - 1, f64::total_cmp);
    ErrorStatistics {
        count: n,
        mean_db: mean,
        rms_db: rms,
        p95_abs_db: *p95,
    }
}

/// How samples are grouped for a statistics table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Grouping {
    /// All samples.
    Overall,
    /// Per flyover id.
    Flyover,
    /// Per flight type.
    FlightType,
    /// Per microphone id.
    Microphone,
    /// Per microphone ground type.
    Ground,
    /// Per band (band grain).
    Band,
}

/// The statistics of one grain, grouped: `(group name, statistics)` in name order
/// (`"all"` for [`Grouping::Overall`]).
pub fn grouped_statistics(
    table: &ResidualTable,
    grain: Grain,
    grouping: Grouping,
) -> Vec<(String, ErrorStatistics)> {
    // The group's name of every index of the grouping's domain (flyovers, microphones or
    // bands: small), so that the per-sample loop only looks an index up; names shared by
    // several indices (a flight type, a ground) are one group.
    let names: Vec<Option<String>> = match grouping {
        Grouping::Overall => vec![Some("all".to_string())],
        Grouping::Flyover => table.flyovers.iter().map(|f| Some(f.id.clone())).collect(),
        Grouping::FlightType => table
            .flyovers
            .iter()
            .map(|f| Some(f.flight_type.clone()))
            .collect(),
        Grouping::Microphone => table
            .microphones
            .iter()
            .map(|m| Some(m.id.clone()))
            .collect(),
        Grouping::Ground => table
            .microphones
            .iter()
            .map(|m| Some(m.ground.clone()))
            .collect(),
        Grouping::Band => table.bands.iter().map(|b| Some(b.clone())).collect(),
    };
    let mut group_of_name: BTreeMap<String, usize> = BTreeMap::new();
    let group_of_index: Vec<Option<usize>> = names
        .iter()
        .map(|name| {
            name.as_ref().map(|n| {
                let next = group_of_name.len();
                *group_of_name.entry(n.clone()).or_insert(next)
            })
        })
        .collect();
    let mut errors: Vec<Vec<f64>> = vec![Vec::new(); group_of_name.len()];
    for s in table.grain(grain) {
        let index = match grouping {
            Grouping::Overall => Some(0),
            Grouping::Flyover | Grouping::FlightType => Some(s.flyover as usize),
            Grouping::Microphone | Grouping::Ground => Some(s.mic as usize),
            Grouping::Band => s.band_index(),
        };
        if let Some(g) = index.and_then(|i| group_of_index.get(i).copied().flatten()) {
            errors[g].push(s.error_db());
        }
    }
    group_of_name
        .into_iter()
        .filter(|(_, g)| !errors[*g].is_empty())
        .map(|(name, g)| (name, error_statistics(&errors[g])))
        .collect()
}

/// Mean error over a 2-D grid of cells of two continuous variables: `(x centre, y centre,
/// mean error dB, count)` for every non-empty cell of `nx` x `ny` equal-width cells over
/// the variables' ranges in the grain (the "where it fails" maps: (mu, alpha_TPP),
/// (mu, C_T), (theta3, phi3)).
pub fn cell_means(
    table: &ResidualTable,
    grain: Grain,
    x: Variable,
    y: Variable,
    nx: usize,
    ny: usize,
) -> Vec<(f64, f64, f64, usize)> {
    let (Some(cx), Some(cy)) = (table.column(x), table.column(y)) else {
        return Vec::new();
    };
    let points: Vec<(f64, f64, f64)> = table
        .grain(grain)
        .filter_map(|s| {
            let (a, b, e) = (s.value(cx), s.value(cy), s.error_db());
            (a.is_finite() && b.is_finite() && e.is_finite()).then_some((a, b, e))
        })
        .collect();
    if points.is_empty() || nx == 0 || ny == 0 {
        return Vec::new();
    }
    let range = |f: &dyn Fn(&(f64, f64, f64)) -> f64| {
        let lo = points.iter().map(f).fold(f64::INFINITY, f64::min);
        let hi = points.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
        (lo, if hi > lo { hi } else { lo + 1.0 })
    };
    let (x0, x1) = range(&|p| p.0);
    let (y0, y1) = range(&|p| p.1);
    let mut sum = vec![0.0; nx * ny];
    let mut count = vec![0usize; nx * ny];
    for &(a, b, e) in &points {
        let i = (((a - x0) / (x1 - x0) * nx as f64) as usize).min(nx - 1);
        let j = (((b - y0) / (y1 - y0) * ny as f64) as usize).min(ny - 1);
        sum[j * nx + i] += e;
        count[j * nx + i] += 1;
    }
    let mut out = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let k = j * nx + i;
            if count[k] > 0 {
                out.push((
                    x0 + (i as f64 + 0.5) * (x1 - x0) / nx as f64,
                    y0 + (j as f64 + 0.5) * (y1 - y0) / ny as f64,
                    sum[k] / count[k] as f64,
                    count[k],
                ));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_of_a_known_set() {
        // 20 values 1..=20: mean 10.5, rms sqrt(sum k^2 / 20) = sqrt(143.5), p95 = 19th.
        let v: Vec<f64> = (1..=20).map(f64::from).collect();
        let s = error_statistics(&v);
        assert!((s.mean_db - 10.5).abs() < 1e-12);
        assert!((s.rms_db - 143.5f64.sqrt()).abs() < 1e-12);
        assert_eq!(s.p95_abs_db, 19.0);
        let e = error_statistics(&[f64::NAN]);
        assert_eq!(e.count, 0);
        assert!(e.rms_db.is_nan());
    }

    #[test]
    fn flight_types() {
        assert_eq!(flight_type_of("descent 6 deg at 65 kt"), "descent");
        assert_eq!(flight_type_of("  Level, 80 kt"), "level");
        assert_eq!(flight_type_of(""), "other");
    }
}
