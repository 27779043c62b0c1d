//! The ray tracer against closed forms.

use hemiprint::domain::{Atmosphere, Wind};
use hemiprint::propagation::{Endpoints, Profile, Search};

/// Travel time between `(0, z1)` and `(r, z2)` in the linear profile `c = |g| |z − z_c|`
/// (virtual origin `z_c = −c0/g`): the hyperbolic distance of the half-plane model,
/// `T = acosh(1 + (r² + (z1 − z2)²) / (2 (z1 − z_c)(z2 − z_c))) / |g|` (the metric
/// `ds/c` with `c ∝ height` is the Poincaré half-plane; its geodesics are the circles
/// centred on `z = z_c`, Pierce 1989 ch. 8).
fn circle_travel_time_s(c0: f64, g: f64, z1: f64, z2: f64, r: f64) -> f64 {
    let zc = -c0 / g;
    let arg = 1.0 + (r * r + (z1 - z2).powi(2)) / (2.0 * (z1 - zc) * (z2 - zc));
    arg.acosh() / g.abs()
}

/// Launch elevation at `(0, z1)` of the circle through `(0, z1)` and `(r, z2)` centred on
/// `z = z_c`: the centre's abscissa `x_c = (r² + (z2 − z_c)² − (z1 − z_c)²) / (2 r)`, the
/// tangent at the source is perpendicular to the radius and points towards the receiver.
fn circle_launch_angle_rad(c0: f64, g: f64, z1: f64, z2: f64, r: f64) -> f64 {
    let zc = -c0 / g;
    let xc = (r * r + (z2 - zc).powi(2) - (z1 - zc).powi(2)) / (2.0 * r);
    (g.signum() * xc).atan2((z1 - zc).abs())
}

fn found(ends: &Endpoints, r: f64) -> hemiprint::propagation::Eigenray {
    match ends.eigenray(r) {
        Search::Found(e) => e,
        other => panic!("no eigenray at {r} m: {other:?}"),
    }
}

#[test]
fn linear_profile_gives_circular_rays_downward_refraction() {
    // c = 340 + 0.05 z (ray radius about 6.8 km): short, medium and long ranges; at
    // 6 km the eigenray is launched upwards and turns above the source.
    let (c0, g) = (340.0, 0.05);
    let profile = Profile::linear(c0, g, 5000.0).unwrap();
    let ends = Endpoints::new(&profile, 150.0, 1.2).unwrap();
    let mut upward = false;
    for r in [200.0, 1500.0, 3000.0, 6000.0] {
        let e = found(&ends, r);
        let t = circle_travel_time_s(c0, g, 150.0, 1.2, r);
        let th = circle_launch_angle_rad(c0, g, 150.0, 1.2, r);
        let a = e.arrival;
        assert!((a.range_m - r).abs() < 1e-6 * r, "range {}", a.range_m);
        assert!(
            (a.travel_time_s - t).abs() < 1e-6 * t,
            "r {r}: T {} vs {t}",
            a.travel_time_s
        );
        assert!(
            (a.launch_angle_rad - th).abs() < 1e-6 * th.abs().max(1e-3),
            "r {r}: launch {} vs {th}",
            a.launch_angle_rad
        );
        upward |= a.launch_angle_rad > 0.0;
    }
    assert!(upward, "the 6 km ray should turn above the source");
}

#[test]
fn linear_profile_gives_circular_rays_upward_refraction() {
    // c = 340 − 0.02 z: rays bend upwards (radius about 17 km); the receiver at 1.2 m is
    // lit up to about sqrt(2 R Δz) ≈ 2.25 km.
    let (c0, g) = (340.0, -0.02);
    let profile = Profile::linear(c0, g, 5000.0).unwrap();
    let ends = Endpoints::new(&profile, 150.0, 1.2).unwrap();
    for r in [300.0, 1200.0, 2100.0] {
        let e = found(&ends, r);
        let t = circle_travel_time_s(c0, g, 150.0, 1.2, r);
        let th = circle_launch_angle_rad(c0, g, 150.0, 1.2, r);
        assert!((e.arrival.travel_time_s - t).abs() < 1e-6 * t);
        assert!((e.arrival.launch_angle_rad - th).abs() < 1e-6 * th.abs());
    }
    // Shadow boundary of the circle tangent to the receiver height: the circle through
    // the source with its lowest point at z = 1.2 m has radius z_c − 1.2 m and reaches it
    // at x = sqrt(ρ² − (z_c − z_s)²).
    let zc = -c0 / g;
    let rho = zc - 1.2;
    let boundary = (rho * rho - (zc - 150.0).powi(2)).sqrt();
    assert!(matches!(ends.eigenray(boundary * 0.999), Search::Found(_)));
    match ends.eigenray(boundary + 100.0) {
        Search::Shadow { distance_m, .. } => {
            assert!((distance_m - 100.0).abs() < 0.5, "into shadow {distance_m}")
        }
        other => panic!("expected shadow, got {other:?}"),
    }
}

#[test]
fn uniform_medium_gives_straight_rays_and_spherical_spreading() {
    let c = 343.2;
    let profile = Profile::linear(c, 0.0, 3000.0).unwrap();
    for (zs, zr, r) in [
        (150.0, 1.2, 1500.0),
        (150.0, 1.2, 0.0),
        (30.0, 10.0, 7.0),
        (1.2, 150.0, 900.0),
        (500.0, 0.0, 20000.0),
    ] {
        let ends = Endpoints::new(&profile, zs, zr).unwrap();
        let e = found(&ends, r);
        let big_r = f64::hypot(r, zs - zr);
        let a = e.arrival;
        assert!((a.travel_time_s - big_r / c).abs() < 1e-9 * big_r / c);
        assert!((a.path_length_m - big_r).abs() < 1e-9 * big_r);
        assert!((a.launch_angle_rad - (zr - zs).atan2(r)).abs() < 1e-9);
        assert!((e.spreading_loss_db - 20.0 * big_r.log10()).abs() < 1e-9);
    }
}

#[test]
fn ray_tube_area_matches_finite_differences_in_a_sheared_wind() {
    // The analytic σs σr dr/dp sum against central differences of the traced range.
    let atmosphere = Atmosphere {
        temperature_lapse_k_per_m: -0.0065,
        ..Atmosphere::default()
    };
    let wind = Wind {
        speed_m_s: 8.0,
        from_deg: 0.0,
        reference_height_m: 10.0,
        shear_exponent: 0.2,
    };
    for along in [1.0, -1.0, 0.3] {
        let profile = Profile::effective(&atmosphere, &wind, along, 3000.0).unwrap();
        let ends = Endpoints::new(&profile, 150.0, 1.2).unwrap();
        for theta in [-1.2f64, -0.5, -0.2, 0.05] {
            let Some(a) = ends.trace(theta) else { continue };
            let drdth = ends.range_derivative_m(&a);
            let fd_area = a.range_m * drdth.abs() * a.arrival_angle_rad.sin().abs() / theta.cos();
            let rel = (a.ray_tube_area_m2 - fd_area).abs() / fd_area;
            assert!(
                rel < 1e-4,
                "along {along} θ0 {theta}: {} vs {fd_area}",
                a.ray_tube_area_m2
            );
        }
    }
}

#[test]
fn ray_tube_area_of_circular_rays_matches_their_geometry() {
    // c = c0 + g z: the ray launched at θ0 from height z_s is the circle centred at
    // (x_c, z_c) = (a tan θ0, −c0/g) of radius ρ = a / cos θ0, a = z_s − z_c; it reaches
    // z_r (b = z_r − z_c) at X = a tan θ0 + sqrt(ρ² − b²) with |sin θ_r| = sqrt(ρ² − b²)/ρ,
    // so dA/dΩ = X |dX/dθ0| |sin θ_r| / cos θ0 in closed form.
    let (c0, g, zs, zr) = (340.0, 0.05, 150.0, 1.2);
    let profile = Profile::linear(c0, g, 5000.0).unwrap();
    let ends = Endpoints::new(&profile, zs, zr).unwrap();
    let (a, b) = (zs + c0 / g, zr + c0 / g);
    for th in [-1.3f64, -0.6, -0.15, -0.02, 0.01, 0.04] {
        let cos = th.cos();
        let root = (a * a / (cos * cos) - b * b).sqrt();
        let x = a * th.tan() + root;
        let dx = a / (cos * cos) + a * a * th.sin() / (cos.powi(3) * root);
        let area = x * dx.abs() * (root * cos / a) / cos;
        let arrival = ends.trace(th).unwrap();
        assert!((arrival.range_m - x).abs() < 1e-9 * x);
        let e = ends.with_spreading(arrival);
        assert!(
            (e.spreading_loss_db - 10.0 * area.log10()).abs() < 1e-6,
            "θ0 {th}: {} vs {}",
            e.spreading_loss_db,
            10.0 * area.log10()
        );
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
    /// Any eigenray found hits its target range, is no shorter than the straight line and
    /// no faster than the straight line at the profile's largest speed.
    #[test]
    fn eigenrays_hit_their_target_and_respect_fermat_bounds(
        speed in 0.0f64..15.0,
        shear in 0.0f64..0.4,
        lapse in -0.01f64..0.01,
        along in -1.0f64..1.0,
        zs in 5.0f64..800.0,
        zr in 0.0f64..20.0,
        r in 10.0f64..5000.0,
    ) {
        let atmosphere = Atmosphere { temperature_lapse_k_per_m: lapse, ..Atmosphere::default() };
        let wind = Wind { speed_m_s: speed, from_deg: 0.0, reference_height_m: 10.0, shear_exponent: shear };
        let profile = Profile::effective(&atmosphere, &wind, along, 10_000.0).unwrap();
        let ends = Endpoints::new(&profile, zs, zr).unwrap();
        let c_max = profile
            .heights_m()
            .iter()
            .map(|&z| profile.speed_at_m_s(z))
            .fold(0.0, f64::max);
        let straight = r.hypot(zs - zr);
        match ends.eigenray(r) {
            Search::Found(e) => {
                let a = e.arrival;
                proptest::prop_assert!((a.range_m - r).abs() < 1e-6 * r);
                proptest::prop_assert!(a.path_length_m >= straight * (1.0 - 1e-9));
                proptest::prop_assert!(a.travel_time_s * c_max >= straight * (1.0 - 1e-9));
                proptest::prop_assert!(e.spreading_loss_db.is_finite());
            }
            Search::Shadow { distance_m, edge } => {
                proptest::prop_assert!(distance_m > 0.0 && edge.arrival.range_m < r);
            }
            Search::Unreachable => {}
        }
    }
}
