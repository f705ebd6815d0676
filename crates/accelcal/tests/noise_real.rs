//! Noise of a real static segment: the longest rest of data/mpu9150/imu0.log (MPU-9150,
//! 100 Hz, m/s²). Its white noise density N must agree with the standard errors that the
//! calibration's detector reports for the same rest: sample σ = se·√n ≈ N·√rate.

use accelcal::detect::{DetectOptions, Detector};
use accelcal::io::log::{LogFormat, read_log};
use accelcal::noise::{basis_for, characterize_axis};

const RATE: f64 = 100.0;

#[test]
fn white_noise_of_a_real_rest_matches_the_detectors_standard_errors() {
    let path = format!("{}/../../data/mpu9150/imu0.log", env!("CARGO_MANIFEST_DIR"));
    let how = LogFormat {
        rate: Some(RATE),
        ..LogFormat::default()
    };
    let log = read_log(std::path::Path::new(&path), &how).unwrap();
    // The detector of `calibrate` at its default settings and the middle of its thresholds.
    let detector = Detector::new(&log, &DetectOptions::default()).unwrap();
    let (intervals, _) = detector.intervals(5.0);
    let rest = intervals.iter().max_by_key(|i| i.len()).unwrap();
    let samples = &log.accel[rest.start..rest.end];
    let basis = basis_for(samples.len()).unwrap();
    eprintln!(
        "rest {:.2}–{:.2} s, {} samples",
        rest.t_start,
        rest.t_end,
        samples.len()
    );
    // The last rest of the log: the CLI test cuts the same lines.
    assert_eq!((rest.start, rest.end), (14960, 15875));
    for axis in 0..3 {
        let a = characterize_axis(samples.iter().map(|v| v[axis]), RATE, &basis).unwrap();
        let n = a.fit.noise_density();
        let (v, s) = (n.value.unwrap(), n.std.unwrap());
        let sigma = rest.se[axis] * (rest.len() as f64).sqrt();
        // The sample σ of n samples has a relative 1σ of 1/√(2(n − 1)).
        let sigma_std = sigma / (2.0 * (rest.len() as f64 - 1.0)).sqrt();
        let diff = v * RATE.sqrt() - sigma;
        let combined = ((s * RATE.sqrt()).powi(2) + sigma_std.powi(2)).sqrt();
        eprintln!(
            "axis {axis}: N·√rate = {:.4e} ± {:.1e}, detector σ = {sigma:.4e} ± {sigma_std:.1e}, \
             difference {:+.2}σ; adev {:?}",
            v * RATE.sqrt(),
            s * RATE.sqrt(),
            diff / combined,
            a.adev
        );
        assert!(
            diff.abs() < 2.0 * combined,
            "axis {axis}: {:+.2}σ",
            diff / combined
        );
        assert!((v * RATE.sqrt() / sigma - 1.0).abs() < 0.05, "axis {axis}");
    }
}
