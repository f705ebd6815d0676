//! Analytic coarse alignment of a unit at rest.

use crate::error::SinsError;
use crate::frames::{Attitude, BodyVector};
use nalgebra::Matrix3;

/// Smallest mean specific force accepted, m/s²: below it the unit is not at rest on the Earth.
const MIN_SPECIFIC_FORCE_M_S2: f64 = 0.1;
/// Smallest horizontal Earth-rate component accepted, rad/s (≈ 2e-4 °/h; the true value is
/// `ω_ie cos L`, 5e-5 rad/s at mid-latitudes and still 1.3e-7 rad/s at 89.9°).
const MIN_HORIZONTAL_RATE_RAD_S: f64 = 1e-9;

/// The attitude `C_b^n` of a unit at rest from its mean specific force `f^b` (m/s²) and mean
/// angular rate `ω_ib^b` (rad/s) over the alignment interval (analytic, TRIAD-style).
///
/// At rest `−f^b` is the local Down axis resolved in the body and `−f^b × ω_ib^b` is East, so
/// the three NED axes in body coordinates are Down `u_D = −f/|f|`,
/// East `u_E = (u_D × ω)/|u_D × ω|` and North `u_N = u_E × u_D`; their rows form `C_b^n`.
/// The level attitude therefore absorbs horizontal accelerometer biases (tilt ≈ ∇/g), and the
/// heading error is ≈ ε_E/(ω_ie cos L) for an east gyro error ε_E. Needs no latitude.
pub fn coarse_align(
    mean_specific_force_m_s2: BodyVector,
    mean_angular_rate_rad_s: BodyVector,
) -> Result<Attitude, SinsError> {
    if !mean_specific_force_m_s2.is_finite() || !mean_angular_rate_rad_s.is_finite() {
        return Err(SinsError::DegenerateAlignment {
            reason: "non-finite mean specific force or angular rate",
        });
    }
    let f_norm = mean_specific_force_m_s2.norm();
    if f_norm < MIN_SPECIFIC_FORCE_M_S2 {
        return Err(SinsError::DegenerateAlignment {
            reason: "specific force too small to find the vertical",
        });
    }
    let down = -mean_specific_force_m_s2 * (1.0 / f_norm);
    let east_raw = down.cross(&mean_angular_rate_rad_s);
    let e_norm = east_raw.norm();
    if e_norm < MIN_HORIZONTAL_RATE_RAD_S {
        return Err(SinsError::DegenerateAlignment {
            reason: "horizontal Earth rate too small to find North (at a pole, or no gyro signal)",
        });
    }
    let east = east_raw * (1.0 / e_norm);
    let north = east.cross(&down);
    let c_bn = Matrix3::from_rows(&[
        north.raw().transpose(),
        east.raw().transpose(),
        down.raw().transpose(),
    ]);
    Ok(Attitude::from_matrix(&c_bn))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::earth::{EARTH_RATE_RAD_S, earth_rate_ned, gravity_ned};
    use crate::frames::NedVector;

    fn truth(att: Attitude, lat: f64) -> (BodyVector, BodyVector) {
        let c_nb = att.inverse();
        let g: NedVector = gravity_ned(lat, 150.0);
        (c_nb.transform(-g), c_nb.transform(earth_rate_ned(lat)))
    }

    #[test]
    fn recovers_an_arbitrary_attitude_exactly() {
        // Error-free inputs: the solution must equal the truth to rounding (1e-12 rad).
        let att = Attitude::from_euler(0.3, -0.2, 2.5);
        let lat = 45.78f64.to_radians();
        let (f, w) = truth(att, lat);
        let est = coarse_align(f, w).unwrap();
        assert!(est.angle_to(&att) < 1e-12, "{}", est.angle_to(&att));
    }

    #[test]
    fn east_gyro_bias_gives_the_textbook_heading_error() {
        // Heading error δψ = ε_E/(ω_ie cos L): 0.01 °/h at 45.78° N gives 9.54e-4 rad. The first
        // order formula is accurate to (δψ)² ≈ 1e-6 relative, so 1e-4 relative is ample.
        let lat = 45.78f64.to_radians();
        let att = Attitude::identity();
        let (f, w) = truth(att, lat);
        let eps = 0.01f64.to_radians() / 3600.0;
        let est = coarse_align(f, w + BodyVector::new(0.0, eps, 0.0)).unwrap();
        let (_, _, heading) = est.euler();
        let expected = eps / (EARTH_RATE_RAD_S * lat.cos());
        assert!(
            (heading.abs() - expected).abs() < 1e-4 * expected,
            "heading {heading}, expected ±{expected}"
        );
    }

    #[test]
    fn north_accel_bias_tilts_by_bias_over_g() {
        // A +∇ on the forward accelerometer looks like the nose pitched up by ∇/g (f_x = +g sin θ
        // for pitch θ); 1e-5 g gives 1e-5 rad to first order (error ~1e-15).
        let lat = 45.78f64.to_radians();
        let att = Attitude::identity();
        let (f, w) = truth(att, lat);
        let g = f.norm();
        let est = coarse_align(f + BodyVector::new(1e-5 * g, 0.0, 0.0), w).unwrap();
        let (_, pitch, _) = est.euler();
        assert!((pitch - 1e-5).abs() < 1e-12, "pitch {pitch}");
    }

    #[test]
    fn degenerate_inputs_are_errors() {
        assert!(coarse_align(BodyVector::zeros(), BodyVector::new(1e-5, 0.0, 0.0)).is_err());
        let f = BodyVector::new(0.0, 0.0, -9.8);
        // Rate parallel to gravity: as at a pole, North is undefined.
        assert!(coarse_align(f, BodyVector::new(0.0, 0.0, 7e-5)).is_err());
        assert!(coarse_align(f, BodyVector::new(f64::NAN, 0.0, 0.0)).is_err());
    }
}
