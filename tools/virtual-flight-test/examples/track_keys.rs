//! How well the quasi-steady keys of a measured track resolve a manoeuvre (THEORY.md
//! section 5 "Trajectory from a measured track"; docs/decisions.md): for every flyover of a
//! spec, the keys `(α_TPP, C_T)` that hemiprint derives from the written track (noisy
//! positions and attitudes, velocities rounded to 1 mm/s) are compared at every track sample
//! with the generator's truth keys (the trim of its exact 0.01 s kinematics), for several
//! track differentiators. The source is not called (`count_only`), so this takes seconds.
//!
//! `cargo run --release -p virtual-flight-test --example track_keys -- [SPEC.toml]`
//! (default `specs/hidden-transient-wake.toml`). Printed per differentiator: over the
//! manoeuvre windows (start − 0.5 s … end + 0.5 s) the rms and largest |Δα_TPP| (deg) and
//! the rms of ΔC_T/C_T (%), the peak α_TPP of the track keys against the truth's; over the
//! steady samples (flyovers without a manoeuvre, 2 s clear of the track ends) the rms
//! |Δα_TPP| and ΔC_T/C_T, which measure the noise. The example asserts that the default
//! differentiator resolves the manoeuvres (rms |Δα| below half that of the fixed ±1 s one)
//! without adding more than 0.05° rms of noise in steady flight.

use hemiprint::flight::{AdaptiveWindow, Differentiator, Trajectory, trim};
use virtual_flight_test::kinematics::{Manoeuvre, STEP_S};
use virtual_flight_test::simulate::{FlyoverTruth, flyover_truth};
use virtual_flight_test::spec::CampaignSpec;

/// Errors of one differentiator accumulated over a campaign.
#[derive(Default)]
struct Tally {
    manoeuvre_alpha_sq: f64,
    manoeuvre_alpha_max: f64,
    manoeuvre_ct_sq: f64,
    manoeuvre_n: usize,
    steady_alpha_sq: f64,
    steady_ct_sq: f64,
    steady_n: usize,
    peaks: Vec<(String, f64, f64)>,
}

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "tools/virtual-flight-test/specs/hidden-transient-wake.toml".into());
    let spec = CampaignSpec::read(std::path::Path::new(&path)).unwrap();
    let mut ctx = virtual_flight_test::context(&spec).unwrap();
    ctx.count_only = true;
    let mut campaign = virtual_flight_test::generate_with(&ctx, |_| {}).unwrap();
    // Optional extra white noise on the written velocities (m/s, per axis), for trackers
    // noisier than the generator's (which rounds exact velocities to 1 mm/s).
    let sigma_v: f64 = std::env::args()
        .nth(2)
        .map(|a| a.parse().unwrap())
        .unwrap_or(0.0);
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut uniform = move || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        ((state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    let mut normal = move || {
        let (u, v) = (uniform(), uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    };
    for f in &mut campaign.flights {
        for s in &mut f.track {
            for v in &mut s.velocity_m_s {
                *v += sigma_v * normal();
            }
        }
    }
    let plans = spec.plans();
    let fixed = |h: f64, degree: usize| Differentiator::Fixed {
        half_window_s: h,
        degree,
    };
    let adaptive = |threshold: f64| {
        Differentiator::Adaptive(AdaptiveWindow {
            threshold,
            ..AdaptiveWindow::default()
        })
    };
    let candidates: Vec<(String, Differentiator)> = vec![
        ("quadratic ±1.0 s (old default)".into(), fixed(1.0, 2)),
        ("quadratic ±0.5 s".into(), fixed(0.5, 2)),
        ("quadratic ±0.3 s".into(), fixed(0.3, 2)),
        ("quartic ±1.0 s".into(), fixed(1.0, 4)),
        ("quartic ±0.6 s".into(), fixed(0.6, 4)),
        ("adaptive ICI Γ=2".into(), adaptive(2.0)),
        ("adaptive ICI Γ=2.5".into(), adaptive(2.5)),
        ("adaptive ICI Γ=3".into(), adaptive(3.0)),
        (
            "adaptive ICI Γ=3.5 (default)".into(),
            Differentiator::default(),
        ),
        ("adaptive ICI Γ=4".into(), adaptive(4.0)),
        ("adaptive ICI Γ=5".into(), adaptive(5.0)),
        (
            "adaptive quartic Γ=2.5".into(),
            Differentiator::Adaptive(AdaptiveWindow {
                degree: 4,
                half_windows_s: vec![0.3, 0.45, 0.7, 1.0, 1.5],
                ..AdaptiveWindow::default()
            }),
        ),
    ];
    let mut tallies: Vec<Tally> = candidates.iter().map(|_| Tally::default()).collect();
    for (index, (plan, flight)) in plans.iter().zip(&campaign.flights).enumerate() {
        let FlyoverTruth {
            conditions: cond,
            trim_wind,
            path: hub,
            ..
        } = flyover_truth(&ctx, plan, index);
        let window = plan.path.manoeuvre.map(|m| match m {
            Manoeuvre::PitchUp {
                duration_s,
                start_s,
                ..
            }
            | Manoeuvre::Roll {
                duration_s,
                start_s,
                ..
            } => (
                hub.centre_s + start_s - 0.5,
                hub.centre_s + start_s + duration_s + 0.5,
            ),
        });
        let (t_first, t_last) = (
            flight.track[0].t_s,
            flight.track[flight.track.len() - 1].t_s,
        );
        let truth: Vec<(f64, f64)> = flight
            .track
            .iter()
            .map(|s| {
                let k = ((s.t_s / STEP_S).round() as usize).min(hub.states.len() - 1);
                let tr = trim(
                    &ctx.helicopter,
                    cond.mass_kg,
                    &cond.truth,
                    Some(&trim_wind),
                    &hub.states[k],
                );
                (tr.keys.alpha_tpp_deg, tr.keys.thrust_coefficient)
            })
            .collect();
        for ((_, d), tally) in candidates.iter().zip(tallies.iter_mut()) {
            let trajectory = Trajectory::from_track_with_differentiator(&flight.track, d).unwrap();
            let mut peak = (f64::NEG_INFINITY, f64::NEG_INFINITY);
            for (s, &(alpha_true, ct_true)) in flight.track.iter().zip(&truth) {
                let state = trajectory.state_at(s.t_s);
                let tr = trim(
                    &campaign.helicopter,
                    flight.mass_kg,
                    &flight.atmosphere,
                    Some(&flight.wind),
                    &state,
                );
                let da = tr.keys.alpha_tpp_deg - alpha_true;
                let dc = (tr.keys.thrust_coefficient - ct_true) / ct_true;
                match window {
                    Some((a, b)) if s.t_s >= a && s.t_s <= b => {
                        tally.manoeuvre_alpha_sq += da * da;
                        tally.manoeuvre_alpha_max = tally.manoeuvre_alpha_max.max(da.abs());
                        tally.manoeuvre_ct_sq += dc * dc;
                        tally.manoeuvre_n += 1;
                        peak.0 = peak.0.max(tr.keys.alpha_tpp_deg);
                        peak.1 = peak.1.max(alpha_true);
                    }
                    None if s.t_s > t_first + 2.0 && s.t_s < t_last - 2.0 => {
                        tally.steady_alpha_sq += da * da;
                        tally.steady_ct_sq += dc * dc;
                        tally.steady_n += 1;
                    }
                    _ => {}
                }
            }
            if window.is_some() {
                tally.peaks.push((plan.id.clone(), peak.0, peak.1));
            }
        }
    }
    let rms = |sq: f64, n: usize| (sq / n.max(1) as f64).sqrt();
    println!(
        "{path}: {} flyovers, extra velocity noise {sigma_v} m/s",
        plans.len()
    );
    println!(
        "{:<32} {:>10} {:>10} {:>10} | {:>10} {:>10}",
        "differentiator", "man. rms α", "max |Δα|", "rms ΔCT %", "steady α", "ΔCT %"
    );
    for ((name, _), t) in candidates.iter().zip(&tallies) {
        println!(
            "{name:<32} {:>10.3} {:>10.3} {:>10.2} | {:>10.4} {:>10.3}",
            rms(t.manoeuvre_alpha_sq, t.manoeuvre_n),
            t.manoeuvre_alpha_max,
            100.0 * rms(t.manoeuvre_ct_sq, t.manoeuvre_n),
            rms(t.steady_alpha_sq, t.steady_n),
            100.0 * rms(t.steady_ct_sq, t.steady_n),
        );
        let peaks: Vec<String> = t
            .peaks
            .iter()
            .map(|(id, m, tr)| format!("{id} {m:.1}/{tr:.1}"))
            .collect();
        println!("    peak α track/truth: {}", peaks.join(", "));
    }
    if std::env::var_os("TRACK_KEYS_NO_ASSERT").is_some() {
        return;
    }
    let old = &tallies[0];
    let new = &tallies[candidates
        .iter()
        .position(|(_, d)| *d == Differentiator::default())
        .unwrap()];
    let (old_m, new_m) = (
        rms(old.manoeuvre_alpha_sq, old.manoeuvre_n),
        rms(new.manoeuvre_alpha_sq, new.manoeuvre_n),
    );
    if old.manoeuvre_n > 0 {
        assert!(new_m < 0.5 * old_m, "manoeuvre rms Δα {new_m} vs {old_m}");
    }
    let new_s = rms(new.steady_alpha_sq, new.steady_n);
    assert!(new_s < 0.05, "steady rms Δα {new_s}");
}
