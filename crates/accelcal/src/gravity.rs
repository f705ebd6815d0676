//! Local gravity and where its value came from: given, the default, or WGS-84 normal gravity
//! at a latitude and height (the `sins` crate's Earth model). The calibration file records the
//! origin as `g_source` (docs/formats.md).

use crate::error::{Error, Result};
use serde_json::{Value, json};

/// Where the local gravity of a calibration came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GravitySource {
    /// Nothing was given: the paper's 9.80655 m/s² ([`crate::calibration::G_LOCAL`]).
    Default,
    /// A value was given (`--g`).
    Given,
    /// WGS-84 normal gravity at a geodetic latitude and height.
    Latitude {
        /// Geodetic latitude, degrees (north positive).
        deg: f64,
        /// Height above the ellipsoid, m.
        height_m: f64,
    },
}

impl GravitySource {
    /// The `g_source` object of the calibration file.
    pub fn to_json(self) -> Value {
        match self {
            GravitySource::Default => json!({"from": "default"}),
            GravitySource::Given => json!({"from": "--g"}),
            GravitySource::Latitude { deg, height_m } => json!({
                "from": "latitude",
                "model": "WGS-84 normal gravity",
                "latitude_deg": deg,
                "height_m": height_m,
            }),
        }
    }

    /// The value `g` (m/s²) and this origin in words, e.g. "g = 9.79364 m/s² (WGS-84 normal
    /// gravity at latitude 30.5°, height 0 m)".
    pub fn describe(self, g: f64) -> String {
        let from = match self {
            GravitySource::Default => {
                "the default, the paper's; give --lat DEG [--height M] or --g for your place: g \
                 varies by 0.5 % over the Earth"
                    .to_string()
            }
            GravitySource::Given => "--g".to_string(),
            GravitySource::Latitude { deg, height_m } => {
                format!("WGS-84 normal gravity at latitude {deg}°, height {height_m} m")
            }
        };
        format!("g = {g} m/s² ({from})")
    }
}

/// WGS-84 normal gravity (m/s²) at geodetic latitude `deg` (degrees, strictly between −90
/// and 90) and height `height_m` above the ellipsoid (−10 km to 100 km); outside, an error.
pub fn normal_gravity_at(deg: f64, height_m: f64) -> Result<f64> {
    let place = sins::earth::Geodetic::from_degrees(deg, 0.0, height_m)
        .map_err(|e| Error::Data(format!("latitude {deg}°, height {height_m} m: {e}")))?;
    Ok(sins::earth::normal_gravity(
        place.latitude_rad(),
        place.height_m(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_gravity_at_the_equator_and_pole_is_the_published_one() {
        // Against Somigliana's closed formula at many places: tests/cli_core.rs, end to end.
        // Published (TR8350.2, Table 3.4): 9.7803253359 m/s² at the equator, 9.8321849378 at
        // the pole (reached within 1e-10 m/s² at 89.9999°).
        assert!((normal_gravity_at(0.0, 0.0).unwrap() - 9.780_325_335_9).abs() < 1e-12);
        assert!((normal_gravity_at(89.9999, 0.0).unwrap() - 9.832_184_937_8).abs() < 1e-9);
        assert!(normal_gravity_at(91.0, 0.0).is_err());
        assert!(normal_gravity_at(10.0, 2e5).is_err());
    }
}
