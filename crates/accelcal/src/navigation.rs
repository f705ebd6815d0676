//! The navigation experiment's accelerometer (paper §7.2; docs/navigation.md): what a navigator
//! receives from a sensor with true coefficients after it has been calibrated with identified ones.
//!
//! The chain, per sample, from the true specific force f (body frame, m/s²):
//!
//! 1. A = f / g_local + bias (g): the specific force the sensor sees;
//! 2. N = forward(truth, A): its raw output (docs/model.md);
//! 3. Â = Inverse(identified)·N (g): the calibrated reading;
//! 4. for a gauge-fixed calibration, Âᵇ = Qᵀ·Â with the truth's RQ rotation Q (docs/navigation.md,
//!    The test);
//! 5. Âᵇ · g_local (m/s²) goes to the navigator.
//!
//! Here the `accelcal` library meets the `sins` crate, which knows nothing of calibrations: a
//! library user asks what a calibration's uncertainty costs in nautical miles with
//! [`uncertainty_cost`]. `accelcal navigate` and `reproduce`'s Table 8 both call
//! [`navigate_coefficients`] (or [`navigate_calibration`]).

use crate::coefficients::Coefficients;
use crate::error::Result;
use crate::gauge::to_gauge12;
use crate::model::{Inverse, InverseError, forward};
use crate::{Calibration, Error};
use nalgebra::{Matrix3, Vector3};
use sins::{StaticImu, StaticTestConfig, StaticTestResult, run_static_test};

/// Local gravity (m/s²) used when no calibration supplies one (the paper's Tables 5–6).
pub const DEFAULT_G_LOCAL: f64 = 9.80655;

/// The prepared sensor chain of steps 1–5 above. Everything that does not depend on the sample
/// (the identified inverse, Qᵀ) is computed once in [`SensorChain::new`]; [`SensorChain::apply`]
/// works on the stack only, because a 24-hour test at 100 Hz calls it 8.64 million times.
#[derive(Clone, Copy, Debug)]
pub struct SensorChain {
    truth: Coefficients,
    inverse: Inverse,
    g_local: f64,
    rotate_back: Option<Matrix3<f64>>,
    bias_g: Vector3<f64>,
}

impl SensorChain {
    /// Prepares the chain.
    ///
    /// - `truth`: the sensor's true coefficients (docs/model.md, raw unit per g), in the body
    ///   frame;
    /// - `identified`: the calibration's coefficients;
    /// - `g_local`: m/s² per g, finite and positive;
    /// - `gauge_rotation`: `Some(Q)` for a gauge-fixed calibration, where Q is the rotation from
    ///   the body frame to the calibrated frame (A' = Q·A, [`crate::gauge::Gauged::rotation`]);
    ///   the calibrated reading is rotated back by Qᵀ. `None` leaves it as calibrated;
    /// - `bias_g`: an extra bias (g) added to the specific force the sensor sees.
    ///
    /// Errors (bad input, exit code 2) on a non-finite or non-positive `g_local`, a non-finite
    /// bias or rotation, or a rotation that is not orthonormal to 1e-9; (computation, exit code 1)
    /// when the identified coefficients cannot be inverted.
    pub fn new(
        truth: &Coefficients,
        identified: &Coefficients,
        g_local: f64,
        gauge_rotation: Option<Matrix3<f64>>,
        bias_g: Vector3<f64>,
    ) -> Result<Self> {
        if !(g_local.is_finite() && g_local > 0.0) {
            return Err(Error::Data(format!(
                "local gravity must be a finite number > 0 m/s², not {g_local}"
            )));
        }
        if !bias_g.iter().all(|v| v.is_finite()) {
            return Err(Error::Data(format!(
                "the accelerometer bias must be finite, not {:?} g",
                bias_g.as_slice()
            )));
        }
        if !truth.is_finite() {
            return Err(Error::Data(
                "the true coefficients are not all finite".into(),
            ));
        }
        if let Some(q) = gauge_rotation {
            // A rotation, or the output would be scaled or sheared as well as turned.
            let off = (q.transpose() * q - Matrix3::identity()).amax();
            if !(off <= 1e-9) {
                return Err(Error::Data(format!(
                    "the gauge rotation is not a rotation (|QᵀQ − I| = {off:e})"
                )));
            }
        }
        let inverse = Inverse::new(identified).map_err(|e| {
            Error::Refused(format!(
                "the identified coefficients cannot calibrate readings: {e}"
            ))
        })?;
        Ok(Self {
            truth: *truth,
            inverse,
            g_local,
            rotate_back: gauge_rotation.map(|q| q.transpose()),
            bias_g,
        })
    }

    /// What the navigator receives (m/s², body frame) for the true specific force `f` (m/s²,
    /// body frame), or why the identified inverse failed on this reading.
    #[inline]
    pub fn try_apply(&self, f: Vector3<f64>) -> Result<Vector3<f64>, InverseError> {
        let a = f / self.g_local + self.bias_g;
        let calibrated = self.inverse.apply(&forward(&self.truth, &a))?;
        let body = match &self.rotate_back {
            Some(qt) => qt * calibrated,
            None => calibrated,
        };
        Ok(body * self.g_local)
    }

    /// As [`SensorChain::try_apply`], for [`run_static_test`]'s error function: a failed inverse
    /// gives NaN, which the static test rejects with an error (never a NaN result). Callers
    /// check [`SensorChain::try_apply`] once at the static specific force first, as
    /// [`navigate_coefficients`] does, so that the failure has a clear message.
    #[inline]
    pub fn apply(&self, f: Vector3<f64>) -> Vector3<f64> {
        self.try_apply(f)
            .unwrap_or_else(|_| Vector3::repeat(f64::NAN))
    }

    /// The chain as [`run_static_test`]'s error function (see [`SensorChain::apply`]).
    pub fn error_fn(self) -> impl Fn(Vector3<f64>) -> Vector3<f64> + Copy + Send + Sync {
        move |f| self.apply(f)
    }
}

/// The result of navigating with one calibration.
#[derive(Clone, Debug)]
pub struct NavigationOutcome {
    /// The static test with the calibrated output in the body frame (for a gauge-fixed
    /// calibration, after the Qᵀ rotation of docs/navigation.md).
    pub result: StaticTestResult,
    /// For a gauge-fixed calibration: the same test without the Qᵀ rotation, i.e. with the
    /// accelerometer-to-gyro misalignment Q that a real system's gyro calibration or alignment
    /// would have to absorb. `None` otherwise.
    pub uncorrected: Option<StaticTestResult>,
    /// For a gauge-fixed calibration: the angle of Q, arcseconds (146.5″ for Table 2).
    pub gauge_rotation_arcsec: Option<f64>,
}

/// Runs the static test of `config` with a sensor of coefficients `truth` calibrated with
/// `identified`, at `g_local` (m/s² per g), with an extra sensor bias `bias_g` (g).
///
/// When `gauge_fixed` (the calibration's model is gauge12 or gauge9, see
/// [`crate::Model::is_gauge_fixed`]) the calibrated output is rotated into the body frame
/// with the truth's Q (docs/navigation.md) and the uncorrected test is run too, in parallel on a
/// second thread (same gyros and seed). Errors as [`SensorChain::new`], on an invalid `config` or
/// truth whose RQ rotation does not exist, and when the identified inverse fails at the static
/// specific force.
pub fn navigate_coefficients(
    truth: &Coefficients,
    identified: &Coefficients,
    gauge_fixed: bool,
    g_local: f64,
    config: &StaticTestConfig,
    bias_g: Vector3<f64>,
) -> Result<NavigationOutcome> {
    let f_static = StaticImu::new(config)
        .map_err(|e| Error::Data(e.to_string()))?
        .true_specific_force()
        .raw();
    let check = |chain: &SensorChain| -> Result<()> {
        chain.try_apply(f_static).map(|_| ()).map_err(Error::from)?;
        Ok(())
    };
    let run = |chain: SensorChain| -> Result<StaticTestResult> {
        run_static_test(config, chain.error_fn())
            .map_err(|e| Error::Computation(format!("static navigation test: {e}")))
    };

    if !gauge_fixed {
        let chain = SensorChain::new(truth, identified, g_local, None, bias_g)?;
        check(&chain)?;
        return Ok(NavigationOutcome {
            result: run(chain)?,
            uncorrected: None,
            gauge_rotation_arcsec: None,
        });
    }
    let gauged = to_gauge12(truth).ok_or_else(|| {
        Error::Data("the true coefficients have no gauge12 form (singular diag(K)·E)".into())
    })?;
    let corrected = SensorChain::new(truth, identified, g_local, Some(gauged.rotation), bias_g)?;
    let uncorrected = SensorChain::new(truth, identified, g_local, None, bias_g)?;
    check(&corrected)?;
    check(&uncorrected)?;
    // The two runs are independent and each takes seconds at 100 Hz: use both cores.
    let (result, uncorrected) = std::thread::scope(|s| {
        let other = s.spawn(|| run(uncorrected));
        let result = run(corrected);
        let other = other
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (result, other)
    });
    Ok(NavigationOutcome {
        result: result?,
        uncorrected: Some(uncorrected?),
        gauge_rotation_arcsec: Some(gauged.angle().to_degrees() * 3600.0),
    })
}

/// [`navigate_coefficients`] for a calibration file's contents: its coefficients, its model's
/// gauge (rotated back when gauge-fixed) and its `g_local`.
pub fn navigate_calibration(
    truth: &Coefficients,
    calibration: &Calibration,
    config: &StaticTestConfig,
    bias_g: Vector3<f64>,
) -> Result<NavigationOutcome> {
    navigate_coefficients(
        truth,
        &calibration.coefficients,
        calibration.model.is_gauge_fixed(),
        calibration.g_local,
        config,
        bias_g,
    )
}

/// The static test with perfect accelerometers plus a bias `bias_g` (g, at `g_local` m/s² per
/// g): the same chain with ideal truth and identified coefficients, so the reference row goes
/// through the same code as every calibration.
pub fn navigate_perfect(
    g_local: f64,
    config: &StaticTestConfig,
    bias_g: Vector3<f64>,
) -> Result<NavigationOutcome> {
    let ideal = Coefficients::ideal(1.0);
    navigate_coefficients(&ideal, &ideal, false, g_local, config, bias_g)
}

/// What a calibration's own uncertainty costs in the static test: the calibration is taken as
/// the sensor's truth, and each draw navigates with that truth perturbed by errors drawn from the
/// calibration's 1σ (independent normal, the file holds no correlations).
#[derive(Clone, Debug)]
pub struct UncertaintyCost {
    /// The test with the calibration's own coefficients (zero residual error), the reference.
    pub reference: StaticTestResult,
    /// Each draw's position error at the end (nmi), in draw order.
    pub final_error_nmi: Vec<f64>,
    /// Each draw's distance from the reference's error vector at the end (m): what the drawn
    /// calibration error adds.
    pub added_final_m: Vec<f64>,
    /// Canonical indices of the coefficients perturbed (those with a 1σ).
    pub perturbed: Vec<usize>,
}

/// The value below which `p` (0–1) of `values` lie (nearest rank; NaN when empty).
pub fn percentile(values: &[f64], p: f64) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    let rank = ((p * v.len() as f64).ceil() as usize).clamp(1, v.len());
    v[rank - 1]
}

/// Runs the reference and `draws` perturbed static tests of `config` for `calibration` (see
/// [`UncertaintyCost`]). Draw d uses ChaCha8 seeded with `seed` on stream d, so a seed fixes
/// the result on any thread count. Errors when the calibration has no 1σ at all, or as
/// [`navigate_coefficients`].
pub fn uncertainty_cost(
    calibration: &Calibration,
    config: &StaticTestConfig,
    bias_g: Vector3<f64>,
    draws: u64,
    seed: u64,
) -> Result<UncertaintyCost> {
    use rand::{Rng, SeedableRng};
    use rayon::prelude::*;
    let truth = calibration.coefficients;
    let perturbed: Vec<usize> = (0..truth.0.len())
        .filter(|&k| calibration.std[k].is_some_and(|s| s.is_finite() && s > 0.0))
        .collect();
    if perturbed.is_empty() {
        return Err(Error::Data(
            "the calibration file lists no 1σ for any coefficient, so its uncertainty cannot be \
             propagated; give --truth paper or a calibration file with uncertainties"
                .into(),
        ));
    }
    let g = calibration.g_local;
    // The calibration is the truth and its own frame is the body frame: no gauge rotation.
    let reference = navigate_coefficients(&truth, &truth, false, g, config, bias_g)?.result;
    let runs: Vec<Result<StaticTestResult>> = (0..draws)
        .into_par_iter()
        .map(|d| {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(d);
            let mut identified = truth;
            for &k in &perturbed {
                let z: f64 = rng.sample(rand_distr::StandardNormal);
                identified.0[k] += z * calibration.std[k].unwrap_or(0.0);
            }
            Ok(navigate_coefficients(&truth, &identified, false, g, config, bias_g)?.result)
        })
        .collect();
    let runs: Vec<StaticTestResult> = runs.into_iter().collect::<Result<_>>()?;
    let last = |r: &StaticTestResult| {
        (
            *r.north_error_m.last().unwrap_or(&f64::NAN),
            *r.east_error_m.last().unwrap_or(&f64::NAN),
        )
    };
    let (n0, e0) = last(&reference);
    Ok(UncertaintyCost {
        final_error_nmi: runs.iter().map(|r| r.final_error_nmi).collect(),
        added_final_m: runs
            .iter()
            .map(|r| {
                let (n, e) = last(r);
                (n - n0).hypot(e - e0)
            })
            .collect(),
        reference,
        perturbed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coefficients::{TABLE2, TABLE3};
    use sins::GyroErrors;

    /// A level unit's specific force at 45.78° N, 150 m: straight up, about 1 g (m/s²).
    fn f_up() -> Vector3<f64> {
        StaticImu::new(&StaticTestConfig::default())
            .unwrap()
            .true_specific_force()
            .raw()
    }

    #[test]
    fn percentiles_by_nearest_rank() {
        let v = [5.0, 1.0, 3.0, 2.0, 4.0];
        assert_eq!(percentile(&v, 0.5), 3.0);
        assert_eq!(percentile(&v, 0.95), 5.0);
        assert_eq!(percentile(&v, 0.2), 1.0);
        assert!(percentile(&[], 0.5).is_nan());
    }

    #[test]
    fn perfect_chain_is_the_identity_plus_the_bias() {
        let bias = Vector3::new(1e-5, -2e-5, 3e-5);
        let chain = SensorChain::new(
            &Coefficients::ideal(1.0),
            &Coefficients::ideal(1.0),
            9.8,
            None,
            bias,
        )
        .unwrap();
        let f = f_up();
        let out = chain.try_apply(f).unwrap();
        // f/g·g rounds to a few ulp of 9.8 m/s² (≈ 1e-15); the bias is 1e-5 g · 9.8 m/s².
        assert!((out - (f + bias * 9.8)).amax() < 1e-14, "{out:?}");
    }

    #[test]
    fn same_truth_and_calibration_returns_the_true_force() {
        // The inverse undoes the forward model to 1e-14 g (model.rs); in m/s² that is ~1e-13.
        let chain =
            SensorChain::new(&TABLE2, &TABLE2, DEFAULT_G_LOCAL, None, Vector3::zeros()).unwrap();
        for f in [
            f_up(),
            Vector3::new(3.0, -4.0, 8.0),
            Vector3::new(-9.8, 0.0, 0.0),
        ] {
            assert!((chain.apply(f) - f).amax() < 2e-13, "{f:?}");
        }
    }

    #[test]
    fn gauge12_truth_is_rotated_back_into_the_body_frame() {
        let gauged = to_gauge12(&TABLE2).unwrap();
        let q = gauged.rotation;
        let f = Vector3::new(0.3, -0.5, -9.7);
        let raw = SensorChain::new(&TABLE2, &gauged.coefficients, 9.8, None, Vector3::zeros())
            .unwrap()
            .apply(f);
        let back = SensorChain::new(
            &TABLE2,
            &gauged.coefficients,
            9.8,
            Some(q),
            Vector3::zeros(),
        )
        .unwrap()
        .apply(f);
        // Without correction the output is the force in the gauge frame, Q·f; the difference
        // from f is ~146″ = 7.1e-4 rad of 9.7 m/s², so the check is far from trivial. What is
        // left is K2 evaluated in the rotated frame: ≲ 1e-9 g ≈ 1e-8 m/s².
        assert!((raw - f).amax() > 1e-3, "{raw:?}");
        assert!((raw - q * f).amax() < 1e-8, "{raw:?}");
        assert!((back - f).amax() < 1e-8, "{back:?}");
    }

    #[test]
    fn bad_inputs_are_errors_not_nan() {
        let z = Vector3::zeros();
        assert!(SensorChain::new(&TABLE2, &TABLE2, 0.0, None, z).is_err());
        assert!(SensorChain::new(&TABLE2, &TABLE2, f64::NAN, None, z).is_err());
        let nan_bias = Vector3::new(f64::NAN, 0.0, 0.0);
        assert!(SensorChain::new(&TABLE2, &TABLE2, 9.8, None, nan_bias).is_err());
        assert!(
            SensorChain::new(&TABLE2, &TABLE2, 9.8, Some(Matrix3::identity() * 2.0), z).is_err()
        );
        let mut singular = TABLE2;
        singular.0[0] = 0.0;
        let e = SensorChain::new(&TABLE2, &singular, 9.8, None, z).unwrap_err();
        assert!(!e.is_bad_input(), "{e:#}");
        // A level unit reads about −1 g on z; a calibration with K2z = 1 maps A to A + A² ≥
        // −0.25 g, so that reading has no inverse: an error before the run, not a NaN series.
        let mut folded = Coefficients::ideal(1.0);
        folded.0[14] = 1.0;
        let config = StaticTestConfig {
            hours: 0.01,
            ..StaticTestConfig::default()
        };
        let e = navigate_coefficients(&Coefficients::ideal(1.0), &folded, false, 9.8, &config, z)
            .unwrap_err();
        assert!(format!("{e:#}").contains("did not converge"), "{e:#}");
    }

    #[test]
    fn bias_alone_gives_the_schuler_peak() {
        // Error theory (docs/navigation.md): a bias ∇ gives a Schuler oscillation of peak 2R∇/g =
        // 127.6 m for 1e-5 g. Perfect gyros isolate it; 2 h covers the first maximum (~42 min).
        // Foucault coupling and the east/north split move the peak by a few %, hence the 10 % band.
        let config = StaticTestConfig {
            hours: 2.0,
            rate_hz: 10.0,
            gyro: GyroErrors::none(),
            ..StaticTestConfig::default()
        };
        let out = navigate_perfect(DEFAULT_G_LOCAL, &config, Vector3::new(1e-5, 0.0, 0.0)).unwrap();
        let peak_m = out.result.max_error_nmi * 1852.0;
        assert!((peak_m / 127.6 - 1.0).abs() < 0.1, "{peak_m} m");
        assert!(out.uncorrected.is_none());
    }

    #[test]
    fn table3_calibration_of_table2_truth_is_paper15_without_rotation() {
        let config = StaticTestConfig {
            hours: 0.5,
            rate_hz: 10.0,
            ..StaticTestConfig::default()
        };
        let out = navigate_coefficients(
            &TABLE2,
            &TABLE3,
            false,
            DEFAULT_G_LOCAL,
            &config,
            Vector3::zeros(),
        )
        .unwrap();
        assert!(out.uncorrected.is_none() && out.gauge_rotation_arcsec.is_none());
        assert!(out.result.final_error_nmi.is_finite());
    }

    /// The 24-hour test (docs/navigation.md) for the Table 2 truth's Q, with the truth's own
    /// gauge12 form as the calibration (perfect but for Q). 10 Hz instead of 100 Hz: the unit is at
    /// rest, so the inputs are constant and the step size hardly matters (measured: the Q-only 24 h
    /// error is 2.1322078 nmi at 10 Hz and 2.1322084 nmi at 100 Hz).
    #[test]
    fn gauge_rotation_costs_nautical_miles_and_the_correction_removes_it() {
        let config = StaticTestConfig {
            hours: 24.0,
            rate_hz: 10.0,
            seed: 7,
            ..StaticTestConfig::default()
        };
        let gauged = to_gauge12(&TABLE2).unwrap();
        let z = Vector3::zeros();
        let perfect = navigate_perfect(DEFAULT_G_LOCAL, &config, z)
            .unwrap()
            .result;
        let out = navigate_coefficients(
            &TABLE2,
            &gauged.coefficients,
            true,
            DEFAULT_G_LOCAL,
            &config,
            z,
        )
        .unwrap();
        let arcsec = out.gauge_rotation_arcsec.unwrap();
        assert!((arcsec - 146.521).abs() < 1e-3, "{arcsec}");
        let corrected = &out.result;
        let uncorrected = out.uncorrected.as_ref().unwrap();
        let (p, c, u) = (
            perfect.final_error_nmi,
            corrected.final_error_nmi,
            uncorrected.final_error_nmi,
        );

        // Corrected: the remaining accelerometer error is K2 in the rotated frame, ≲ 1e-9 g,
        // whose Schuler peak 2R∇/g is ~1 cm = 7e-6 nmi; gyro errors and ARW draws are shared.
        assert!((c - p).abs() < 1e-5, "corrected {c} vs perfect {p}");
        assert!((corrected.max_error_nmi - perfect.max_error_nmi).abs() < 1e-5);

        // Uncorrected: a level unit's calibrated gravity is tilted by the horizontal part of Q's
        // third column, 85.5″ of the 146.5″ (the z part turns heading only and costs nothing at
        // rest). That is a horizontal bias ∇ = tilt (g), whose Schuler peak is 2R∇/g
        // (docs/navigation.md). The navigation error is linear in small errors, so the Q part is
        // the difference of the error vectors with and without correction, whatever the gyros do.
        let q = gauged.rotation;
        let tilt = q[(0, 2)].hypot(q[(1, 2)]);
        let peak_nmi = 2.0 * sins::earth::SEMI_MAJOR_AXIS_M * tilt / 1852.0;
        let q_part_nmi: Vec<f64> = (0..uncorrected.times_s.len())
            .map(|k| {
                let dn = uncorrected.north_error_m[k] - corrected.north_error_m[k];
                let de = uncorrected.east_error_m[k] - corrected.east_error_m[k];
                dn.hypot(de) / 1852.0
            })
            .collect();
        let max_q = q_part_nmi.iter().copied().fold(0.0, f64::max);
        let final_q = *q_part_nmi.last().unwrap();
        eprintln!(
            "24 h: perfect {p} nmi, corrected {c}, uncorrected {u}; Q part final {final_q}, \
             largest {max_q}, theory peak {peak_nmi}"
        );
        // Theory 2.855 nmi; Foucault modulation and the Earth-rate coupling change the envelope
        // by ≲ 1 % over a day (measured with perfect gyros: 2.85509 nmi).
        assert!(
            (max_q / peak_nmi - 1.0).abs() < 0.01,
            "{max_q} vs {peak_nmi}"
        );
        // Expected: "about 2 nmi in 24 h" (docs/navigation.md). With perfect gyros it is
        // 2.1322 nmi (at 10 and 100 Hz);
        // the gyros' errors couple with Q only at second order (~1e-5 rad × 4e-4), so 0.01 nmi.
        assert!((final_q - 2.1322).abs() < 0.01, "{final_q}");
        // And the total uncorrected error is visibly not the perfect one.
        assert!((u - p).abs() > 0.5, "uncorrected {u} vs perfect {p}");
    }
}
