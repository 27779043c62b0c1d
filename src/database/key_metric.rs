//! The key metric: the space in which the key index triangulates the emission keys.
//!
//! The seed tool (DLR paper, section on the selection of noise emission spheres) scales
//! each of `(α_TPP, C_T, μ)` onto [-1, 1] over the database's range and tetrahedralizes
//! them. Which neighbours a Delaunay tetrahedron joins, and so what barycentric weights
//! blend, depends on that scaling: where the emission changes fast along one direction of
//! key space (the blade-vortex interaction ridge of descents, which runs obliquely through
//! `(α_TPP, C_T, μ)`), a metric that stretches that direction makes the tetrahedra join
//! keys on the same side of the ridge. A [`KeyMetric`] is that choice:
//!
//! - a first coordinate ([`KeyCoordinate`]): `α_TPP` itself (the seed), or the angle of the
//!   mean wake below the tip-path plane, `ε_w = atan2(λ, μ)` with Glauert's inflow
//!   ([`crate::source::tpp_wake_angle_rad`]), a function of the three keys alone whose
//!   tangent is the mean tip-vortex miss distance per rotor radius of Beddoes' wake; the
//!   BVI ridge lies along `ε_w ≈ 0`, straight in `(ε_w, C_T, μ)`;
//! - a factor on each normalised coordinate, `x''_k = s_k x'_k` ([`KeyMetric::scale`]).
//!
//! The database stores the metric; `hemiprint ingest` chooses it by cross-validation over
//! the campaign's flyovers (`hemiprint::validation::choose_key_metric`) and stores the
//! table of candidates with it; `--key-metric` overrides it. THEORY.md section 8 §1
//! ("The key metric") states the rule and its measured effect.

use crate::interpolation::BlendDomain;
use serde::{Deserialize, Serialize};
use std::fmt;

/// The first coordinate of the key index's space.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum KeyCoordinate {
    /// The tip-path-plane angle of attack `α_TPP`, degrees (the seed's key).
    TppAngle,
    /// The mean wake angle below the tip-path plane `ε_w`, degrees
    /// ([`crate::source::tpp_wake_angle_rad`]).
    WakeAngle,
}

impl KeyCoordinate {
    /// The name used on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            KeyCoordinate::TppAngle => "alpha-tpp",
            KeyCoordinate::WakeAngle => "wake-angle",
        }
    }
}

/// The space of the key index (module documentation).
///
/// ```
/// use hemiprint::database::{KeyCoordinate, KeyMetric};
/// let m: KeyMetric = "wake-angle:2,0.5,1".parse().unwrap();
/// assert_eq!(m.coordinate, KeyCoordinate::WakeAngle);
/// assert_eq!(m.scale, [2.0, 0.5, 1.0]);
/// assert_eq!(m.to_string(), "wake-angle:2,0.5,1");
/// assert_eq!("seed".parse::<KeyMetric>().unwrap(), KeyMetric::SEED);
/// // Hover: the wake goes straight down, 90 degrees below the disk.
/// let c = m.coordinates([0.0, 0.006, 0.0]);
/// assert!((c[0] - 90.0).abs() < 1e-9 && c[1] == 0.006);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KeyMetric {
    /// The first coordinate.
    pub coordinate: KeyCoordinate,
    /// Factor `s_k` on each normalised coordinate (first coordinate, C_T, μ); finite and
    /// positive.
    pub scale: [f64; 3],
}

/// A `--key-metric` text that is not `seed` nor `COORDINATE:S1,S2,S3`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "key metric `{text}`: {why}; write `seed`, or `alpha-tpp:S1,S2,S3` or \
     `wake-angle:S1,S2,S3` with three positive factors (e.g. `wake-angle:2,0.5,1`)"
)]
pub struct KeyMetricParseError {
    /// The text given.
    pub text: String,
    /// What is wrong with it.
    pub why: String,
}

impl KeyMetric {
    /// The seed tool's space: `α_TPP`, every normalised coordinate unscaled.
    pub const SEED: KeyMetric = KeyMetric {
        coordinate: KeyCoordinate::TppAngle,
        scale: [1.0; 3],
    };

    /// The index coordinates of a raw key `(α_TPP deg, C_T, μ)`: (`α_TPP` or `ε_w` in
    /// degrees, C_T, μ), before the normalisation and the scale.
    pub fn coordinates(&self, key: [f64; 3]) -> [f64; 3] {
        match self.coordinate {
            KeyCoordinate::TppAngle => key,
            KeyCoordinate::WakeAngle => [
                crate::source::tpp_wake_angle_rad(key[1], key[2], key[0].to_radians()).to_degrees(),
                key[1],
                key[2],
            ],
        }
    }

    /// The first stage of the search the cross-validation at ingest runs: both
    /// coordinates with factors 1, 2, 4, 8 on the first, C_T and μ unscaled (the seed
    /// first).
    pub fn first_stage() -> Vec<KeyMetric> {
        let mut out = Vec::new();
        for coordinate in [KeyCoordinate::TppAngle, KeyCoordinate::WakeAngle] {
            for s0 in [1.0, 2.0, 4.0, 8.0] {
                out.push(KeyMetric {
                    coordinate,
                    scale: [s0, 1.0, 1.0],
                });
            }
        }
        out
    }

    /// The second stage, around the first stage's best `self`: its C_T factor times 0.25,
    /// 0.5 and 2 (μ stays unscaled: only the ratios of the factors matter to the
    /// triangulation).
    pub fn second_stage(&self) -> Vec<KeyMetric> {
        [0.25, 0.5, 2.0]
            .map(|f| KeyMetric {
                coordinate: self.coordinate,
                scale: [self.scale[0], self.scale[1] * f, self.scale[2]],
            })
            .to_vec()
    }
}

impl Default for KeyMetric {
    fn default() -> Self {
        KeyMetric::SEED
    }
}

impl fmt::Display for KeyMetric {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [a, b, c] = self.scale;
        write!(f, "{}:{a},{b},{c}", self.coordinate.name())
    }
}

impl std::str::FromStr for KeyMetric {
    type Err = KeyMetricParseError;

    fn from_str(text: &str) -> Result<KeyMetric, KeyMetricParseError> {
        let fail = |why: &str| KeyMetricParseError {
            text: text.to_string(),
            why: why.to_string(),
        };
        let t = text.trim();
        if t == "seed" {
            return Ok(KeyMetric::SEED);
        }
        let (name, factors) = t
            .split_once(':')
            .ok_or_else(|| fail("no `:` between the coordinate and the factors"))?;
        let coordinate = [KeyCoordinate::TppAngle, KeyCoordinate::WakeAngle]
            .into_iter()
            .find(|c| c.name() == name.trim())
            .ok_or_else(|| fail("unknown coordinate"))?;
        let values: Vec<f64> = factors
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| fail("a factor is not a number"))?;
        let scale: [f64; 3] = values.try_into().map_err(|_| fail("not three factors"))?;
        if scale.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(fail("a factor is not a finite positive number"));
        }
        Ok(KeyMetric { coordinate, scale })
    }
}

/// One candidate of the cross-validation that chose a database's metric.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KeyMetricScore {
    /// The candidate.
    pub metric: KeyMetric,
    /// RMS over (flyover, microphone) of the leave-one-flyover-out error of the emission
    /// SEL proxy, dB.
    pub sel_rms_db: f64,
    /// RMS of the same of the LAmax proxy, dB.
    pub lamax_rms_db: f64,
    /// Number of (flyover, microphone) pairs compared.
    pub pairs: usize,
}

/// How a database's predictions blend the emissions of an instant's conditions across
/// key space (the barycentric weights' average: in dB, in pressure amplitude, in energy,
/// or with an exponent that follows the BVI ridge, [`BlendDomain`]) and how it was chosen: by the same leave-one-flyover-out at
/// the emission as the key metric (`hemiprint::validation::choose_key_metric`), or given.
/// A Doc 32 database blends in energy whatever this says (its guidance, Eq. 8).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct ConditionBlendRecord {
    /// The domain of the blend across conditions.
    pub domain: BlendDomain,
    /// The candidates scored in a domain other than the key-metric table's (empty when
    /// the domain was given, not chosen).
    pub selection: Vec<ConditionBlendScore>,
}

/// One (metric, blend domain) candidate of the cross-validation; the scores as
/// [`KeyMetricScore`]'s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConditionBlendScore {
    /// The key metric.
    pub metric: KeyMetric,
    /// The blend domain across conditions.
    pub domain: BlendDomain,
    /// RMS of the emission SEL proxy's leave-one-flyover-out error, dB.
    pub sel_rms_db: f64,
    /// RMS of the LAmax proxy's, dB.
    pub lamax_rms_db: f64,
    /// Number of (flyover, microphone) pairs compared.
    pub pairs: usize,
}

/// The metric a database's key index uses and how it was chosen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct KeyMetricRecord {
    /// The metric.
    pub metric: KeyMetric,
    /// The cross-validation table it was chosen from, in candidate order (empty when the
    /// metric was given, not chosen).
    pub selection: Vec<KeyMetricScore>,
}
