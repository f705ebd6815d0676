//! Local gravity, stated (docs/commands.md, Local gravity): `--g`, or WGS-84 normal gravity at
//! `--lat` (and `--height`), or the default; the value used and where it came from are printed
//! and recorded in the calibration file as `g_source`.

use crate::output::usage;
use accelcal::strategy::direct::G_LOCAL;
use serde_json::{Value, json};

/// Options that set local gravity.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct GravityArgs {
    /// Local gravity in m/s² (what 1 g means when the calibration is applied). Default: WGS-84
    /// normal gravity at --lat, else 9.80655 (the paper's).
    #[arg(long = "g")]
    pub g: Option<f64>,
    /// Latitude of the place of the calibration, degrees (north positive): g is WGS-84
    /// normal gravity there.
    #[arg(long, allow_hyphen_values = true)]
    pub lat: Option<f64>,
    /// Height above the WGS-84 ellipsoid in m, with --lat (default 0).
    #[arg(long, allow_hyphen_values = true)]
    pub height: Option<f64>,
}

/// Where the value of g came from.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Source {
    /// Nothing was given: the paper's 9.80655 m/s².
    #[default]
    Default,
    /// `--g`.
    Given,
    /// WGS-84 normal gravity at a latitude (degrees) and height (m).
    Latitude {
        /// Geodetic latitude, degrees.
        deg: f64,
        /// Height above the ellipsoid, m.
        height_m: f64,
    },
}

/// The local gravity a command uses, and where it came from.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Gravity {
    /// Local gravity, m/s².
    pub g: f64,
    /// Where it came from.
    pub source: Source,
}

impl GravityArgs {
    /// These options as given, for a command run on the user's behalf.
    pub fn forwarded(&self) -> Vec<String> {
        let given = [
            ("--g", self.g),
            ("--lat", self.lat),
            ("--height", self.height),
        ];
        given
            .into_iter()
            .filter_map(|(flag, v)| v.map(|v| [flag.to_string(), v.to_string()]))
            .flatten()
            .collect()
    }

    /// The gravity these options give; --g with --lat, or --height alone, is an error of use.
    pub fn resolve(&self) -> anyhow::Result<Gravity> {
        match (self.g, self.lat, self.height) {
            (Some(_), Some(_), _) => usage("give --g or --lat, not both"),
            (_, None, Some(_)) => usage("--height goes with --lat"),
            (Some(g), None, None) => Ok(Gravity {
                g,
                source: Source::Given,
            }),
            (None, Some(deg), height) => {
                let height_m = height.unwrap_or(0.0);
                let place = match sins::earth::Geodetic::from_degrees(deg, 0.0, height_m) {
                    Ok(p) => p,
                    Err(e) => return usage(format!("--lat/--height: {e}")),
                };
                Ok(Gravity {
                    g: sins::earth::normal_gravity(place.latitude_rad(), place.height_m()),
                    source: Source::Latitude { deg, height_m },
                })
            }
            (None, None, None) => Ok(Gravity {
                g: G_LOCAL,
                source: Source::Default,
            }),
        }
    }
}

impl Gravity {
    /// The value and its origin in words, e.g. "g = 9.793806 m/s² (WGS-84 normal gravity at
    /// 30.53°, 20 m)".
    pub fn describe(&self) -> String {
        let from = match self.source {
            Source::Default => {
                "the default, the paper's; give --lat DEG [--height M] or --g for your place: g \
                 varies by 0.5 % over the Earth"
                    .to_string()
            }
            Source::Given => "--g".to_string(),
            Source::Latitude { deg, height_m } => {
                format!("WGS-84 normal gravity at latitude {deg}°, height {height_m} m")
            }
        };
        format!("g = {} m/s² ({from})", self.g)
    }

    /// The calibration file's `g_source` object (docs/formats.md).
    pub fn to_json(self) -> Value {
        match self.source {
            Source::Default => json!({"from": "default"}),
            Source::Given => json!({"from": "--g"}),
            Source::Latitude { deg, height_m } => json!({
                "from": "latitude",
                "model": "WGS-84 normal gravity",
                "latitude_deg": deg,
                "height_m": height_m,
            }),
        }
    }

    /// Records where g came from in the calibration file's JSON `v`.
    pub fn record(&self, v: &mut Value) {
        v["g_source"] = self.to_json();
    }
}

/// Says on stderr which g the calibration file `path` makes a command use.
pub fn say_from_file(cal: &accelcal::Calibration, path: &std::path::Path) {
    eprintln!(
        "accelcal: g = {} m/s² (from {})",
        cal.g_local,
        path.display()
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(lat: f64, height: Option<f64>) -> f64 {
        let args = GravityArgs {
            g: None,
            lat: Some(lat),
            height,
        };
        args.resolve().unwrap().g
    }

    #[test]
    fn latitude_gives_wgs84_normal_gravity() {
        // Against Somigliana's closed formula at many places: tests/cli_core.rs, end to end.
        // Published (TR8350.2, Table 3.4): 9.7803253359 m/s² at the equator, 9.8321849378 at
        // the pole (reached within 1e-10 m/s² at 89.9999°).
        assert!((at(0.0, None) - 9.780_325_335_9).abs() < 1e-12);
        assert!((at(89.9999, None) - 9.832_184_937_8).abs() < 1e-9);
        // Wuhan (30.5° N): 0.13 % below the default.
        assert!((at(30.5, None) / G_LOCAL - 1.0 + 1.3e-3).abs() < 1e-4);
    }

    #[test]
    fn conflicting_or_impossible_places_are_errors_of_use() {
        let both = GravityArgs {
            g: Some(9.8),
            lat: Some(10.0),
            height: None,
        };
        assert!(both.resolve().is_err());
        let alone = GravityArgs {
            height: Some(10.0),
            ..GravityArgs::default()
        };
        assert!(alone.resolve().is_err());
        let pole = GravityArgs {
            lat: Some(91.0),
            ..GravityArgs::default()
        };
        assert!(pole.resolve().is_err());
        let default = GravityArgs::default().resolve().unwrap();
        assert_eq!((default.g, default.source), (G_LOCAL, Source::Default));
        assert!(default.describe().contains("--lat"));
    }
}
