//! The shadow's radius of curvature: the effective-sound-speed gradient where the first
//! creeping mode lives (THEORY.md section 10 §5), against closed forms.

use hemiprint::acoustics::bands::BandGrid;
use hemiprint::domain::{Atmosphere, Wind};
use hemiprint::effects::wind_refraction::{
    AIRY_DERIVATIVE_FIRST_ZERO, SHADOW_CAP_DB, shadow_curvature_radius_m, shadow_mode_height_m,
};
use hemiprint::effects::{EffectList, PropagationSetup};
use hemiprint::propagation::{PathGeometry, Profile};
use nalgebra::Vector3;

/// The hidden wind-refraction campaign's wind: 12 m/s at 10 m, shear exponent 0.35, from
/// the west (blowing east).
fn campaign_wind() -> Wind {
    Wind {
        speed_m_s: 12.0,
        from_deg: 270.0,
        reference_height_m: 10.0,
        shear_exponent: 0.35,
    }
}

/// Isothermal air: the gradient is the wind's alone, so the radius has a closed form.
fn isothermal() -> Atmosphere {
    Atmosphere {
        temperature_lapse_k_per_m: 0.0,
        ..Atmosphere::default()
    }
}

fn wavenumber(f_hz: f64, c_m_s: f64) -> f64 {
    2.0 * std::f64::consts::PI * f_hz / c_m_s
}

/// For a linear profile the near-ground mean gradient is the gradient itself, so the
/// radius is `c(z_r)/|g|`, the same as from the mean gradient between receiver and source,
/// independent of the frequency (to rounding, 1e-9 relative).
#[test]
fn linear_profile_keeps_the_former_radius() {
    for g in [-0.1, -0.02, 0.05] {
        let profile = Profile::linear(340.0, g, 1000.0).unwrap();
        for z_r in [0.0, 1.2, 4.0, 30.0] {
            let former = (340.0 + g * z_r) / g.abs();
            for f in [50.0, 1000.0, 10_000.0] {
                let r = shadow_curvature_radius_m(&profile, z_r, f, 340.0);
                assert!(
                    (r / former - 1.0).abs() < 1e-9,
                    "g {g}, z_r {z_r}, f {f}: {r} vs {former}"
                );
            }
        }
    }
}

/// Upwind in a power-law wind `u = u₁₀ (z/10)^p`, isothermal: `ḡ(H) = u(H)/H`, so with
/// `H = ℓ = (R/(2k²))^{1/3}` and `R = c_eff(z_r)/ḡ(H)` the fixed point is
/// `H^{2+p} = c_eff(z_r) 10^p / (2 k² u₁₀)` (low frequency, `H > z_r`); at high frequency
/// `ℓ < z_r` and `R = c_eff(z_r) z_r / u(z_r)`. Tolerance 0.5 %: the profile is piecewise
/// linear between levels ×1.25 apart (1e-3 interpolation error).
#[test]
fn power_law_radius_matches_the_closed_form_and_falls_with_frequency() {
    let (atmosphere, wind) = (isothermal(), campaign_wind());
    let profile = Profile::effective(&atmosphere, &wind, -1.0, 10_000.0).unwrap();
    let c0 = atmosphere.speed_of_sound_m_s();
    let p = wind.shear_exponent;
    let u = |z: f64| wind.speed_m_s * (z / 10.0).powf(p);
    let z_r = 1.2;
    let c_r = c0 - u(z_r);
    // 50 Hz: the mode is above the microphone.
    let k = wavenumber(50.0, c0);
    let h = (c_r * 10f64.powf(p) / (2.0 * k * k * wind.speed_m_s)).powf(1.0 / (2.0 + p));
    let expected = c_r * h / u(h);
    let r50 = shadow_curvature_radius_m(&profile, z_r, 50.0, c0);
    println!("50 Hz: H = {h:.2} m, R = {expected:.1} m (code {r50:.1} m)");
    assert!(h > z_r && (r50 / expected - 1.0).abs() < 5e-3);
    assert!((shadow_mode_height_m(r50, 50.0, c0) / h - 1.0).abs() < 5e-3);
    // 1 kHz: the mode is below the microphone, the layer is [0, z_r].
    let expected = c_r * z_r / u(z_r);
    let r1k = shadow_curvature_radius_m(&profile, z_r, 1000.0, c0);
    println!("1 kHz: R = {expected:.1} m (code {r1k:.1} m)");
    assert!(shadow_mode_height_m(r1k, 1000.0, c0) < z_r);
    assert!((r1k / expected - 1.0).abs() < 5e-3);
    // The former rule's mean gradient between the microphone and a 150 m source is an
    // order of magnitude flatter.
    let former = c_r * (150.0 - z_r) / (u(150.0) - u(z_r));
    assert!(former > 10.0 * r50, "former {former:.0} m");
    // Shear steepest at the ground: the radius never grows with frequency.
    let mut previous = f64::INFINITY;
    for f in BandGrid::standard_50_to_10k().exact_mid_hz() {
        let r = shadow_curvature_radius_m(&profile, z_r, f, c0);
        assert!(r <= previous * (1.0 + 1e-12), "{f} Hz: {r} > {previous}");
        previous = r;
    }
}

/// Through the propagator, upwind of a 150 m source (a table height node) at 1.2 m: deep
/// enough in the shadow the attenuation grows linearly with range at the first mode's rate
/// `20 lg(e) (√3/2) |a1'| (k/(2R²))^{1/3}` with the closed-form near-ground radius above,
/// until the 20 dB cap.
#[test]
fn shadow_attenuation_grows_at_the_near_ground_rate() {
    let (atmosphere, wind) = (isothermal(), campaign_wind());
    let bands = BandGrid::standard_50_to_10k();
    let setup = PropagationSetup {
        bands: &bands,
        atmosphere: &atmosphere,
        wind: &wind,
        flow_resistivities_kpa_s_m2: &[200.0],
    };
    let refracted = EffectList::parse("wind-refraction")
        .unwrap()
        .propagator(&setup)
        .unwrap();
    let attenuation = |x: f64| {
        let path = PathGeometry::new(
            Vector3::new(0.0, 0.0, 150.0),
            Vector3::new(40.0, 0.0, -2.0),
            Vector3::new(-x, 0.0, 1.2),
            1.2,
            200.0,
        );
        let t = refracted.terms(&path);
        (
            t.ray.shadow,
            t.breakdown[0].1.iter().map(|a| -a).collect::<Vec<f64>>(),
        )
    };
    let boundary = (0..400)
        .map(|i| 200.0 + 2.0 * i as f64)
        .find(|&x| attenuation(x).0)
        .expect("a shadow upwind within 1 km");
    let c0 = atmosphere.speed_of_sound_m_s();
    let p = wind.shear_exponent;
    let u = |z: f64| wind.speed_m_s * (z / 10.0).powf(p);
    let c_r = c0 - u(1.2);
    let (x1, x2) = (boundary + 40.0, boundary + 70.0);
    let (a1, a2) = (attenuation(x1).1, attenuation(x2).1);
    for (b, f) in bands.exact_mid_hz().iter().enumerate().take(2) {
        let k = wavenumber(*f, c0);
        let h = (c_r * 10f64.powf(p) / (2.0 * k * k * wind.speed_m_s)).powf(1.0 / (2.0 + p));
        let radius = c_r * h / u(h);
        let rate = 20.0
            * std::f64::consts::LOG10_E
            * 0.5
            * 3f64.sqrt()
            * AIRY_DERIVATIVE_FIRST_ZERO
            * (k / (2.0 * radius * radius)).cbrt();
        let slope = (a2[b] - a1[b]) / (x2 - x1);
        println!(
            "{f:.1} Hz: boundary {boundary} m, {:.2} -> {:.2} dB, slope {slope:.4} vs {rate:.4} dB/m",
            a1[b], a2[b]
        );
        assert!(a2[b] < SHADOW_CAP_DB);
        assert!((slope / rate - 1.0).abs() < 0.02);
    }
}
