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
/// `W = [t0, t1) ∩ [times[0], times[n−1]]`: the prediction of a `levels.csv` row, which
/// FORMAT.md defines as the Leq over `[t − frame_s/2, t + frame_s/2)`. Between two instants
/// `e` is the cubic Hermite interpolant whose slope at each instant is that of the parabola
/// through it and its two neighbours ([`hermite_slope`]; a secant at the history's ends and
/// next to a missing energy), integrated exactly: it reproduces a quadratic energy history,
/// where the linear interpolation of instants `h` apart lowers a peak's frame mean by
/// `e'' h²/12` (as much again as the frame's own averaging, `e'' T²/24` at `T = h`; the
/// hemispheres hold instantaneous levels, `database::ingest` step 2). A segment whose cubic
/// integral is not positive is integrated linearly. A frame reaching past the first or last
/// reception time is averaged over the part covered. `None` when the frame centre is not
/// bracketed, the times do not increase, or an energy it needs is not finite.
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
        let h = b - a;
        let secant = (e1 - e0) / h;
        let neighbour = |j: Option<usize>| {
            j.filter(|&j| j < n)
                .map(|j| (times[j], e(j)))
                .filter(|(_, v)| v.is_finite())
        };
        let m0 =
            hermite_slope(neighbour(k.checked_sub(1)), (a, e0), Some((b, e1))).unwrap_or(secant);
        let m1 = hermite_slope(Some((a, e0)), (b, e1), neighbour(Some(k + 2))).unwrap_or(secant);
        let (s0, s1) = ((x0 - a) / h, (x1 - a) / h);
        let cubic = h
            * (hermite_integral(s1, e0, e1, h * m0, h * m1)
                - hermite_integral(s0, e0, e1, h * m0, h * m1));
        let at = |x: f64| e0 + (e1 - e0) * (x - a) / h;
        let linear = 0.5 * (at(x0) + at(x1)) * (x1 - x0);
        integral += if cubic.is_finite() && cubic > 0.0 {
            cubic
        } else {
            linear
        };
        covered += x1 - x0;
    }
    (covered > 0.0).then(|| integral / covered)
}

/// The slope at `(t, e)` of the parabola through it and its neighbours `before` and
/// `after`, `(d₁ h₂ + d₂ h₁) / (h₁ + h₂)` with `d` the two secants and `h` the two steps (the
/// three-point derivative on an uneven grid, exact for a quadratic: Fornberg, Math. Comp.
/// 51, 1988, the first derivative on three nodes); `None` without both neighbours.
fn hermite_slope(
    before: Option<(f64, f64)>,
    (t, e): (f64, f64),
    after: Option<(f64, f64)>,
) -> Option<f64> {
    let ((ta, ea), (tb, eb)) = (before?, after?);
    let (h1, h2) = (t - ta, tb - t);
    if !(h1 > 0.0 && h2 > 0.0) {
        return None;
    }
    let (d1, d2) = ((e - ea) / h1, (eb - e) / h2);
    Some((d1 * h2 + d2 * h1) / (h1 + h2))
}

/// `∫_0^s p(σ) dσ` of the cubic Hermite polynomial on the unit interval with end values
/// `p0`, `p1` and end slopes (per unit interval) `m0`, `m1`: the integral of the basis
/// `h00 = 2s³ − 3s² + 1`, `h10 = s³ − 2s² + s`, `h01 = −2s³ + 3s²`, `h11 = s³ − s²`
/// (the cubic Hermite basis of piecewise cubic interpolation: C. de Boor, *A Practical
/// Guide to Splines*, Springer, 1978, chapter IV).
fn hermite_integral(s: f64, p0: f64, p1: f64, m0: f64, m1: f64) -> f64 {
    let (s2, s3, s4) = (s * s, s * s * s, s * s * s * s);
    p0 * (0.5 * s4 - s3 + s)
        + m0 * (0.25 * s4 - 2.0 * s3 / 3.0 + 0.5 * s2)
        + p1 * (-0.5 * s4 + s3)
        + m1 * (0.25 * s4 - s3 / 3.0)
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
    fn frame_leq_of_a_linear_and_a_quadratic_energy_history_is_exact() {
        // A linear history: the cubic reproduces it, so a frame mean is the line's mean.
        let t = [0.0, 1.0, 2.0, 3.0];
        let line = |k: usize| 1.0 + 2.0 * t[k];
        let mean_of_line = |a: f64, b: f64| 1.0 + (a + b);
        for (a, b) in [(0.25, 0.75), (0.5, 2.5), (1.2, 1.4)] {
            let got = frame_leq_energy(&t, &line, a, b).unwrap();
            assert!((got - mean_of_line(a, b)).abs() < 1e-12, "{a} {b}: {got}");
        }
        // A quadratic peak e = 10 − (t − 1.5)² on uneven instants: the interior segments
        // (whose both slopes come from parabolas) give the exact frame mean
        // 10 − ((b − 1.5)³ − (a − 1.5)³) / (3 (b − a)); a linear interpolation would not.
        let t = [0.0, 0.7, 1.5, 2.1, 3.0];
        let peak = |k: usize| 10.0 - (t[k] - 1.5f64).powi(2);
        let exact =
            |a: f64, b: f64| 10.0 - ((b - 1.5f64).powi(3) - (a - 1.5f64).powi(3)) / (3.0 * (b - a));
        for (a, b) in [(1.25, 1.75), (0.8, 2.0)] {
            let got = frame_leq_energy(&t, &peak, a, b).unwrap();
            assert!(
                (got - exact(a, b)).abs() < 1e-12,
                "{a} {b}: {got} vs {}",
                exact(a, b)
            );
        }
        // Past the last reception time: averaged over the covered part.
        let t = [0.0, 1.0, 2.0, 3.0];
        let flat = |_: usize| 4.0;
        assert!((frame_leq_energy(&t, &flat, 2.5, 3.5).unwrap() - 4.0).abs() < 1e-12);
        // Centre outside: none; a missing energy the frame needs: none.
        assert_eq!(frame_leq_energy(&t, &flat, 3.2, 3.8), None);
        let nan = |k: usize| if k == 3 { f64::NAN } else { 4.0 };
        assert_eq!(frame_leq_energy(&t, &nan, 1.5, 2.5), None);
        // A missing neighbour only turns the slope next to it into a secant.
        let nan0 = |k: usize| if k == 0 { f64::NAN } else { 4.0 };
        assert!((frame_leq_energy(&t, &nan0, 1.5, 2.5).unwrap() - 4.0).abs() < 1e-12);
    }
}
