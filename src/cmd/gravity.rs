//! Local gravity as options (docs/commands.md, Local gravity): `--g`, or WGS-84 normal
//! gravity at `--lat` (and `--height`), or the default ([`accelcal::gravity`]).

use crate::output::usage;
use accelcal::gravity::{GravitySource, normal_gravity_at};
use accelcal::strategy::direct::G_LOCAL;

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

impl GravityArgs {
    /// These options as given, for the command that calibrates a log later.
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

    /// The local gravity (m/s²) these options give and where it came from; --g with --lat,
    /// --height alone, or an impossible place is an error of use.
    pub fn resolve(&self) -> anyhow::Result<(f64, GravitySource)> {
        match (self.g, self.lat, self.height) {
            (Some(_), Some(_), _) => usage("give --g or --lat, not both"),
            (_, None, Some(_)) => usage("--height goes with --lat"),
            (Some(g), None, None) => Ok((g, GravitySource::Given)),
            (None, Some(deg), height) => {
                let height_m = height.unwrap_or(0.0);
                match normal_gravity_at(deg, height_m) {
                    Ok(g) => Ok((g, GravitySource::Latitude { deg, height_m })),
                    Err(e) => usage(format!("--lat/--height: {e}")),
                }
            }
            (None, None, None) => Ok((G_LOCAL, GravitySource::Default)),
        }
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
        let (g, source) = GravityArgs::default().resolve().unwrap();
        assert_eq!((g, source), (G_LOCAL, GravitySource::Default));
        assert!(source.describe(g).contains("--lat"));
        let wuhan = GravityArgs {
            lat: Some(30.5),
            height: Some(20.0),
            ..GravityArgs::default()
        };
        let (g, _) = wuhan.resolve().unwrap();
        assert!((g / G_LOCAL - 1.0 + 1.32e-3).abs() < 1e-4, "{g}");
    }
}
