//! The WGS-84 Earth: ellipsoid, radii of curvature, normal gravity, Earth and transport rates.

use crate::error::SinsError;
use crate::frames::NedVector;

/// WGS-84 semi-major axis `a`, m.
pub const SEMI_MAJOR_AXIS_M: f64 = 6_378_137.0;
/// WGS-84 flattening `f` (dimensionless).
pub const FLATTENING: f64 = 1.0 / 298.257_223_563;
/// WGS-84 first eccentricity squared `e² = f(2 − f)` (dimensionless).
pub const ECCENTRICITY_SQ: f64 = FLATTENING * (2.0 - FLATTENING);
/// WGS-84 Earth rotation rate `ω_ie`, rad/s.
pub const EARTH_RATE_RAD_S: f64 = 7.292_115e-5;
/// WGS-84 normal gravity at the equator `γ_e`, m/s².
pub const GRAVITY_EQUATOR_M_S2: f64 = 9.780_325_335_9;
/// WGS-84 Somigliana constant `k = (b γ_p − a γ_e)/(a γ_e)` (dimensionless).
pub const SOMIGLIANA_K: f64 = 0.001_931_852_652_41;
/// WGS-84 `m = ω² a² b / GM` used by the free-air correction (dimensionless).
pub const GRAVITY_RATIO_M: f64 = 0.003_449_786_506_84;
/// One international nautical mile, m (the paper's 1851.8518 m is not used; docs/navigation.md).
pub const NAUTICAL_MILE_M: f64 = 1852.0;

/// Heights accepted by [`Geodetic`], m: the second-order free-air expansion of normal gravity is
/// accurate near the ellipsoid, not at orbital heights.
pub const HEIGHT_RANGE_M: (f64, f64) = (-10_000.0, 100_000.0);

/// A geodetic position on the WGS-84 ellipsoid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geodetic {
    latitude_rad: f64,
    longitude_rad: f64,
    height_m: f64,
}

impl Geodetic {
    /// A position from latitude and longitude in rad and ellipsoidal height in m.
    ///
    /// Errors if the latitude is not strictly inside (−90°, 90°), the longitude is not finite, or
    /// the height is outside [`HEIGHT_RANGE_M`].
    pub fn new(latitude_rad: f64, longitude_rad: f64, height_m: f64) -> Result<Self, SinsError> {
        if !latitude_rad.is_finite() || latitude_rad.abs() >= std::f64::consts::FRAC_PI_2 {
            return Err(SinsError::InvalidLatitude {
                latitude_deg: latitude_rad.to_degrees(),
            });
        }
        if !longitude_rad.is_finite() {
            return Err(SinsError::InvalidPosition {
                what: "longitude",
                value: longitude_rad,
            });
        }
        if !(HEIGHT_RANGE_M.0..=HEIGHT_RANGE_M.1).contains(&height_m) {
            return Err(SinsError::InvalidPosition {
                what: "height",
                value: height_m,
            });
        }
        Ok(Self {
            latitude_rad,
            longitude_rad,
            height_m,
        })
    }

    /// A position from latitude and longitude in degrees and height in m.
    pub fn from_degrees(
        latitude_deg: f64,
        longitude_deg: f64,
        height_m: f64,
    ) -> Result<Self, SinsError> {
        if !latitude_deg.is_finite() || latitude_deg.abs() >= 90.0 {
            return Err(SinsError::InvalidLatitude { latitude_deg });
        }
        Self::new(
            latitude_deg.to_radians(),
            longitude_deg.to_radians(),
            height_m,
        )
    }

    /// The default place of the paper's static test (paper §7.2): 45.78° N, 126.68° E, 150 m.
    pub fn harbin() -> Self {
        Self {
            latitude_rad: 45.78f64.to_radians(),
            longitude_rad: 126.68f64.to_radians(),
            height_m: 150.0,
        }
    }

    /// Geodetic latitude L, rad.
    #[inline]
    pub fn latitude_rad(&self) -> f64 {
        self.latitude_rad
    }
    /// Longitude λ, rad (not wrapped: a navigator that drifts past ±180° keeps counting).
    #[inline]
    pub fn longitude_rad(&self) -> f64 {
        self.longitude_rad
    }
    /// Ellipsoidal height h, m.
    #[inline]
    pub fn height_m(&self) -> f64 {
        self.height_m
    }

    /// Moves the position by increments from the mechanization; crate-private because only the
    /// navigator may leave the validated state, and it keeps latitude off the poles by physics.
    #[inline]
    pub(crate) fn advance(&mut self, d_lat_rad: f64, d_lon_rad: f64) {
        self.latitude_rad += d_lat_rad;
        self.longitude_rad += d_lon_rad;
    }
}

impl Default for Geodetic {
    fn default() -> Self {
        Self::harbin()
    }
}

/// The radii of curvature at a latitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Radii {
    /// Meridian radius `R_M = a(1 − e²)/(1 − e² sin²L)^{3/2}`, m.
    pub meridian_m: f64,
    /// Prime-vertical (transverse) radius `R_N = a/(1 − e² sin²L)^{1/2}`, m.
    pub prime_vertical_m: f64,
}

/// The meridian and prime-vertical radii of curvature at geodetic latitude `latitude_rad` (rad).
#[inline]
pub fn radii(latitude_rad: f64) -> Radii {
    radii_from_sin(latitude_rad.sin())
}

#[inline]
pub(crate) fn radii_from_sin(sin_lat: f64) -> Radii {
    let w2 = 1.0 - ECCENTRICITY_SQ * sin_lat * sin_lat;
    let w = w2.sqrt();
    let prime_vertical_m = SEMI_MAJOR_AXIS_M / w;
    Radii {
        meridian_m: prime_vertical_m * (1.0 - ECCENTRICITY_SQ) / w2,
        prime_vertical_m,
    }
}

/// WGS-84 normal gravity (gravitation plus centrifugal), m/s², at latitude `latitude_rad` (rad)
/// and height `height_m` (m): Somigliana's closed formula on the ellipsoid with the second-order
/// free-air correction in height.
#[inline]
pub fn normal_gravity(latitude_rad: f64, height_m: f64) -> f64 {
    normal_gravity_from_sin(latitude_rad.sin(), height_m)
}

#[inline]
pub(crate) fn normal_gravity_from_sin(sin_lat: f64, height_m: f64) -> f64 {
    let s2 = sin_lat * sin_lat;
    let surface =
        GRAVITY_EQUATOR_M_S2 * (1.0 + SOMIGLIANA_K * s2) / (1.0 - ECCENTRICITY_SQ * s2).sqrt();
    let a = SEMI_MAJOR_AXIS_M;
    surface
        * (1.0 - 2.0 / a * (1.0 + FLATTENING + GRAVITY_RATIO_M - 2.0 * FLATTENING * s2) * height_m
            + 3.0 / (a * a) * height_m * height_m)
}

/// The normal gravity vector `g^n = (0, 0, γ)` in NED, m/s² (it points down).
#[inline]
pub fn gravity_ned(latitude_rad: f64, height_m: f64) -> NedVector {
    NedVector::new(0.0, 0.0, normal_gravity(latitude_rad, height_m))
}

/// The Earth rate resolved in NED, `ω_ie^n = ω_ie (cos L, 0, −sin L)`, rad/s.
#[inline]
pub fn earth_rate_ned(latitude_rad: f64) -> NedVector {
    let (s, c) = latitude_rad.sin_cos();
    NedVector::new(EARTH_RATE_RAD_S * c, 0.0, -EARTH_RATE_RAD_S * s)
}

/// The transport rate `ω_en^n = (v_E/(R_N+h), −v_N/(R_M+h), −v_E tan L/(R_N+h))`, rad/s, of the NED
/// frame moving over the ellipsoid with velocity `velocity_ned` (m/s) at `position`.
#[inline]
pub fn transport_rate_ned(position: &Geodetic, velocity_ned: NedVector) -> NedVector {
    let (s, c) = position.latitude_rad.sin_cos();
    let r = radii_from_sin(s);
    transport_rate(velocity_ned, &r, position.height_m, s / c)
}

#[inline]
pub(crate) fn transport_rate(v: NedVector, r: &Radii, h: f64, tan_lat: f64) -> NedVector {
    let rn_h = r.prime_vertical_m + h;
    let rm_h = r.meridian_m + h;
    NedVector::new(v.y() / rn_h, -v.x() / rm_h, -v.y() * tan_lat / rn_h)
}

/// The horizontal position error of the paper's eq. 19 in nautical miles:
/// `sqrt((ΔL·a)² + (Δλ·a·cos L)²) / 1852`, with `a` the WGS-84 semi-major axis (R = a),
/// `L` the true latitude, and `Δλ` wrapped to (−π, π].
#[inline]
pub fn position_error_nmi(truth: &Geodetic, computed: &Geodetic) -> f64 {
    let (north_m, east_m) = position_error_m(truth, computed);
    north_m.hypot(east_m) / NAUTICAL_MILE_M
}

/// The north and east components of the eq. 19 position error, m (computed minus truth, on a
/// sphere of radius `a` as eq. 19 does).
#[inline]
pub fn position_error_m(truth: &Geodetic, computed: &Geodetic) -> (f64, f64) {
    use std::f64::consts::{PI, TAU};
    let d_lat = computed.latitude_rad - truth.latitude_rad;
    let mut d_lon = (computed.longitude_rad - truth.longitude_rad) % TAU;
    if d_lon > PI {
        d_lon -= TAU;
    } else if d_lon <= -PI {
        d_lon += TAU;
    }
    (
        d_lat * SEMI_MAJOR_AXIS_M,
        d_lon * SEMI_MAJOR_AXIS_M * truth.latitude_rad.cos(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn gravity_matches_wgs84_equator_and_pole() {
        // NIMA TR8350.2 Table 3.4 values: γ_e = 9.7803253359, γ_p = 9.8321849378 m/s². At the
        // pole we evaluate a hair inside 90° (1e-9 rad), which changes γ by < 1e-16.
        assert_relative_eq!(normal_gravity(0.0, 0.0), 9.780_325_335_9, epsilon = 1e-12);
        let pole = std::f64::consts::FRAC_PI_2 - 1e-9;
        assert_relative_eq!(normal_gravity(pole, 0.0), 9.832_184_937_8, epsilon = 1e-9);
    }

    #[test]
    fn free_air_gradient_is_about_3_086e_minus_6_per_metre() {
        // The textbook free-air gradient is −0.3086 mGal/m at mid-latitudes; 1 km up changes γ by
        // about −3.086e-3 m/s². The second-order term contributes ~1.4e-6, within the 2e-5 band.
        let l = 45f64.to_radians();
        let d = normal_gravity(l, 1000.0) - normal_gravity(l, 0.0);
        assert!((d + 3.086e-3).abs() < 2e-5, "gradient {d}");
    }

    #[test]
    fn radii_at_equator_and_pole() {
        // Closed forms: R_M(0) = a(1 − e²), R_N(0) = a, R_M(90°) = R_N(90°) = a/√(1 − e²).
        let r0 = radii(0.0);
        assert_relative_eq!(r0.meridian_m, 6_335_439.327, epsilon = 1e-3);
        assert_relative_eq!(r0.prime_vertical_m, SEMI_MAJOR_AXIS_M, epsilon = 1e-9);
        let rp = radii(std::f64::consts::FRAC_PI_2);
        assert_relative_eq!(rp.meridian_m, 6_399_593.626, epsilon = 1e-3);
        assert_relative_eq!(rp.prime_vertical_m, 6_399_593.626, epsilon = 1e-3);
    }

    #[test]
    fn gravity_at_45_degrees_and_at_the_default_place() {
        // Independent check: the GRS80 series γ_e(1 + 0.0053024 sin²L − 0.0000058 sin²2L) with
        // the WGS-84 γ_e truncates the closed formula at about 0.05 mGal (< 1e-6 m/s²).
        for deg in [10.0f64, 45.0, 45.78, 70.0] {
            let l = deg.to_radians();
            let series = GRAVITY_EQUATOR_M_S2
                * (1.0 + 0.005_302_4 * l.sin().powi(2) - 0.000_005_8 * (2.0 * l).sin().powi(2));
            assert!((normal_gravity(l, 0.0) - series).abs() < 1e-6, "{deg}°");
        }
        // At 45.78° N the latitude term adds ≈ γ_e·k·sin 2L·ΔL ≈ +7.05e-4 to the 45° value and
        // 150 m of free air −4.63e-4, giving ≈ 9.80644.
        let p = Geodetic::harbin();
        let g = normal_gravity(p.latitude_rad(), p.height_m());
        assert!((g - 9.806_44).abs() < 2e-5, "g = {g}");
    }

    #[test]
    fn rejects_poles_and_non_finite() {
        assert!(matches!(
            Geodetic::from_degrees(90.0, 0.0, 0.0),
            Err(SinsError::InvalidLatitude { .. })
        ));
        assert!(Geodetic::from_degrees(-90.0, 0.0, 0.0).is_err());
        assert!(Geodetic::from_degrees(f64::NAN, 0.0, 0.0).is_err());
        assert!(Geodetic::from_degrees(10.0, f64::INFINITY, 0.0).is_err());
        assert!(Geodetic::from_degrees(10.0, 0.0, 1e7).is_err());
        assert!(Geodetic::from_degrees(89.999, 0.0, 0.0).is_ok());
    }

    #[test]
    fn eq19_error_of_one_arcminute_of_latitude() {
        // One arc-minute of latitude on a sphere of radius a is a·π/10800 = 1855.3 m = 1.00180 nmi
        // (not exactly 1 nmi because a > the mean radius the mile was defined from).
        let t = Geodetic::harbin();
        let c = Geodetic::new(
            t.latitude_rad() + (1.0f64 / 60.0).to_radians(),
            t.longitude_rad(),
            150.0,
        )
        .unwrap();
        assert_relative_eq!(position_error_nmi(&t, &c), 1.001_80, epsilon = 1e-5);
        // Longitude wraps: +359.99° is −0.01°.
        let w = Geodetic::new(
            t.latitude_rad(),
            t.longitude_rad() + 359.99f64.to_radians(),
            150.0,
        )
        .unwrap();
        let e = 0.01f64.to_radians() * SEMI_MAJOR_AXIS_M * t.latitude_rad().cos() / 1852.0;
        assert_relative_eq!(position_error_nmi(&t, &w), e, epsilon = 1e-9);
    }
}
