//! The gyroscope's part of a calibration (issue 20): its fit after the accelerometer's, the
//! unit named checked against the scale the data give, and the fit judged before it is kept.
//! A gyroscope fit that fails its judgement is left out with a warning that names the likely
//! causes; the accelerometer's calibration stands.

use super::{GyroSettings, Messages};
use crate::error::Error;
use crate::gyro::GyroOutcome;
use crate::gyro::unit::{GyroUnit, MAX_BIAS_DEG_S, UNIT_TOLERANCE, implied_unit, significant};
use std::f64::consts::PI;

/// A fit that leaves an RMS direction error above this (deg) is refused: a MEMS gyroscope
/// fitted on hand-held turns leaves 0.05–0.5° (docs/gyro.md, measured), a wrong unit, clock or
/// axis order tens of degrees.
pub const MAX_AFTER_DEG: f64 = 2.0;
/// A fit must also divide the RMS direction error before it (the raw rate at the data's
/// scale, no bias removed) by at least this …
pub const MIN_GAIN: f64 = 2.0;
/// … unless it is below this already (deg): a gyroscope that needed little calibration.
pub const GOOD_AFTER_DEG: f64 = 0.5;

/// What a failed gyroscope fit usually comes from, for the warning.
const CAUSES: &str = "likely causes: the gyroscope's unit (--gyro-unit), a time column not in \
                      seconds or the sample period given as --rate, the axis order (--columns), \
                      or a \"rest\" during which the sensor moved";

/// Why the fit of `out` cannot be kept, if it cannot.
pub fn judge(out: &GyroOutcome) -> Option<String> {
    let [before, after] = out.calibration.fit.rms_direction_error_deg;
    let refused =
        !(after <= MAX_AFTER_DEG) || (after > GOOD_AFTER_DEG && !(after * MIN_GAIN <= before));
    refused.then(|| {
        format!(
            "the gyroscope's fit leaves an RMS direction error of {after:.2}° ({before:.2}° \
             before it; a sound fit leaves less than {MAX_AFTER_DEG}° and halves it)"
        )
    })
}

/// Names the unit of a fitted gyroscope (`auto` takes the one the data imply) and says when
/// the data contradict the unit given; then judges the fit. None when it is left out.
pub(super) fn checked(
    mut out: GyroOutcome,
    settings: &GyroSettings,
    say: &mut Messages,
) -> Option<GyroOutcome> {
    for w in &out.warnings {
        say.warn(w.clone());
    }
    let k = out.calibration.model.scale.mean();
    let implied = implied_unit(k);
    if let Some(why) = judge(&out) {
        say.warn(format!(
            "gyroscope part left out, the accelerometer's calibration is written without it: \
             {why}; {CAUSES}"
        ));
        return None;
    }
    let cal = &mut out.calibration;
    match GyroUnit::parse(&settings.unit) {
        GyroUnit::Auto => {
            cal.unit = match implied.as_str() {
                "rad/s" | "deg/s" => implied.clone(),
                _ => "count".into(),
            };
            say.note(format!(
                "gyroscope unit {} (--gyro-unit auto: the turns give {} raw units per rad/s, \
                 {implied})",
                cal.unit,
                significant(k, 4)
            ));
        }
        GyroUnit::Known { name, scale } => {
            if !((k / scale - 1.0).abs() <= UNIT_TOLERANCE) {
                say.warn(format!(
                    "the turns give the gyroscope {} raw units per rad/s, not the {} of \
                     --gyro-unit {name}: the data imply {implied} (give --gyro-unit auto, or \
                     the right unit)",
                    significant(k, 4),
                    significant(scale, 4)
                ));
            }
            let bias_deg_s = cal.model.bias.amax() / scale * 180.0 / PI;
            if bias_deg_s > MAX_BIAS_DEG_S {
                say.warn(format!(
                    "a rest bias of {bias_deg_s:.0} °/s is implausible for --gyro-unit {name} \
                     (beyond ±{MAX_BIAS_DEG_S} °/s): the data imply {implied}"
                ));
            }
        }
        GyroUnit::Named(_) => {}
    }
    Some(out)
}

/// A gyroscope fit that failed outright (too few rests left by its stillness test, turns about
/// too few axes, …) is left out as a failed judgement is: the accelerometer's calibration stands.
pub(super) fn failed(e: Error, say: &mut Messages) -> Option<GyroOutcome> {
    say.warn(format!(
        "gyroscope part left out, the accelerometer's calibration is written without it: {e}; \
         {CAUSES}"
    ));
    None
}

/// What the refusal of a log with a gyroscope adds (issue 20, item 3): how many rests the
/// detector keeps with the gyroscope's tests (its trim of a rest's edges) and how many the
/// accelerometer alone keeps, which is what `--no-gyro` would calibrate on; the most over the
/// threshold factors `opts.ks`, as rests and as distinct orientations.
pub(super) fn without_gyro_note(
    log: &mut crate::io::log::Log,
    opts: &crate::detect::DetectOptions,
) -> crate::error::Result<String> {
    use crate::detect::{Detector, positions_of};
    let most = |log: &crate::io::log::Log| -> crate::error::Result<(usize, usize)> {
        let detector = Detector::new(log, opts)?;
        Ok(opts.ks.iter().fold((0, 0), |(rests, poses), &k| {
            let kept = detector.detect(k).kept;
            let orientations = positions_of(&kept).distinct_orientations();
            (rests.max(kept.len()), poses.max(orientations))
        }))
    };
    let (with, with_poses) = most(log)?;
    // The accelerometer alone: the gyroscope taken out for the look and put back (a copy of
    // the log would double the memory of a long one).
    let gyro = log.gyro.take();
    let alone = most(log);
    log.gyro = gyro;
    let (without, without_poses) = alone?;
    let verdict = if without_poses > with_poses {
        "so the gyroscope's tests cost the accelerometer poses: try --no-gyro, or hold each pose \
         stiller"
    } else {
        "so the gyroscope is not the cause, and --no-gyro would not help: hold more poses"
    };
    Ok(format!(
        "With the gyroscope's stillness tests the detector keeps at most {with} rests in \
         {with_poses} distinct orientations; the accelerometer alone (--no-gyro) keeps at most \
         {without} in {without_poses}, {verdict}"
    ))
}
