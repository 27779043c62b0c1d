//! The hot-loop form of the propagation terms for the footprint's receiver loop.
//!
//! [`crate::propagation::Propagator::terms`] is general (any effect list, a breakdown per
//! effect, allocations per call). For effect lists whose every effect declares a
//! straight-ray form ([`crate::effects::PathTabulation`]: spreading, absorption, ground,
//! Doppler, or not on the path at all, as `wind-trim` and `transient-wake`) [`FastTerms`]
//! computes the same terms without allocation:
//!
//! - spreading `−20 lg(r / 1 m)` and the straight ray at the speed of sound of the path's
//!   mean height, as [`crate::propagation::Propagator::straight_ray`];
//! - absorption `−ᾱ_b(z_r, z_s) r` from the same [`AbsorptionTable`], with the 24 mean
//!   coefficients computed once per (emission instant, receiver height) — they do not
//!   depend on the horizontal position;
//! - ground: either the exact [`GroundBandModel`] per path, or a [`GroundTable`]: the
//!   band-averaged ground effect of one (ground, receiver height) tabulated on
//!   `(ln R2, ln cos θ)` (image-path length and the cosine of its incidence from the ground
//!   normal), bilinear between nodes (accuracy measured in `tests/footprint/tabulated.rs`
//!   and stated in THEORY.md section 8 §4), optionally only over the band of nodes that
//!   the trajectory's height sums reach ([`GroundTable::banded`]);
//! - Doppler `D = 1/(1 − M_r)`, `M_r` clamped to ±0.95, as the `doppler` effect.
//!
//! The Doppler re-mapping of the emitted bands is [`crate::acoustics::doppler`]'s.

use crate::acoustics::bands::BandGrid;
use crate::acoustics::doppler::doppler_frequency_factor;
use crate::acoustics::ground::{GroundBandModel, GroundGeometry};
use crate::acoustics::spreading::spherical_spreading_db;
use crate::domain::atmosphere::Atmosphere;
use crate::effects::EffectList;
use crate::effects::atmospheric_absorption::AbsorptionTable;
use rayon::prelude::*;

/// Node spacing of [`GroundTable`] in `ln R2`.
pub const GROUND_TABLE_STEP_LN_R: f64 = 0.05;
/// Node spacing of [`GroundTable`] in `ln cos θ`.
pub const GROUND_TABLE_STEP_LN_COS: f64 = 0.025;

/// Receiver classes beyond this many keep the exact ground model (a table costs ~10^4
/// exact evaluations).
pub const MAX_GROUND_TABLES: usize = 8;

/// Band-averaged ground effect of one ground and one receiver height, tabulated (module
/// documentation).
#[derive(Debug, Clone)]
pub struct GroundTable {
    bands: usize,
    receiver_height_m: f64,
    ln_r0: f64,
    nr: usize,
    ln_c0: f64,
    nc: usize,
    /// `values[(ic * nr + ir) * bands + b]`, dB (only the nodes of `rows` are computed).
    values: Vec<f64>,
    /// Per `ln R2` node `ir`: the `ln cos θ` nodes `lo..=hi` that were computed.
    rows: Vec<(usize, usize)>,
}

impl GroundTable {
    /// Tabulates `model` for receiver height `receiver_height_m` over image-path lengths
    /// `r2_range_m` and incidence cosines down to `min_cos` (nodes every
    /// [`GROUND_TABLE_STEP_LN_R`] and [`GROUND_TABLE_STEP_LN_COS`]; built in parallel).
    pub fn new(
        model: &GroundBandModel,
        receiver_height_m: f64,
        r2_range_m: (f64, f64),
        min_cos: f64,
    ) -> GroundTable {
        GroundTable::banded(model, receiver_height_m, r2_range_m, min_cos, None)
    }

    /// As [`GroundTable::new`], computing only the nodes that paths with a height sum
    /// `h_s + h_r` within `height_sum_m = (lo, hi)` can reach (m): at image-path length
    /// `R2` their cosine lies in `[lo/R2, hi/R2]` (`cos θ = (h_s + h_r)/R2`), so per `ln R2`
    /// node only the `ln cos θ` nodes of that range (over the two cells that share the node,
    /// plus one node either side) are evaluated; a look-up outside them returns `false`
    /// (the caller's exact fallback). `None`: every node.
    pub fn banded(
        model: &GroundBandModel,
        receiver_height_m: f64,
        r2_range_m: (f64, f64),
        min_cos: f64,
        height_sum_m: Option<(f64, f64)>,
    ) -> GroundTable {
        let bands = model.len();
        let ln_r0 = r2_range_m.0.max(1e-3).ln() - GROUND_TABLE_STEP_LN_R;
        let ln_r1 = r2_range_m.1.max(r2_range_m.0.max(1e-3) * 1.01).ln() + GROUND_TABLE_STEP_LN_R;
        let nr = (((ln_r1 - ln_r0) / GROUND_TABLE_STEP_LN_R).ceil() as usize + 1).clamp(2, 2000);
        let ln_c0 = min_cos.clamp(1e-6, 0.5).ln() - GROUND_TABLE_STEP_LN_COS;
        let nc = ((-ln_c0 / GROUND_TABLE_STEP_LN_COS).ceil() as usize + 1).clamp(2, 2000);
        let h_r = receiver_height_m.max(0.0);
        let rows: Vec<(usize, usize)> = (0..nr)
            .map(|ir| match height_sum_m {
                Some((lo, hi)) if lo > 0.0 && hi >= lo => {
                    let ln_r = |k: f64| ln_r0 + k * GROUND_TABLE_STEP_LN_R;
                    let node = |ln_cos: f64| (ln_cos - ln_c0) / GROUND_TABLE_STEP_LN_COS;
                    let y_lo = node(lo.ln() - ln_r(ir as f64 + 1.0));
                    let y_hi = node((hi.ln() - ln_r(ir as f64 - 1.0)).min(0.0));
                    let first = (y_lo.floor() - 1.0).clamp(0.0, (nc - 1) as f64) as usize;
                    let last = (y_hi.ceil() + 1.0).clamp(0.0, (nc - 1) as f64) as usize;
                    (first, last.max(first))
                }
                _ => (0, nc - 1),
            })
            .collect();
        let mut values = vec![0.0; nr * nc * bands];
        values
            .par_chunks_mut(bands)
            .enumerate()
            .for_each(|(node, out)| {
                let (ic, ir) = (node / nr, node % nr);
                if ic < rows[ir].0 || ic > rows[ir].1 {
                    return;
                }
                let r2 = (ln_r0 + ir as f64 * GROUND_TABLE_STEP_LN_R).exp();
                let cos = (ln_c0 + ic as f64 * GROUND_TABLE_STEP_LN_COS)
                    .exp()
                    .min(1.0);
                let sum_h = r2 * cos;
                let geometry = GroundGeometry {
                    source_height_m: (sum_h - h_r).max(0.0),
                    receiver_height_m: h_r,
                    horizontal_distance_m: r2 * (1.0 - cos * cos).max(0.0).sqrt(),
                };
                model.spectrum_db(&geometry, out);
            });
        GroundTable {
            bands,
            receiver_height_m: h_r,
            ln_r0,
            nr,
            ln_c0,
            nc,
            values,
            rows,
        }
    }

    /// The receiver height the table was built for, m.
    pub fn receiver_height_m(&self) -> f64 {
        self.receiver_height_m
    }

    /// Ground effect per band (dB) of a source `source_height_m` above the ground at
    /// horizontal distance `horizontal_distance_m`, bilinear in the table, written to
    /// `out`; `false` (and `out` untouched) when the point lies outside the table.
    pub fn spectrum_db(
        &self,
        source_height_m: f64,
        horizontal_distance_m: f64,
        out: &mut [f64],
    ) -> bool {
        let sum_h = source_height_m.max(0.0) + self.receiver_height_m;
        let r2 = horizontal_distance_m.hypot(sum_h);
        if r2 <= 0.0 {
            return false;
        }
        let x = (r2.ln() - self.ln_r0) / GROUND_TABLE_STEP_LN_R;
        let y = ((sum_h / r2).ln() - self.ln_c0) / GROUND_TABLE_STEP_LN_COS;
        if !(x >= 0.0 && y >= 0.0) {
            return false;
        }
        let (ir, ic) = (x.floor() as usize, y.floor() as usize);
        let (ir, fx) = if ir + 1 >= self.nr {
            if ir + 1 > self.nr || x > (self.nr - 1) as f64 {
                return false;
            }
            (self.nr - 2, 1.0)
        } else {
            (ir, x - ir as f64)
        };
        let (ic, fy) = if ic + 1 >= self.nc {
            (self.nc - 2, 1.0)
        } else {
            (ic, y - ic as f64)
        };
        let (lo, hi) = (self.rows[ir], self.rows[ir + 1]);
        if ic < lo.0.max(hi.0) || ic + 1 > lo.1.min(hi.1) {
            return false;
        }
        let n = self.bands;
        let a = &self.values[(ic * self.nr + ir) * n..][..n];
        let b = &self.values[(ic * self.nr + ir + 1) * n..][..n];
        let c = &self.values[((ic + 1) * self.nr + ir) * n..][..n];
        let d = &self.values[((ic + 1) * self.nr + ir + 1) * n..][..n];
        let (w00, w10, w01, w11) = (
            (1.0 - fx) * (1.0 - fy),
            fx * (1.0 - fy),
            (1.0 - fx) * fy,
            fx * fy,
        );
        for k in 0..n.min(out.len()) {
            out[k] = w00 * a[k] + w10 * b[k] + w01 * c[k] + w11 * d[k];
        }
        true
    }
}

/// Ground of one receiver class: exact model or a table, and the model for fallbacks.
#[derive(Debug, Clone)]
struct GroundClass {
    flow_resistivity_kpa_s_m2: f64,
    receiver_height_m: f64,
    model: GroundBandModel,
    table: Option<GroundTable>,
}

/// The propagation terms of the seed effects in hot-loop form (module documentation).
pub struct FastTerms {
    bands: usize,
    atmosphere: Atmosphere,
    spreading: bool,
    absorption: Option<AbsorptionTable>,
    doppler: bool,
    grounds: Vec<GroundClass>,
}

/// The terms of one path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FastPath {
    /// Distance source → receiver, m.
    pub distance_m: f64,
    /// Travel time, s.
    pub travel_time_s: f64,
    /// Unit launch direction, G.
    pub launch: [f64; 3],
    /// Doppler factor.
    pub doppler_factor: f64,
}

impl std::fmt::Debug for FastTerms {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FastTerms")
            .field("bands", &self.bands)
            .field("spreading", &self.spreading)
            .field("absorption", &self.absorption.is_some())
            .field("doppler", &self.doppler)
            .field("grounds", &self.grounds.len())
            .finish()
    }
}

impl FastTerms {
    /// The fast form of `effects` for one atmosphere and the receiver classes `(flow
    /// resistivity, height)`; `None` when an effect of the list can only be
    /// evaluated exactly ([`crate::effects::PathTabulation::ExactOnly`]) or a ground model
    /// cannot be built. With `table_range = Some((r2
    /// range, min cos))` the ground is tabulated per class.
    pub fn new(
        effects: &EffectList,
        bands: &BandGrid,
        atmosphere: &Atmosphere,
        classes: &[(f64, f64)],
        table_range: Option<((f64, f64), f64)>,
    ) -> Option<FastTerms> {
        FastTerms::with_height_band(effects, bands, atmosphere, classes, table_range, None)
    }

    /// As [`FastTerms::new`], the ground tables built by [`GroundTable::banded`] for the
    /// height sums `h_s + h_r` in `height_sum_m` (m; `None`: every node). Paths outside
    /// the band take the exact ground model.
    pub fn with_height_band(
        effects: &EffectList,
        bands: &BandGrid,
        atmosphere: &Atmosphere,
        classes: &[(f64, f64)],
        table_range: Option<((f64, f64), f64)>,
        height_sum_m: Option<(f64, f64)>,
    ) -> Option<FastTerms> {
        let terms = effects.tabulated_terms()?;
        if terms.doppler
            && bands
                .bands()
                .windows(2)
                .any(|w| w[1].index != w[0].index + 1)
        {
            return None;
        }
        let c_ground = atmosphere.speed_of_sound_m_s();
        let mut grounds = Vec::new();
        if terms.ground {
            for (i, &(sigma, h)) in classes.iter().enumerate() {
                let model = GroundBandModel::new(bands.bands(), sigma, c_ground).ok()?;
                let table = table_range
                    .filter(|_| i < MAX_GROUND_TABLES)
                    .map(|(r2, cos)| GroundTable::banded(&model, h, r2, cos, height_sum_m));
                grounds.push(GroundClass {
                    flow_resistivity_kpa_s_m2: sigma,
                    receiver_height_m: h,
                    model,
                    table,
                });
            }
        }
        Some(FastTerms {
            bands: bands.len(),
            atmosphere: *atmosphere,
            spreading: terms.spreading,
            absorption: terms
                .absorption
                .then(|| AbsorptionTable::new(bands, atmosphere)),
            doppler: terms.doppler,
            grounds,
        })
    }

    /// Index of the receiver class `(σ, h)` given to [`FastTerms::new`].
    pub fn class_of(
        &self,
        flow_resistivity_kpa_s_m2: f64,
        receiver_height_m: f64,
    ) -> Option<usize> {
        self.grounds.iter().position(|g| {
            g.flow_resistivity_kpa_s_m2 == flow_resistivity_kpa_s_m2
                && g.receiver_height_m == receiver_height_m
        })
    }

    /// Mean absorption coefficients `ᾱ_b` (dB/m) between receiver height `z_r` and source
    /// height `z_s` above the receiver's ground, into `out` (zeros without absorption).
    pub fn mean_absorption_db_per_m(&self, z_r: f64, z_s: f64, out: &mut [f64]) {
        match &self.absorption {
            Some(t) => {
                for (b, o) in out.iter_mut().enumerate().take(self.bands) {
                    *o = t.mean_alpha(b, z_r, z_s);
                }
            }
            None => out.iter_mut().for_each(|o| *o = 0.0),
        }
    }

    /// The list holds `doppler`.
    pub(crate) fn has_doppler(&self) -> bool {
        self.doppler
    }

    /// Band-averaged ground effect (dB) of receiver class `class` for a source
    /// `source_height_m` above the receiver's ground at horizontal distance
    /// `horizontal_distance_m`: the class's table where it covers the point, the exact model
    /// otherwise, into `out`; `false` (and `out` untouched) without such a class. The term
    /// [`FastTerms::path`] adds.
    pub(crate) fn ground_db(
        &self,
        class: Option<usize>,
        source_height_m: f64,
        receiver_height_m: f64,
        horizontal_distance_m: f64,
        out: &mut [f64],
    ) -> bool {
        match class.and_then(|c| self.grounds.get(c)) {
            Some(gc) => {
                let tabulated = gc.table.as_ref().is_some_and(|t| {
                    t.spectrum_db(source_height_m.max(0.0), horizontal_distance_m, out)
                });
                if !tabulated {
                    let geometry = GroundGeometry {
                        source_height_m: source_height_m.max(0.0),
                        receiver_height_m: receiver_height_m.max(0.0),
                        horizontal_distance_m,
                    };
                    gc.model.spectrum_db(&geometry, out);
                }
                true
            }
            None => false,
        }
    }

    /// The per-band level terms (dB) of a straight path of length `r_m` from a source
    /// `source_height_m` above the receiver's ground to a membrane `receiver_height_m`
    /// above it, `horizontal_m` apart, receiver class `class`, mean absorption `alpha`
    /// (dB/m): spreading `−20 lg(r / 1 m)` − `ᾱ_b r` + the ground effect, into `level_db`
    /// (`ground` is scratch of the band count). `false` when the list has ground
    /// reflection and the receiver no class. The one form of the tabulated path terms: per
    /// path in [`FastTerms::path`], per distance node in the carpet's tables.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub(crate) fn level_terms_db(
        &self,
        r_m: f64,
        source_height_m: f64,
        receiver_height_m: f64,
        horizontal_m: f64,
        class: Option<usize>,
        alpha: &[f64],
        ground: &mut [f64],
        level_db: &mut [f64],
    ) -> bool {
        let spreading = if self.spreading {
            -spherical_spreading_db(r_m.max(1e-3))
        } else {
            0.0
        };
        for (b, l) in level_db.iter_mut().enumerate().take(self.bands) {
            *l = spreading - alpha[b] * r_m;
        }
        if self.grounds.is_empty() {
            return true;
        }
        if !self.ground_db(
            class,
            source_height_m,
            receiver_height_m,
            horizontal_m,
            ground,
        ) {
            return false;
        }
        for (l, x) in level_db.iter_mut().zip(ground.iter()) {
            *l += x;
        }
        true
    }

    /// The ray and per-band level terms of a path from `source` (velocity `velocity`) to
    /// `observer` (membrane `receiver_height_m` above its ground, receiver class `class`),
    /// with `alpha` the path's mean absorption coefficients; level terms into `level_db`.
    #[allow(clippy::too_many_arguments)]
    pub fn path(
        &self,
        source: [f64; 3],
        velocity: [f64; 3],
        observer: [f64; 3],
        receiver_height_m: f64,
        class: Option<usize>,
        alpha: &[f64],
        level_db: &mut [f64],
    ) -> FastPath {
        let d = [
            observer[0] - source[0],
            observer[1] - source[1],
            observer[2] - source[2],
        ];
        let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let e = if r > 0.0 {
            [d[0] / r, d[1] / r, d[2] / r]
        } else {
            [0.0; 3]
        };
        let ground_z = observer[2] - receiver_height_m;
        let source_height = source[2] - ground_z;
        let mean_height = 0.5 * (source_height + receiver_height_m);
        let c = self.atmosphere.speed_of_sound_m_s_at(mean_height.max(0.0));
        let mut g = [0.0f64; 64];
        let g = &mut g[..self.bands.min(64)];
        let horizontal = d[0].hypot(d[1]);
        // Band counts above 64 (no such grid exists) would need a heap scratch for the ground.
        let done = (self.grounds.is_empty() || self.bands <= 64)
            && self.level_terms_db(
                r,
                source_height,
                receiver_height_m,
                horizontal,
                class,
                alpha,
                g,
                level_db,
            );
        if !done {
            level_db.iter_mut().for_each(|l| *l = f64::NAN);
        }
        let doppler_factor = if self.doppler {
            let mach = (velocity[0] * e[0] + velocity[1] * e[1] + velocity[2] * e[2]) / c;
            doppler_frequency_factor(mach.clamp(-0.95, 0.95))
        } else {
            1.0
        };
        FastPath {
            distance_m: r,
            travel_time_s: r / c,
            launch: e,
            doppler_factor,
        }
    }
}

/// Image-path lengths `R2` (min, max) and the smallest incidence cosine `cos θ` the paths
/// from `sources` (hub positions, m) to receivers inside the box `x_m` × `y_m` can take,
/// with ground elevations in `ground_m` and receiver heights in `height_m` (all ranges
/// `(lo, hi)`): the range over which a ground table must be built (THEORY.md section 8 §4,
/// `R2 = √(d² + (h_s + h_r)²)`, `cos θ = (h_s + h_r)/R2`). Bounds, not exact extremes.
pub(crate) fn image_path_range(
    sources: impl Iterator<Item = nalgebra::Vector3<f64>>,
    x_m: (f64, f64),
    y_m: (f64, f64),
    ground_m: (f64, f64),
    height_m: (f64, f64),
) -> ((f64, f64), f64) {
    let (mut r_min, mut r_max, mut cos_min) = (f64::INFINITY, 0.0f64, 1.0f64);
    for p in sources {
        let dx = (p.x - x_m.0).abs().max((p.x - x_m.1).abs());
        let dy = (p.y - y_m.0).abs().max((p.y - y_m.1).abs());
        let d_max = dx.hypot(dy);
        let sum_lo = (p.z - ground_m.1).max(0.0) + height_m.0;
        let sum_hi = (p.z - ground_m.0).max(0.0) + height_m.1;
        let r_hi = d_max.hypot(sum_hi);
        r_min = r_min.min(sum_lo.max(1e-2));
        r_max = r_max.max(r_hi);
        cos_min = cos_min.min(sum_lo / r_hi.max(1e-9));
    }
    if !r_min.is_finite() {
        return ((1.0, 10.0), 0.1);
    }
    ((r_min, r_max.max(r_min * 1.1)), cos_min.max(1e-6))
}
