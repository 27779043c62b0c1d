//! Where a leave-one-out fold's database supports a prediction in key space: the nearest
//! stored key, the offset from it, the flyovers near it and the span of the keys an
//! interpolation drew on (the support variables of the diagnosis).

use crate::interpolation::key_index::KeyNormalisation;

/// Nearest-neighbour distance in normalised key space, brute force over a sorted axis.
pub(crate) struct KeySupport {
    normalisation: KeyNormalisation,
    /// Normalised keys sorted by the first coordinate.
    keys: Vec<[f64; 3]>,
    /// The flyover of each key of `keys`.
    flights: Vec<u32>,
}

/// Cells `(α_TPP deg, C_T, μ)` at whose centres [`Variable::MissDistance`] is evaluated:
/// a tenth of the default pooling cells (`1°, 2·10⁻⁴, 0.01`).
pub const MISS_DISTANCE_CELL: [f64; 3] = [0.1, 2e-5, 1e-3];

/// Radius of [`Variable::KeyDensity`], normalised key units (a tenth of the half-range
/// of each key over the database).
pub const KEY_DENSITY_RADIUS: f64 = 0.1;

impl KeySupport {
    /// The support of a database's hemisphere keys (with their flyovers) and their
    /// normalisation.
    pub(crate) fn new(
        keys: &[[f64; 3]],
        flights: &[u32],
        normalisation: KeyNormalisation,
    ) -> KeySupport {
        let mut keyed: Vec<([f64; 3], u32)> = keys
            .iter()
            .zip(flights.iter().chain(std::iter::repeat(&u32::MAX)))
            .map(|(&k, &f)| (normalisation.normalised_key(k), f))
            .collect();
        keyed.sort_by(|a, b| a.0[0].total_cmp(&b.0[0]).then(a.1.cmp(&b.1)));
        KeySupport {
            normalisation,
            keys: keyed.iter().map(|k| k.0).collect(),
            flights: keyed.iter().map(|k| k.1).collect(),
        }
    }

    /// The weighted rms distance, normalised units, of the keys an interpolation drew on
    /// from `key` ([`Variable::KeySpan`]); `NaN` without weight.
    pub(crate) fn span(&self, key: [f64; 3], drawn: &[([f64; 3], f64)]) -> f64 {
        let q = self.normalisation.normalised_key(key);
        let (mut sw, mut swd) = (0.0, 0.0);
        for &(k, w) in drawn {
            if w > 0.0 {
                let n = self.normalisation.normalised_key(k);
                sw += w;
                swd += w * (0..3).map(|d| (n[d] - q[d]).powi(2)).sum::<f64>();
            }
        }
        if sw > 0.0 {
            (swd / sw).sqrt()
        } else {
            f64::NAN
        }
    }

    /// Number of distinct flyovers with a key within `radius` (normalised units) of `key`.
    pub(crate) fn flyovers_within(&self, key: [f64; 3], radius: f64) -> f64 {
        let q = self.normalisation.normalised_key(key);
        if !q.iter().all(|x| x.is_finite()) {
            return f64::NAN;
        }
        let lo = self.keys.partition_point(|k| k[0] < q[0] - radius);
        let hi = self.keys.partition_point(|k| k[0] <= q[0] + radius);
        let mut seen: Vec<u32> = (lo..hi)
            .filter(|&i| {
                (0..3)
                    .map(|d| (self.keys[i][d] - q[d]).powi(2))
                    .sum::<f64>()
                    <= radius * radius
            })
            .map(|i| self.flights[i])
            .collect();
        seen.sort_unstable();
        seen.dedup();
        seen.len() as f64
    }

    /// Distance of `key` to the nearest stored key, normalised units.
    pub(crate) fn distance(&self, key: [f64; 3]) -> f64 {
        self.nearest(key).map_or(f64::NAN, |(d2, _)| d2.sqrt())
    }

    /// The squared distance to the nearest stored key and the offset `key − nearest`,
    /// normalised units (the first of equally near keys in sorted order).
    pub(crate) fn nearest(&self, key: [f64; 3]) -> Option<(f64, [f64; 3])> {
        let q = self.normalisation.normalised_key(key);
        if !q.iter().all(|x| x.is_finite()) || self.keys.is_empty() {
            return None;
        }
        let start = self.keys.partition_point(|k| k[0] < q[0]);
        let mut best = f64::INFINITY;
        let mut at = [f64::NAN; 3];
        let d2 = |k: &[f64; 3]| (0..3).map(|i| (k[i] - q[i]).powi(2)).sum::<f64>();
        for k in &self.keys[start..] {
            if (k[0] - q[0]).powi(2) > best {
                break;
            }
            if d2(k) < best {
                best = d2(k);
                at = *k;
            }
        }
        for k in self.keys[..start].iter().rev() {
            if (k[0] - q[0]).powi(2) > best {
                break;
            }
            if d2(k) < best {
                best = d2(k);
                at = *k;
            }
        }
        Some((best, [q[0] - at[0], q[1] - at[1], q[2] - at[2]]))
    }
}
