//! `fit:VARIABLE`: an empirical source-stage correction for an effect nobody has written
//! yet, a straight line per band in one variable (flight-level, or the emission's sideslip),
//!
//! `ΔL_b(v) = a_b (v − v_ref)` dB,
//!
//! with `v` the flight's value of the variable (its temperature, humidity, pressure,
//! temperature lapse rate, ground density altitude, mass or wind speed), or the emission's
//! (the instant's sideslip `β`, or `β · e_H2` towards the emission direction), `v_ref` the mean
//! over the flyovers it was fitted on and `a_b` the slope of band `b`. Like every
//! source-stage effect it is normalised out at ingest and applied in every prediction
//! (THEORY.md section 3.5), so the interpolated emission of a flight at `v` carries
//! `a_b (v − Σ_k w_k v_k)` against its database support `k` (weights `w_k`).
//!
//! The slopes are fitted by the validation layer (`validation::fit`) on leave-one-flyover-out
//! residuals at the emission; in a leave-one-out run each fold fits its own on the training
//! flyovers only. An effect parsed from `fit:VARIABLE` is unfitted (no slopes: it changes
//! nothing) until then; a database stores the fitted slopes as the effect's parameters and
//! [`super::Registry::effects_for`] rebuilds the effect from them. A straight line is the
//! first term of any smooth dependence; it extrapolates linearly beyond the fitted range,
//! so the fit's range is stored beside it and `inspect` shows it.

use super::{
    Effect, EffectError, EffectInfo, KeyContext, KeyedInstant, PathTabulation, PreparedSource,
    Stage, Variable,
};
use crate::acoustics::bands::BandGrid;
use crate::geometry::frames::Directivity;

/// The variables `fit:` accepts, with their effects' names: flight-level quantities a
/// source change can follow, the instant's sideslip, the sideslip towards the microphone and
/// the fuselage's tilt from the tip-path plane towards the nose (`fit:tilt-fore-aft`, the
/// fit of the diagnosis variable `tilt-vs-support-fore-aft`: its value `τ · e_H1`, whose
/// leave-one-out residual follows `(τ_f − Σ_g w_g τ_g) · e_H1`).
pub const FITTABLE: [(Variable, &str); 10] = [
    (Variable::Temperature, "fit:temperature"),
    (Variable::Humidity, "fit:humidity"),
    (Variable::Pressure, "fit:pressure"),
    (Variable::LapseRate, "fit:lapse-rate"),
    (Variable::DensityAltitude, "fit:density-altitude"),
    (Variable::Mass, "fit:mass"),
    (Variable::WindSpeed, "fit:wind-speed"),
    (Variable::Sideslip, "fit:sideslip"),
    (Variable::SideslipToMicrophone, "fit:sideslip-to-microphone"),
    (Variable::TiltVsSupportForeAft, "fit:tilt-fore-aft"),
];

/// The attitude of an emission that the instant-level fitted variables follow.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EmissionAttitude {
    /// The trim's air-relative sideslip `β`, deg.
    pub sideslip_deg: f64,
    /// The fuselage's tilt relative to the tip-path plane `τ = θ − (γ + α_TPP)`, deg (nose
    /// up positive; [`KeyedInstant::fuselage_tilt_deg`]).
    pub tilt_deg: f64,
}

/// The value of a fittable `variable` at an emission: `flight`, the flight's value
/// ([`flight_value`], evaluated once per flight by the caller), for a flight-level variable;
/// the instant's sideslip `β` (deg, the trim's); `β · e_H2` with `e_H2` the H2 component of
/// the unit emission direction `direction` (deg; the diagnosis variable of the same name); or
/// `τ · e_H1`, the fuselage's tilt from the tip-path plane times the H1 (forward) component
/// (deg; `fit:tilt-fore-aft`).
pub fn emission_value(
    variable: Variable,
    flight: Option<f64>,
    attitude: EmissionAttitude,
    direction: &Directivity,
) -> Option<f64> {
    match variable {
        Variable::Sideslip => Some(attitude.sideslip_deg),
        Variable::SideslipToMicrophone => {
            Some(attitude.sideslip_deg * direction.unit_vector_body().y)
        }
        Variable::TiltVsSupportForeAft => Some(attitude.tilt_deg * direction.unit_vector_body().x),
        _ => flight,
    }
}

/// Whether the value of `variable` changes with the emission direction.
pub fn depends_on_direction(variable: Variable) -> bool {
    matches!(
        variable,
        Variable::SideslipToMicrophone | Variable::TiltVsSupportForeAft
    )
}

/// The side of the helicopter a direction lies on for a direction-dependent `variable`,
/// where its value changes sign: starboard (`e_H2 > 0`) for the sideslip towards the
/// microphone, ahead (`e_H1 > 0`) for the tilt towards the nose; `false` for the others.
pub fn side_of(variable: Variable, direction: &Directivity) -> bool {
    let e = direction.unit_vector_body();
    match variable {
        Variable::SideslipToMicrophone => e.y > 0.0,
        Variable::TiltVsSupportForeAft => e.x > 0.0,
        _ => false,
    }
}

/// How many parts of the directions `variable` is fitted in, each with its own slopes: two
/// for the sideslip towards the microphone (ahead of the rotor, `e_H1 > 0`, and behind),
/// one for the others. A sideslip `β` turns the emission's pattern about the rotor axis,
/// `ΔL ≈ −β ∂L/∂φ3`; with `β · e_H2` as the variable a slope stands for `−∂L/∂φ3 / e_H2`,
/// whose size and sign differ ahead of the rotor (the blade-vortex interaction lobe) and
/// behind it.
pub fn parts_of(variable: Variable) -> usize {
    match variable {
        Variable::SideslipToMicrophone => 2,
        _ => 1,
    }
}

/// The part of the directions ([`parts_of`]) `direction` lies in: 0 ahead (`e_H1 > 0`),
/// 1 behind, for a variable fitted in two parts; 0 for the others.
pub fn part_of(variable: Variable, direction: &Directivity) -> usize {
    if parts_of(variable) == 2 {
        usize::from(direction.unit_vector_body().x <= 0.0)
    } else {
        0
    }
}

/// Whether the value of `variable` changes from one emission instant to the next.
pub fn depends_on_instant(variable: Variable) -> bool {
    matches!(
        variable,
        Variable::Sideslip | Variable::SideslipToMicrophone | Variable::TiltVsSupportForeAft
    )
}

/// Name prefix of the fitted effects.
pub const PREFIX: &str = "fit:";

/// The flight-level value of `variable` in a flight (`None` for a variable `fit:` does not
/// take): temperature °C, relative humidity %, pressure kPa, lapse rate K/m, density
/// altitude of the ground-level air m (ISO 2533:1975, [`crate::constants::density_altitude_m`]),
/// mass kg, wind speed at its reference height m/s.
pub fn flight_value(variable: Variable, context: &KeyContext) -> Option<f64> {
    let a = context.atmosphere;
    Some(match variable {
        Variable::Temperature => a.temperature_c,
        Variable::Humidity => a.relative_humidity_pct,
        Variable::Pressure => a.pressure_kpa,
        Variable::LapseRate => a.temperature_lapse_k_per_m,
        Variable::DensityAltitude => {
            crate::constants::density_altitude_m(crate::flight::air_density_at_height_kg_m3(a, 0.0))
        }
        Variable::Mass => context.mass_kg,
        Variable::WindSpeed => context.wind.speed_m_s,
        _ => return None,
    })
}

/// The variable of a `fit:` name (`fit:temperature` → temperature), if `fit:` takes it.
pub fn variable_of(name: &str) -> Option<Variable> {
    FITTABLE.iter().find(|(_, n)| *n == name).map(|(v, _)| *v)
}

/// The `fit:` name of `variable`, if `fit:` takes it.
pub fn name_of(variable: Variable) -> Option<&'static str> {
    FITTABLE
        .iter()
        .find(|(v, _)| *v == variable)
        .map(|(_, n)| *n)
}

/// A fitted (or not yet fitted) source correction in one variable (module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct FittedSource {
    /// The variable.
    pub variable: Variable,
    /// `v_ref`, the mean of the variable over the fitted flyovers.
    pub reference: f64,
    /// Range of the variable over the fitted flyovers `(min, max)`.
    pub range: (f64, f64),
    /// `a_b`, dB per unit of the variable, one per band of each part of the directions
    /// (`parts` blocks of the bands, ahead first; [`parts_of`]); empty before the fit.
    pub slope_db: Vec<f64>,
    /// How many parts of the directions `slope_db` holds slopes for (1 for a correction
    /// stored before corrections were fitted in parts: its slopes serve every part).
    pub parts: usize,
    /// Flyovers the slopes were fitted on.
    pub flyovers: usize,
}

impl FittedSource {
    /// The effect before its fit (it changes nothing).
    pub fn unfitted(variable: Variable) -> FittedSource {
        FittedSource {
            variable,
            reference: 0.0,
            range: (0.0, 0.0),
            slope_db: Vec::new(),
            parts: parts_of(variable),
            flyovers: 0,
        }
    }

    /// Whether the slopes are fitted.
    pub fn is_fitted(&self) -> bool {
        !self.slope_db.is_empty()
    }

    /// The effect's name, `fit:VARIABLE`.
    pub fn name(&self) -> String {
        name_of(self.variable).map_or_else(
            || format!("{PREFIX}{}", self.variable.name()),
            str::to_string,
        )
    }

    /// Rebuilds the effect from its stored description (the parameters [`Effect::info`]
    /// writes).
    pub fn from_info(info: &EffectInfo) -> Result<FittedSource, String> {
        let variable = variable_of(&info.name).ok_or_else(|| {
            format!(
                "`{}` is not a fit: effect of a fittable variable",
                info.name
            )
        })?;
        let get = |key: &str| {
            info.parameters
                .iter()
                .find(|(k, _)| k == key)
                .map(|(_, v)| v.as_str())
                .ok_or_else(|| format!("{}: parameter `{key}` missing", info.name))
        };
        let numbers = |key: &str| -> Result<Vec<f64>, String> {
            get(key)?
                .split_whitespace()
                .map(|x| {
                    x.parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| format!("{}: `{key}` holds `{x}`, not a number", info.name))
                })
                .collect()
        };
        let reference = numbers("reference")?;
        let range = numbers("range")?;
        let flyovers = get("flyovers")?
            .parse::<usize>()
            .map_err(|e| format!("{}: flyovers: {e}", info.name))?;
        if reference.len() != 1 || range.len() != 2 {
            return Err(format!("{}: reference and range malformed", info.name));
        }
        // Absent in a correction stored before the directions were fitted in parts.
        let parts = match get("parts") {
            Ok(text) => text
                .parse::<usize>()
                .ok()
                .filter(|&p| p == 1 || p == parts_of(variable))
                .ok_or_else(|| {
                    format!(
                        "{}: parts `{text}`, expected 1 or {}",
                        info.name,
                        parts_of(variable)
                    )
                })?,
            Err(_) => 1,
        };
        let slope_db = numbers("slope_db_per_unit")?;
        if slope_db.len() % parts != 0 {
            return Err(format!(
                "{}: {} slopes do not divide into {parts} parts",
                info.name,
                slope_db.len()
            ));
        }
        Ok(FittedSource {
            variable,
            reference: reference[0],
            range: (range[0], range[1]),
            slope_db,
            parts,
            flyovers,
        })
    }

    /// The bands the slopes are fitted on.
    pub fn bands(&self) -> usize {
        self.slope_db.len() / self.parts.max(1)
    }

    /// `ΔL_b = a_b (v − v_ref)` of band `b` in part `part` of the directions ([`part_of`])
    /// at `value`, dB (0 before the fit).
    pub fn level_change_db(&self, part: usize, band: usize, value: f64) -> f64 {
        let n = self.bands();
        if band >= n {
            return 0.0;
        }
        let part = part.min(self.parts.max(1) - 1);
        self.slope_db
            .get(part * n + band)
            .map_or(0.0, |a| a * (value - self.reference))
    }
}

impl Effect for FittedSource {
    fn path_tabulation(&self) -> PathTabulation {
        PathTabulation::NotOnPath
    }

    fn info(&self) -> EffectInfo {
        let list = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:e}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        EffectInfo {
            name: self.name(),
            version: 1,
            stages: vec![Stage::SourceCorrection],
            description: format!(
                "Empirical source correction: a straight line per band in the flight's {}{}, \
                 dL_b = a_b (v - v_ref), fitted on leave-one-flyover-out residuals at the \
                 emission ({} flyovers, v from {:.4} to {:.4}).",
                self.variable.name(),
                if self.parts == 2 {
                    " (one ahead of the rotor, one behind)"
                } else {
                    ""
                },
                self.flyovers,
                self.range.0,
                self.range.1
            ),
            reference: "hemiprint THEORY.md section 3.7 (fitted, not physics: replace it \
                        with the effect that explains it)"
                .into(),
            acts_through: vec![self.variable],
            parameters: vec![
                ("reference".into(), format!("{:e}", self.reference)),
                (
                    "range".into(),
                    format!("{:e} {:e}", self.range.0, self.range.1),
                ),
                ("flyovers".into(), self.flyovers.to_string()),
                ("parts".into(), self.parts.to_string()),
                ("slope_db_per_unit".into(), list(&self.slope_db)),
            ],
        }
    }

    fn prepare_source(
        &self,
        context: &KeyContext,
        bands: &BandGrid,
    ) -> Result<Option<Box<dyn PreparedSource>>, EffectError> {
        if !self.is_fitted() {
            return Ok(None);
        }
        if self.bands() != bands.len() {
            return Err(EffectError::Unsupported {
                effect: self.name(),
                reason: format!(
                    "fitted on {} bands, the flight has {}",
                    self.bands(),
                    bands.len()
                ),
            });
        }
        let flight = flight_value(self.variable, context);
        if !depends_on_instant(self.variable) && !flight.is_some_and(f64::is_finite) {
            return Err(EffectError::Unsupported {
                effect: self.name(),
                reason: format!("the flight's {} is {flight:?}", self.variable.name()),
            });
        }
        Ok(Some(Box::new(Prepared {
            fit: self.clone(),
            flight,
            name: name_of(self.variable).unwrap_or(PREFIX),
        })))
    }
}

/// A fitted correction prepared for one flight.
struct Prepared {
    fit: FittedSource,
    /// The flight-level value (`None` for an instant-level variable).
    flight: Option<f64>,
    name: &'static str,
}

impl PreparedSource for Prepared {
    fn name(&self) -> &'static str {
        self.name
    }

    fn depends_on_direction(&self) -> bool {
        depends_on_direction(self.fit.variable)
    }

    fn add_level_change_db(&self, instant: &KeyedInstant, d: &Directivity, band_db: &mut [f64]) {
        let attitude = EmissionAttitude {
            sideslip_deg: instant.trim.sideslip_deg,
            tilt_deg: instant.fuselage_tilt_deg(),
        };
        let Some(value) =
            emission_value(self.fit.variable, self.flight, attitude, d).filter(|v| v.is_finite())
        else {
            return;
        };
        let part = part_of(self.fit.variable, d);
        for (b, x) in band_db.iter_mut().enumerate() {
            *x += self.fit.level_change_db(part, b, value);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tilt_towards_the_nose_changes_sign_fore_and_aft() {
        let attitude = EmissionAttitude {
            sideslip_deg: 7.0,
            tilt_deg: 4.0,
        };
        let v = Variable::TiltVsSupportForeAft;
        let towards = |phi3_deg: f64| Directivity {
            theta3_deg: 90.0,
            phi3_deg,
        };
        let value = |phi3_deg| emission_value(v, None, attitude, &towards(phi3_deg)).unwrap();
        // Straight ahead in the rotor plane: the whole tilt; behind: minus it; abeam: 0.
        assert!((value(0.0) - 4.0).abs() < 1e-12);
        assert!((value(180.0) + 4.0).abs() < 1e-12);
        assert!(value(90.0).abs() < 1e-12);
        assert!(side_of(v, &towards(10.0)) && !side_of(v, &towards(170.0)));
        assert!(depends_on_direction(v) && depends_on_instant(v));
        assert_eq!(name_of(v), Some("fit:tilt-fore-aft"));
        // The sideslip variables keep their value and side.
        let s = Variable::SideslipToMicrophone;
        assert!((emission_value(s, None, attitude, &towards(90.0)).unwrap() - 7.0).abs() < 1e-12);
        assert!(side_of(s, &towards(90.0)) && !side_of(s, &towards(-90.0)));
        assert_eq!((parts_of(s), parts_of(v)), (2, 1));
        assert_eq!(
            [part_of(s, &towards(30.0)), part_of(s, &towards(150.0))],
            [0, 1]
        );
        assert_eq!(part_of(v, &towards(150.0)), 0);
    }

    #[test]
    fn a_fitted_correction_round_trips_through_its_stored_description() {
        let f = FittedSource {
            variable: Variable::Temperature,
            reference: 15.25,
            range: (3.5, 29.0),
            slope_db: vec![0.1, -0.05, 1.0 / 3.0],
            parts: 1,
            flyovers: 6,
        };
        let back = FittedSource::from_info(&f.info()).unwrap();
        assert_eq!(back, f);
        assert!((f.level_change_db(0, 0, 25.25) - 1.0).abs() < 1e-12);
        assert_eq!(
            FittedSource::unfitted(Variable::Mass).level_change_db(0, 0, 9.0),
            0.0
        );
        // The sideslip towards the microphone: slopes ahead, then behind.
        let s = FittedSource {
            variable: Variable::SideslipToMicrophone,
            reference: 0.0,
            range: (-5.0, 5.0),
            slope_db: vec![0.2, 0.1, -0.3, -0.4],
            parts: 2,
            flyovers: 16,
        };
        assert_eq!(FittedSource::from_info(&s.info()).unwrap(), s);
        assert_eq!(s.bands(), 2);
        assert!((s.level_change_db(0, 1, 2.0) - 0.2).abs() < 1e-12);
        assert!((s.level_change_db(1, 1, 2.0) + 0.8).abs() < 1e-12);
        assert_eq!(s.level_change_db(1, 2, 2.0), 0.0);
        // Stored before the parts (no `parts` parameter): one set of slopes for both.
        let mut old = s.info();
        old.parameters.retain(|(k, _)| k != "parts");
        old.parameters
            .iter_mut()
            .filter(|(k, _)| k == "slope_db_per_unit")
            .for_each(|(_, v)| *v = "2e-1 1e-1".into());
        let old = FittedSource::from_info(&old).unwrap();
        assert_eq!((old.parts, old.bands()), (1, 2));
        assert_eq!(
            old.level_change_db(1, 0, 1.0),
            old.level_change_db(0, 0, 1.0)
        );
        let mut bad = s.info();
        bad.parameters
            .iter_mut()
            .filter(|(k, _)| k == "parts")
            .for_each(|(_, v)| *v = "3".into());
        assert!(
            FittedSource::from_info(&bad)
                .unwrap_err()
                .contains("parts `3`")
        );
        assert_eq!(variable_of("fit:lapse-rate"), Some(Variable::LapseRate));
        assert_eq!(variable_of("fit:theta3"), None);
        for (v, _) in FITTABLE {
            assert_eq!(variable_of(&FittedSource::unfitted(v).name()), Some(v));
        }
    }
}
