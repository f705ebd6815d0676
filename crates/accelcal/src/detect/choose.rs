//! The automatic threshold (SPEC §6.3): detect at every k, fit each interval set by LM weighted
//! by the interval standard errors, and keep the k with the smallest normalized cost
//! Σδ²/(m − p). imu_tk minimizes the plain Σδ², which a smaller set of intervals always wins;
//! dividing by the degrees of freedom compares the fits on equal terms.

use super::{DetectOptions, Detector, Interval, positions_of};
use crate::coefficients::{Coefficients, Model};
use crate::error::{Error, Result};
use crate::io::log::Log;
use crate::strategy::direct::{Outcome, Units, calibrate_lm};

/// What one threshold factor k gave.
#[derive(Clone, Debug, PartialEq)]
pub struct KTrial {
    /// The threshold factor.
    pub k: f64,
    /// Static intervals kept at this k.
    pub intervals: usize,
    /// Intervals dropped because an axis was stuck at full scale.
    pub stuck: usize,
    /// Σδ²/(m − p) of the fit (g⁴), when there was one.
    pub cost: Option<f64>,
    /// Why there was no fit.
    pub note: Option<String>,
}

/// A calibration from a raw log, with what the detector found.
#[derive(Clone, Debug)]
pub struct LogCalibration {
    /// The calibration (its `fit.positions` is the number of intervals used) and the fit's
    /// warnings.
    pub outcome: Outcome,
    /// The chosen threshold factor.
    pub k: f64,
    /// The intervals used, in time order.
    pub intervals: Vec<Interval>,
    /// Intervals dropped at the chosen k because an axis was stuck at full scale, with the axis.
    pub stuck: Vec<(Interval, usize)>,
    /// Every k tried.
    pub trials: Vec<KTrial>,
    /// ς_ref of the accelerometer (sensor units²).
    pub reference: f64,
    /// ς_ref of the gyroscope, when there is one.
    pub gyro_reference: Option<f64>,
    /// Everything the user should be told: gaps, stuck axes, the fit's warnings.
    pub warnings: Vec<String>,
}

/// Detects the static intervals of `log` at every k of `opts`, calibrates `model` by LM on
/// each interval set, and returns the calibration of the k with the smallest Σδ²/(m − p).
/// Fewer than p + 3 intervals at every k is an error that lists the counts found at each k.
pub fn calibrate_log(
    log: &Log,
    opts: &DetectOptions,
    model: Model,
    fixed_values: &Coefficients,
    units: &Units,
) -> Result<LogCalibration> {
    if model == Model::Linear12 {
        return Err(Error::Data(
            "linear12 needs known orientations (the turntable method); a hand-turned log is \
             calibrated with gauge9 or gauge12"
                .into(),
        ));
    }
    if opts.ks.is_empty() {
        return Err(Error::Data("no threshold factor k to try".into()));
    }
    let detector = Detector::new(log, opts)?;
    let p = model.dim().min(Model::Gauge12.dim());
    let mut trials = Vec::with_capacity(opts.ks.len());
    type Fit = (Vec<Interval>, Vec<(Interval, usize)>, Outcome, f64);
    let mut best: Option<(f64, Fit)> = None;
    let mut previous: Option<(Vec<Interval>, Option<f64>, Option<String>)> = None;
    for &k in &opts.ks {
        let (kept, stuck) = detector.intervals(k);
        let mut trial = KTrial {
            k,
            intervals: kept.len(),
            stuck: stuck.len(),
            cost: None,
            note: None,
        };
        // Neighbouring k often find the very same intervals: the fit would be the same too.
        if let Some((prev, cost, note)) = &previous
            && *prev == kept
        {
            trial.cost = *cost;
            trial.note = note.clone();
            trials.push(trial);
            continue;
        }
        if kept.len() < p + 3 {
            trial.note = Some(format!("{} intervals, {} needed", kept.len(), p + 3));
        } else {
            match calibrate_lm(&positions_of(&kept), model, fixed_values, units) {
                Ok(outcome) => {
                    let m = kept.len() as f64;
                    let fit = &outcome.calibration.fit;
                    let cost = fit.sigma * fit.sigma * (m - 1.0) / (m - p as f64);
                    trial.cost = Some(cost);
                    if best.as_ref().is_none_or(|(c, _)| cost < *c) {
                        best = Some((cost, (kept.clone(), stuck, outcome, k)));
                    }
                }
                Err(e) => trial.note = Some(e.to_string()),
            }
        }
        previous = Some((kept, trial.cost, trial.note.clone()));
        trials.push(trial);
    }
    let Some((_, (intervals, stuck, outcome, k))) = best else {
        return Err(too_few(log, opts, model, p, &trials));
    };
    let mut warnings = detector.warnings.clone();
    for (interval, axis) in &stuck {
        warnings.push(format!(
            "{}: static interval {:.2}–{:.2} s dropped: axis {} is stuck at full scale \
             ({})",
            log.file,
            interval.t_start,
            interval.t_end,
            ["x", "y", "z"][*axis],
            interval.mean[*axis]
        ));
    }
    warnings.extend(outcome.warnings.iter().cloned());
    Ok(LogCalibration {
        outcome,
        k,
        intervals,
        stuck,
        trials,
        reference: detector.reference(),
        gyro_reference: detector.gyro_reference(),
        warnings,
    })
}

/// The error for a log in which no k found enough intervals (or no fit succeeded).
fn too_few(log: &Log, opts: &DetectOptions, model: Model, p: usize, trials: &[KTrial]) -> Error {
    let counts: Vec<String> = trials
        .iter()
        .map(|t| {
            if t.stuck > 0 {
                format!("k={}: {} (+{} stuck)", t.k, t.intervals, t.stuck)
            } else {
                format!("k={}: {}", t.k, t.intervals)
            }
        })
        .collect();
    let enough = trials.iter().any(|t| t.intervals >= p + 3);
    if enough {
        let notes: Vec<String> = trials
            .iter()
            .filter_map(|t| t.note.as_ref().map(|n| format!("k={}: {n}", t.k)))
            .collect();
        return Error::Data(format!(
            "{}: no static-interval set could be calibrated with {model}: {}",
            log.file,
            notes.join("; ")
        ));
    }
    Error::Data(format!(
        "{}: too few static intervals for {model} ({p} free coefficients need at least {}); \
         found {}. Hold the sensor still in more, different orientations, each for at least \
         {} s",
        log.file,
        p + 3,
        counts.join(", "),
        opts.min_interval_s
    ))
}
