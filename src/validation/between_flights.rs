//! A change between flights at one class of microphones: the flyover × ground-type
//! interaction of the SEL residual as a variance component.
//!
//! The joint model of the diagnosis ranks variables by what they predict for a flyover held
//! out of its fit. A change that takes a new random value every flight at one class of
//! microphones (the ground's moisture, cover or frost under the grass microphones; a
//! recorder whose gain drifts between flights) follows no variable a campaign records, and
//! a held-out flyover's own value is not predicted by the other flyovers': no ranking by
//! out-of-fold prediction can find it. What it leaves is a contrast between the classes
//! that varies from flight to flight more than a contrast between arbitrary groups of the
//! same microphones does.
//!
//! The residual first loses what neighbouring microphones share: for flyover `f`,
//! `r_{f,m}` is the SEL residual at microphone `m` minus the mean of those at its three
//! nearest microphones on the ground ([`NEIGHBOURS`]). Database support errs by direction,
//! smoothly, so neighbours share it; without this step a layout whose classes lie apart
//! (concrete along the track, grass beside it) turns the flights' support errors into a
//! contrast between the classes (on the subtle specs of the virtual flight test: p = 0.035
//! for a BVI change through the manoeuvre's history; with six neighbours instead of three,
//! p = 0.04 on the clean spec). `r̄_f` is the mean of these departures over the flyover's
//! microphones and `m_{f,l}` the mean over the `n_{f,l}` of them in class `l`,
//! the class deviation is `d_{f,l} = m_{f,l} − r̄_f` and its mean over flights
//! `D_l = Σ_f n_{f,l} d_{f,l} / Σ_f n_{f,l}`. The statistic is the interaction mean square
//!
//! `S = Σ_{f,l} n_{f,l} (d_{f,l} − D_l)² / Σ_{f,l} n_{f,l}`
//!
//! (dB², the two-way layout's interaction term, Scheffé, *The Analysis of Variance*, 1959,
//! Sect. 4.1, with flights as one factor and the class as the other). A constant offset of a
//! class or of one microphone enters `D_l`, not `S`; a support error common to a flyover's
//! microphones enters `r̄_f`, not `S`. Its null distribution comes from permuting the class
//! labels over the microphones, the same permutation for every flight (Manly,
//! *Randomization, Bootstrap and Monte Carlo Methods in Biology*, 3rd ed., 2007, Ch. 7):
//! the flights' residuals keep their structure, only the grouping of the microphones is
//! arbitrary. `p = (1 + #{S_perm ≥ S}) / (1 + B)`.
//!
//! What is reported, for reading in dB: the standard deviation over flights of the
//! contrast `m_{f,a} − m_{f,b}` between the two most populated classes, against its median
//! over the permutations (the same contrast between random groups of those sizes), and the
//! excess `√(max(c² − c_0², 0))`. The test is significant when `p` is below the diagnosis's
//! level and the excess reaches its materiality floor.
//!
//! Stated limits: the classes are the ground labels of `microphones.csv`; the test sees a
//! change only where microphones of different classes are neighbours (a block of grass
//! microphones far from any other class departs from its own class only), and a support
//! error that changes faster than the microphone spacing still enters the contrast.

use super::attribution::SplitMix64;
use super::residuals::{Grain, ResidualTable};
use super::support_map::median;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Permutations of the class labels.
pub const PERMUTATIONS: usize = 999;

/// Seed of the permutations (deterministic).
const SEED: u64 = 0x6265_7477_6565_6e21;

/// Fewest flights with microphones of two classes for the test to run.
pub const MIN_FLIGHTS: usize = 4;

/// The flyover × ground-type interaction of the SEL residual (module documentation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BetweenFlights {
    /// The microphone attribute whose classes are compared (`ground-type`).
    pub attribute: String,
    /// The classes, most populated first, with their microphone counts.
    pub classes: Vec<(String, usize)>,
    /// Flights used (with microphones of at least two classes).
    pub flights: usize,
    /// `√S`, the interaction's rms, dB.
    pub interaction_rms_db: f64,
    /// Its median over the permutations, dB.
    pub random_split_rms_db: f64,
    /// Standard deviation over flights of the contrast between the two most populated
    /// classes, dB.
    pub contrast_sd_db: f64,
    /// The same for random groups of those sizes (median over the permutations), dB.
    pub random_contrast_sd_db: f64,
    /// `√(max(contrast² − random contrast², 0))`, dB.
    pub excess_db: f64,
    /// Permutation p-value of `S`.
    pub p_value: f64,
    /// Whether `p_value < alpha` and `excess_db` reaches the floor.
    pub significant: bool,
    /// Per flight with microphones of the first two classes, in flyover order: its id and
    /// its contrast less the contrast's mean over flights, dB.
    #[serde(default)]
    pub per_flight: Vec<(String, f64)>,
}

/// Per flight: `(microphone, residual)` of its SEL samples.
type Flights = Vec<Vec<(usize, f64)>>;

/// `(S, contrast sd between classes 0 and 1)` of `flights` with class `class[m]` for
/// microphone `m` (`classes` of them).
fn statistics(flights: &Flights, class: &[usize], classes: usize) -> (f64, f64) {
    let mut dev: Vec<Vec<(f64, f64)>> = Vec::with_capacity(flights.len());
    let (mut sum_n, mut mean_num) = (vec![0.0; classes], vec![0.0; classes]);
    for samples in flights {
        let mut n = vec![0.0; classes];
        let mut s = vec![0.0; classes];
        for &(m, r) in samples {
            n[class[m]] += 1.0;
            s[class[m]] += r;
        }
        if n.iter().filter(|&&x| x > 0.0).count() < 2 {
            continue;
        }
        let total: f64 = n.iter().sum();
        let mean = s.iter().sum::<f64>() / total;
        let d: Vec<(f64, f64)> = (0..classes)
            .map(|l| {
                if n[l] > 0.0 {
                    (n[l], s[l] / n[l] - mean)
                } else {
                    (0.0, 0.0)
                }
            })
            .collect();
        for l in 0..classes {
            sum_n[l] += d[l].0;
            mean_num[l] += d[l].0 * d[l].1;
        }
        dev.push(d);
    }
    let mean_dev: Vec<f64> = (0..classes)
        .map(|l| {
            if sum_n[l] > 0.0 {
                mean_num[l] / sum_n[l]
            } else {
                0.0
            }
        })
        .collect();
    let (mut ss, mut w) = (0.0, 0.0);
    for d in &dev {
        for (l, &(n, x)) in d.iter().enumerate() {
            ss += n * (x - mean_dev[l]).powi(2);
            w += n;
        }
    }
    let s = if w > 0.0 { ss / w } else { f64::NAN };
    let c: Vec<f64> = contrasts(flights, class)
        .into_iter()
        .map(|(_, c)| c)
        .collect();
    (s, standard_deviation(&c))
}

/// Microphones of the local reference ([`local_departures`]).
pub const NEIGHBOURS: usize = 3;

/// Each flight's residuals as departures from their local reference: `r_{f,m}` minus the
/// mean of `r_{f,j}` over the `k` microphones nearest to `m` on the ground (by their `x, y`;
/// those of them with a sample in the flight; a microphone with none is dropped). A support
/// error varies smoothly with the direction, so neighbouring microphones share it and it
/// leaves the departures; a change at one class of microphones stays where a microphone's
/// neighbours are of another class.
fn local_departures(flights: &Flights, table: &ResidualTable, k: usize) -> Flights {
    let mics = &table.microphones;
    let near: Vec<Vec<usize>> = (0..mics.len())
        .map(|i| {
            let mut by: Vec<(f64, usize)> = (0..mics.len())
                .filter(|&j| j != i)
                .map(|j| {
                    let (dx, dy) = (mics[j].x_m - mics[i].x_m, mics[j].y_m - mics[i].y_m);
                    (dx * dx + dy * dy, j)
                })
                .collect();
            by.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            by.into_iter().take(k).map(|(_, j)| j).collect()
        })
        .collect();
    flights
        .iter()
        .map(|samples| {
            let mut at = vec![f64::NAN; mics.len()];
            for &(m, r) in samples {
                at[m] = r;
            }
            samples
                .iter()
                .filter_map(|&(m, r)| {
                    let refs: Vec<f64> = near[m]
                        .iter()
                        .map(|&j| at[j])
                        .filter(|x| x.is_finite())
                        .collect();
                    (!refs.is_empty())
                        .then(|| (m, r - refs.iter().sum::<f64>() / refs.len() as f64))
                })
                .collect()
        })
        .collect()
}

/// Per flight (index) with microphones of classes 0 and 1: the contrast of their mean
/// departures.
fn contrasts(flights: &Flights, class: &[usize]) -> Vec<(usize, f64)> {
    flights
        .iter()
        .enumerate()
        .filter_map(|(f, samples)| {
            let (mut n, mut s) = ([0.0; 2], [0.0; 2]);
            for &(m, r) in samples {
                if class[m] < 2 {
                    n[class[m]] += 1.0;
                    s[class[m]] += r;
                }
            }
            (n[0] > 0.0 && n[1] > 0.0).then(|| (f, s[0] / n[0] - s[1] / n[1]))
        })
        .collect()
}

/// Sample standard deviation (NaN for fewer than two values).
fn standard_deviation(x: &[f64]) -> f64 {
    if x.len() < 2 {
        return f64::NAN;
    }
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
}

/// The test on `table`'s SEL residuals by the microphones' ground labels (module
/// documentation), significant at level `alpha` with the materiality floor
/// `floor_db`; `None` when fewer than two labels have two microphones each, or fewer than
/// [`MIN_FLIGHTS`] flights have microphones of two labels.
pub fn between_flights(table: &ResidualTable, alpha: f64, floor_db: f64) -> Option<BetweenFlights> {
    let mut flights: Flights = vec![Vec::new(); table.flyovers.len()];
    let mut used = vec![false; table.microphones.len()];
    for s in table.grain(Grain::Sel) {
        let e = s.error_db();
        let (f, m) = (s.flyover as usize, s.mic as usize);
        if e.is_finite() && f < flights.len() && m < used.len() {
            flights[f].push((m, e));
            used[m] = true;
        }
    }
    // Classes by label, most populated first (ties by label, for determinism).
    let mut count: BTreeMap<&str, usize> = BTreeMap::new();
    for (m, info) in table.microphones.iter().enumerate() {
        if used[m] {
            *count.entry(info.ground.as_str()).or_default() += 1;
        }
    }
    let mut classes: Vec<(String, usize)> = count
        .into_iter()
        .filter(|&(_, n)| n >= 2)
        .map(|(l, n)| (l.to_string(), n))
        .collect();
    classes.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
    if classes.len() < 2 {
        return None;
    }
    // Microphones of a label with fewer than two are left out, as are those without samples.
    let class_of = |m: usize| {
        classes
            .iter()
            .position(|(l, _)| *l == table.microphones[m].ground)
    };
    let members: Vec<usize> = (0..table.microphones.len())
        .filter(|&m| used[m] && class_of(m).is_some())
        .collect();
    let mut class = vec![0usize; table.microphones.len()];
    for &m in &members {
        class[m] = class_of(m).unwrap_or(0);
    }
    let mut flights = local_departures(&flights, table, NEIGHBOURS);
    for samples in &mut flights {
        samples.retain(|&(m, _)| class_of(m).is_some());
    }
    let k = classes.len();
    let flights_used = flights
        .iter()
        .filter(|s| {
            let mut seen = vec![false; k];
            s.iter().for_each(|&(m, _)| seen[class[m]] = true);
            seen.iter().filter(|&&x| x).count() >= 2
        })
        .count();
    if flights_used < MIN_FLIGHTS {
        return None;
    }
    let (s_obs, c_obs) = statistics(&flights, &class, k);
    let mut rng = SplitMix64(SEED);
    let mut labels: Vec<usize> = members.iter().map(|&m| class[m]).collect();
    let mut permuted = class.clone();
    let (mut s_null, mut c_null) = (Vec::with_capacity(PERMUTATIONS), Vec::new());
    let mut at_least = 0usize;
    for _ in 0..PERMUTATIONS {
        rng.shuffle(&mut labels);
        for (&m, &l) in members.iter().zip(&labels) {
            permuted[m] = l;
        }
        let (s, c) = statistics(&flights, &permuted, k);
        if s >= s_obs {
            at_least += 1;
        }
        s_null.push(s);
        if c.is_finite() {
            c_null.push(c);
        }
    }
    let p_value = (1 + at_least) as f64 / (1 + PERMUTATIONS) as f64;
    let observed = contrasts(&flights, &class);
    let mean = observed.iter().map(|c| c.1).sum::<f64>() / observed.len().max(1) as f64;
    let per_flight = observed
        .into_iter()
        .map(|(f, c)| (table.flyovers[f].id.clone(), c - mean))
        .collect();
    let random_contrast = median(c_null);
    let excess = (c_obs * c_obs - random_contrast * random_contrast)
        .max(0.0)
        .sqrt();
    Some(BetweenFlights {
        attribute: "ground-type".into(),
        classes,
        flights: flights_used,
        interaction_rms_db: s_obs.max(0.0).sqrt(),
        random_split_rms_db: median(s_null).max(0.0).sqrt(),
        contrast_sd_db: c_obs,
        random_contrast_sd_db: random_contrast,
        excess_db: excess,
        p_value,
        significant: p_value < alpha && excess >= floor_db,
        per_flight,
    })
}

/// The verdict's sentence for a significant test, else empty.
pub fn sentence(b: &BetweenFlights) -> String {
    if !b.significant {
        return String::new();
    }
    let names: Vec<String> = b
        .classes
        .iter()
        .map(|(l, n)| format!("{l} ({n})"))
        .collect();
    format!(
        " Between flights: the SEL error at the microphones on {} differs from that on {} \
         by a contrast that varies from flight to flight with {:.2} dB sd, against {:.2} dB \
         for random groups of the same microphones (p = {:.3}, {} flights; microphones by \
         ground: {}). Something at one class of microphones changes between flights that \
         no file records (the ground's moisture, cover or frost; a recorder's gain), which \
         no variable of the ranking can carry: compare the flights' ground notes, and read \
         the per-ground statistics.",
        b.classes[0].0,
        b.classes[1].0,
        b.contrast_sd_db,
        b.random_contrast_sd_db,
        b.p_value,
        b.flights,
        names.join(", ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_interaction_of_a_two_by_two_layout_is_its_analytic_value() {
        let class = [0, 0, 1, 1];
        let of = |r: [[f64; 4]; 2]| -> Flights {
            r.iter()
                .map(|f| f.iter().copied().enumerate().collect())
                .collect()
        };
        // The classes swap sign between the flights: d = ±1 about D = 0, so S = 1, and the
        // contrast is +2 then -2 (sample sd 2√2).
        let (s, c) = statistics(
            &of([[1.0, 1.0, -1.0, -1.0], [-1.0, -1.0, 1.0, 1.0]]),
            &class,
            2,
        );
        assert!(
            (s - 1.0).abs() < 1e-12 && (c - 8f64.sqrt()).abs() < 1e-12,
            "{s} {c}"
        );
        // A constant offset of one class and a common offset of each flight: no interaction.
        let (s, c) = statistics(&of([[1.0, 1.0, 0.0, 0.0], [4.0, 4.0, 3.0, 3.0]]), &class, 2);
        assert!(s.abs() < 1e-12 && c.abs() < 1e-12, "{s} {c}");
    }

    #[test]
    fn a_flight_with_one_class_only_does_not_count() {
        let flights: Flights = vec![vec![(0, 5.0), (1, -5.0)], vec![(0, 1.0), (2, -1.0)]];
        let (s, c) = statistics(&flights, &[0, 0, 1], 2);
        // Only the second flight has both classes: d = ±1 equal to its own mean D.
        assert!(s.abs() < 1e-12, "{s}");
        assert!(c.is_nan(), "one contrast has no spread: {c}");
    }
}
