//! The track differentiators of `flight::smoothing` against analytic cases (THEORY.md
//! section 5 "Trajectory from a measured track"): the noise gain of the local quadratic
//! against its closed form `1/(Δt sqrt(Σ k²))`, the adaptive (ICI) window keeping the ±1 s
//! gain on pure noise, the Gasser et al. noise estimate, and a sin² acceleration pulse
//! (the generator's pitch-up, 1.5 s) whose derivative is known: the fixed ±1 s slope is the
//! pulse smoothed by the continuous-window kernel `K(s) = 3(h² − s²)/(4h³)` (the
//! least-squares slope is `∫ v(t+s) s ds / ∫ s² ds`, integrated by parts), and the adaptive
//! one follows the pulse.

use super::track::Gauss;
use hemiprint::flight::{
    AdaptiveWindow, adaptive_derivatives, noise_sigma, polynomial_derivatives, smoothed_derivatives,
};
use std::f64::consts::PI;

const DT: f64 = 0.1;

fn times(n: usize) -> Vec<f64> {
    (0..n).map(|i| DT * i as f64).collect()
}

fn sd(x: &[f64]) -> f64 {
    let m = x.iter().sum::<f64>() / x.len() as f64;
    (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
}

/// Interior samples (full windows of ±1 s).
fn interior(x: &[f64]) -> &[f64] {
    &x[10..x.len() - 10]
}

#[test]
fn quadratic_noise_gain_matches_the_closed_form() {
    let mut g = Gauss(0x1234_5678_9ABC_DEF1);
    let n = 20_000;
    let sigma = 0.1;
    let t = times(n);
    let y: Vec<f64> = (0..n).map(|_| sigma * g.normal()).collect();
    for (h, m) in [(1.0, 10.0), (0.3, 3.0)] {
        let closed = sigma / (DT * (m * (m + 1.0) * (2.0 * m + 1.0) / 3.0f64).sqrt());
        let d = smoothed_derivatives(&t, &y, h);
        let measured = sd(interior(&d));
        eprintln!("±{h} s: slope noise {measured:.4} vs {closed:.4} per s");
        assert!(
            (measured / closed - 1.0).abs() < 0.03,
            "{measured} vs {closed}"
        );
    }
    // The adaptive window keeps the ±1 s gain on noise: it shrinks only where the
    // estimates of the candidate windows disagree beyond ±3.5 σ̂ G.
    let fixed = sd(interior(&smoothed_derivatives(&t, &y, 1.0)));
    let adaptive = sd(interior(&adaptive_derivatives(
        &t,
        &y,
        &AdaptiveWindow::default(),
    )));
    eprintln!("adaptive on noise: {adaptive:.4} vs ±1 s {fixed:.4}");
    assert!(adaptive < 1.02 * fixed, "{adaptive} vs {fixed}");
}

#[test]
fn noise_estimate_recovers_the_noise_beside_a_smooth_signal_and_a_pulse() {
    let mut g = Gauss(0x0F0F_1234_4321_F0F0);
    let t = times(3000);
    for sigma in [0.01, 0.1] {
        let y: Vec<f64> = t
            .iter()
            .map(|&t| {
                let pulse = if (100.0..101.5).contains(&t) {
                    3.0 * (PI * (t - 100.0) / 1.5).sin().powi(2)
                } else {
                    0.0
                };
                40.0 + 2.0 * (2.0 * PI * t / 30.0).sin() + pulse + sigma * g.normal()
            })
            .collect();
        let estimate = noise_sigma(&t, &y);
        eprintln!("noise {sigma}: estimated {estimate:.5}");
        assert!(
            (estimate / sigma - 1.0).abs() < 0.05,
            "{estimate} vs {sigma}"
        );
    }
}

/// The generator's pitch-up acceleration `A sin²(π (t − t0)/T)` and its velocity.
fn pulse(t: f64, a_peak: f64, t0: f64, duration: f64) -> (f64, f64) {
    let s = ((t - t0) / duration).clamp(0.0, 1.0);
    let a = a_peak * (PI * s).sin().powi(2);
    // ∫ sin²(π s) dt = T (s/2 − sin(2π s)/(4π))
    let v = 50.0 + a_peak * duration * (s / 2.0 - (2.0 * PI * s).sin() / (4.0 * PI));
    (v, a)
}

#[test]
fn a_fast_pulse_is_flattened_by_the_fixed_window_as_its_kernel_says_and_followed_by_the_adaptive_one()
 {
    let (a_peak, t0, duration) = (0.3 * 9.80665, 10.0, 1.5);
    let t = times(200);
    let peak_index = ((t0 + 0.5 * duration) / DT).round() as usize;
    // Continuous-window prediction of the fixed ±1 s slope at the peak:
    // ∫ a(t_p + s) K(s) ds, Simpson on 2000 intervals.
    let h = 1.0;
    let kernel = |s: f64| 3.0 * (h * h - s * s) / (4.0 * h * h * h);
    let steps = 2000;
    let predicted: f64 = (0..=steps)
        .map(|k| {
            let s = -h + 2.0 * h * k as f64 / steps as f64;
            let w = if k == 0 || k == steps {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
            w * pulse(t[peak_index] + s, a_peak, t0, duration).1 * kernel(s)
        })
        .sum::<f64>()
        * (2.0 * h / steps as f64)
        / 3.0;
    let mut g = Gauss(0xDEAD_BEEF_0BAD_F00D);
    for sigma_v in [0.001, 0.02] {
        let v: Vec<f64> = t
            .iter()
            .map(|&t| pulse(t, a_peak, t0, duration).0 + sigma_v * g.normal())
            .collect();
        let truth: Vec<f64> = t
            .iter()
            .map(|&t| pulse(t, a_peak, t0, duration).1)
            .collect();
        let fixed = smoothed_derivatives(&t, &v, 1.0);
        let adaptive = adaptive_derivatives(&t, &v, &AdaptiveWindow::default());
        let quartic = polynomial_derivatives(&t, &v, 1.0, 4);
        let max_err = |d: &[f64]| {
            d.iter()
                .zip(&truth)
                .skip(20)
                .take(160)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0f64, f64::max)
        };
        eprintln!(
            "σ_v {sigma_v}: peak {a_peak:.3}, fixed ±1 s {:.3} (kernel {predicted:.3}), adaptive {:.3}, quartic ±1 s {:.3}; max error fixed {:.3}, adaptive {:.3}, quartic {:.3} m/s²",
            fixed[peak_index],
            adaptive[peak_index],
            quartic[peak_index],
            max_err(&fixed),
            max_err(&adaptive),
            max_err(&quartic),
        );
        // Discrete 21-sample window against the continuous kernel: within 3 % of A.
        assert!(
            (fixed[peak_index] - predicted).abs() < 0.03 * a_peak + 5.0 * sigma_v,
            "{} vs {predicted}",
            fixed[peak_index]
        );
        assert!(max_err(&fixed) > 0.45 * a_peak);
        // The adaptive error is the bias of the narrowest window (y‴ h²/10 = 0.035 A at
        // 0.2 s) plus what the noise lets ICI resolve: measured 0.048 A and 0.12 A.
        let bound = if sigma_v < 0.01 { 0.06 } else { 0.2 };
        assert!(
            max_err(&adaptive) < bound * a_peak,
            "{} vs {}",
            max_err(&adaptive),
            bound * a_peak
        );
    }
}
