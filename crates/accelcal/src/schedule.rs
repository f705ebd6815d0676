//! Orientation schedules: the paper's 24-position turntable sequence and random orientations
//! (docs/reproduction.md, The data). Each orientation is the true specific force A in g, in the
//! reference frame.

use nalgebra::Vector3;
use rand::Rng;
use rand_distr::StandardNormal;
use std::f64::consts::FRAC_1_SQRT_2;
use std::fmt;
use std::str::FromStr;

/// The 24 positions of §7.1: x-, y- then z-axis north, each turned in 45° steps.
pub fn paper24() -> Vec<Vector3<f64>> {
    // (cos θ, sin θ) for θ = 0°, 45°, …, 315°, exact rather than from sin/cos rounding.
    const R: f64 = FRAC_1_SQRT_2;
    const TURN: [(f64, f64); 8] = [
        (1.0, 0.0),
        (R, R),
        (0.0, 1.0),
        (-R, R),
        (-1.0, 0.0),
        (-R, -R),
        (0.0, -1.0),
        (R, -R),
    ];
    let x_north = TURN.iter().map(|&(c, s)| Vector3::new(0.0, s, c));
    let y_north = TURN.iter().map(|&(c, s)| Vector3::new(-s, 0.0, c));
    let z_north = TURN.iter().map(|&(c, s)| Vector3::new(c, s, 0.0));
    x_north.chain(y_north).chain(z_north).collect()
}

/// `m` orientations uniform on the sphere (normalized Gaussian 3-vectors).
pub fn random<R: Rng>(m: usize, rng: &mut R) -> Vec<Vector3<f64>> {
    let mut out = Vec::with_capacity(m);
    while out.len() < m {
        let v = Vector3::new(
            rng.sample::<f64, _>(StandardNormal),
            rng.sample::<f64, _>(StandardNormal),
            rng.sample::<f64, _>(StandardNormal),
        );
        let norm = v.norm();
        if norm > 1e-9 {
            out.push(v / norm);
        }
    }
    out
}

/// Most positions of a random schedule: 100 000 fit in seconds, far beyond what a calibration
/// needs (the bound keeps `random:M` from exhausting memory).
pub const MAX_RANDOM_POSITIONS: usize = 100_000;

/// A schedule as named on the command line: `paper24` or `random:M`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Schedule {
    /// The paper's 24-position sequence.
    Paper24,
    /// M random orientations.
    Random(usize),
}

impl Schedule {
    /// The orientations (g); `rng` is used by random schedules only.
    pub fn orientations<R: Rng>(self, rng: &mut R) -> Vec<Vector3<f64>> {
        match self {
            Schedule::Paper24 => paper24(),
            Schedule::Random(m) => random(m, rng),
        }
    }
}

impl fmt::Display for Schedule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Schedule::Paper24 => f.write_str("paper24"),
            Schedule::Random(m) => write!(f, "random:{m}"),
        }
    }
}

impl FromStr for Schedule {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s == "paper24" {
            return Ok(Schedule::Paper24);
        }
        let m = s
            .strip_prefix("random:")
            .ok_or_else(|| format!("unknown schedule '{s}' (expected paper24 or random:M)"))?;
        match m.parse::<u64>() {
            Ok(m) if (1..=MAX_RANDOM_POSITIONS as u64).contains(&m) => {
                Ok(Schedule::Random(m as usize))
            }
            _ => Err(format!(
                "random:M takes a whole number of positions M from 1 to {MAX_RANDOM_POSITIONS},                  not '{m}'"
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper24_matches_the_independent_reference() {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../data/paper/reference_values.toml"
        ))
        .unwrap();
        let doc: toml::Table = text.parse().unwrap();
        let rows = doc["schedule_paper24"]["A"].as_array().unwrap();
        let ours = paper24();
        assert_eq!(rows.len(), 24);
        for (row, a) in rows.iter().zip(&ours) {
            for k in 0..3 {
                let want = row.as_array().unwrap()[k].as_float().unwrap();
                assert!((a[k] - want).abs() <= 1e-16, "{a:?} vs {row:?}"); // -0.0 == 0.0
            }
        }
    }

    #[test]
    fn schedule_names_round_trip() {
        assert_eq!("random:100".parse(), Ok(Schedule::Random(100)));
        assert_eq!(Schedule::Random(7).to_string(), "random:7");
        assert!("random:0".parse::<Schedule>().is_err());
        assert!("random:".parse::<Schedule>().is_err());
        assert!("random:100000".parse::<Schedule>().is_ok());
        for too_many in ["random:100001", "random:18446744073709551615", "random:1e9"] {
            let e = too_many.parse::<Schedule>().unwrap_err();
            assert!(e.contains("from 1 to 100000"), "{e}");
        }
    }
}
