//! Frames and directivity angles, exactly as FORMAT.md defines them.
//!
//! - Ground frame G: `x` east, `y` north, `z` up (metres).
//! - Attitude: heading `ψ` (clockwise from north), pitch `θ` (nose up), roll `φ` (right side
//!   down), a Z-Y-X Euler sequence from north-east-down (N = y, E = x, D = -z) to the
//!   helicopter frame H (H1 nose, H2 starboard, H3 down through the floor).
//! - Directivity of an emission-to-reception vector `e` in H: `θ3` = angle between H3 and
//!   `e`; `φ3` = angle from H1 to the projection of `e` on H1-H2, positive towards H2, in
//!   (-180°, 180°]. The directivity plane is `(θ3 cos φ3, θ3 sin φ3)` with `θ3` in degrees.
//!
//! The rotation is the aerospace direction-cosine matrix `C = R1(φ) R2(θ) R3(ψ)` (Stevens,
//! Lewis & Johnson, *Aircraft Control and Simulation*, 3rd ed., 2016, Eq. 1.3-20).
//!
//! ```
//! use hemiprint::geometry::{Attitude, directivity_of_ground_vector};
//! use nalgebra::Vector3;
//! let level_east = Attitude::from_degrees(0.0, 0.0, 90.0);
//! let d = directivity_of_ground_vector(&level_east, &Vector3::new(0.0, 0.0, -100.0));
//! assert!(d.theta3_deg.abs() < 1e-9); // straight below
//! ```

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// Attitude of the helicopter frame H relative to north-east-down, in radians.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Attitude {
    /// Roll `φ`, right side down positive, rad.
    pub roll_rad: f64,
    /// Pitch `θ`, nose up positive, rad.
    pub pitch_rad: f64,
    /// Heading `ψ`, clockwise from north, rad.
    pub heading_rad: f64,
}

impl Attitude {
    /// Attitude from roll, pitch and heading in degrees (the units of `track.csv`).
    pub fn from_degrees(roll_deg: f64, pitch_deg: f64, heading_deg: f64) -> Attitude {
        Attitude {
            roll_rad: roll_deg.to_radians(),
            pitch_rad: pitch_deg.to_radians(),
            heading_rad: heading_deg.to_radians(),
        }
    }

    /// Direction-cosine matrix `C_HN` taking a north-east-down vector to H:
    /// `C = R1(φ) R2(θ) R3(ψ)` (Stevens, Lewis & Johnson 2016, Eq. 1.3-20).
    pub fn ned_to_body(&self) -> Matrix3<f64> {
        let (sf, cf) = self.roll_rad.sin_cos();
        let (st, ct) = self.pitch_rad.sin_cos();
        let (sp, cp) = self.heading_rad.sin_cos();
        Matrix3::new(
            ct * cp,
            ct * sp,
            -st,
            sf * st * cp - cf * sp,
            sf * st * sp + cf * cp,
            sf * ct,
            cf * st * cp + sf * sp,
            cf * st * sp - sf * cp,
            cf * ct,
        )
    }

    /// Matrix taking a ground-frame G (east, north, up) vector to H.
    pub fn ground_to_body(&self) -> Matrix3<f64> {
        self.ned_to_body() * ground_to_ned()
    }

    /// Matrix taking an H vector to the ground frame G (the transpose of
    /// [`Attitude::ground_to_body`]).
    pub fn body_to_ground(&self) -> Matrix3<f64> {
        self.ground_to_body().transpose()
    }

    /// The attitude whose `ned_to_body` matrix is `c` (inverse of the Z-Y-X sequence,
    /// Stevens, Lewis & Johnson 2016, Eq. 1.3-21). Pitch is clamped to ±90°.
    pub fn from_ned_to_body(c: &Matrix3<f64>) -> Attitude {
        let pitch = (-c[(0, 2)]).clamp(-1.0, 1.0).asin();
        let roll = c[(1, 2)].atan2(c[(2, 2)]);
        let mut heading = c[(0, 1)].atan2(c[(0, 0)]);
        if heading < 0.0 {
            heading += std::f64::consts::TAU;
        }
        Attitude {
            roll_rad: roll,
            pitch_rad: pitch,
            heading_rad: heading,
        }
    }
}

/// Permutation taking G (east, north, up) to NED (north, east, down).
pub fn ground_to_ned() -> Matrix3<f64> {
    Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0)
}

/// Directivity angles of an emission-to-reception direction in the helicopter frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Directivity {
    /// `θ3`: angle between H3 (down through the floor) and the direction, degrees, 0..180.
    pub theta3_deg: f64,
    /// `φ3`: azimuth from H1 towards H2 of the direction's projection on H1-H2, degrees,
    /// in (-180, 180]; 0 when the direction is along ±H3.
    pub phi3_deg: f64,
}

impl Directivity {
    /// The same direction in a frame turned by `offset_deg` about H3 (towards H2): `φ3 −
    /// offset`, wrapped to (−180, 180]; `θ3` is unchanged (a direction along ±H3 keeps
    /// `φ3 = 0`).
    pub fn with_azimuth_offset(&self, offset_deg: f64) -> Directivity {
        if offset_deg == 0.0 || self.theta3_deg == 0.0 || self.theta3_deg == 180.0 {
            return *self;
        }
        let mut phi = (self.phi3_deg - offset_deg) % 360.0;
        if phi > 180.0 {
            phi -= 360.0;
        } else if phi <= -180.0 {
            phi += 360.0;
        }
        Directivity {
            theta3_deg: self.theta3_deg,
            phi3_deg: phi,
        }
    }

    /// Coordinates in the directivity plane `(θ3 cos φ3, θ3 sin φ3)`, degrees (FORMAT.md).
    pub fn plane_point(&self) -> [f64; 2] {
        let (s, c) = self.phi3_deg.to_radians().sin_cos();
        [self.theta3_deg * c, self.theta3_deg * s]
    }

    /// The direction whose directivity-plane coordinates are `(u, v)` (inverse of
    /// [`Directivity::plane_point`]).
    pub fn from_plane_point(u: f64, v: f64) -> Directivity {
        let theta3_deg = u.hypot(v);
        let phi3_deg = if theta3_deg == 0.0 {
            0.0
        } else {
            wrap_phi_deg(v.atan2(u).to_degrees())
        };
        Directivity {
            theta3_deg,
            phi3_deg,
        }
    }

    /// Unit vector in H pointing in this direction.
    pub fn unit_vector_body(&self) -> Vector3<f64> {
        let (st, ct) = self.theta3_deg.to_radians().sin_cos();
        let (sp, cp) = self.phi3_deg.to_radians().sin_cos();
        Vector3::new(st * cp, st * sp, ct)
    }
}

/// Wraps an azimuth in degrees into (-180, 180].
pub fn wrap_phi_deg(phi_deg: f64) -> f64 {
    let mut p = phi_deg % 360.0;
    if p <= -180.0 {
        p += 360.0;
    } else if p > 180.0 {
        p -= 360.0;
    }
    p
}

/// Directivity `(θ3, φ3)` of a direction `e_body` given in H (FORMAT.md, "Frames and angles").
/// A zero vector gives `(0, 0)`.
pub fn directivity_of_body_vector(e_body: &Vector3<f64>) -> Directivity {
    let n = e_body.norm();
    if n == 0.0 || !n.is_finite() {
        return Directivity {
            theta3_deg: 0.0,
            phi3_deg: 0.0,
        };
    }
    let theta3_deg = (e_body.z / n).clamp(-1.0, 1.0).acos().to_degrees();
    let horizontal = e_body.x.hypot(e_body.y);
    let phi3_deg = if horizontal <= 1e-15 * n {
        0.0
    } else {
        wrap_phi_deg(e_body.y.atan2(e_body.x).to_degrees())
    };
    Directivity {
        theta3_deg,
        phi3_deg,
    }
}

/// Directivity of an emission-to-reception vector `e_ground` given in G, for a helicopter
/// at `attitude`.
pub fn directivity_of_ground_vector(attitude: &Attitude, e_ground: &Vector3<f64>) -> Directivity {
    directivity_of_body_vector(&(attitude.ground_to_body() * e_ground))
}

/// Horizontal unit vector in G pointing along a heading (degrees clockwise from north).
pub fn heading_unit_vector(heading_deg: f64) -> Vector3<f64> {
    let (s, c) = heading_deg.to_radians().sin_cos();
    Vector3::new(s, c, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_azimuth_offset_turns_the_direction_about_h3() {
        let d = Directivity {
            theta3_deg: 40.0,
            phi3_deg: 170.0,
        };
        let r = d.with_azimuth_offset(-20.0);
        assert_eq!((r.theta3_deg, r.phi3_deg), (40.0, -170.0));
        assert_eq!(d.with_azimuth_offset(170.0).phi3_deg, 0.0);
        // The same unit vector as turning the body vector by -offset about H3.
        let o = 25f64.to_radians();
        let v = d.unit_vector_body();
        let turned = Vector3::new(
            v.x * o.cos() + v.y * o.sin(),
            -v.x * o.sin() + v.y * o.cos(),
            v.z,
        );
        let e = directivity_of_body_vector(&turned);
        let r = d.with_azimuth_offset(25.0);
        assert!(
            (e.phi3_deg - r.phi3_deg).abs() < 1e-9 && (e.theta3_deg - r.theta3_deg).abs() < 1e-9
        );
        let down = Directivity {
            theta3_deg: 0.0,
            phi3_deg: 0.0,
        };
        assert_eq!(down.with_azimuth_offset(30.0), down);
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    #[test]
    fn straight_below_ahead_starboard() {
        for heading in [0.0, 37.0, 90.0, 200.0] {
            let att = Attitude::from_degrees(0.0, 0.0, heading);
            let below = directivity_of_ground_vector(&att, &Vector3::new(0.0, 0.0, -5.0));
            assert!(close(below.theta3_deg, 0.0));
            let ahead = directivity_of_ground_vector(&att, &heading_unit_vector(heading));
            assert!(close(ahead.theta3_deg, 90.0) && close(ahead.phi3_deg, 0.0));
            let right = directivity_of_ground_vector(&att, &heading_unit_vector(heading + 90.0));
            assert!(close(right.theta3_deg, 90.0) && close(right.phi3_deg, 90.0));
            let behind = directivity_of_ground_vector(&att, &heading_unit_vector(heading + 180.0));
            assert!(close(behind.phi3_deg, 180.0), "{}", behind.phi3_deg);
        }
    }

    #[test]
    fn nose_down_pitch_moves_below_forward() {
        // Pitching the nose down by 10° tilts H3 backwards, so the ground point straight
        // below lies 10° ahead of H3 (towards +H1): θ3 = 10°, φ3 = 0°.
        let att = Attitude::from_degrees(0.0, -10.0, 0.0);
        let d = directivity_of_ground_vector(&att, &Vector3::new(0.0, 0.0, -1.0));
        assert!(close(d.theta3_deg, 10.0) && close(d.phi3_deg, 0.0), "{d:?}");
        // Right side down by 20° tilts H3 to port, so the point below appears towards
        // starboard (+H2).
        let att = Attitude::from_degrees(20.0, 0.0, 0.0);
        let d = directivity_of_ground_vector(&att, &Vector3::new(0.0, 0.0, -1.0));
        assert!(
            close(d.theta3_deg, 20.0) && close(d.phi3_deg, 90.0),
            "{d:?}"
        );
    }

    #[test]
    fn attitude_round_trips() {
        for &(r, p, h) in &[(0.0, 0.0, 0.0), (10.0, -5.0, 90.0), (-30.0, 20.0, 271.0)] {
            let a = Attitude::from_degrees(r, p, h);
            let b = Attitude::from_ned_to_body(&a.ned_to_body());
            assert!(close(a.roll_rad, b.roll_rad) && close(a.pitch_rad, b.pitch_rad));
            assert!(close(a.heading_rad, b.heading_rad));
            let m = a.ground_to_body() * a.body_to_ground();
            assert!((m - Matrix3::identity()).norm() < 1e-12);
        }
    }

    #[test]
    fn plane_point_round_trip() {
        let d = Directivity {
            theta3_deg: 60.0,
            phi3_deg: -135.0,
        };
        let [u, v] = d.plane_point();
        let e = Directivity::from_plane_point(u, v);
        assert!(close(e.theta3_deg, 60.0) && close(e.phi3_deg, -135.0));
        let back = directivity_of_body_vector(&d.unit_vector_body());
        assert!(close(back.theta3_deg, 60.0) && close(back.phi3_deg, -135.0));
    }
}
