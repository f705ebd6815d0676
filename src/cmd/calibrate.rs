//! `accelcal calibrate`: identify the error coefficients from a positions file.

use crate::output::{usage, warn, write_file};
use accelcal::coefficients::{COUNT, Coefficients, Model, NAMES};
use accelcal::io::{read_positions, to_json};
use accelcal::strategy::direct::{G_LOCAL, Units, calibrate_lm, calibrate_turntable};
use std::path::PathBuf;

/// Identification methods.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// Levenberg–Marquardt on the gravity norm (deterministic).
    Lm,
    /// The conventional turntable calibration (needs known orientations).
    Turntable,
}

/// Options of `accelcal calibrate`.
#[derive(clap::Args)]
pub struct Args {
    /// A positions file (CSV with ax,ay,az and optionally sx,sy,sz and ux,uy,uz).
    input: PathBuf,
    /// The coefficients to fit (default gauge12, paper15 for turntable).
    #[arg(long)]
    model: Option<Model>,
    /// Identification method.
    #[arg(long, value_enum, default_value = "lm")]
    method: Method,
    /// Local gravity in m/s² (what 1 g means when the calibration is applied).
    #[arg(long = "g", default_value_t = G_LOCAL)]
    g_local: f64,
    /// The sensor's raw output unit, recorded in the calibration file.
    #[arg(long, default_value = "pulse")]
    unit: String,
    /// The calibration file to write.
    #[arg(long)]
    out: PathBuf,
    /// Also print the calibration JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Replace OUT if it exists.
    #[arg(long)]
    force: bool,
}

/// Runs `accelcal calibrate`.
pub fn run(a: Args) -> anyhow::Result<()> {
    if !(a.g_local > 0.0) || !a.g_local.is_finite() {
        return usage(format!(
            "--g must be a positive number of m/s², not {}",
            a.g_local
        ));
    }
    if a.out.exists() && !a.force {
        return Err(accelcal::Error::Exists(a.out.clone()).into());
    }
    let positions = read_positions(&a.input)?;
    let units = Units {
        output_unit: a.unit.clone(),
        g_local: a.g_local,
    };
    let outcome = match a.method {
        Method::Lm => calibrate_lm(
            &positions,
            a.model.unwrap_or(Model::Gauge12),
            &Coefficients([0.0; COUNT]),
            &units,
        )?,
        Method::Turntable => {
            calibrate_turntable(&positions, a.model.unwrap_or(Model::Paper15), &units)?
        }
    };
    for w in &outcome.warnings {
        warn(w);
    }
    let cal = &outcome.calibration;
    if !cal.not_identifiable.is_empty() {
        warn(&format!(
            "not identifiable from this data (1σ larger than the value): {}",
            cal.not_identifiable_names().join(", ")
        ));
    }
    let text = serde_json::to_string_pretty(&to_json(cal))? + "\n";
    write_file(&a.out, &text, a.force)?;
    if a.json {
        print!("{text}");
    } else {
        print_summary(cal);
    }
    eprintln!("accelcal: calibration written to {}", a.out.display());
    Ok(())
}

/// A table of the coefficients with their 1σ, for people.
fn print_summary(cal: &accelcal::Calibration) {
    println!(
        "{} fit of {} on {} positions: σ = {:.3e} g², RMS(|a|-1) = {:.3e} g",
        cal.fit.method, cal.model, cal.fit.positions, cal.fit.sigma, cal.fit.residual_rms_g
    );
    for k in 0..COUNT {
        let note = if cal.fixed.contains(&k) {
            "fixed"
        } else if cal.not_identifiable.contains(&k) {
            "not identifiable from this data"
        } else {
            ""
        };
        let std = cal.std[k].map_or("-".to_string(), |s| format!("{s:.3e}"));
        println!(
            "  {:<4} {:>+20.12e}  ± {:<10} {}",
            NAMES[k], cal.coefficients.0[k], std, note
        );
    }
}
