//! The path kernel: how the predictor computes the terms of one emission path (ray, level
//! terms per band, Doppler factor), with two implementations chosen by one rule.
//!
//! - [`ExactPaths`]: [`Propagator::terms`] per path, through every effect of the list (any
//!   effect list; the form ingest back-propagated with).
//! - [`TabulatedPaths`]: [`FastTerms`], the effects' straight-ray tabulated forms with the
//!   mean absorption precomputed per (instant, receiver class) (THEORY.md section 8 §4).
//!
//! The choice is [`choose_path_kernel`]: the tabulated kernel whenever
//! [`crate::effects::EffectList::tabulated_terms`] says every effect of the list can be
//! carried by it, the exact kernel otherwise; the carpet takes its own per-instant tables by
//! the same rule, so footprints and leave-one-out use the same physics for the same list.

use super::FootprintError;
use super::predictor::Receiver;
use super::tabulated::{FastTerms, image_path_range};
use crate::acoustics::bands::BandGrid;
use crate::domain::atmosphere::{Atmosphere, Wind};
use crate::effects::{EffectList, PropagationSetup};
use crate::propagation::{PathGeometry, Propagator};
use nalgebra::Vector3;

/// The terms of one path that the receiver loop needs besides the level terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PathSample {
    /// Propagation time from emission to reception `T`, s.
    pub travel_time_s: f64,
    /// Unit launch direction at the source (ground frame).
    pub launch: Vector3<f64>,
    /// Doppler frequency factor `D = f_received / f_emitted`.
    pub doppler_factor: f64,
}

/// How the terms of a path from an emission instant to a receiver are computed.
pub(crate) trait PathKernel: Sync {
    /// What the kernel precomputes per receiver (its class in the kernel's tables).
    type ReceiverClass: Copy;

    /// The receiver's class, once per receiver.
    fn receiver_class(&self, receiver: &Receiver) -> Self::ReceiverClass;

    /// The path from instant `k` (hub `position_m`, velocity `velocity_m_s`, ground frame)
    /// to `receiver`: per-band level terms (dB, added to the 1 m emission) into `level_db`.
    fn path(
        &self,
        k: usize,
        position_m: &Vector3<f64>,
        velocity_m_s: &Vector3<f64>,
        receiver: &Receiver,
        class: Self::ReceiverClass,
        level_db: &mut [f64],
    ) -> PathSample;
}

/// [`Propagator::terms`] per path.
pub(crate) struct ExactPaths(pub Propagator);

impl PathKernel for ExactPaths {
    type ReceiverClass = ();

    fn receiver_class(&self, _receiver: &Receiver) {}

    fn path(
        &self,
        _k: usize,
        position_m: &Vector3<f64>,
        velocity_m_s: &Vector3<f64>,
        receiver: &Receiver,
        _class: (),
        level_db: &mut [f64],
    ) -> PathSample {
        let path = PathGeometry::new(
            *position_m,
            *velocity_m_s,
            Vector3::from(receiver.position_m),
            receiver.height_m,
            receiver.flow_resistivity_kpa_s_m2,
        );
        let terms = self.0.terms(&path);
        level_db.copy_from_slice(&terms.level_db);
        PathSample {
            travel_time_s: terms.ray.travel_time_s,
            launch: Vector3::from(terms.ray.launch_direction),
            doppler_factor: terms.doppler_factor,
        }
    }
}

/// [`FastTerms`] with the mean absorption per (instant, receiver class).
pub(crate) struct TabulatedPaths {
    terms: FastTerms,
    /// Receiver classes (σ, h_r, ground z).
    classes: Vec<(f64, f64, f64)>,
    /// `alpha[(instant * classes + class) * bands + band]`, dB/m.
    alpha: Vec<f64>,
    bands: usize,
}

impl PathKernel for TabulatedPaths {
    /// (Index of the receiver's absorption class, if among the precomputed ones; index of
    /// its ground class in the ground table.)
    type ReceiverClass = (Option<usize>, Option<usize>);

    fn receiver_class(&self, r: &Receiver) -> Self::ReceiverClass {
        let absorption = self.classes.iter().position(|c| {
            c.0 == r.flow_resistivity_kpa_s_m2
                && c.1 == r.height_m
                && c.2 == r.position_m[2] - r.height_m
        });
        let ground = self.terms.class_of(r.flow_resistivity_kpa_s_m2, r.height_m);
        (absorption, ground)
    }

    fn path(
        &self,
        k: usize,
        position_m: &Vector3<f64>,
        velocity_m_s: &Vector3<f64>,
        receiver: &Receiver,
        (absorption, ground): Self::ReceiverClass,
        level_db: &mut [f64],
    ) -> PathSample {
        let n = self.bands;
        let own_alpha;
        let alpha_k: &[f64] = match absorption {
            Some(c) => &self.alpha[(k * self.classes.len() + c) * n..][..n],
            None => {
                let mut a = vec![0.0; n];
                let ground_z = receiver.position_m[2] - receiver.height_m;
                self.terms.mean_absorption_db_per_m(
                    receiver.height_m,
                    position_m.z - ground_z,
                    &mut a,
                );
                own_alpha = a;
                &own_alpha
            }
        };
        let p = self.terms.path(
            [position_m.x, position_m.y, position_m.z],
            [velocity_m_s.x, velocity_m_s.y, velocity_m_s.z],
            receiver.position_m,
            receiver.height_m,
            ground,
            alpha_k,
            level_db,
        );
        PathSample {
            travel_time_s: p.travel_time_s,
            launch: Vector3::from(p.launch),
            doppler_factor: p.doppler_factor,
        }
    }
}

/// The kernel [`choose_path_kernel`] chose.
pub(crate) enum ChosenKernel {
    /// Any effect list.
    Exact(ExactPaths),
    /// Effect lists whose every effect has a tabulated form.
    Tabulated(TabulatedPaths),
}

/// Receiver classes (ground, height, ground elevation) with precomputed absorption; a
/// receiver beyond them computes its own.
const MAX_RECEIVER_CLASSES: usize = 64;

/// The path kernel of a prediction of the hub positions `positions_m` to `receivers`:
/// [`TabulatedPaths`] when the effect list allows it ([`FastTerms::new`] returns it only
/// then), [`ExactPaths`] otherwise. `tabulated_ground` tabulates the ground effect on
/// (image-path length, incidence) over the range the paths can take.
pub(crate) fn choose_path_kernel(
    effects: &EffectList,
    bands: &BandGrid,
    positions_m: &[Vector3<f64>],
    atmosphere: &Atmosphere,
    wind: &Wind,
    receivers: &[Receiver],
    tabulated_ground: bool,
) -> Result<ChosenKernel, FootprintError> {
    let mut classes: Vec<(f64, f64, f64)> = Vec::new();
    for r in receivers {
        let c = (
            r.flow_resistivity_kpa_s_m2,
            r.height_m,
            r.position_m[2] - r.height_m,
        );
        if !classes.contains(&c) && classes.len() < MAX_RECEIVER_CLASSES {
            classes.push(c);
        }
    }
    let mut ground_classes: Vec<(f64, f64)> = Vec::new();
    for r in receivers {
        let g = (r.flow_resistivity_kpa_s_m2, r.height_m);
        if !ground_classes.contains(&g) {
            ground_classes.push(g);
        }
    }
    let range = tabulated_ground.then(|| table_range(positions_m, receivers));
    match FastTerms::new(effects, bands, atmosphere, &ground_classes, range) {
        Some(terms) => {
            let n = bands.len();
            let mut alpha = vec![0.0; positions_m.len() * classes.len() * n];
            for (k, position) in positions_m.iter().enumerate() {
                for (c, class) in classes.iter().enumerate() {
                    let at = (k * classes.len() + c) * n;
                    terms.mean_absorption_db_per_m(
                        class.1,
                        position.z - class.2,
                        &mut alpha[at..at + n],
                    );
                }
            }
            Ok(ChosenKernel::Tabulated(TabulatedPaths {
                terms,
                classes,
                alpha,
                bands: n,
            }))
        }
        None => {
            let grounds: Vec<f64> = ground_classes.iter().map(|g| g.0).collect();
            let setup = PropagationSetup {
                bands,
                atmosphere,
                wind,
                flow_resistivities_kpa_s_m2: &grounds,
            };
            Ok(ChosenKernel::Exact(ExactPaths(effects.propagator(&setup)?)))
        }
    }
}

/// Image-path lengths and incidence cosines the paths of a prediction can take (bounds
/// from the receivers' bounding box), for the ground table.
fn table_range(positions_m: &[Vector3<f64>], receivers: &[Receiver]) -> ((f64, f64), f64) {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    let (mut g0, mut g1, mut h0, mut h1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for r in receivers {
        x0 = x0.min(r.position_m[0]);
        x1 = x1.max(r.position_m[0]);
        y0 = y0.min(r.position_m[1]);
        y1 = y1.max(r.position_m[1]);
        let g = r.position_m[2] - r.height_m;
        g0 = g0.min(g);
        g1 = g1.max(g);
        h0 = h0.min(r.height_m);
        h1 = h1.max(r.height_m);
    }
    image_path_range(
        positions_m.iter().copied(),
        (x0, x1),
        (y0, y1),
        (g0, g1),
        (h0, h1),
    )
}

/// The path terms of one flyover at a list of receivers, computed by the first prediction
/// that needs a receiver's and reused by every later prediction of the same flyover (same
/// emission instants, atmosphere, wind, receivers and effect list) from another database:
/// the path terms do not depend on the hemispheres, so the leave-one-out and in-sample
/// predictions of a flyover share them. Safe to share between threads (each receiver's
/// entry is filled once).
#[derive(Debug, Default)]
pub struct PathMemo {
    receivers: Vec<std::sync::OnceLock<ReceiverPaths>>,
}

/// One receiver's path terms at every emission instant.
#[derive(Debug)]
pub(crate) struct ReceiverPaths {
    /// Per instant.
    pub samples: Vec<PathSample>,
    /// Per instant, the level terms of every band (instant-major).
    pub level_db: Vec<f64>,
}

impl PathMemo {
    /// An empty memo for `receivers` receivers.
    pub fn new(receivers: usize) -> PathMemo {
        PathMemo {
            receivers: (0..receivers).map(|_| std::sync::OnceLock::new()).collect(),
        }
    }

    /// Receiver `i`'s entry (`None` beyond the receivers the memo was made for).
    pub(crate) fn receiver(&self, i: usize) -> Option<&std::sync::OnceLock<ReceiverPaths>> {
        self.receivers.get(i)
    }
}
