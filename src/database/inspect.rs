//! What `hemiprint inspect` reports about a database: counts, key ranges, the effect
//! list, hemispheres per flyover, helicopter extras.

use super::Database;
use super::KeyMetricRecord;
use serde::{Deserialize, Serialize};

/// Range of one key.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KeyRange {
    /// Key name.
    pub key: String,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
}

/// Per-flyover counts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlightCount {
    /// Flyover id.
    pub id: String,
    /// Description.
    pub description: String,
    /// Hemispheres.
    pub hemispheres: usize,
    /// Directivity samples.
    pub samples: usize,
}

/// One hemisphere of a Doc 32 database.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Doc32Condition {
    /// Its name.
    pub name: String,
    /// Airspeed, m/s.
    pub airspeed_m_s: f64,
    /// Path angle, degrees.
    pub path_angle_deg: f64,
    /// Reference distance, m.
    pub reference_distance_m: f64,
    /// Bins with data in some band, and bins of the grid.
    pub measured_bins: usize,
    /// Bins of the grid.
    pub bins: usize,
}

/// The summary (JSON schema `hemiprint-inspect/1`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DatabaseSummary {
    /// `hemiprint-inspect/1`.
    pub schema: String,
    /// Campaign name.
    pub campaign: String,
    /// Version that built it.
    pub built_by: String,
    /// Helicopter name.
    pub helicopter: String,
    /// Helicopter extra keys.
    pub helicopter_extra: Vec<(String, String)>,
    /// Effects with versions.
    pub effects: Vec<String>,
    /// The fitted corrections (`fit:VARIABLE`): one line each with the reference value,
    /// the range and count of flyovers fitted on, and the slope of every band.
    #[serde(default)]
    pub fitted: Vec<String>,
    /// Bands, nominal Hz.
    pub bands_hz: Vec<f64>,
    /// Number of hemispheres.
    pub hemispheres: usize,
    /// Number of samples.
    pub samples: usize,
    /// Share of band values with no data.
    pub no_data_fraction: f64,
    /// Key ranges (alpha_TPP deg, C_T, mu).
    pub keys: Vec<KeyRange>,
    /// Per flyover.
    pub flights: Vec<FlightCount>,
    /// Excluded flyovers: an `--exclude` id, or `ID (track check: REASON)` for a flyover
    /// the campaign reader's track checks left out.
    pub excluded: Vec<String>,
    /// The key index's metric and the cross-validation table it was chosen from.
    #[serde(default)]
    pub key_metric: KeyMetricRecord,
    /// The blend across conditions and the candidates scored in the other domains.
    #[serde(default)]
    pub condition_blend: super::ConditionBlendRecord,
    /// `seed` (measured hemispheres keyed by α_TPP, C_T, μ) or `doc32`.
    #[serde(default)]
    pub kind: String,
    /// A Doc 32 database's hemispheres, one per flight condition (empty otherwise).
    #[serde(default)]
    pub doc32_conditions: Vec<Doc32Condition>,
}

/// Summarises a database.
pub fn summarise(db: &Database) -> DatabaseSummary {
    let names = ["alpha_tpp_deg", "thrust_coefficient", "advance_ratio"];
    let keys = (0..3)
        .map(|k| KeyRange {
            key: names[k].into(),
            min: db
                .hemispheres
                .iter()
                .map(|h| h.keys[k])
                .fold(f64::INFINITY, f64::min),
            max: db
                .hemispheres
                .iter()
                .map(|h| h.keys[k])
                .fold(f64::NEG_INFINITY, f64::max),
        })
        .collect();
    let mut flights: Vec<FlightCount> = db
        .flights
        .iter()
        .map(|f| FlightCount {
            id: f.id.clone(),
            description: f.description.clone(),
            hemispheres: 0,
            samples: 0,
        })
        .collect();
    let (mut values, mut missing) = (0usize, 0usize);
    for h in &db.hemispheres {
        let f = &mut flights[h.flight as usize];
        f.hemispheres += 1;
        f.samples += h.samples.len();
        for s in h.samples.iter() {
            values += s.levels_db.len();
            missing += s.levels_db.iter().filter(|l| l.is_nan()).count();
        }
    }
    DatabaseSummary {
        schema: "hemiprint-inspect/1".into(),
        campaign: db.meta.campaign_name.clone(),
        built_by: db.meta.program_version.clone(),
        helicopter: db.helicopter.name.clone(),
        helicopter_extra: db
            .helicopter
            .extra
            .iter()
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect(),
        effects: db
            .effects
            .iter()
            .map(|e| format!("{} v{}", e.name, e.version))
            .collect(),
        fitted: db
            .effects
            .iter()
            .filter_map(|e| crate::effects::fitted::FittedSource::from_info(e).ok())
            .map(|f| {
                let hz = db.bands.nominal_hz();
                let n = f.bands().max(1);
                // One list per part of the directions (ahead of the rotor, then behind).
                let parts: Vec<String> = f
                    .slope_db
                    .chunks(n)
                    .enumerate()
                    .map(|(part, slopes)| {
                        let listed: Vec<String> = hz
                            .iter()
                            .zip(slopes)
                            .map(|(hz, a)| format!("{hz} Hz {a:+.4}"))
                            .collect();
                        match (f.parts, part) {
                            (1, _) => listed.join(", "),
                            (_, 0) => format!("ahead {}", listed.join(", ")),
                            _ => format!("behind {}", listed.join(", ")),
                        }
                    })
                    .collect();
                format!(
                    "{}: reference {:.4}, fitted on {} flyovers from {:.4} to {:.4}; dB per unit: {}",
                    f.name(),
                    f.reference,
                    f.flyovers,
                    f.range.0,
                    f.range.1,
                    parts.join("; ")
                )
            })
            .collect(),
        bands_hz: db.bands.nominal_hz(),
        hemispheres: db.hemispheres.len(),
        samples: flights.iter().map(|f| f.samples).sum(),
        no_data_fraction: if values > 0 {
            missing as f64 / values as f64
        } else {
            0.0
        },
        keys,
        flights,
        excluded: db.meta.excluded_flights.clone(),
        key_metric: db.key_metric.clone(),
        condition_blend: db.condition_blend.clone(),
        kind: match &db.kind {
            super::DatabaseKind::Seed => "seed".into(),
            super::DatabaseKind::Doc32(_) => "doc32".into(),
        },
        doc32_conditions: match &db.kind {
            super::DatabaseKind::Seed => Vec::new(),
            super::DatabaseKind::Doc32(set) => set
                .hemispheres
                .iter()
                .map(|h| Doc32Condition {
                    name: h.name.clone(),
                    airspeed_m_s: h.airspeed_m_s,
                    path_angle_deg: h.path_angle_deg,
                    reference_distance_m: h.reference_distance_m,
                    measured_bins: h.measured_bins(db.bands.len()),
                    bins: h.azimuth_deg.len() * h.polar_deg.len(),
                })
                .collect(),
        },
    }
}

impl DatabaseSummary {
    /// The key metric and, when it was chosen, the candidates' leave-one-flyover-out
    /// errors at the emission.
    fn key_metric_text(&self) -> String {
        let record = &self.key_metric;
        let blend = &self.condition_blend;
        let chosen_among_blends = blend
            .selection
            .iter()
            .any(|c| c.metric == record.metric && c.domain == blend.domain);
        // The key-metric table is in dB when the domain was chosen too, else in the given
        // domain.
        let table_domain = if blend.selection.is_empty() {
            blend.domain
        } else {
            crate::interpolation::BlendDomain::Decibel
        };
        let mut s = format!(
            "key metric: {} ({})\n",
            record.metric,
            if record.selection.is_empty() {
                "given at ingest".to_string()
            } else {
                format!(
                    "chosen by leave-one-flyover-out at the emission; SEL and LAmax proxy rms, blended in {table_domain}"
                )
            }
        );
        for c in &record.selection {
            s.push_str(&format!(
                "  {:<26} SEL {:>5.2} dB  LAmax {:>5.2} dB  ({} pairs){}\n",
                c.metric.to_string(),
                c.sel_rms_db,
                c.lamax_rms_db,
                c.pairs,
                if c.metric == record.metric && !chosen_among_blends {
                    "  <- chosen"
                } else {
                    ""
                }
            ));
        }
        s.push_str(&format!(
            "blend across conditions: {} ({})\n",
            blend.domain,
            if blend.selection.is_empty() {
                "given at ingest"
            } else {
                "chosen by the same cross-validation; the candidates in the other domains"
            }
        ));
        for c in &blend.selection {
            s.push_str(&format!(
                "  {:<26} SEL {:>5.2} dB  LAmax {:>5.2} dB  ({} pairs){}\n",
                format!("{} in {}", c.metric, c.domain),
                c.sel_rms_db,
                c.lamax_rms_db,
                c.pairs,
                if c.metric == record.metric && c.domain == blend.domain {
                    "  <- chosen"
                } else {
                    ""
                }
            ));
        }
        s
    }

    /// Plain-text form.
    pub fn to_text(&self) -> String {
        let mut s = format!(
            "database of campaign \"{}\" (built by hemiprint {}), helicopter {}\n",
            self.campaign, self.built_by, self.helicopter
        );
        if self.kind == "doc32" {
            s.push_str(&format!(
                "ECAC Doc 32 hemispheres keyed by airspeed and path angle; effects: {}; {} bands {}..{} Hz\n",
                self.effects.join(", "),
                self.bands_hz.len(),
                self.bands_hz.first().copied().unwrap_or(0.0),
                self.bands_hz.last().copied().unwrap_or(0.0),
            ));
            s.push_str("condition          V m/s  gamma deg  r_h m  measured bins\n");
            for c in &self.doc32_conditions {
                s.push_str(&format!(
                    "{:<16} {:>7.1} {:>10.1} {:>6.0}  {} of {}\n",
                    c.name,
                    c.airspeed_m_s,
                    c.path_angle_deg,
                    c.reference_distance_m,
                    c.measured_bins,
                    c.bins
                ));
            }
            return s;
        }
        for (k, v) in &self.helicopter_extra {
            s.push_str(&format!("  helicopter extra: {k} = {v}\n"));
        }
        s.push_str(&format!("effects: {}\n", self.effects.join(", ")));
        for line in &self.fitted {
            s.push_str(&format!("  {line}\n"));
        }
        s.push_str(&format!(
            "{} bands {}..{} Hz; {} hemispheres, {} samples, {:.1} % band values without data\n",
            self.bands_hz.len(),
            self.bands_hz.first().copied().unwrap_or(0.0),
            self.bands_hz.last().copied().unwrap_or(0.0),
            self.hemispheres,
            self.samples,
            100.0 * self.no_data_fraction
        ));
        for k in &self.keys {
            s.push_str(&format!(
                "  {:<20} {:>10.5} .. {:>10.5}\n",
                k.key, k.min, k.max
            ));
        }
        s.push_str(&self.key_metric_text());
        s.push_str("flyover       hemispheres  samples  description\n");
        for f in &self.flights {
            s.push_str(&format!(
                "{:<12} {:>12} {:>8}  {}\n",
                f.id, f.hemispheres, f.samples, f.description
            ));
        }
        // One line each: an entry may carry its reason (a track check's file and line).
        for e in &self.excluded {
            s.push_str(&format!("excluded: {e}\n"));
        }
        s
    }
}
