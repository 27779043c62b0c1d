//! Microphone layouts: the PAVE-like default array and explicit lists.
//!
//! The PAVE 2004 array (seed tool) counted 43 head-down ground microphones on grass and
//! concrete, laid out so that "the layout allows to collect the instantaneous noise
//! emission with a good directivity coverage when the helicopter is approximately above the
//! center of the microphone carpet". The default here is a centre microphone, three rings
//! (75, 150, 225 m) and a line along the nominal flight direction (x) out to ±600 m, with a
//! concrete strip along the runway axis and grass elsewhere; a few 1.2 m pole microphones
//! give interference patterns the ground model must explain.

use hemiprint::domain::{Ground, Microphone};
use serde::{Deserialize, Serialize};

/// How the microphones are laid out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "layout", rename_all = "kebab-case", deny_unknown_fields)]
pub enum LayoutSpec {
    /// The PAVE-like default; `count` microphones (12 to 60; the default array has 40).
    Pave {
        /// Number of microphones.
        #[serde(default = "default_count")]
        count: usize,
        /// Fraction of microphones on 1.2 m poles instead of head-down on the ground.
        #[serde(default = "default_pole_fraction")]
        pole_fraction: f64,
    },
    /// An explicit list.
    List {
        /// The microphones.
        microphones: Vec<MicrophoneSpec>,
    },
}

fn default_count() -> usize {
    40
}
fn default_pole_fraction() -> f64 {
    0.1
}

/// One explicit microphone.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MicrophoneSpec {
    /// Id.
    pub id: String,
    /// East, m.
    pub x_m: f64,
    /// North, m.
    pub y_m: f64,
    /// Membrane height, m.
    #[serde(default = "default_height")]
    pub height_m: f64,
    /// `grass`, `concrete` or a flow resistivity in kPa s m^-2.
    #[serde(default = "default_ground")]
    pub ground: String,
}

fn default_height() -> f64 {
    0.01
}
fn default_ground() -> String {
    "grass".into()
}

/// Why a layout is not usable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LayoutError {
    /// Count out of range.
    #[error("microphone count {0}: expected 3 to 200")]
    Count(usize),
    /// Bad ground text.
    #[error("microphone {id}: ground `{ground}` is not grass, concrete or a positive number")]
    Ground {
        /// Microphone.
        id: String,
        /// The text.
        ground: String,
    },
    /// Duplicate id.
    #[error("microphone id {0} appears twice")]
    Duplicate(String),
}

/// Parses a ground label of FORMAT.md.
pub fn parse_ground(text: &str) -> Option<Ground> {
    match text {
        "grass" => Some(Ground::Grass),
        "concrete" => Some(Ground::Concrete),
        other => other
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite() && *v > 0.0)
            .map(Ground::FlowResistivity),
    }
}

/// The microphones of a layout, deterministic.
pub fn microphones(spec: &LayoutSpec) -> Result<Vec<Microphone>, LayoutError> {
    let mics = match spec {
        LayoutSpec::Pave {
            count,
            pole_fraction,
        } => pave(*count, *pole_fraction)?,
        LayoutSpec::List { microphones } => microphones
            .iter()
            .map(|m| {
                Ok(Microphone {
                    id: m.id.clone(),
                    x_m: m.x_m,
                    y_m: m.y_m,
                    ground_z_m: 0.0,
                    height_m: m.height_m,
                    ground: parse_ground(&m.ground).ok_or_else(|| LayoutError::Ground {
                        id: m.id.clone(),
                        ground: m.ground.clone(),
                    })?,
                })
            })
            .collect::<Result<Vec<_>, _>>()?,
    };
    for (i, a) in mics.iter().enumerate() {
        if mics[i + 1..].iter().any(|b| b.id == a.id) {
            return Err(LayoutError::Duplicate(a.id.clone()));
        }
    }
    Ok(mics)
}

fn pave(count: usize, pole_fraction: f64) -> Result<Vec<Microphone>, LayoutError> {
    if !(3..=200).contains(&count) {
        return Err(LayoutError::Count(count));
    }
    // Candidate positions in order of importance: centre, inner ring, flight line,
    // middle ring, outer ring, far flight line.
    let mut positions: Vec<(f64, f64)> = vec![(0.0, 0.0)];
    let ring = |r: f64, n: usize, offset_deg: f64| -> Vec<(f64, f64)> {
        (0..n)
            .map(|k| {
                let a = (offset_deg + 360.0 * k as f64 / n as f64).to_radians();
                (r * a.cos(), r * a.sin())
            })
            .collect()
    };
    positions.extend(ring(75.0, 6, 30.0));
    positions.extend([(-150.0, 0.0), (150.0, 0.0)]);
    positions.extend(ring(150.0, 8, 22.5));
    positions.extend([(-300.0, 0.0), (300.0, 0.0), (0.0, -300.0), (0.0, 300.0)]);
    positions.extend(ring(225.0, 10, 0.0));
    positions.extend([(-450.0, 0.0), (450.0, 0.0), (-600.0, 0.0), (600.0, 0.0)]);
    positions.extend(ring(300.0, 12, 15.0));
    positions.extend(ring(400.0, 16, 11.25));
    positions.extend(ring(500.0, 20, 9.0));
    positions.extend(ring(650.0, 24, 7.5));
    positions.extend(ring(800.0, 28, 6.4));
    positions.extend(ring(1000.0, 40, 4.5));
    let poles = ((count as f64) * pole_fraction.clamp(0.0, 1.0)).round() as usize;
    let pole_every = count.checked_div(poles).unwrap_or(usize::MAX);
    Ok(positions
        .into_iter()
        .take(count)
        .enumerate()
        .map(|(i, (x, y))| {
            let on_runway = y.abs() < 40.0;
            let pole = poles > 0 && i % pole_every == pole_every - 1 && i / pole_every < poles;
            Microphone {
                id: format!("M{:02}", i + 1),
                x_m: (x * 10.0f64).round() / 10.0,
                y_m: (y * 10.0f64).round() / 10.0,
                ground_z_m: 0.0,
                height_m: if pole { 1.2 } else { 0.01 },
                ground: if on_runway {
                    Ground::Concrete
                } else {
                    Ground::Grass
                },
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pave_default_has_forty_on_grass_and_concrete() {
        let m = microphones(&LayoutSpec::Pave {
            count: 40,
            pole_fraction: 0.1,
        })
        .unwrap();
        assert_eq!(m.len(), 40);
        let concrete = m.iter().filter(|m| m.ground == Ground::Concrete).count();
        assert!((5..20).contains(&concrete), "{concrete}");
        assert_eq!(m.iter().filter(|m| m.height_m > 1.0).count(), 4);
        assert!(matches!(
            microphones(&LayoutSpec::Pave {
                count: 1,
                pole_fraction: 0.0
            }),
            Err(LayoutError::Count(1))
        ));
    }
}
