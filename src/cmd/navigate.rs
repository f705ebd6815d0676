//! `accelcal navigate`: the static navigation test of the paper's §7.2 (docs/navigation.md) with
//! perfect or calibrated accelerometers.

use crate::cmd::simulate::load_truth;
use crate::output::{Outputs, usage};
use accelcal::io::read_calibration;
use accelcal::navigation::{
    DEFAULT_G_LOCAL, NavigationOutcome, navigate_calibration, navigate_perfect,
};
use nalgebra::Vector3;
use serde_json::json;
use sins::mechanization::{MAX_NAV_RATE_HZ, MIN_NAV_RATE_HZ};
use sins::static_test::MAX_DURATION_S;
use sins::{Alignment, Geodetic, GyroErrors, StaticTestConfig, StaticTestResult};
use std::fmt::Write as _;
use std::path::PathBuf;

/// How the navigator gets its initial attitude.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Align {
    /// Start from the true attitude.
    True,
    /// Analytic coarse alignment from the first 60 s of samples.
    Coarse,
}

/// Options of `accelcal navigate`.
#[derive(clap::Args)]
pub struct Args {
    /// The calibration to navigate with; without it the accelerometers are perfect (plus
    /// --accel-bias). Without --truth the calibration is taken as the sensor's truth and its
    /// own 1σ are propagated: --draws perturbed calibrations give the distribution of the
    /// error they cost.
    #[arg(long)]
    cal: Option<PathBuf>,
    /// The sensor's true coefficients, to navigate a calibration against: "paper" (Table 2,
    /// the paper's experiment) or a calibration file.
    #[arg(long, requires = "cal")]
    truth: Option<String>,
    /// Perturbed calibrations drawn from the calibration's 1σ (without --truth).
    #[arg(long, default_value_t = 20, conflicts_with = "truth")]
    draws: u64,
    /// Navigation duration, hours.
    #[arg(long, default_value_t = 24.0, allow_hyphen_values = true)]
    hours: f64,
    /// Sample and navigation rate, Hz.
    #[arg(long, default_value_t = 100.0, allow_hyphen_values = true)]
    rate: f64,
    /// Gyro bias on the body x, y, z axes, °/h.
    #[arg(long, value_name = "X,Y,Z", default_value = "0.01,0.01,0.01",
          value_parser = parse_triple, allow_hyphen_values = true)]
    gyro_bias: [f64; 3],
    /// Gyro angle random walk, °/√h.
    #[arg(long, default_value_t = 0.001, allow_hyphen_values = true)]
    gyro_arw: f64,
    /// A noise file (the imu.yaml of `accelcal noise`, or any Kalibr imu.yaml): the gyro angle
    /// random walk is its gyroscope_noise_density (rad/s/√Hz, converted to °/√h) instead of
    /// --gyro-arw. The accelerometer keys are not used: the test's accelerometers err only
    /// by their calibration and --accel-bias.
    #[arg(long, value_name = "IMU_YAML", conflicts_with = "gyro_arw")]
    noise: Option<PathBuf>,
    /// Extra accelerometer bias on x, y, z, g (added to the specific force the sensor sees).
    #[arg(long, value_name = "X,Y,Z", default_value = "0,0,0",
          value_parser = parse_triple, allow_hyphen_values = true)]
    accel_bias: [f64; 3],
    /// Latitude of the unit, degrees (north positive).
    #[arg(long, default_value_t = 45.78, allow_hyphen_values = true)]
    lat: f64,
    /// Longitude of the unit, degrees (east positive).
    #[arg(long, default_value_t = 126.68, allow_hyphen_values = true)]
    lon: f64,
    /// Initial attitude: the true one, or coarse alignment from the first 60 s.
    #[arg(long, value_enum, default_value_t = Align::True)]
    align: Align,
    /// Seed of the gyro angle random walk and of the calibration draws.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Write the position error against time (CSV t_s,error_nmi, every second) to this file
    /// (`-`: standard output).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace OUT if it exists.
    #[arg(long, requires = "out")]
    force: bool,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
}

/// Parses "X,Y,Z" into three finite numbers.
fn parse_triple(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let [x, y, z] = parts[..] else {
        return Err(format!(
            "expected three comma-separated numbers X,Y,Z, got {} value(s)",
            parts.len()
        ));
    };
    let num = |p: &str| match p.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("'{p}' is not a finite number")),
    };
    Ok([num(x)?, num(y)?, num(z)?])
}

/// The static test's configuration from the options, with option-named messages for bad values.
fn config(a: &Args) -> anyhow::Result<StaticTestConfig> {
    let max_hours = MAX_DURATION_S / 3600.0;
    if !(a.hours.is_finite() && a.hours > 0.0 && a.hours <= max_hours) {
        return usage(format!(
            "--hours must be a number > 0 and at most {max_hours:.1}, not {}",
            a.hours
        ));
    }
    if !(-180.0..=180.0).contains(&a.lon) {
        return usage(format!(
            "--lon must be between -180 and 180 degrees, not {}",
            a.lon
        ));
    }
    if !(a.rate.is_finite() && (MIN_NAV_RATE_HZ..=MAX_NAV_RATE_HZ).contains(&a.rate)) {
        return usage(format!(
            "--rate must be between {MIN_NAV_RATE_HZ} and {MAX_NAV_RATE_HZ} Hz \
             (the error is recorded every second), not {}",
            a.rate
        ));
    }
    if !(a.gyro_arw.is_finite() && a.gyro_arw >= 0.0) {
        return usage(format!(
            "--gyro-arw must be a finite number ≥ 0 (°/√h), not {}",
            a.gyro_arw
        ));
    }
    let position = match Geodetic::from_degrees(a.lat, a.lon, Geodetic::harbin().height_m()) {
        Ok(p) => p,
        Err(e) => return usage(format!("--lat/--lon: {e}")),
    };
    let config = StaticTestConfig {
        position,
        rate_hz: a.rate,
        hours: a.hours,
        gyro: GyroErrors::from_deg_per_hour(a.gyro_bias, a.gyro_arw),
        alignment: match a.align {
            Align::True => Alignment::TrueAttitude,
            Align::Coarse => Alignment::coarse_60s(),
        },
        seed: a.seed,
        ..StaticTestConfig::default()
    };
    // Anything the checks above missed is still the user's input.
    if let Err(e) = config.validate() {
        return usage(e.to_string());
    }
    Ok(config)
}

/// °/√h per rad/√s (= rad/s/√Hz): degrees per radian times √(3600 s/h).
const DEG_SQRT_H_PER_RAD_SQRT_S: f64 = 180.0 / std::f64::consts::PI * 60.0;

/// The gyro angle random walk (°/√h) of the noise file `path`, said on stderr.
fn arw_from_noise_file(path: &std::path::Path) -> anyhow::Result<f64> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|error| accelcal::Error::Io {
        path: path.to_path_buf(),
        error,
    })?;
    let density = accelcal::noise::report::kalibr_value(&file, &text, "gyroscope_noise_density")?;
    let arw = density * DEG_SQRT_H_PER_RAD_SQRT_S;
    eprintln!(
        "accelcal: gyro angle random walk from {file}: gyroscope_noise_density {density:e} \
         rad/s/√Hz = {arw:.6} °/√h"
    );
    Ok(arw)
}

/// `x` with at most six decimals, without trailing zeros.
fn short(x: f64) -> String {
    let s = format!("{x:.6}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Runs `accelcal navigate`.
pub fn run(mut a: Args) -> anyhow::Result<()> {
    if let Some(path) = &a.noise {
        a.gyro_arw = arw_from_noise_file(path)?;
    }
    let config = config(&a)?;
    // Fail before a run of minutes rather than after it.
    let truth_file = a
        .truth
        .as_deref()
        .filter(|t| *t != "paper")
        .map(std::path::Path::new);
    let mut inputs: Vec<&std::path::Path> = truth_file.into_iter().collect();
    inputs.extend(a.cal.as_deref());
    inputs.extend(a.noise.as_deref());
    let mut outputs = Outputs::new(a.force, &inputs);
    if let Some(out) = &a.out {
        outputs.add(out)?;
        if a.json && outputs.uses_stdout() {
            return usage("--out - and --json both print on standard output: give one");
        }
    }
    let bias_g = Vector3::from(a.accel_bias);
    let (outcome, what) = match (&a.cal, &a.truth) {
        (None, _) => (
            navigate_perfect(DEFAULT_G_LOCAL, &config, bias_g)?,
            "perfect accelerometers".to_string(),
        ),
        (Some(path), None) => return run_uncertainty(&a, path, &config, bias_g, outputs),
        (Some(path), Some(truth_name)) => {
            let cal = read_calibration(path)?;
            let truth = load_truth(truth_name)?;
            (
                navigate_calibration(&truth, &cal, &config, bias_g)?,
                format!(
                    "truth {} calibrated with {} ({})",
                    truth_name,
                    path.display(),
                    cal.model
                ),
            )
        }
    };
    eprintln!(
        "accelcal: static test, {what}, accelerometer bias {:?} g; {} h at {} Hz, \
         {}° {}°, gyro bias {:?} °/h, ARW {} °/√h, {} attitude, seed {}",
        a.accel_bias,
        a.hours,
        a.rate,
        a.lat,
        a.lon,
        a.gyro_bias,
        short(a.gyro_arw),
        match a.align {
            Align::True => "true initial",
            Align::Coarse => "coarse-aligned (60 s)",
        },
        a.seed
    );
    if let Some(out) = &a.out {
        let to_stdout = outputs.uses_stdout();
        outputs.commit(&[series_csv(&outcome.result)])?;
        if to_stdout {
            // The series is the output: no table after it.
            return Ok(());
        }
        eprintln!("accelcal: error series -> {}", out.display());
    }
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&to_json(&outcome, a.seed))?
        );
    } else {
        print_text(&outcome);
    }
    Ok(())
}

/// Most calibrations `--draws` may take: each one is a whole navigation run.
const MAX_DRAWS: u64 = 1000;

/// `navigate --cal FILE` without --truth: what the calibration's own uncertainty costs.
fn run_uncertainty(
    a: &Args,
    path: &std::path::Path,
    config: &StaticTestConfig,
    bias_g: Vector3<f64>,
    outputs: Outputs,
) -> anyhow::Result<()> {
    if !(2..=MAX_DRAWS).contains(&a.draws) {
        return usage(format!(
            "--draws must be between 2 (the result is a distribution) and {MAX_DRAWS} (each \
             draw is a whole navigation run), not {}",
            a.draws
        ));
    }
    let cal = read_calibration(path)?;
    eprintln!(
        "accelcal: static test with {} taken as the sensor's truth; {} calibrations drawn from its \
         1σ (seed {}); {} h at {} Hz, {}° {}°, gyro bias {:?} °/h, ARW {} °/√h",
        path.display(),
        a.draws,
        a.seed,
        a.hours,
        a.rate,
        a.lat,
        a.lon,
        a.gyro_bias,
        short(a.gyro_arw)
    );
    let cost = accelcal::navigation::uncertainty_cost(&cal, config, bias_g, a.draws, a.seed)?;
    if let Some(out) = &a.out {
        outputs.commit(&[series_csv(&cost.reference)])?;
        eprintln!(
            "accelcal: error series of the calibration itself -> {}",
            out.display()
        );
    }
    let p = accelcal::navigation::percentile;
    let names: Vec<&str> = cost
        .perturbed
        .iter()
        .map(|&k| accelcal::coefficients::NAMES[k])
        .collect();
    if a.json {
        let v = json!({
            "mode": "calibration uncertainty",
            "hours": cost.reference.hours,
            "rate_hz": cost.reference.rate_hz,
            "seed": a.seed,
            "draws": a.draws,
            "perturbed": names,
            "reference_final_error_nmi": cost.reference.final_error_nmi,
            "final_error_nmi": {
                "median": p(&cost.final_error_nmi, 0.5),
                "p95": p(&cost.final_error_nmi, 0.95),
                "values": cost.final_error_nmi,
            },
            "added_final_error_m": {
                "median": p(&cost.added_final_m, 0.5),
                "p95": p(&cost.added_final_m, 0.95),
                "values": cost.added_final_m,
            },
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!(
            "The calibration is taken as the sensor's truth; {} calibrations drawn from its 1σ \
             (independent normal: {}) navigate it.",
            a.draws,
            names.join(", ")
        );
        println!(
            "with the calibration itself: error after {} h {:.4} nmi",
            cost.reference.hours, cost.reference.final_error_nmi
        );
        println!(
            "with the drawn calibrations: error after {} h median {:.4} nmi, 95th percentile {:.4} nmi",
            cost.reference.hours,
            p(&cost.final_error_nmi, 0.5),
            p(&cost.final_error_nmi, 0.95)
        );
        println!(
            "what the calibration error adds at the end: median {:.1} m, 95th percentile {:.1} m",
            p(&cost.added_final_m, 0.5),
            p(&cost.added_final_m, 0.95)
        );
    }
    Ok(())
}

/// The error series as CSV: `t_s,error_nmi`, one row per second.
fn series_csv(r: &StaticTestResult) -> String {
    let mut text = String::from("t_s,error_nmi\n");
    for (t, e) in r.series() {
        // Shortest representation that reads back to the same f64.
        let _ = writeln!(text, "{t},{e}");
    }
    text
}

/// The JSON of issue 6; a gauge-fixed calibration adds the uncorrected row and the angle of Q.
fn to_json(o: &NavigationOutcome, seed: u64) -> serde_json::Value {
    let r = &o.result;
    let mut v = json!({
        "hours": r.hours,
        "rate_hz": r.rate_hz,
        "final_error_nmi": r.final_error_nmi,
        "max_error_nmi": r.max_error_nmi,
        "max_error_time_s": r.max_error_time_s,
        "seed": seed,
    });
    if let (Some(u), Some(arcsec)) = (&o.uncorrected, o.gauge_rotation_arcsec) {
        v["uncorrected_final_error_nmi"] = json!(u.final_error_nmi);
        v["uncorrected_max_error_nmi"] = json!(u.max_error_nmi);
        v["gauge_rotation_arcsec"] = json!(arcsec);
    }
    v
}

fn print_text(o: &NavigationOutcome) {
    let row = |label: &str, r: &StaticTestResult| {
        println!(
            "{label}: error after {} h {:.4} nmi; largest {:.4} nmi at {:.2} h",
            r.hours,
            r.final_error_nmi,
            r.max_error_nmi,
            r.max_error_time_s / 3600.0
        );
    };
    match (&o.uncorrected, o.gauge_rotation_arcsec) {
        (Some(u), Some(arcsec)) => {
            println!(
                "The calibration is gauge-fixed: its frame is rotated by Q ({arcsec:.1}″ for \
                 this truth) from the body frame, which gravity alone cannot see."
            );
            row("rotated into the body frame (Qᵀ)", &o.result);
            row("uncorrected (calibrated frame)", u);
            println!(
                "On a real system Q is the accelerometer-to-gyro misalignment: a separate gyro \
                 calibration or the alignment must absorb it. The simulation knows Q and removes it."
            );
        }
        _ => row("position error", &o.result),
    }
}

#[cfg(test)]
mod tests {
    use super::parse_triple;

    #[test]
    fn triples_parse_and_bad_ones_say_why() {
        assert_eq!(parse_triple("0.01, -2,3e-3"), Ok([0.01, -2.0, 3e-3]));
        assert!(parse_triple("1,2").unwrap_err().contains("three"));
        assert!(parse_triple("1,2,3,4").unwrap_err().contains("three"));
        assert!(parse_triple("1,x,3").unwrap_err().contains("'x'"));
        assert!(parse_triple("1,inf,3").unwrap_err().contains("finite"));
    }
}
