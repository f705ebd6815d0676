//! The magnetometer's 1σ through the whole pipeline (issue 24): `pipeline::calibrate` of
//! simulated 9-DoF logs, its reported 1σ of b, M and the dip against their errors over many
//! seeds. `mag_fit` checks the fit alone on the rests it is given; this checks what the
//! pipeline gives it too: the rests it found, the accelerometer's directions and the noise.

use accelcal::calibration::Units;
use accelcal::gyro::GyroModel;
use accelcal::pipeline::{MagSettings, Options, Source, calibrate};
use accelcal::simulate_log::{GyroTruth, LogSpec, MagTruth, mems_accel, simulate_mag_log};

const FIELD_UT: f64 = 50.0;
const DIP_DEG: f64 = 62.0;

/// The tests' magnetometer in µT (`simulate_log::mems_mag`), 0.3 µT of noise per reading.
fn truth() -> MagTruth {
    accelcal::simulate_log::mems_mag(0.3)
}

/// RMS of error/1σ over `seeds` logs with rests of `static_s` seconds, for b (3), M (9,
/// row-major) and the dip; and how many logs were refused (random attitudes can leave a
/// direction of the field unvisited, which the coverage check refuses).
fn ratios(static_s: Vec<f64>, seeds: u64) -> (Vec<f64>, u64) {
    let truth = truth();
    let spec = LogSpec {
        rate: 100.0,
        static_s,
        move_s: (1.0, 2.5),
        noise_g: 2e-3,
        gyro_noise: Some(5e-3),
    };
    let gyro = GyroTruth {
        model: GyroModel::ideal(1.0),
        turn_axis: None,
    };
    let mut sums = [0.0; 13];
    let (mut fitted, mut refused) = (0.0, 0);
    for seed in 0..seeds {
        let mut rng = accelcal::simulate::noise_rng(seed, 2477);
        let sim = simulate_mag_log(&mems_accel(), &gyro, &truth, &spec, &mut rng);
        let mut o = Options::new(Source::Log(sim.log));
        o.units = Units {
            output_unit: "m/s^2".into(),
            g_local: 9.81,
        };
        o.mag = MagSettings {
            unit: "uT".into(),
            field_strength_ut: Some(FIELD_UT),
            ..MagSettings::default()
        };
        let m = match calibrate(&o) {
            Ok(out) => out.magnetometer.expect("a magnetometer"),
            Err(e) => {
                let why = e.to_string();
                assert!(
                    why.contains("do not cover the sphere"),
                    "seed {seed}: {why}"
                );
                refused += 1;
                continue;
            }
        };
        for k in 0..3 {
            sums[k] += ((m.model.offset[k] - truth.model.offset[k]) / m.std.offset[k]).powi(2);
        }
        for k in 0..9 {
            let (r, c) = (k / 3, k % 3);
            let e = m.model.matrix[(r, c)] - truth.model.matrix[(r, c)];
            sums[3 + k] += (e / m.std.matrix[(r, c)]).powi(2);
        }
        sums[12] += ((m.fit.dip_deg - DIP_DEG) / m.fit.dip_sd_deg).powi(2);
        fitted += 1.0;
    }
    (sums.iter().map(|s| (s / fitted).sqrt()).collect(), refused)
}

#[test]
fn the_pipelines_magnetometer_1_sigma_match_the_spread_over_seeds() {
    // Short rests (40 of 2 s) and long ones (24 of about 5 s, as `record` holds them).
    for (label, static_s) in [
        (
            "40 rests of 2 s",
            (0..40).map(|i| 2.0 + 0.02 * i as f64).collect(),
        ),
        (
            "24 rests of 5 s",
            (0..24).map(|i| 4.5 + 0.08 * i as f64).collect::<Vec<_>>(),
        ),
    ] {
        let (r, refused) = ratios(static_s, 100);
        let shown: Vec<String> = r.iter().map(|v| format!("{v:.2}")).collect();
        println!(
            "{label}: RMS error / 1σ of b {}, M {}, dip {} ({refused} of 100 refused for their \
             coverage)",
            shown[..3].join(" "),
            shown[3..12].join(" "),
            shown[12]
        );
        assert!(refused <= 10, "{label}: {refused} refused");
        for (k, v) in r.iter().enumerate() {
            assert!((0.8..=1.25).contains(v), "{label}: coefficient {k}: {v}");
        }
    }
}
