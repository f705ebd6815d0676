//! A calibration file read back gives the very same numbers: serde_json's default float
//! parser can be off by one unit in the last place, which would make `apply` on a file differ
//! from the calibration that wrote it.

use accelcal::calibration::{Calibration, FitSummary, Units};
use accelcal::coefficients::{COUNT, Coefficients, Model};
use accelcal::io::calibration_file::{parse_calibration, to_json};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;

#[test]
fn every_coefficient_survives_the_file_bit_for_bit() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..200 {
        let mut v = [0.0; COUNT];
        for (k, x) in v.iter_mut().enumerate() {
            let scale = if k < 3 { 700.0 } else { 1e-3 };
            *x = scale * (1.0 + rng.random_range(-0.5..0.5));
        }
        let std: [Option<f64>; COUNT] = std::array::from_fn(|k| Some(v[k] * 1e-5 / 3.0));
        let fit = FitSummary {
            method: "lm".into(),
            positions: 24,
            sigma: rng.random_range(1e-6..1e-4),
            residual_rms_g: rng.random_range(1e-6..1e-4),
            evaluations: 6,
            seed: None,
            runs: 1,
            stopped_by: BTreeMap::new(),
            accuracy: None,
        };
        let cal = Calibration::new(Model::Paper15, &Units::default(), Coefficients(v), std, fit);
        let text = serde_json::to_string_pretty(&to_json(&cal)).unwrap();
        let back = parse_calibration("mem", &text).unwrap();
        for k in 0..COUNT {
            assert_eq!(
                back.coefficients.0[k].to_bits(),
                v[k].to_bits(),
                "coefficient {k}"
            );
        }
        assert_eq!(back.fit.sigma.to_bits(), cal.fit.sigma.to_bits());
    }
}
