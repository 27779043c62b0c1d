//! `atmospheric-absorption`: the ISO 9613-1:1993 absorption of each band along the path.
//!
//! The flight's atmosphere is stratified: temperature `T(z) = T_g + L z` (FORMAT.md lapse
//! `L`), pressure from the hydrostatic equation of a linear-lapse (or isothermal) ideal-gas
//! atmosphere, `p(z) = p_g (T(z)/T_g)^(−g/(R L))` or `p_g exp(−g z/(R T_g))` when `L = 0`
//! (ISO 2533:1975, Eqs. 12-13), and the relative humidity is held at its ground value (a
//! stated departure: radiosonde humidity profiles are not part of FORMAT.md). The band
//! coefficients `α_b(z)` (dB/m, [`band_absorption_db_per_m`]) are tabulated every 10 m and
//! integrated in height, so the loss of a straight ray from height `z_r` to `z_s` with
//! length `r` is `r · (1/(z_s − z_r)) ∫ α_b(z) dz` — exact for a straight ray in a
//! stratified medium, up to the table's linear interpolation.

use super::{
    Effect, EffectError, EffectInfo, PathTabulation, PreparedPropagation, PropagationSetup, Stage,
    Variable,
};
use crate::acoustics::absorption::band_absorption_db_per_m;
use crate::acoustics::bands::BandGrid;
use crate::domain::atmosphere::Atmosphere;
use crate::flight::density::pressure_at_height_kpa;
use crate::propagation::{PathGeometry, PathTerms};

/// Height step of the absorption table, m.
pub const TABLE_STEP_M: f64 = 10.0;
/// Top of the absorption table, m; above it the top coefficients are held.
pub const TABLE_TOP_M: f64 = 3000.0;

/// The atmospheric-absorption effect.
#[derive(Debug, Clone, Copy, Default)]
pub struct AtmosphericAbsorption;

impl Effect for AtmosphericAbsorption {
    fn path_tabulation(&self) -> PathTabulation {
        PathTabulation::Absorption
    }

    fn info(&self) -> EffectInfo {
        EffectInfo {
            name: "atmospheric-absorption".into(),
            version: 1,
            stages: vec![Stage::Propagation],
            description: "Classical, rotational and vibrational (O2, N2) relaxation \
                          absorption of ISO 9613-1 per band, for the flight's temperature, \
                          humidity and pressure, integrated along the ray through a \
                          stratified atmosphere (linear temperature lapse, hydrostatic \
                          pressure, constant relative humidity)."
                .into(),
            reference: "ISO 9613-1:1993, Eqs. (3)-(5) and Annex B; ISO 2533:1975 Eqs. 12-13".into(),
            acts_through: vec![
                Variable::Temperature,
                Variable::Humidity,
                Variable::Distance,
                Variable::Band,
                Variable::AtmosphericAttenuation,
                Variable::HighBandAttenuation,
                Variable::Pressure,
            ],
            parameters: vec![
                ("table_step_m".into(), format!("{TABLE_STEP_M}")),
                ("table_top_m".into(), format!("{TABLE_TOP_M}")),
            ],
        }
    }

    fn prepare_propagation(
        &self,
        setup: &PropagationSetup,
    ) -> Result<Option<Box<dyn PreparedPropagation>>, EffectError> {
        Ok(Some(Box::new(AbsorptionTable::new(
            setup.bands,
            setup.atmosphere,
        ))))
    }
}

/// Height-integrated band absorption of one flight's atmosphere.
pub struct AbsorptionTable {
    band_count: usize,
    /// `cumulative[k * band_count + b]` = ∫_0^{k Δz} α_b(z) dz, dB.
    cumulative_db: Vec<f64>,
    /// α_b at each table height, dB/m.
    alpha_db_per_m: Vec<f64>,
}

impl AbsorptionTable {
    /// Tabulates and integrates the band coefficients of `atmosphere` on `bands`.
    pub fn new(bands: &BandGrid, atmosphere: &Atmosphere) -> AbsorptionTable {
        let n = bands.len();
        let levels = (TABLE_TOP_M / TABLE_STEP_M) as usize + 1;
        let mut alpha = Vec::with_capacity(levels * n);
        for k in 0..levels {
            let z = k as f64 * TABLE_STEP_M;
            let layer = Atmosphere {
                temperature_c: atmosphere.temperature_c + atmosphere.temperature_lapse_k_per_m * z,
                relative_humidity_pct: atmosphere.relative_humidity_pct,
                pressure_kpa: pressure_at_height_kpa(atmosphere, z),
                temperature_lapse_k_per_m: 0.0,
            };
            alpha.extend(band_absorption_db_per_m(bands, &layer));
        }
        let mut cumulative = vec![0.0; levels * n];
        for k in 1..levels {
            for b in 0..n {
                cumulative[k * n + b] = cumulative[(k - 1) * n + b]
                    + 0.5 * TABLE_STEP_M * (alpha[(k - 1) * n + b] + alpha[k * n + b]);
            }
        }
        AbsorptionTable {
            band_count: n,
            cumulative_db: cumulative,
            alpha_db_per_m: alpha,
        }
    }

    fn levels(&self) -> usize {
        self.alpha_db_per_m.len() / self.band_count
    }

    /// α_b(z) in dB/m at height `z_m`, linear between table heights.
    pub fn alpha_at(&self, band: usize, z_m: f64) -> f64 {
        let top = (self.levels() - 1) as f64;
        let x = (z_m.max(0.0) / TABLE_STEP_M).min(top);
        let k = (x.floor() as usize).min(self.levels() - 2);
        let f = x - k as f64;
        let n = self.band_count;
        self.alpha_db_per_m[k * n + band] * (1.0 - f) + self.alpha_db_per_m[(k + 1) * n + band] * f
    }

    /// ∫_0^z α_b dz in dB (exact for the piecewise-linear α of the table; linear
    /// continuation above the top).
    pub fn integral_to(&self, band: usize, z_m: f64) -> f64 {
        let n = self.band_count;
        let z = z_m.max(0.0);
        let top_z = (self.levels() - 1) as f64 * TABLE_STEP_M;
        if z >= top_z {
            let k = self.levels() - 1;
            return self.cumulative_db[k * n + band]
                + (z - top_z) * self.alpha_db_per_m[k * n + band];
        }
        let k = (z / TABLE_STEP_M).floor() as usize;
        let z0 = k as f64 * TABLE_STEP_M;
        let a0 = self.alpha_db_per_m[k * n + band];
        let az = self.alpha_at(band, z);
        self.cumulative_db[k * n + band] + 0.5 * (z - z0) * (a0 + az)
    }

    /// Mean α_b in dB/m over heights `z_a..z_b`.
    pub fn mean_alpha(&self, band: usize, z_a: f64, z_b: f64) -> f64 {
        if (z_b - z_a).abs() < 1e-6 {
            return self.alpha_at(band, 0.5 * (z_a + z_b));
        }
        (self.integral_to(band, z_b) - self.integral_to(band, z_a)) / (z_b - z_a)
    }
}

impl PreparedPropagation for AbsorptionTable {
    fn name(&self) -> &'static str {
        "atmospheric-absorption"
    }
    fn apply(&self, path: &PathGeometry, terms: &mut PathTerms, band_terms_db: &mut [f64]) {
        let z_s = path.source_height_m();
        let z_r = path.observer_height_m;
        let length = terms.ray.path_length_m;
        for (b, term) in band_terms_db.iter_mut().enumerate() {
            *term = -self.mean_alpha(b, z_r, z_s) * length;
        }
    }
}
