//! A noise hemisphere on a regular grid of azimuth and polar angle (ECAC Doc 32 / NORAH2):
//! gap fill and the direction interpolation within one hemisphere.
//!
//! NORAH2 modelling guidance (EASA.2020.FC.06 SC01.D1.5d) §A.3.2, the hemisphere of ECAC
//! Doc 32 (1st ed.): one-third-octave band levels `L(f, φ, θ)` at the reference distance
//! (60 m) on a grid of azimuth `φ` (−90° port … +90° starboard, 0 straight down) and polar
//! angle `θ` (0° forward … 180° rearward), in the frame x forward, y starboard, z down
//! (Doc 32 Eq. 3); the unit direction of bin `(φ, θ)` is (Eq. 11 with `r_h = 1`)
//!
//! ```text
//!     x = cos θ,   y = sin θ sin φ,   z = sin θ cos φ.
//! ```
//!
//! - **Gap fill** (Eq. 14/15): every empty bin of a band takes the level of its angularly
//!   nearest filled bin of that band, `ρ = arccos(x · x_{m,n})`; equally near bins are
//!   energy-averaged. A band with no data at all stays missing (NaN).
//! - **Lookup** (Eq. 13): bilinear interpolation in energy over the four bins around
//!   `(φ, θ)` of the filled grid; a query beyond the grid is clamped onto its edge.
//!
//! ```
//! use hemiprint::interpolation::HemisphereGrid;
//! // Two azimuths, two polar angles, one band; one bin missing.
//! let grid = HemisphereGrid::new(vec![-10.0, 10.0], vec![80.0, 100.0],
//!                                vec![70.0, 70.0, 70.0, f32::NAN], 1).unwrap();
//! let mut out = [0.0];
//! grid.lookup_db(0.0, 90.0, &mut out);
//! assert!((out[0] - 70.0).abs() < 1e-9); // filled from its nearest bins, all 70 dB
//! ```

use thiserror::Error;

/// Two bins whose dot products with an empty bin differ by less than this are equally near
/// (the guidance's tie rule; the tolerance of the clean-room reference implementation).
const TIE_TOLERANCE: f64 = 1e-9;

/// Errors building a [`HemisphereGrid`].
#[derive(Debug, Clone, PartialEq, Error)]
pub enum HemisphereGridError {
    /// An angle axis is empty, not strictly increasing, not finite or outside its range.
    #[error("{axis} axis {values:?}: expected strictly increasing finite angles within {range}")]
    Axis {
        /// `azimuth` or `polar`.
        axis: &'static str,
        /// The axis.
        values: Vec<f64>,
        /// The admitted range.
        range: &'static str,
    },
    /// The level array does not hold one level per (azimuth, polar, band).
    #[error("{found} levels for {azimuths} azimuths x {polars} polar angles x {bands} bands")]
    Shape {
        /// Levels given.
        found: usize,
        /// Azimuth count.
        azimuths: usize,
        /// Polar-angle count.
        polars: usize,
        /// Band count.
        bands: usize,
    },
    /// A level is infinite (a missing bin is NaN).
    #[error(
        "azimuth {azimuth_deg} deg, polar {polar_deg} deg, band {band}: level {value} is infinite"
    )]
    Infinite {
        /// Azimuth of the bin, degrees.
        azimuth_deg: f64,
        /// Polar angle of the bin, degrees.
        polar_deg: f64,
        /// Band index.
        band: usize,
        /// The level.
        value: f32,
    },
}

/// One hemisphere on a regular `(φ, θ)` grid, with its gap-filled levels (module
/// documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct HemisphereGrid {
    azimuth_deg: Vec<f64>,
    polar_deg: Vec<f64>,
    bands: usize,
    /// As given, `(a * polars + p) * bands + b`; NaN = missing.
    levels_db: Vec<f32>,
    /// Gap-filled energies `10^{L/10}`, same layout; NaN only in a band without data.
    filled_energy: Vec<f64>,
}

/// Unit direction of bin `(φ, θ)` in degrees (Eq. 11 with `r_h = 1`): x forward, y
/// starboard, z down.
pub fn hemisphere_direction(azimuth_deg: f64, polar_deg: f64) -> [f64; 3] {
    let (sp, cp) = azimuth_deg.to_radians().sin_cos();
    let (st, ct) = polar_deg.to_radians().sin_cos();
    [ct, st * sp, st * cp]
}

/// The hemisphere angles `(φ, θ)` in degrees of a unit direction `(x forward, y starboard,
/// z down)`: `θ = arccos x`, `φ = atan2(y, z)` (the inverse of [`hemisphere_direction`] on
/// the lower hemisphere `z >= 0`; above it `|φ| > 90°`, which a lookup clamps).
pub fn hemisphere_angles(direction: [f64; 3]) -> (f64, f64) {
    let theta = direction[0].clamp(-1.0, 1.0).acos().to_degrees();
    let phi = direction[1].atan2(direction[2]).to_degrees();
    (phi, theta)
}

fn check_axis(
    axis: &'static str,
    values: &[f64],
    lo: f64,
    hi: f64,
    range: &'static str,
) -> Result<(), HemisphereGridError> {
    let ok = !values.is_empty()
        && values
            .iter()
            .all(|v| v.is_finite() && (lo..=hi).contains(v))
        && values.windows(2).all(|w| w[0] < w[1]);
    if ok {
        Ok(())
    } else {
        Err(HemisphereGridError::Axis {
            axis,
            values: values.to_vec(),
            range,
        })
    }
}

impl HemisphereGrid {
    /// A hemisphere from its azimuth axis (degrees, within [−180, 180]), polar axis
    /// (degrees, within [0, 180]), and levels `(a * polars + p) * bands + b` (dB at the
    /// reference distance; NaN = missing bin); fills the gaps (Eq. 14/15).
    pub fn new(
        azimuth_deg: Vec<f64>,
        polar_deg: Vec<f64>,
        levels_db: Vec<f32>,
        bands: usize,
    ) -> Result<HemisphereGrid, HemisphereGridError> {
        HemisphereGrid::check(&azimuth_deg, &polar_deg, &levels_db, bands)?;
        let filled_energy = filled_energies(&azimuth_deg, &polar_deg, &levels_db, bands);
        Ok(HemisphereGrid {
            azimuth_deg,
            polar_deg,
            bands,
            levels_db,
            filled_energy,
        })
    }

    /// Checks what [`HemisphereGrid::new`] checks, without filling the gaps: the axes
    /// strictly increasing within range, one level per (azimuth, polar angle, band), none
    /// infinite.
    pub fn check(
        azimuth_deg: &[f64],
        polar_deg: &[f64],
        levels_db: &[f32],
        bands: usize,
    ) -> Result<(), HemisphereGridError> {
        check_axis("azimuth", azimuth_deg, -180.0, 180.0, "[-180, 180] deg")?;
        check_axis("polar", polar_deg, 0.0, 180.0, "[0, 180] deg")?;
        let (na, np) = (azimuth_deg.len(), polar_deg.len());
        if levels_db.len() != na * np * bands || bands == 0 {
            return Err(HemisphereGridError::Shape {
                found: levels_db.len(),
                azimuths: na,
                polars: np,
                bands,
            });
        }
        if let Some(i) = levels_db.iter().position(|l| l.is_infinite()) {
            let bin = i / bands;
            return Err(HemisphereGridError::Infinite {
                azimuth_deg: azimuth_deg[bin / np],
                polar_deg: polar_deg[bin % np],
                band: i % bands,
                value: levels_db[i],
            });
        }
        Ok(())
    }

    /// The azimuth axis, degrees.
    pub fn azimuth_deg(&self) -> &[f64] {
        &self.azimuth_deg
    }

    /// The polar axis, degrees.
    pub fn polar_deg(&self) -> &[f64] {
        &self.polar_deg
    }

    /// Number of bands.
    pub fn bands(&self) -> usize {
        self.bands
    }

    /// The levels as given, `(a * polars + p) * bands + b`, dB (NaN = missing).
    pub fn levels_db(&self) -> &[f32] {
        &self.levels_db
    }

    /// Whether bin `(a, p)` holds data in at least one band.
    pub fn is_measured(&self, a: usize, p: usize) -> bool {
        let at = (a * self.polar_deg.len() + p) * self.bands;
        self.levels_db[at..at + self.bands]
            .iter()
            .any(|l| l.is_finite())
    }

    /// Whether direction `(φ, θ)` lies within the grid's measured coverage: every bin the
    /// lookup gives a positive weight holds data in some band (on a node, that node).
    pub fn covers(&self, azimuth_deg: f64, polar_deg: f64) -> bool {
        self.corners(azimuth_deg, polar_deg)
            .iter()
            .all(|&(a, p, w)| w <= 0.0 || self.is_measured(a, p))
    }

    /// The four bins `(a, p)` around direction `(φ, θ)` (clamped onto the grid) and their
    /// bilinear weights.
    fn corners(&self, azimuth_deg: f64, polar_deg: f64) -> [(usize, usize, f64); 4] {
        let (a0, a1, wa) = cell(&self.azimuth_deg, azimuth_deg);
        let (p0, p1, wp) = cell(&self.polar_deg, polar_deg);
        [
            (a0, p0, (1.0 - wa) * (1.0 - wp)),
            (a1, p0, wa * (1.0 - wp)),
            (a0, p1, (1.0 - wa) * wp),
            (a1, p1, wa * wp),
        ]
    }

    /// The band energies `10^{L/10}` at direction `(φ, θ)` in degrees into `out` (one per
    /// band; NaN in a band without data anywhere): bilinear in energy over the four bins
    /// around it on the filled grid, clamped onto the grid's edge (Eq. 13). Returns whether
    /// the direction lies within the measured coverage ([`HemisphereGrid::covers`]).
    pub fn lookup_energy(&self, azimuth_deg: f64, polar_deg: f64, out: &mut [f64]) -> bool {
        let np = self.polar_deg.len();
        let n = self.bands;
        let corners = self.corners(azimuth_deg, polar_deg);
        out.iter_mut().take(n).for_each(|o| *o = 0.0);
        let mut covered = true;
        for &(a, p, w) in &corners {
            let at = (a * np + p) * n;
            for (o, e) in out.iter_mut().zip(&self.filled_energy[at..at + n]) {
                *o += w * e;
            }
            covered &= w <= 0.0 || self.is_measured(a, p);
        }
        covered
    }

    /// As [`HemisphereGrid::lookup_energy`], in dB.
    pub fn lookup_db(&self, azimuth_deg: f64, polar_deg: f64, out: &mut [f64]) -> bool {
        let covered = self.lookup_energy(azimuth_deg, polar_deg, out);
        for o in out.iter_mut() {
            *o = 10.0 * o.log10();
        }
        covered
    }
}

/// The cell of `x` on axis `nodes`: lower and upper node and the fractional weight of the
/// upper one, `x` clamped onto the axis (a single node: weight 0 on itself).
fn cell(nodes: &[f64], x: f64) -> (usize, usize, f64) {
    let n = nodes.len();
    if n == 1 {
        return (0, 0, 0.0);
    }
    let x = if x.is_nan() {
        nodes[0]
    } else {
        x.clamp(nodes[0], nodes[n - 1])
    };
    let upper = nodes.partition_point(|&v| v < x).clamp(1, n - 1);
    let lower = upper - 1;
    let w = (x - nodes[lower]) / (nodes[upper] - nodes[lower]);
    (lower, upper, w.clamp(0.0, 1.0))
}

/// An empty bin and its equally nearest filled bins.
type NearestBins = (usize, Vec<usize>);

/// The gap-filled energies of a grid (Eq. 14/15), layout `(a * polars + p) * bands + b`.
/// The nearest filled bins of an empty one depend only on which bins of the band hold data,
/// so they are found once per distinct pattern of filled bins (most bands of a measured
/// hemisphere share one).
fn filled_energies(azimuth: &[f64], polar: &[f64], levels: &[f32], bands: usize) -> Vec<f64> {
    let bins: Vec<[f64; 3]> = azimuth
        .iter()
        .flat_map(|&a| polar.iter().map(move |&p| hemisphere_direction(a, p)))
        .collect();
    let mut energy: Vec<f64> = levels
        .iter()
        .map(|&l| {
            if l.is_finite() {
                10f64.powf(f64::from(l) / 10.0)
            } else {
                f64::NAN
            }
        })
        .collect();
    let dot = |i: usize, j: usize| {
        (bins[i][0] * bins[j][0] + bins[i][1] * bins[j][1] + bins[i][2] * bins[j][2])
            .clamp(-1.0, 1.0)
    };
    // Per distinct pattern: for each empty bin, its equally nearest filled bins.
    let mut patterns: Vec<(Vec<bool>, Vec<NearestBins>)> = Vec::new();
    for b in 0..bands {
        let filled: Vec<bool> = (0..bins.len())
            .map(|i| levels[i * bands + b].is_finite())
            .collect();
        let count = filled.iter().filter(|&&f| f).count();
        if count == 0 || count == bins.len() {
            continue;
        }
        let k = match patterns.iter().position(|(p, _)| *p == filled) {
            Some(k) => k,
            None => {
                let sources: Vec<usize> = (0..bins.len()).filter(|&j| filled[j]).collect();
                let nearest = (0..bins.len())
                    .filter(|&i| !filled[i])
                    .map(|i| {
                        let best = sources
                            .iter()
                            .map(|&j| dot(i, j))
                            .fold(f64::NEG_INFINITY, f64::max);
                        let ties = sources
                            .iter()
                            .copied()
                            .filter(|&j| dot(i, j) >= best - TIE_TOLERANCE)
                            .collect();
                        (i, ties)
                    })
                    .collect();
                patterns.push((filled, nearest));
                patterns.len() - 1
            }
        };
        for (i, ties) in &patterns[k].1 {
            let sum: f64 = ties.iter().map(|&j| energy[j * bands + b]).sum();
            energy[i * bands + b] = sum / ties.len() as f64;
        }
    }
    energy
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions_and_angles_are_inverse_on_the_lower_hemisphere() {
        for &(phi, theta) in &[(0.0, 90.0), (-90.0, 30.0), (45.0, 120.0), (80.0, 10.0)] {
            let (p, t) = hemisphere_angles(hemisphere_direction(phi, theta));
            assert!((p - phi).abs() < 1e-9 && (t - theta).abs() < 1e-9);
        }
        // Straight down is (0, 90); forward is theta 0.
        let d = hemisphere_direction(0.0, 90.0);
        assert!(d[0].abs() < 1e-15 && d[1].abs() < 1e-15 && (d[2] - 1.0).abs() < 1e-15);
    }

    #[test]
    fn bilinear_in_energy_and_clamped_at_the_edge() {
        let grid = HemisphereGrid::new(
            vec![0.0, 10.0],
            vec![90.0, 100.0],
            vec![60.0, 70.0, 60.0, 70.0],
            1,
        )
        .unwrap();
        let mut e = [0.0];
        grid.lookup_energy(5.0, 95.0, &mut e);
        assert!((e[0] - 0.5 * (1e6 + 1e7)).abs() < 1e-6);
        let mut l = [0.0];
        grid.lookup_db(50.0, 200.0, &mut l);
        assert!((l[0] - 70.0).abs() < 1e-9, "{}", l[0]);
    }

    #[test]
    fn gaps_take_the_nearest_bin_and_ties_average_energy() {
        // Polar 60, 90, 120 at azimuth 0; the middle bin missing: its two neighbours are
        // equally near, so it takes their energy mean.
        let grid = HemisphereGrid::new(
            vec![0.0],
            vec![60.0, 90.0, 120.0],
            vec![60.0, f32::NAN, 70.0],
            1,
        )
        .unwrap();
        let mut l = [0.0];
        grid.lookup_db(0.0, 90.0, &mut l);
        let expected = 10.0 * (0.5 * (1e6 + 1e7f64)).log10();
        assert!((l[0] - expected).abs() < 1e-9);
        assert!(!grid.covers(0.0, 90.0) && grid.covers(0.0, 60.0));
        // A band with no data stays missing.
        let empty = HemisphereGrid::new(vec![0.0], vec![90.0], vec![f32::NAN], 1).unwrap();
        empty.lookup_db(0.0, 90.0, &mut l);
        assert!(l[0].is_nan());
    }

    #[test]
    fn bad_grids_are_refused() {
        assert!(HemisphereGrid::new(vec![], vec![90.0], vec![], 1).is_err());
        assert!(HemisphereGrid::new(vec![10.0, 0.0], vec![90.0], vec![1.0, 1.0], 1).is_err());
        assert!(HemisphereGrid::new(vec![0.0], vec![190.0], vec![1.0], 1).is_err());
        assert!(HemisphereGrid::new(vec![0.0], vec![90.0], vec![1.0, 2.0], 1).is_err());
        assert!(matches!(
            HemisphereGrid::new(vec![0.0], vec![90.0], vec![f32::INFINITY], 1),
            Err(HemisphereGridError::Infinite { band: 0, .. })
        ));
    }
}
