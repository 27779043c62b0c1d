//! Measured frames against a predicted history: the Leq of a frame from a piecewise-linear
//! energy history, and the SEL of consecutive frames.

use crate::acoustics::levels::{db_from_energy, energy_from_db};

/// The sound exposure level of consecutive frames, `SEL = 10 lg(Σ 10^{L_i/10} Δt / T0)` dB,
/// `Δt = frame_s`, `T0 = 1 s` (ISO 1996-1:2016, 3.9: each frame's Leq held over its
/// duration). Non-finite frames carry no energy; `NaN` when none is finite.
pub fn sel_of_frames_db(la_db: &[f64], frame_s: f64) -> f64 {
    let e: f64 = la_db
        .iter()
        .filter(|l| l.is_finite())
        .map(|&l| energy_from_db(l))
        .sum();
    if e > 0.0 && frame_s > 0.0 {
        db_from_energy(e * frame_s)
    } else {
        f64::NAN
    }
}

/// The mean energy `(1/|W|) ∫_W e(t) dt` of a reception history over the frame
/// `W = [t0, t1) ∩ [times[0], times[n−1]]`, with `e` linear between the instants (the
/// interpolation of [`bracket`]): the prediction of a `levels.csv` row, which FORMAT.md
/// defines as the Leq over `[t − frame_s/2, t + frame_s/2)`. A frame reaching past the
/// first or last reception time is averaged over the part covered. `None` when the frame
/// centre is not bracketed, the times do not increase, or an energy it needs is not finite.
pub(crate) fn frame_leq_energy(
    times: &[f64],
    e: &dyn Fn(usize) -> f64,
    t0: f64,
    t1: f64,
) -> Option<f64> {
    let (i_mid, _) = bracket(times, 0.5 * (t0 + t1))?;
    if t1.partial_cmp(&t0) != Some(std::cmp::Ordering::Greater) {
        let (i, f) = bracket(times, t0)?;
        let (e0, e1) = (e(i), e(i + 1));
        return (e0.is_finite() && e1.is_finite()).then_some((1.0 - f) * e0 + f * e1);
    }
    let n = times.len();
    let (lo, hi) = (t0.max(times[0]), t1.min(times[n - 1]));
    // Segments [times[k], times[k+1]] overlapping [lo, hi], found from the centre outward.
    let mut first = i_mid;
    while first > 0 && times[first] > lo {
        first -= 1;
    }
    let mut last = i_mid;
    while last + 1 < n - 1 && times[last + 1] < hi {
        last += 1;
    }
    let (mut integral, mut covered) = (0.0, 0.0);
    for k in first..=last {
        let (a, b) = (times[k], times[k + 1]);
        if b.partial_cmp(&a) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        let (x0, x1) = (a.max(lo), b.min(hi));
        if x1 <= x0 {
            continue;
        }
        let (e0, e1) = (e(k), e(k + 1));
        if !(e0.is_finite() && e1.is_finite()) {
            return None;
        }
        let at = |x: f64| e0 + (e1 - e0) * (x - a) / (b - a);
        integral += 0.5 * (at(x0) + at(x1)) * (x1 - x0);
        covered += x1 - x0;
    }
    (covered > 0.0).then(|| integral / covered)
}

/// The instants `(i, fraction)` with `times[i] <= t <= times[i + 1]` and
/// `fraction = (t − times[i]) / (times[i + 1] − times[i])`; `None` outside or for times that
/// do not increase there.
pub(crate) fn bracket(times: &[f64], t: f64) -> Option<(usize, f64)> {
    if times.len() < 2 || !t.is_finite() {
        return None;
    }
    let k = times.partition_point(|&x| x <= t);
    let i = if k == 0 {
        return None;
    } else if k >= times.len() {
        if (times[times.len() - 1] - t).abs() < 1e-9 {
            times.len() - 2
        } else {
            return None;
        }
    } else {
        k - 1
    };
    let (a, b) = (times[i], times[i + 1]);
    if b.partial_cmp(&a) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    Some((i, ((t - a) / (b - a)).clamp(0.0, 1.0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sel_of_constant_frames() {
        // 10 frames of 0.5 s at 80 dB: SEL = 80 + 10 lg 5.
        let sel = sel_of_frames_db(&[80.0; 10], 0.5);
        assert!((sel - (80.0 + 10.0 * 5f64.log10())).abs() < 1e-9);
    }

    #[test]
    fn brackets() {
        let t = [0.0, 1.0, 2.0];
        assert_eq!(bracket(&t, 0.25), Some((0, 0.25)));
        assert_eq!(bracket(&t, 2.0), Some((1, 1.0)));
        assert_eq!(bracket(&t, -0.1), None);
        assert_eq!(bracket(&t, 2.1), None);
    }

    #[test]
    fn frame_leq_of_piecewise_linear_energy() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let e = [1.0, 3.0, 3.0, 7.0];
        let f = |k: usize| e[k];
        // Inside one segment: the energy at the centre (linear).
        assert!((frame_leq_energy(&t, &f, 0.25, 0.75).unwrap() - 2.0).abs() < 1e-12);
        // Across segments: (∫_0.5^1 + ∫_1^2.5) / 2 = (1.25 + 3 + 2.0) / 2... exactly:
        // [0.5,1]: mean 2.5 over 0.5 = 1.25; [1,2]: 3; [2,2.5]: mean 4 over 0.5 = 2.
        assert!((frame_leq_energy(&t, &f, 0.5, 2.5).unwrap() - 6.25 / 2.0).abs() < 1e-12);
        // Past the last reception time: averaged over the covered part [2.5, 3].
        assert!((frame_leq_energy(&t, &f, 2.5, 3.5).unwrap() - 6.0).abs() < 1e-12);
        // Centre outside: none; a peak between instants is averaged, never point-sampled.
        assert_eq!(frame_leq_energy(&t, &f, 3.2, 3.8), None);
        let nan = |k: usize| if k == 3 { f64::NAN } else { e[k] };
        assert_eq!(frame_leq_energy(&t, &nan, 1.5, 2.5), None);
    }
}
