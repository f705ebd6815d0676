//! What a real sensor can read (docs/noise.md, Plausibility): the bounds that catch a wrong
//! unit before any statistics are computed on it, each refusal naming the unit the data
//! imply. Accelerometer at rest: |a| is 1 g. Gyroscope at rest: its bias and the Earth's rate,
//! far below 1 rad/s. Noise densities: between the best navigation-grade sensors and the
//! noisiest MEMS, with a wide margin on both sides. The sampling rate's bounds are in
//! [`crate::io::clock::RATE_RANGE_HZ`].

/// Standard gravity (m/s²): what a datasheet's "g" means.
pub const STANDARD_G: f64 = 9.80665;

/// A mean |a| at rest within this factor of 1 g is an accelerometer in the unit given
/// (gravity varies by 0.5 % over the Earth; the rest is an uncalibrated sensor's scale and
/// bias, a few % at most).
pub const ONE_G_TOLERANCE: (f64, f64) = (0.7, 1.3);

/// Largest mean rotation rate at rest (rad/s): the Earth turns at 7.3e-5 rad/s and a MEMS
/// gyroscope's bias is a few °/s (0.05 rad/s); a reading above 1 rad/s (57 °/s) at rest is the
/// wrong unit.
pub const GYRO_REST_MAX_RAD_S: f64 = 1.0;

/// Largest zero-rate offset of a MEMS gyroscope (°/s) in the datasheets: a reading that is
/// this small in °/s but too large in rad/s is in °/s.
const GYRO_BIAS_MAX_DEG_S: f64 = 10.0;

/// Accelerometer white noise densities of real sensors (m/s²/√Hz): from 0.01 µg/√Hz (below
/// the best quartz and servo accelerometers, about 1 µg/√Hz) to 10 mg/√Hz (above the noisiest
/// MEMS, about 0.4 mg/√Hz).
pub const ACCEL_DENSITY: (f64, f64) = (1e-7, 0.1);

/// Gyroscope white noise densities of real sensors (rad/s/√Hz): from 3e-5 °/√h (below the
/// best ring-laser gyroscopes, about 5e-4 °/√h) to 0.57 °/s/√Hz (above the noisiest MEMS,
/// about 0.03 °/s/√Hz).
pub const GYRO_DENSITY: (f64, f64) = (1e-8, 1e-2);

/// An error in words unless `raw`, the mean |a| of a resting accelerometer in the unit
/// `unit` of `scale` m/s² (m/s^2: 1, g: 9.80665), is about 1 g; the message says which unit
/// the number suggests, and `counts` what to do with raw counts.
pub fn accel_at_rest(raw: f64, scale: f64, unit: &str, counts: &str) -> Result<(), String> {
    let near_1g = |ms2: f64| (ONE_G_TOLERANCE.0..=ONE_G_TOLERANCE.1).contains(&(ms2 / STANDARD_G));
    let ms2 = raw * scale;
    if near_1g(ms2) {
        return Ok(());
    }
    let probable = if ms2 < 0.1 * STANDARD_G {
        "near zero, as a gyroscope's rates are at rest: if these columns are a gyroscope, name \
         them wx, wy, wz (--columns)"
            .to_string()
    } else if near_1g(raw * STANDARD_G) {
        "the readings are in g: give --unit g".to_string()
    } else if near_1g(raw) {
        "the readings are in m/s²: give --unit m/s^2".to_string()
    } else {
        format!("the readings look like raw counts ({raw:.0} per g if they are): {counts}")
    };
    let read = if scale == 1.0 {
        format!("{raw:.4} m/s²,")
    } else {
        format!("{raw:.4} {unit}, {ms2:.4} m/s²,")
    };
    Err(format!(
        "the mean |a| at rest is {read} not about 9.8 m/s²: {probable}"
    ))
}

/// What [`accel_at_rest`] says of a calibration's declared unit: an error when its scale
/// factors (`k_mean`, raw units per g) contradict a unit of m/s² or g, a warning when a unit
/// of counts (anything else) has the scale of m/s² or g.
pub fn calibration_unit(k_mean: f64, unit: &str) -> Result<Option<String>, String> {
    let counts = "give their unit with --unit (e.g. --unit count)";
    match unit {
        "m/s^2" | "m/s2" | "m/s²" => accel_at_rest(k_mean, 1.0, "m/s^2", counts).map(|_| None),
        "g" => accel_at_rest(k_mean, STANDARD_G, "g", counts).map(|_| None),
        _ => {
            let near =
                |one_g: f64| (ONE_G_TOLERANCE.0..=ONE_G_TOLERANCE.1).contains(&(k_mean / one_g));
            Ok([(1.0, "g"), (STANDARD_G, "m/s^2")]
                .into_iter()
                .find(|&(one_g, _)| near(one_g))
                .map(|(_, u)| {
                    format!(
                        "1 g reads {k_mean:.4} {unit}: the readings look like {u}, not raw \
                         counts; give --unit {u} so that the calibration file says so"
                    )
                }))
        }
    }
}

/// An error in words unless `mean_rate`, the mean rotation rate (rad/s) of a resting
/// gyroscope whose readings were `raw_mean` in the unit `unit`, is below
/// [`GYRO_REST_MAX_RAD_S`]; the message names the unit the readings are probably in.
pub fn gyro_at_rest(mean_rate: f64, raw_mean: f64, unit: &str) -> Result<(), String> {
    if mean_rate <= GYRO_REST_MAX_RAD_S {
        return Ok(());
    }
    let probable = if raw_mean <= GYRO_BIAS_MAX_DEG_S && unit != "deg/s" {
        format!("the readings are probably in deg/s ({raw_mean:.3} °/s): give --gyro-unit deg/s")
    } else {
        "the readings are probably raw counts (LSB): convert them to rad/s or deg/s first with \
         the datasheet's sensitivity (e.g. 131 counts per °/s at ±250 °/s)"
            .to_string()
    };
    Err(format!(
        "the gyroscope reads {mean_rate:.4} rad/s ({:.1} °/s) at rest as read in {unit}: a \
         gyroscope at rest reads its bias and the Earth's rate, far below {GYRO_REST_MAX_RAD_S} \
         rad/s; {probable}",
        mean_rate.to_degrees()
    ))
}

/// An error in words unless the white noise density `n` of `sensor` ("accelerometer" or
/// "gyroscope", in SI units per √Hz) lies within the range of real sensors; `resolved` is
/// false when `n` is only a 2σ upper limit (then only a limit below the range is refused).
pub fn noise_density(sensor: &str, n: f64, resolved: bool) -> Result<(), String> {
    let ((lo, hi), unit) = if sensor == "accelerometer" {
        (ACCEL_DENSITY, "m/s²/√Hz")
    } else {
        (GYRO_DENSITY, "rad/s/√Hz")
    };
    if n < lo {
        return Err(format!(
            "the {sensor}'s white noise density is {n:.3e} {unit}, below any real sensor's \
             ({lo:.0e}): the readings barely change (a stuck sensor, a repeated value, or \
             readings scaled down by a wrong unit)"
        ));
    }
    if resolved && n > hi {
        return Err(format!(
            "the {sensor}'s white noise density is {n:.3e} {unit}, above any real sensor's \
             ({hi:.0e}): check the unit of the readings and the rate (--rate is in Hz, not the \
             sampling period)"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wrong_accelerometer_unit_is_named() {
        assert!(accel_at_rest(9.79, 1.0, "m/s^2", "").is_ok());
        assert!(accel_at_rest(1.01, STANDARD_G, "g", "").is_ok());
        let g = accel_at_rest(1.0, 1.0, "m/s^2", "").unwrap_err();
        assert!(g.contains("--unit g"), "{g}");
        let ms2 = accel_at_rest(9.81, STANDARD_G, "g", "").unwrap_err();
        assert!(ms2.contains("--unit m/s^2"), "{ms2}");
        let counts = accel_at_rest(16384.0, STANDARD_G, "g", "").unwrap_err();
        assert!(counts.contains("raw counts (16384 per g"), "{counts}");
        let gyro = accel_at_rest(0.012, 1.0, "m/s^2", "").unwrap_err();
        assert!(gyro.contains("gyroscope"), "{gyro}");
    }

    #[test]
    fn a_calibration_unit_that_contradicts_its_scale_is_named() {
        assert_eq!(calibration_unit(9.81, "m/s^2"), Ok(None));
        assert!(
            calibration_unit(16384.0, "m/s^2")
                .unwrap_err()
                .contains("--unit")
        );
        assert!(
            calibration_unit(9.81, "g")
                .unwrap_err()
                .contains("--unit m/s^2")
        );
        assert_eq!(calibration_unit(701.9, "pulse"), Ok(None));
        let w = calibration_unit(1.002, "pulse").unwrap().unwrap();
        assert!(w.contains("--unit g"), "{w}");
    }

    #[test]
    fn a_gyroscope_turning_at_rest_is_a_unit_error() {
        assert!(gyro_at_rest(0.05, 0.05, "rad/s").is_ok());
        let counts = gyro_at_rest(28.0, 28.0, "rad/s").unwrap_err();
        assert!(counts.contains("raw counts") && counts.contains("28.0000 rad/s"));
        let deg = gyro_at_rest(3.0, 3.0, "rad/s").unwrap_err();
        assert!(deg.contains("--gyro-unit deg/s"), "{deg}");
        let deg_counts = gyro_at_rest(2.0, 114.6, "deg/s").unwrap_err();
        assert!(deg_counts.contains("raw counts"), "{deg_counts}");
    }

    #[test]
    fn densities_outside_real_sensors_are_refused() {
        assert!(noise_density("accelerometer", 2e-3, true).is_ok());
        assert!(noise_density("accelerometer", 0.4, true).is_err());
        // A large upper limit is only a limit (a short log): not refused.
        assert!(noise_density("gyroscope", 0.4, false).is_ok());
        assert!(noise_density("gyroscope", 1e-9, false).is_err());
    }
}
