//! The magnetometer's part of a calibration (issue 24): the log's magnetometer readings and
//! the accelerometer's rests handed to [`crate::mag::fit`] after the accelerometer's fit.
//!
//! The readings are given as the fit weighs them best: every reading taken while the sensor
//! moved (a value held over several samples of a faster IMU counted once), and each rest as
//! its mean with its standard error (the rest's readings all lie at one point of the sphere,
//! so their mean carries what they carry). The noise is the magnetometer's own scatter within
//! the rests. A log whose magnetometer cannot be calibrated is refused with the fit's words
//! and the way out (`--no-mag`): the checks run before anything is written.

use super::{MagSettings, Messages};
use crate::calibration::Calibration;
use crate::detect::Interval;
use crate::error::{Error, Result};
use crate::io::log::Log;
use crate::mag::{MagCalibration, MagInput, MagOptions, MagRest, checks, ellipsoid};
use crate::model::Inverse;
use nalgebra::Vector3;

/// The magnetometer's readings of `log` split for the fit: the moving ones, and per rest of
/// `intervals` its mean and its number of distinct readings (None for a rest with no
/// reading), with the noise per axis pooled over the rests.
struct Split {
    moving: Vec<Vector3<f64>>,
    means: Vec<Option<Vector3<f64>>>,
    counts: Vec<usize>,
    noise: Vector3<f64>,
}

/// Whether `x` is a reading: no magnetometer reads exactly 0, 0, 0 in the Earth's field, and
/// a board sends that while its magnetometer is not ready, or when it has none.
pub(super) fn is_reading(x: &Vector3<f64>) -> bool {
    *x != Vector3::zeros()
}

fn split(mag: &[Vector3<f64>], intervals: &[Interval]) -> Split {
    let mut in_rest = vec![false; mag.len()];
    let mut means = Vec::with_capacity(intervals.len());
    let mut counts = Vec::with_capacity(intervals.len());
    let mut squares = Vector3::zeros();
    let mut dof = 0usize;
    for iv in intervals {
        in_rest[iv.start..iv.end].iter_mut().for_each(|r| *r = true);
        let part = || mag[iv.start..iv.end].iter().filter(|x| is_reading(x));
        let n = part().count();
        if n == 0 {
            means.push(None);
            counts.push(0);
            continue;
        }
        let mean = part().sum::<Vector3<f64>>() / n as f64;
        for x in part() {
            squares += (x - mean).component_mul(&(x - mean));
        }
        dof += n - 1;
        means.push(Some(mean));
        // A value held over several samples is one reading: the mean's standard error counts
        // the readings, not the samples.
        let held: Vec<&Vector3<f64>> = part().collect();
        counts.push(1 + held.windows(2).filter(|w| w[0] != w[1]).count());
    }
    let moving = mag
        .iter()
        .enumerate()
        .filter(|&(j, x)| !in_rest[j] && is_reading(x) && (j == 0 || mag[j - 1] != *x))
        .map(|(_, x)| *x)
        .collect();
    Split {
        moving,
        means,
        counts,
        noise: (squares / dof.max(1) as f64).map(f64::sqrt),
    }
}

/// The magnetometer's calibration from `log` (whose `mag` is Some) and the accelerometer's
/// calibration `cal` with the rests it used; an error that says what to do when the log
/// cannot support one.
pub(super) fn calibrate(
    log: &Log,
    intervals: &[Interval],
    cal: &Calibration,
    settings: &MagSettings,
    latitude_deg: Option<f64>,
    say: &mut Messages,
) -> Result<MagCalibration> {
    let mag = log
        .mag
        .as_deref()
        .ok_or_else(|| Error::Data("the log has no magnetometer columns".into()))?;
    if mag.len() != log.accel.len() {
        return Err(Error::File {
            file: log.file.clone(),
            message: format!(
                "{} magnetometer readings for {} accelerometer readings",
                mag.len(),
                log.accel.len()
            ),
        });
    }
    // Readings of exactly 0, 0, 0 are none (a magnetometer not ready yet): left out.
    let zeros = mag.iter().filter(|x| !is_reading(x)).count();
    let readings: std::borrow::Cow<[Vector3<f64>]> = if zeros == 0 {
        mag.into()
    } else {
        say.note(format!(
            "{zeros} magnetometer readings of exactly 0, 0, 0 (a magnetometer not ready yet)              are left out"
        ));
        mag.iter()
            .copied()
            .filter(is_reading)
            .collect::<Vec<_>>()
            .into()
    };
    // A clipped axis is judged on every reading: the rests' means would hide the pile.
    checks::saturation(&readings, ellipsoid::fit(&readings).as_ref()).map_err(refused)?;
    let parts = split(mag, intervals);
    // A noise-free magnetometer (simulated, or one whose readings are held constant) has no
    // scatter to weigh by: the fit then weighs by the scatter about its first estimate.
    let floor = 1e-12
        * parts
            .means
            .iter()
            .flatten()
            .map(|m| m.norm())
            .fold(0.0, f64::max);
    let noise = parts.noise.map(|s| s.max(floor));
    let inv = Inverse::new(&cal.coefficients)?;
    let mut rests = Vec::with_capacity(intervals.len());
    for (k, iv) in intervals.iter().enumerate() {
        let Some(mean) = parts.means[k] else {
            continue;
        };
        let a = inv.apply(&iv.mean)?;
        // The accelerometer's standard error carried through its calibration, per axis
        // across the direction.
        let moved = inv.apply(&(iv.mean + iv.se))? - a;
        rests.push(MagRest {
            up: a.normalize(),
            up_sigma: (moved.norm() / 3f64.sqrt() / a.norm()).max(1e-12),
            mean,
            mean_sigma: noise / (parts.counts[k] as f64).sqrt(),
            label: format!("the rest at {:.1}–{:.1} s", iv.t_start, iv.t_end),
        });
    }
    let mut samples = parts.moving.clone();
    let mut sigma = vec![noise; samples.len()];
    samples.extend(rests.iter().map(|r| r.mean));
    sigma.extend(rests.iter().map(|r| r.mean_sigma));
    let rests_used = rests.len();
    let input = MagInput {
        samples,
        sample_sigma: Some(sigma),
        rests,
    };
    let mut out = fit(&input, settings, "hand-held")?;
    let mirrored = out.fit.dip_deg < 0.0;
    match latitude_deg.filter(|lat| lat.abs() >= HEMISPHERE_LAT_DEG) {
        // The latitude says which way the field must point: a fit that finds it the other
        // way is the field reversed, that is a mirrored magnetometer.
        Some(lat) if mirrored == (lat > 0.0) => {
            out = reversed(out);
            say.note(format!(
                "the magnetometer's axes are a mirror image of the accelerometer's (one axis \
                 reversed, as on the LSM9DS1): at latitude {lat:.1}° the field points {} the \
                 horizon, so its sign is taken from there (det M < 0)",
                if lat > 0.0 { "below" } else { "above" }
            ));
        }
        Some(_) => {}
        None if mirrored => say.warn(format!(
            "the magnetometer's field points {:.1}° above the horizon: right south of the \
             magnetic equator; north of it, the magnetometer's axes are a mirror image of the \
             accelerometer's (one axis reversed, as on the LSM9DS1) and the field is reversed: \
             give --lat, which decides it",
            -out.fit.dip_deg
        )),
        None => {}
    }
    say.note(format!(
        "magnetometer: {} moving readings and {} rests; |m| scatters {:.2} % after calibration \
         ({:.1} % before), dip {:.3}° ± {:.3}°",
        parts.moving.len(),
        rests_used,
        100.0 * out.fit.magnitude_rms[1],
        100.0 * out.fit.magnitude_rms[0],
        out.fit.dip_deg,
        out.fit.dip_sd_deg
    ));
    Ok(out)
}

/// Beyond this latitude (deg) the field points below the horizon in the north and above it
/// in the south everywhere (the magnetic equator strays about 15° from the geographic one).
pub const HEMISPHERE_LAT_DEG: f64 = 30.0;

/// The calibration of a magnetometer whose field is the opposite of `c`'s: the dip-angle
/// invariant cannot tell them apart, and the fit takes the right-handed one. M and the dip
/// change sign; their 1σ and the spreads do not.
fn reversed(mut c: MagCalibration) -> MagCalibration {
    c.model.matrix = -c.model.matrix;
    c.fit.dip_deg = -c.fit.dip_deg;
    c
}

/// The magnetometer's calibration from a positions file's `shots` (issue 29): every shot a
/// rest, its accelerometer mean in `positions` calibrated by `cal`. A shot without standard
/// errors is weighed by the shots' scatter about the algebraic fit (for the magnetometer)
/// and about |a| = 1 g (for the accelerometer): with no noise given, the data say theirs.
pub(super) fn calibrate_shots(
    positions: &crate::positions::Positions,
    shots: &crate::io::MagShots,
    cal: &Calibration,
    settings: &MagSettings,
    say: &mut Messages,
) -> Result<MagCalibration> {
    let n = shots.means.len();
    let inv = Inverse::new(&cal.coefficients)?;
    let mut up = Vec::with_capacity(n);
    let mut up_sigma = Vec::with_capacity(n);
    for p in &positions.items {
        let a = inv.apply(&p.n)?;
        up.push(a);
        up_sigma.push(match p.se {
            Some(se) => Some((inv.apply(&(p.n + se))? - a).norm() / 3f64.sqrt() / a.norm()),
            None => None,
        });
    }
    // Without standard errors: the relative scatter of |a| about its mean stands for the
    // angle's noise per axis (an error along the direction moves |a| as much as one across
    // it moves the direction).
    let norms: Vec<f64> = up.iter().map(|a| a.norm()).collect();
    let mean_norm = norms.iter().sum::<f64>() / n.max(1) as f64;
    let scatter = (norms
        .iter()
        .map(|v| (v / mean_norm - 1.0).powi(2))
        .sum::<f64>()
        / n.saturating_sub(1).max(1) as f64)
        .sqrt();
    let mag_sigma = match &shots.se {
        Some(se) => se.clone(),
        None => vec![shot_noise(&shots.means); n],
    };
    let rests: Vec<MagRest> = (0..n)
        .map(|k| MagRest {
            up: up[k].normalize(),
            up_sigma: up_sigma[k].unwrap_or(scatter).max(1e-12),
            mean: shots.means[k],
            mean_sigma: mag_sigma[k],
            label: format!("the shot on line {}", shots.lines[k]),
        })
        .collect();
    let input = MagInput {
        samples: shots.means.clone(),
        sample_sigma: Some(mag_sigma),
        rests,
    };
    let out = fit(&input, settings, "shots")?;
    say.note(format!(
        "magnetometer: {n} shots{}; field strength spread {:.3} % after calibration ({:.2} % \
         before), dip {:.2}° ± {:.2}°, dip spread {:.3}° after ({:.2}° before)",
        if shots.se.is_some() {
            ""
        } else {
            " without smx, smy, smz (their noise taken from their scatter)"
        },
        100.0 * out.fit.magnitude_rms[1],
        100.0 * out.fit.magnitude_rms[0],
        out.fit.dip_deg,
        out.fit.dip_sd_deg,
        out.fit.dip_spread_deg[1],
        out.fit.dip_spread_deg[0],
    ));
    Ok(out)
}

/// The shots' noise per axis when the file gives none: their RMS distance from the
/// algebraic ellipsoid (with its nine coefficients' degrees of freedom taken off), in each
/// axis' raw units, floored at 1e-12 of the field so that noise-free shots still weigh.
fn shot_noise(means: &[Vector3<f64>]) -> Vector3<f64> {
    let floor = 1e-12 * means.iter().map(|m| m.norm()).fold(0.0, f64::max);
    let Some(e) = ellipsoid::fit(means) else {
        // No ellipsoid: the fit refuses these shots in its own words.
        return Vector3::repeat(floor.max(f64::MIN_POSITIVE));
    };
    let Some(m) = e.correction.try_inverse() else {
        return Vector3::repeat(floor.max(f64::MIN_POSITIVE));
    };
    let squares: f64 = means
        .iter()
        .map(|x| ((e.correction * (x - e.offset)).norm() - 1.0).powi(2))
        .sum();
    let dof = means.len().saturating_sub(9).max(1) as f64;
    let relative = (squares / dof).sqrt();
    Vector3::from_fn(|i, _| (relative * m.row(i).norm()).max(floor))
}

/// [`crate::mag::fit`] of `input` with the settings' unit and field strength, its refusal
/// with the way out.
fn fit(input: &MagInput, settings: &MagSettings, method: &str) -> Result<MagCalibration> {
    let options = MagOptions {
        unit: settings.unit.clone(),
        field_strength_ut: settings.field_strength_ut,
        method: method.into(),
    };
    crate::mag::fit(input, &options).map_err(refused)
}

/// The fit's refusal, with the way to calibrate without the magnetometer.
fn refused(e: Error) -> Error {
    let way_out = "(give --no-mag to calibrate the accelerometer and gyroscope without it)";
    match e {
        Error::Refused(m) => Error::Refused(format!("magnetometer: {m} {way_out}")),
        Error::Data(m) => Error::Data(format!("magnetometer: {m} {way_out}")),
        Error::Computation(m) => Error::Computation(format!("magnetometer: {m} {way_out}")),
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A magnetometer at a quarter of the IMU's rate: each reading held over four samples.
    #[test]
    fn held_readings_count_once() {
        let readings: Vec<Vector3<f64>> = (0..40)
            .map(|j| Vector3::new(f64::from(j / 4), f64::from(j / 4 % 2), 1.0))
            .collect();
        let rest = Interval {
            start: 8,
            end: 24,
            t_start: 0.08,
            t_end: 0.24,
            mean: Vector3::zeros(),
            se: Vector3::zeros(),
        };
        let parts = split(&readings, &[rest]);
        // 16 samples of the rest hold 4 readings; the 24 moving samples hold 6.
        assert_eq!(parts.counts, vec![4]);
        assert_eq!(parts.moving.len(), 6);
        assert_eq!(parts.means[0], Some(Vector3::new(3.5, 0.5, 1.0)));
    }

    /// Readings of exactly 0, 0, 0 (a magnetometer not ready yet) are no readings: not in a
    /// rest's mean or count, nor among the moving ones; a rest of nothing else has no mean.
    #[test]
    fn zero_readings_are_left_out() {
        let mut readings: Vec<Vector3<f64>> = (0..40)
            .map(|j| Vector3::new(f64::from(j), 2.0, 1.0))
            .collect();
        for r in &mut readings[..12] {
            *r = Vector3::zeros();
        }
        let interval = |start: usize, end: usize| Interval {
            start,
            end,
            t_start: 0.0,
            t_end: 0.0,
            mean: Vector3::zeros(),
            se: Vector3::zeros(),
        };
        let parts = split(
            &readings,
            &[interval(0, 8), interval(8, 16), interval(30, 40)],
        );
        assert_eq!(parts.means[0], None);
        // 12..16 are readings: their mean is (13.5, 2, 1).
        assert_eq!(parts.means[1], Some(Vector3::new(13.5, 2.0, 1.0)));
        assert_eq!(parts.counts, vec![0, 4, 10]);
        // The moving samples 16..30, none of them zero.
        assert_eq!(parts.moving.len(), 14);
    }
}
