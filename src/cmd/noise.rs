//! `accelcal noise`: the Allan deviation of a static log and the noise parameters that
//! filters and Kalibr take (white noise density, random walk, bias instability), each with
//! its 1σ.

use super::calibrate::LogReadOptions;
use crate::output::{Outputs, usage, warn};
use accelcal::detect::{DetectOptions, Detector};
use accelcal::io::log::{Log, median_step, read_log};
use accelcal::io::read_calibration;
use accelcal::model::Inverse;
use accelcal::noise::{AxisAllan, Estimate, basis_for, characterize_axis};
use nalgebra::Vector3;
use rayon::prelude::*;
use serde_json::{Value, json};
use std::fmt::Write;
use std::path::PathBuf;

/// Standard gravity (m/s²): what a datasheet's "g" means.
const STANDARD_G: f64 = 9.80665;

/// Options of `accelcal noise`.
#[derive(clap::Args)]
pub struct Args {
    /// A static log (the layouts of `calibrate`: headerless text, or CSV with a t column).
    input: PathBuf,
    /// A calibration file: the accelerometer columns are raw readings, calibrated with it
    /// first (the gyroscope columns still need --gyro-unit).
    #[arg(long)]
    cal: Option<PathBuf>,
    /// Unit of the accelerometer columns without --cal: m/s^2 or g.
    #[arg(long)]
    unit: Option<String>,
    /// Unit of the gyroscope columns: rad/s or deg/s.
    #[arg(long = "gyro-unit")]
    gyro_unit: Option<String>,
    /// The Kalibr imu.yaml to write.
    #[arg(long)]
    out: PathBuf,
    /// Also print the per-axis results and the Allan curves as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Draw the Allan deviation of every axis, with its band and fit, into this SVG file.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Replace existing outputs.
    #[arg(long)]
    force: bool,
    /// How to read the log.
    #[command(flatten)]
    log: LogReadOptions,
}

/// The results of one sensor (three axes).
pub struct Sensor {
    /// "accelerometer" or "gyroscope".
    pub name: &'static str,
    /// SI unit of the readings.
    pub unit: &'static str,
    /// The three axes.
    pub axes: Vec<AxisAllan>,
}

/// Runs `accelcal noise`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let mut inputs = vec![a.input.as_path()];
    inputs.extend(a.cal.as_deref());
    let mut outputs = Outputs::new(a.force, &inputs);
    outputs.add(&a.out)?;
    if let Some(plot) = &a.plot {
        outputs.add(plot)?;
    }
    let accel_scale = match (&a.cal, a.unit.as_deref()) {
        (Some(_), Some(_)) => {
            return usage("--unit is for a log in SI units; with --cal the readings are raw");
        }
        (Some(_), None) => None,
        (None, Some("m/s^2" | "m/s2" | "m/s²")) => Some(1.0),
        (None, Some("g")) => Some(STANDARD_G),
        (None, Some(u)) => return usage(format!("--unit must be m/s^2 or g, not '{u}'")),
        (None, None) => {
            return usage(
                "give the accelerometer's unit with --unit m/s^2 or --unit g, or calibrate raw \
                 readings first with --cal CAL",
            );
        }
    };
    let mut log = read_log(&a.input, &a.log.log_format())?;
    let gyro_scale = match (&log.gyro, a.gyro_unit.as_deref()) {
        (None, _) => None,
        (Some(_), Some("rad/s")) => Some(1.0),
        (Some(_), Some("deg/s")) => Some(std::f64::consts::PI / 180.0),
        (Some(_), Some(u)) => {
            return usage(format!("--gyro-unit must be rad/s or deg/s, not '{u}'"));
        }
        (Some(_), None) => {
            return usage(
                "the log has gyroscope columns: give their unit with --gyro-unit rad/s or deg/s",
            );
        }
    };
    let rate = sampling_rate(&log, a.log.log_format().rate)?;
    check_static(&log)?;
    to_si(&mut log, accel_scale, a.cal.as_ref())?;
    if let (Some(g), Some(s)) = (log.gyro.as_mut(), gyro_scale) {
        g.iter_mut().for_each(|w| *w *= s);
    }
    let basis = basis_for(log.len()).map_err(|e| anyhow::anyhow!("{}: {e}", log.file))?;
    let mut sensors = vec![characterize(
        "accelerometer",
        "m/s^2",
        &log.accel,
        rate,
        &basis,
    )?];
    if let Some(g) = &log.gyro {
        sensors.push(characterize("gyroscope", "rad/s", g, rate, &basis)?);
    } else {
        warn("the log has no gyroscope columns: only the accelerometer keys are written");
    }
    for s in &sensors {
        for (i, a) in s.axes.iter().enumerate() {
            if !a.fit.consistent {
                warn(&format!(
                    "{} axis {}: the Allan curve does not follow white noise + bias \
                     instability + random walk from any τ (χ² = {:.1}): its values are not to \
                     be trusted — look at the plot",
                    s.name, AXES[i], a.fit.misfit
                ));
            } else if a.fit.first > 0 {
                warn(&format!(
                    "{} axis {}: the fit starts at τ = {} s; the shorter τ lie off the model \
                     (a low-pass filter in the sensor, or vibration)",
                    s.name, AXES[i], a.tau[a.fit.first]
                ));
            }
        }
        let short: Vec<&str> = (0..3)
            .filter(|&i| s.axes[i].fit.random_walk().value.is_none())
            .map(|i| AXES[i])
            .collect();
        if !short.is_empty() {
            warn(&format!(
                "{} axis {}: the log ({:.0} s) is too short to show the random walk (the +½ \
                 slope); the file gives its 2σ upper limit. Record longer: the walk shows \
                 past the flat floor, and τ reaches only a tenth of the log",
                s.name,
                short.join(", "),
                log.len() as f64 / rate
            ));
        }
    }
    let yaml = kalibr_yaml(&log, rate, &sensors);
    let mut contents = vec![yaml];
    if a.plot.is_some() {
        contents.push(super::noise_plot::render(&sensors, &log.file)?);
    }
    outputs.commit(&contents)?;
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&to_json(&log, rate, &sensors))?
        );
    } else {
        print_summary(&sensors);
    }
    eprintln!("accelcal: noise parameters written to {}", a.out.display());
    Ok(())
}

/// Axis names.
const AXES: [&str; 3] = ["x", "y", "z"];

/// The sampling rate (Hz) of an unbroken record: `given` (--rate) or from the time column,
/// where a gap or a log without times is an error.
fn sampling_rate(log: &Log, given: Option<f64>) -> anyhow::Result<f64> {
    let t = log.times()?;
    if t.len() < 2 {
        return Err(accelcal::Error::File {
            file: log.file.clone(),
            message: "the log has fewer than two samples".into(),
        }
        .into());
    }
    let dt = median_step(t);
    // The Allan variance needs evenly spaced samples: a lost stretch joins data that are not
    // neighbours in time.
    if let Some(j) = (1..t.len()).find(|&j| t[j] - t[j - 1] > 1.5 * dt) {
        // Exit 1: the data cannot support the result (not a malformed file).
        return Err(anyhow::anyhow!(
            "{}:{}: time gap of {:.4} s (median step {dt:.4} s): the Allan deviation needs an \
             unbroken record; cut the log at the gap",
            log.file,
            log.lines.get(j),
            t[j] - t[j - 1]
        ));
    }
    Ok(given.unwrap_or(1.0 / dt))
}

/// Refuses a log that moves: the detector's static intervals (at its most lenient threshold)
/// must cover the whole log.
fn check_static(log: &Log) -> anyhow::Result<()> {
    let opts = DetectOptions::default();
    let detector = Detector::new(log, &opts).map_err(|e| anyhow::anyhow!("{e}"))?;
    let k = opts.ks.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (intervals, _) = detector.intervals(k);
    let t = log.times()?;
    let n = log.len();
    // The gaps between static intervals (and at the ends) are motion.
    let mut edges = vec![0usize];
    for iv in &intervals {
        edges.push(iv.start);
        edges.push(iv.end);
    }
    edges.push(n);
    let moving: Vec<(usize, usize)> = edges
        .chunks(2)
        .map(|c| (c[0], c[1]))
        .filter(|(a, b)| b > a)
        .collect();
    let moving_samples: usize = moving.iter().map(|(a, b)| b - a).sum();
    if let Some(&(a, b)) = moving.first() {
        return Err(anyhow::anyhow!(
            "{}: the log moves ({} stretch{} of motion, {:.1} % of the samples; the first from \
             line {} to line {}, t = {:.2}–{:.2} s): the noise needs a static log — cut out a \
             still part",
            log.file,
            moving.len(),
            if moving.len() == 1 { "" } else { "es" },
            100.0 * moving_samples as f64 / n as f64,
            log.lines.get(a),
            log.lines.get(b - 1),
            t[a],
            t[b - 1]
        ));
    }
    Ok(())
}

/// Converts the accelerometer readings to m/s²: by the unit's scale, or through the
/// calibration's inverse model for raw readings.
fn to_si(log: &mut Log, scale: Option<f64>, cal: Option<&PathBuf>) -> anyhow::Result<()> {
    match (scale, cal) {
        (Some(s), _) => log.accel.iter_mut().for_each(|v| *v *= s),
        (None, Some(path)) => {
            let cal = read_calibration(path)?;
            let inv = Inverse::new(&cal.coefficients)?;
            let (file, lines) = (&log.file, &log.lines);
            log.accel
                .par_iter_mut()
                .enumerate()
                .try_for_each(|(j, n)| {
                    *n = inv
                        .apply(n)
                        .map_err(|e| anyhow::anyhow!("{file}:{}: {e}", lines.get(j)))?
                        * cal.g_local;
                    Ok::<(), anyhow::Error>(())
                })?;
        }
        (None, None) => unreachable!("the unit is checked first"),
    }
    // A static accelerometer reads 1 g: anything else is the wrong unit.
    let mean = log.accel.iter().sum::<Vector3<f64>>() / log.len() as f64;
    if !(0.7 * STANDARD_G..1.3 * STANDARD_G).contains(&mean.norm()) {
        return Err(accelcal::Error::Data(format!(
            "{}: the mean |a| is {:.4} m/s² in the unit given, not about 9.8: the log is not a \
             static accelerometer in that unit (give --unit g, or raw readings with --cal)",
            log.file,
            mean.norm()
        ))
        .into());
    }
    Ok(())
}

/// The Allan deviation and fit of the three axes of `samples`, on two threads' worth of
/// memory at a time (one prefix-sum array per axis in flight).
fn characterize(
    name: &'static str,
    unit: &'static str,
    samples: &[Vector3<f64>],
    rate: f64,
    basis: &accelcal::noise::Basis,
) -> anyhow::Result<Sensor> {
    let axes = (0..3)
        .into_par_iter()
        .map(|axis| characterize_axis(samples.iter().map(|v| v[axis]), rate, basis))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Sensor { name, unit, axes })
}

/// The value Kalibr gets for a sensor's parameter: the worst axis, an upper limit where the
/// data do not resolve it. Returns (value, axis, is an upper limit).
fn worst(sensor: &Sensor, get: impl Fn(&AxisAllan) -> Estimate) -> (f64, usize, bool) {
    (0..3)
        .map(|i| {
            let e = get(&sensor.axes[i]);
            match e.value {
                Some(v) => (v, i, false),
                None => (e.upper, i, true),
            }
        })
        .fold((f64::NEG_INFINITY, 0, false), |best, x| {
            if x.0 > best.0 { x } else { best }
        })
}

/// Kalibr's imu.yaml with comments saying what each value is.
fn kalibr_yaml(log: &Log, rate: f64, sensors: &[Sensor]) -> String {
    let mut y = String::new();
    let _ = writeln!(
        y,
        "# IMU noise for Kalibr (imu.yaml), measured by `accelcal noise` from {}\n\
         # ({} samples at {rate:.3} Hz, {:.1} s) by the overlapping Allan deviation.\n\
         # Kalibr's convention: continuous-time noise densities in SI units. Kalibr takes one\n\
         # value for the three axes of a sensor: each value is that of the worst (largest)\n\
         # axis; `accelcal noise --json` has every axis with its 1σ. See docs/noise.md.\n\
         # Kalibr also needs `rostopic:` (your IMU's topic), which a log does not record.",
        log.file,
        log.len(),
        log.len() as f64 / rate
    );
    let units = |s: &Sensor| {
        if s.name == "accelerometer" {
            ("m/s^2/sqrt(Hz)", "m/s^3/sqrt(Hz)", "m/s^2")
        } else {
            ("rad/s/sqrt(Hz)", "rad/s^2/sqrt(Hz)", "rad/s")
        }
    };
    for s in sensors {
        let (density_unit, walk_unit, unit) = units(s);
        let (n, n_axis, _) = worst(s, |a| a.fit.noise_density());
        let (k, k_axis, k_bound) = worst(s, |a| a.fit.random_walk());
        let (b, b_axis, b_bound) = worst(s, |a| a.fit.bias_instability());
        let _ = writeln!(
            y,
            "{}_noise_density: {n:.6e}  # white noise N, {density_unit}, axis {}",
            s.name, AXES[n_axis]
        );
        let _ = writeln!(
            y,
            "{}_random_walk: {k:.6e}  # bias random walk K, {walk_unit}, axis {}{}",
            s.name,
            AXES[k_axis],
            if k_bound {
                " — a 2σ upper limit: the log is too short to show the random walk"
            } else {
                ""
            }
        );
        let _ = writeln!(
            y,
            "# {} bias instability B: {b:.3e} {unit}, axis {}{} (not a Kalibr key)",
            s.name,
            AXES[b_axis],
            if b_bound { ", 2σ upper limit" } else { "" }
        );
    }
    let _ = writeln!(y, "update_rate: {rate:.3}  # Hz");
    let _ = writeln!(
        y,
        "# sensor_msgs/Imu covariances (row-major 3×3, per sample): N² × update_rate per axis."
    );
    for s in sensors {
        let key = if s.name == "accelerometer" {
            "linear_acceleration_covariance"
        } else {
            "angular_velocity_covariance"
        };
        let d: Vec<f64> = s
            .axes
            .iter()
            .map(|a| {
                let n = a.fit.noise_density();
                n.value.unwrap_or(n.upper).powi(2) * rate
            })
            .collect();
        let _ = writeln!(
            y,
            "{key}: [{:.6e}, 0, 0, 0, {:.6e}, 0, 0, 0, {:.6e}]",
            d[0], d[1], d[2]
        );
    }
    y
}

/// The JSON of `--json`.
fn to_json(log: &Log, rate: f64, sensors: &[Sensor]) -> Value {
    let mut out = serde_json::Map::new();
    out.insert("file".into(), json!(log.file));
    out.insert("samples".into(), json!(log.len()));
    out.insert("rate_hz".into(), json!(rate));
    out.insert("duration_s".into(), json!(log.len() as f64 / rate));
    for s in sensors {
        let field = |get: &dyn Fn(&AxisAllan) -> Estimate| {
            let e: Vec<Estimate> = s.axes.iter().map(get).collect();
            (
                json!(e.iter().map(|e| e.value).collect::<Vec<_>>()),
                json!(e.iter().map(|e| e.std).collect::<Vec<_>>()),
                json!(e.iter().map(|e| e.upper).collect::<Vec<_>>()),
            )
        };
        let (n, n_std, n_up) = field(&|a| a.fit.noise_density());
        let (k, k_std, k_up) = field(&|a| a.fit.random_walk());
        let (b, b_std, b_up) = field(&|a| a.fit.bias_instability());
        let allan: Vec<Value> = s
            .axes
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let band: Vec<(f64, f64)> = (0..a.tau.len()).map(|j| a.interval(j)).collect();
                json!({
                    "axis": AXES[i],
                    "tau_s": a.tau,
                    "adev": a.adev,
                    "adev_lower_1sigma": band.iter().map(|b| b.0).collect::<Vec<_>>(),
                    "adev_upper_1sigma": band.iter().map(|b| b.1).collect::<Vec<_>>(),
                    "edf": a.fit.edf,
                    "model_adev": a.fit.model.iter().map(|v| v.sqrt()).collect::<Vec<_>>(),
                    "fit_from_tau_s": a.tau[a.fit.first],
                    "misfit_chi2": a.fit.misfit,
                    "model_consistent": a.fit.consistent,
                    "theta": a.fit.theta,
                })
            })
            .collect();
        let units = if s.name == "accelerometer" {
            json!({"noise_density": "m/s^2/sqrt(Hz)", "random_walk": "m/s^3/sqrt(Hz)",
                   "bias_instability": "m/s^2", "adev": "m/s^2"})
        } else {
            json!({"noise_density": "rad/s/sqrt(Hz)", "random_walk": "rad/s^2/sqrt(Hz)",
                   "bias_instability": "rad/s", "adev": "rad/s"})
        };
        out.insert(
            s.name.into(),
            json!({
                "units": units,
                "noise_density": n,
                "random_walk": k,
                "bias_instability": b,
                "std": {"noise_density": n_std, "random_walk": k_std, "bias_instability": b_std},
                "upper_2sigma": {"noise_density": n_up, "random_walk": k_up,
                                 "bias_instability": b_up},
                "allan": allan,
            }),
        );
    }
    Value::Object(out)
}

/// A table of the per-axis parameters, for people.
fn print_summary(sensors: &[Sensor]) {
    let show = |e: Estimate| match (e.value, e.std) {
        (Some(v), Some(s)) => format!("{v:.3e} ± {s:.1e}"),
        _ => format!("< {:.2e} (2σ)", e.upper),
    };
    for s in sensors {
        let (density, walk) = if s.name == "accelerometer" {
            ("m/s²/√Hz", "m/s³/√Hz")
        } else {
            ("rad/s/√Hz", "rad/s²/√Hz")
        };
        println!(
            "{} ({}): N [{density}], B [{}], K [{walk}]",
            s.name, s.unit, s.unit
        );
        for (i, a) in s.axes.iter().enumerate() {
            println!(
                "  {}  N {:<22} B {:<22} K {}",
                AXES[i],
                show(a.fit.noise_density()),
                show(a.fit.bias_instability()),
                show(a.fit.random_walk())
            );
        }
    }
}
