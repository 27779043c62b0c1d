//! One path through an instant's tables: its geometry (distance, travel time, emission
//! grid cell) and its band energies.

use super::*;
use crate::footprint::emission::DirectionFill;

/// `acos x` in rad by Abramowitz & Stegun (1964) Eq. 4.4.46: `√(1 − x) Σ a_k x^k`
/// (degree 7, |error| ≤ 2e-8 rad on `0 ≤ x ≤ 1`), `π − acos(−x)` below 0; `x` clamped to
/// `[−1, 1]`. A few multiply-adds instead of the library call: the emission grid is
/// spaced 2°, so 2e-8 rad (1e-6°) moves a look-up by 6e-7 of a cell (unit test against
/// `f64::acos`).
#[inline]
pub(crate) fn acos_rad(x: f64) -> f64 {
    const A: [f64; 8] = [
        1.570_796_305_0,
        -0.214_598_801_6,
        0.088_978_987_4,
        -0.050_174_304_6,
        0.030_891_881_0,
        -0.017_088_125_6,
        0.006_670_090_1,
        -0.001_262_491_1,
    ];
    let x = x.clamp(-1.0, 1.0);
    let t = x.abs();
    let poly = A[0]
        + t * (A[1] + t * (A[2] + t * (A[3] + t * (A[4] + t * (A[5] + t * (A[6] + t * A[7]))))));
    let r = (1.0 - t).sqrt() * poly;
    if x < 0.0 { std::f64::consts::PI - r } else { r }
}

/// The geometry of one path: where it looks up the tables (the first stage of
/// [`path_sample`]).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct PathLookup {
    pub(super) travel_s: f32,
    /// Distance, m.
    pub(super) r: f64,
    /// Emission grid node of the cell's lower corner and the fractions in `u`, `v`.
    pub(super) base: usize,
    pub(super) fu: f32,
    pub(super) fv: f32,
}

/// One path through the tables; `bands` receives the unweighted band energies when given
/// (zeros without data; at least [`padded_bands`] long). `a_weighting` is padded to
/// [`padded_bands`] with zeros.
#[inline]
pub(super) fn path_sample(
    tables: &InstantTables,
    class: usize,
    observer: &[f64; 3],
    a_weighting: &[f32],
    bands: Option<&mut [f32]>,
) -> Slot {
    let lookup = path_lookup(tables, class, observer);
    path_energies(tables, class, &lookup, a_weighting, bands)
}

/// The first stage of a path: distance, travel time and emission grid cell (no table
/// look-up yet, so that the stages of neighbouring paths overlap).
#[inline]
pub(super) fn path_lookup(tables: &InstantTables, class: usize, observer: &[f64; 3]) -> PathLookup {
    let d = [
        observer[0] - tables.source[0],
        observer[1] - tables.source[1],
        observer[2] - tables.source[2],
    ];
    let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let dt = &tables.distance[class];
    let travel_s = (r * dt.inverse_speed_s_m) as f32;
    // Direction in the body frame and its directivity-plane point.
    let e = tables.ground_to_body * Vector3::new(d[0], d[1], d[2]);
    let (theta_deg, horizontal) = if r > 0.0 {
        (
            acos_rad(e.z / r).to_degrees(),
            (e.x * e.x + e.y * e.y).sqrt(),
        )
    } else {
        (0.0, 0.0)
    };
    let (pu, pv) = if horizontal <= 1e-15 * r {
        (theta_deg, 0.0)
    } else {
        let s = theta_deg / horizontal;
        (s * e.x, s * e.y)
    };
    let g = &tables.grid;
    let cell = |x: f64, count: usize| -> (usize, f32) {
        if x.is_nan() || x <= 0.0 {
            (0, 0.0)
        } else if x >= (count - 1) as f64 {
            (count - 2, 1.0)
        } else {
            let i = x as usize;
            (i, (x - i as f64) as f32)
        }
    };
    let (iu, fu) = cell((pu - g.u0) * g.inv_step, g.nu);
    let (iv, fv) = cell((pv - g.v0) * g.inv_step, g.nv);
    PathLookup {
        travel_s,
        r,
        base: iv * g.nu + iu,
        fu,
        fv,
    }
}

/// The second stage of a path: the table look-ups and the band sums.
#[inline]
pub(super) fn path_energies(
    tables: &InstantTables,
    class: usize,
    lookup: &PathLookup,
    a_weighting: &[f32],
    bands: Option<&mut [f32]>,
) -> Slot {
    let nb = a_weighting.len();
    let PathLookup {
        travel_s,
        r,
        base,
        fu,
        fv,
    } = *lookup;
    let g = &tables.grid;
    let dt = &tables.distance[class];
    let stride = g.stride;
    let node = |k: usize| &g.records[k * stride..(k + 1) * stride];
    let rec = [
        node(base),
        node(base + 1),
        node(base + g.nu),
        node(base + g.nu + 1),
    ];
    let mut w = [
        (1.0 - fu) * (1.0 - fv),
        fu * (1.0 - fv),
        (1.0 - fu) * fv,
        fu * fv,
    ];
    let nearest = rec[usize::from(fu >= 0.5) + 2 * usize::from(fv >= 0.5)];
    // The extrapolated share, bilinear over the nodes (it is continuous in the
    // direction); the distance of the nearest node.
    let e: f32 = w
        .iter()
        .zip(&rec)
        .map(|(wk, x)| wk * extrapolated_share(x[nb + 1]))
        .sum();
    let outside = f64::from(e) > DirectionFill::EXTRAPOLATED_SHARE;
    let coverage = coverage_word(outside, f64::from(nearest[nb]));
    let no_data = Slot {
        travel_s,
        la_energy: f32::NAN,
        oaspl_energy: f32::NAN,
        coverage,
    };
    if !dt.valid {
        return no_data;
    }
    // Nodes without data carry no weight (weights renormalised over the others).
    if !rec.iter().all(|x| x[nb + 1] > 0.0) {
        let mut sum = 0.0;
        for (wk, x) in w.iter_mut().zip(&rec) {
            if x[nb + 1] <= 0.0 {
                *wk = 0.0;
            }
            sum += *wk;
        }
        if sum <= 0.0 {
            return no_data;
        }
        w.iter_mut().for_each(|wk| *wk /= sum);
    }
    let (j, ft) = distance_node(r);
    let j = j.saturating_sub(dt.first) as usize;
    let (j, ft) = if j + 1 >= dt.nodes {
        (dt.nodes - 2, 1.0)
    } else {
        (j, ft)
    };
    // Whole groups of LANES bands as fixed-size arrays, so that the loop vectorises.
    let groups = nb / LANES;
    /// The `groups` whole groups of `x` (every slice here is at least that long).
    pub(super) fn lanes(x: &[f32], groups: usize) -> impl Iterator<Item = &[f32; LANES]> {
        x.chunks_exact(LANES)
            .take(groups)
            .map(|c| <&[f32; LANES]>::try_from(c).unwrap_or(&[0.0; LANES]))
    }
    let t0 = &dt.energy[j * nb..(j + 1) * nb];
    let t1 = &dt.energy[(j + 1) * nb..(j + 2) * nb];
    // Summed in LANES independent lanes that are added in a fixed order at the end.
    let mut la = [0.0f32; LANES];
    let mut oa = [0.0f32; LANES];
    let mut out = bands;
    let parts = lanes(rec[0], groups)
        .zip(lanes(rec[1], groups))
        .zip(lanes(rec[2], groups).zip(lanes(rec[3], groups)))
        .zip(lanes(t0, groups).zip(lanes(t1, groups)))
        .zip(lanes(a_weighting, groups));
    for (c, ((((g00, g10), (g01, g11)), (t0, t1)), aw)) in parts.enumerate() {
        let mut x = [0.0f32; LANES];
        for l in 0..LANES {
            let emission = w[0] * g00[l] + w[1] * g10[l] + w[2] * g01[l] + w[3] * g11[l];
            x[l] = emission * (t0[l] + ft * (t1[l] - t0[l]));
            la[l] += x[l] * aw[l];
            oa[l] += x[l];
        }
        if let Some(o) = out.as_deref_mut()
            && let Some(o) = o.get_mut(c * LANES..(c + 1) * LANES)
        {
            o.copy_from_slice(&x);
        }
    }
    let sum = |a: [f32; LANES]| {
        let h = [a[0] + a[4], a[1] + a[5], a[2] + a[6], a[3] + a[7]];
        (h[0] + h[1]) + (h[2] + h[3])
    };
    Slot {
        travel_s,
        la_energy: sum(la),
        oaspl_energy: sum(oa),
        coverage,
    }
}
