//! Retarded time: which emission instant of a moving source is heard at an observer at a
//! given reception time, and the reverse map.
//!
//! With straight rays in a medium at rest, sound emitted at `τ` from `y(τ)` reaches a fixed
//! observer `x` at `t = τ + |x − y(τ)| / c` (the retarded-time equation, e.g. Farassat 2007,
//! NASA/TM-2007-214853, Eq. 2.3). For a source slower than sound, `dt/dτ = 1 − M_r > 0`, so
//! `t(τ)` is strictly increasing and the emission time of a reception time is unique: it is
//! found by a bracketed Newton iteration (safeguarded by bisection), which always converges.
//!
//! ```
//! use hemiprint::geometry::{SampledPath, emission_time_s, reception_time_s};
//! use nalgebra::Vector3;
//! // A source flying east at 50 m/s, 100 m up, observed from the origin.
//! let t: Vec<f64> = (0..=100).map(|i| i as f64 * 0.5).collect();
//! let p: Vec<_> = t.iter().map(|&t| Vector3::new(-1000.0 + 50.0 * t, 0.0, 100.0)).collect();
//! let v = vec![Vector3::new(50.0, 0.0, 0.0); t.len()];
//! let path = SampledPath::new(t, p, v).unwrap();
//! let obs = Vector3::zeros();
//! let te = emission_time_s(&path, 25.0, &obs, 340.0).unwrap();
//! assert!((reception_time_s(&path, te, &obs, 340.0) - 25.0).abs() < 1e-9);
//! ```

use nalgebra::Vector3;

/// Why an emission time cannot be found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RetardedTimeError {
    /// The sound heard at `reception_s` was emitted before the path starts or after it ends.
    #[error(
        "reception time {reception_s:.3} s: its emission time lies outside the track ({start_s:.3} s to {end_s:.3} s)"
    )]
    NotCovered {
        /// The reception time asked for, s.
        reception_s: f64,
        /// First time of the path, s.
        start_s: f64,
        /// Last time of the path, s.
        end_s: f64,
    },
    /// The path is not usable (fewer than two samples, times not increasing, non-finite).
    #[error("source path: {0}")]
    BadPath(String),
    /// A non-finite time, position or speed of sound was given.
    #[error("non-finite input to the retarded-time solver")]
    NonFinite,
}

/// A source path in G: position and velocity at any time of its range.
pub trait SourcePath {
    /// First and last time covered, s.
    fn time_range_s(&self) -> (f64, f64);
    /// Position at `t_s` (inside the range), m.
    fn position_at(&self, t_s: f64) -> Vector3<f64>;
    /// Velocity at `t_s` (inside the range), m/s.
    fn velocity_at(&self, t_s: f64) -> Vector3<f64>;
}

/// A path sampled at increasing times with positions and velocities, interpolated by cubic
/// Hermite segments (position and velocity continuous; exact for constant acceleration).
#[derive(Debug, Clone, PartialEq)]
pub struct SampledPath {
    t_s: Vec<f64>,
    position_m: Vec<Vector3<f64>>,
    velocity_m_s: Vec<Vector3<f64>>,
}

impl SampledPath {
    /// A path from samples; times must be finite and strictly increasing, at least two.
    pub fn new(
        t_s: Vec<f64>,
        position_m: Vec<Vector3<f64>>,
        velocity_m_s: Vec<Vector3<f64>>,
    ) -> Result<SampledPath, RetardedTimeError> {
        if t_s.len() < 2 || position_m.len() != t_s.len() || velocity_m_s.len() != t_s.len() {
            return Err(RetardedTimeError::BadPath(
                "needs at least two samples with a position and a velocity each".into(),
            ));
        }
        if t_s.iter().any(|t| !t.is_finite()) || t_s.windows(2).any(|w| w[1] <= w[0]) {
            return Err(RetardedTimeError::BadPath(
                "times must be finite and strictly increasing".into(),
            ));
        }
        if position_m
            .iter()
            .chain(velocity_m_s.iter())
            .any(|v| !v.iter().all(|x| x.is_finite()))
        {
            return Err(RetardedTimeError::BadPath(
                "non-finite position or velocity".into(),
            ));
        }
        Ok(SampledPath {
            t_s,
            position_m,
            velocity_m_s,
        })
    }

    fn segment(&self, t_s: f64) -> usize {
        match self.t_s.partition_point(|&x| x <= t_s) {
            0 => 0,
            i => (i - 1).min(self.t_s.len() - 2),
        }
    }

    fn hermite(&self, t_s: f64) -> (Vector3<f64>, Vector3<f64>) {
        let i = self.segment(t_s);
        let (t0, t1) = (self.t_s[i], self.t_s[i + 1]);
        let h = t1 - t0;
        let s = ((t_s - t0) / h).clamp(0.0, 1.0);
        let (p0, p1) = (self.position_m[i], self.position_m[i + 1]);
        let (m0, m1) = (self.velocity_m_s[i] * h, self.velocity_m_s[i + 1] * h);
        let s2 = s * s;
        let s3 = s2 * s;
        let pos = p0 * (2.0 * s3 - 3.0 * s2 + 1.0)
            + m0 * (s3 - 2.0 * s2 + s)
            + p1 * (-2.0 * s3 + 3.0 * s2)
            + m1 * (s3 - s2);
        let vel = (p0 * (6.0 * s2 - 6.0 * s)
            + m0 * (3.0 * s2 - 4.0 * s + 1.0)
            + p1 * (-6.0 * s2 + 6.0 * s)
            + m1 * (3.0 * s2 - 2.0 * s))
            / h;
        (pos, vel)
    }
}

impl SourcePath for SampledPath {
    fn time_range_s(&self) -> (f64, f64) {
        (self.t_s[0], *self.t_s.last().expect("two samples"))
    }
    fn position_at(&self, t_s: f64) -> Vector3<f64> {
        self.hermite(t_s).0
    }
    fn velocity_at(&self, t_s: f64) -> Vector3<f64> {
        self.hermite(t_s).1
    }
}

/// Reception time `t = τ + |x − y(τ)| / c` in s of the sound emitted at `emission_s`
/// (Farassat 2007, Eq. 2.3; straight rays, medium at rest).
pub fn reception_time_s<P: SourcePath + ?Sized>(
    path: &P,
    emission_s: f64,
    observer_m: &Vector3<f64>,
    speed_of_sound_m_s: f64,
) -> f64 {
    emission_s + (observer_m - path.position_at(emission_s)).norm() / speed_of_sound_m_s
}

/// Emission time `τ` in s whose sound reaches `observer_m` at `reception_s`: the root of
/// `τ + |x − y(τ)| / c − t = 0`, unique for subsonic sources (module docs).
///
/// Errors with [`RetardedTimeError::NotCovered`] when the root lies outside the path.
pub fn emission_time_s<P: SourcePath + ?Sized>(
    path: &P,
    reception_s: f64,
    observer_m: &Vector3<f64>,
    speed_of_sound_m_s: f64,
) -> Result<f64, RetardedTimeError> {
    if !reception_s.is_finite()
        || !speed_of_sound_m_s.is_finite()
        || speed_of_sound_m_s <= 0.0
        || !observer_m.iter().all(|x| x.is_finite())
    {
        return Err(RetardedTimeError::NonFinite);
    }
    let (start_s, end_s) = path.time_range_s();
    let g = |tau: f64| reception_time_s(path, tau, observer_m, speed_of_sound_m_s) - reception_s;
    let not_covered = RetardedTimeError::NotCovered {
        reception_s,
        start_s,
        end_s,
    };
    let (mut lo, mut hi) = (start_s, end_s.min(reception_s));
    if hi < lo {
        return Err(not_covered);
    }
    let (g_lo, g_hi) = (g(lo), g(hi));
    if g_lo > 0.0 || g_hi < 0.0 {
        return Err(not_covered);
    }
    if g_lo == 0.0 {
        return Ok(lo);
    }
    if g_hi == 0.0 {
        return Ok(hi);
    }
    // Newton on g with derivative 1 − M_r, kept inside the bracket by bisection.
    let mut tau = 0.5 * (lo + hi);
    for _ in 0..100 {
        let value = g(tau);
        if value.abs() < 1e-12 {
            return Ok(tau);
        }
        if value > 0.0 {
            hi = tau;
        } else {
            lo = tau;
        }
        let r = observer_m - path.position_at(tau);
        let distance = r.norm();
        let radial_mach = if distance > 0.0 {
            path.velocity_at(tau).dot(&r) / (distance * speed_of_sound_m_s)
        } else {
            0.0
        };
        let slope = 1.0 - radial_mach;
        let newton = tau - value / slope;
        tau = if slope > 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if hi - lo < 1e-13 * (1.0 + hi.abs()) {
            return Ok(tau);
        }
    }
    Ok(tau)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn straight(speed: f64) -> SampledPath {
        let t: Vec<f64> = (0..=200).map(|i| i as f64 * 0.1).collect();
        let p = t
            .iter()
            .map(|&t| Vector3::new(-500.0 + speed * t, 0.0, 150.0))
            .collect();
        let v = vec![Vector3::new(speed, 0.0, 0.0); t.len()];
        SampledPath::new(t, p, v).unwrap()
    }

    #[test]
    fn overhead_pass_closed_form() {
        // Source at x = -500 + V τ, 150 m up; observer at the origin. For the emission at
        // τ = 10 s the source is directly overhead: t = 10 + 150 / c exactly.
        let path = straight(50.0);
        let c = 340.0;
        let te = emission_time_s(&path, 10.0 + 150.0 / c, &Vector3::zeros(), c).unwrap();
        assert!((te - 10.0).abs() < 1e-9, "{te}");
    }

    #[test]
    fn round_trip_and_monotone() {
        let path = straight(60.0);
        let obs = Vector3::new(30.0, -70.0, 1.2);
        let mut last = f64::NEG_INFINITY;
        for k in 0..50 {
            let tr = 2.0 + k as f64 * 0.35;
            let te = emission_time_s(&path, tr, &obs, 343.0).unwrap();
            assert!((reception_time_s(&path, te, &obs, 343.0) - tr).abs() < 1e-9);
            assert!(te > last);
            last = te;
        }
    }

    #[test]
    fn outside_the_track_is_an_error() {
        let path = straight(50.0);
        let obs = Vector3::zeros();
        // Too early: the sound of t = 0 arrives after ~1.5 s.
        assert!(matches!(
            emission_time_s(&path, 0.5, &obs, 340.0),
            Err(RetardedTimeError::NotCovered { .. })
        ));
        assert!(matches!(
            emission_time_s(&path, 100.0, &obs, 340.0),
            Err(RetardedTimeError::NotCovered { .. })
        ));
        assert!(matches!(
            emission_time_s(&path, f64::NAN, &obs, 340.0),
            Err(RetardedTimeError::NonFinite)
        ));
    }

    #[test]
    fn hermite_is_exact_for_constant_acceleration() {
        let a = Vector3::new(-1.0, 0.5, 0.2);
        let v0 = Vector3::new(40.0, 0.0, -3.0);
        let t: Vec<f64> = (0..=20).map(|i| i as f64).collect();
        let p = t.iter().map(|&t| v0 * t + a * (0.5 * t * t)).collect();
        let v = t.iter().map(|&t| v0 + a * t).collect();
        let path = SampledPath::new(t, p, v).unwrap();
        let tq = 7.3;
        let exact = v0 * tq + a * (0.5 * tq * tq);
        assert!((path.position_at(tq) - exact).norm() < 1e-9);
        assert!((path.velocity_at(tq) - (v0 + a * tq)).norm() < 1e-9);
    }
}
