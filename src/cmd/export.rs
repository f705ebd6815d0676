//! `accelcal export CAL.json --to imutk|kalibr|c|px4|ardupilot|fusion`: the calibration in
//! another tool's format, or as C for firmware.

use crate::output::{Outputs, usage, warn, write_file};
use accelcal::io::export::to_target;
use accelcal::io::read_calibration;
use std::path::{Path, PathBuf};

/// Target formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Target {
    /// imu_tk's .calib text (a = T·K·(raw − b)).
    Imutk,
    /// Kalibr's scale-misalignment YAML (a_meas = M·a + b, M lower-triangular).
    Kalibr,
    /// A C99 header: the coefficients and accelcal_apply()/accelcal_apply_f() (m/s²).
    C,
    /// A PX4 parameter file (CAL_ACC0_*OFF/*SCALE, QGroundControl format).
    Px4,
    /// An ArduPilot parameter file (INS_ACCOFFS_*, INS_ACCSCAL_*).
    Ardupilot,
    /// x-io Fusion's inertial calibration (misalignment, sensitivity, offset) as C.
    Fusion,
}

impl Target {
    /// The command-line name.
    fn name(self) -> &'static str {
        match self {
            Target::Imutk => "imutk",
            Target::Kalibr => "kalibr",
            Target::C => "c",
            Target::Px4 => "px4",
            Target::Ardupilot => "ardupilot",
            Target::Fusion => "fusion",
        }
    }
}

/// Options of `accelcal export`.
#[derive(clap::Args)]
pub struct Args {
    /// The calibration file.
    calibration: PathBuf,
    /// The format to write.
    #[arg(long, value_enum)]
    to: Target,
    /// The file to write (default or `-`: standard output).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write the calibration's gyroscope for imu_tk to this file (with --to imutk).
    #[arg(long = "gyro-out")]
    gyro_out: Option<std::path::PathBuf>,
    /// Replace OUT if it exists.
    #[arg(long)]
    force: bool,
    /// Print {"to", "text", "warnings"} as JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// Runs `accelcal export`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let mut outputs = Outputs::new(a.force, &[&a.calibration]);
    // With --json alone the text is inside the JSON.
    let path = a.out.as_deref().unwrap_or(std::path::Path::new("-"));
    let write_text = a.out.is_some() || !a.json;
    if write_text {
        outputs.add(path)?;
    }
    if a.json && outputs.uses_stdout() {
        return usage("--json already prints the exported text on standard output: drop --out -");
    }
    let cal = read_calibration(&a.calibration)?;
    let mut export = match a.to {
        // The header carries the gyroscope's twin when the file has a gyroscope.
        Target::C => c_header(&a.calibration, &cal)?,
        _ => to_target(a.to.name(), &cal)?,
    };
    let gyro_out = a.gyro_out.as_deref();
    export.text += &gyro_export(&a.calibration, &cal, a.to.name(), gyro_out, a.force)?;
    for w in &export.warnings {
        warn(w);
    }
    let to_file = a.out.is_some() && !outputs.uses_stdout();
    let texts: &[&str] = if write_text { &[&export.text] } else { &[] };
    outputs.commit(texts)?;
    if to_file {
        eprintln!("accelcal: exported to {}", path.display());
    }
    if a.json {
        let v = serde_json::json!({ "to": a.to.name(), "text": export.text, "warnings": export.warnings });
        println!("{}", serde_json::to_string_pretty(&v)?);
    }
    Ok(())
}

/// The C header of the calibration file `path`, with `accelcal_apply_gyro` when it holds a
/// gyroscope (ω = M·(raw − b) in rad/s).
fn c_header(
    path: &std::path::Path,
    cal: &accelcal::Calibration,
) -> anyhow::Result<accelcal::io::export::Export> {
    use accelcal::io::export_c::{LinearTwin, to_c_header_with};
    let twin = match accelcal::io::calibration_file::read_gyroscope(path)? {
        None => None,
        Some(g) => Some(LinearTwin {
            name: "accelcal_apply_gyro".into(),
            prefix: "ACCELCAL_GYRO".into(),
            output: "angular rate in rad/s".into(),
            matrix: g.model.inverse_matrix().ok_or_else(|| {
                anyhow::anyhow!(
                    "{}: the gyroscope's calibration is singular",
                    path.display()
                )
            })?,
            bias: g.model.bias,
        }),
    };
    Ok(to_c_header_with(cal, twin.as_ref())?)
}

/// `export --gyro-out FILE` (imu_tk) or the gyroscope block appended to Kalibr's YAML: the
/// text to append to the accelerometer's export of target `to`, if any. The other targets
/// hold the accelerometer only.
fn gyro_export(
    calibration: &Path,
    cal: &accelcal::Calibration,
    to: &str,
    gyro_out: Option<&Path>,
    force: bool,
) -> anyhow::Result<String> {
    if gyro_out.is_some() && to != "imutk" {
        return usage(format!(
            "--gyro-out is for --to imutk (Kalibr's YAML holds both sensors; --to {to} writes \
             the accelerometer only)"
        ));
    }
    let gyro: Option<accelcal::gyro::GyroCalibration> =
        accelcal::io::calibration_file::read_gyroscope(calibration)?;
    let Some(g) = gyro else {
        if gyro_out.is_some() {
            return usage(format!(
                "{}: the calibration has no gyroscope to write with --gyro-out",
                calibration.display()
            ));
        }
        return Ok(String::new());
    };
    match (to, gyro_out) {
        ("kalibr", _) => {
            let e = accelcal::io::export_gyro::gyro_to_kalibr(cal, &g)?;
            e.warnings.iter().for_each(|w| warn(w));
            Ok(e.text)
        }
        ("imutk", Some(path)) => {
            let e = accelcal::io::export_gyro::gyro_to_imutk(&g)?;
            write_file(path, &e.text, force)?;
            eprintln!("accelcal: gyroscope exported to {}", path.display());
            Ok(String::new())
        }
        ("imutk", None) => {
            warn("the calibration has a gyroscope: give --gyro-out FILE to export it for imu_tk");
            Ok(String::new())
        }
        _ => Ok(String::new()),
    }
}
