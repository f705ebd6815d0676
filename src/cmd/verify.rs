//! `accelcal verify`: the 24-position verification of a calibration (§7.1, Tables 5–7).

use crate::output::usage;
use accelcal::coefficients::TABLE2;
use accelcal::io::{read_calibration, read_positions};
use accelcal::schedule::paper24;
use accelcal::simulate::{STANDARD_NOISE_G, noise_rng, simulate_positions};
use accelcal::verify::{Verification, verify};
use serde_json::json;
use std::path::PathBuf;

/// Options of `accelcal verify`.
#[derive(clap::Args)]
pub struct Args {
    /// The calibration file to verify.
    calibration: PathBuf,
    /// Verification data: a positions file with known orientations (ux, uy, uz).
    #[arg(long, conflicts_with = "simulate")]
    data: Option<PathBuf>,
    /// Make fresh 24-position data from the Table 2 truth instead.
    #[arg(long)]
    simulate: bool,
    /// Noise of the simulated data (g per axis).
    #[arg(long, default_value_t = STANDARD_NOISE_G, requires = "simulate")]
    noise: f64,
    /// Seed of the simulated data.
    #[arg(long, default_value_t = 1, requires = "simulate")]
    seed: u64,
    /// Print the verification as JSON.
    #[arg(long)]
    json: bool,
}

/// Runs `accelcal verify`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let cal = read_calibration(&a.calibration)?;
    super::gravity::say_from_file(&cal, &a.calibration);
    let positions = match (&a.data, a.simulate) {
        (Some(path), false) => read_positions(path)?,
        (None, true) => {
            crate::cmd::simulate::check_noise(a.noise)?;
            eprintln!(
                "accelcal: fresh paper24 data from Table 2, noise {} g, seed {}",
                a.noise, a.seed
            );
            simulate_positions(
                &TABLE2,
                &paper24(),
                a.noise,
                &mut noise_rng(a.seed, 1 << 20),
            )
        }
        _ => return usage("give either --data FILE or --simulate"),
    };
    // One rule for every model: the summary is the error after removing the frame rotation,
    // which a gravity-only calibration cannot determine (gauge12 fixes it by convention,
    // paper15 leaves it where its start was); the error as calibrated is shown beside it.
    let v = verify(&cal.coefficients, &positions, cal.g_local, true)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&to_json(&v))?);
    } else {
        print_table(&v);
    }
    Ok(())
}

/// The verification as the JSON of issue 5.
pub fn to_json(v: &Verification) -> serde_json::Value {
    let arr = |x: &nalgebra::Vector3<f64>| json!([x.x, x.y, x.z]);
    json!({
        "positions": v.positions.iter().map(|p| json!({
            "theoretical": arr(&p.theoretical),
            "calculated": arr(&p.calculated),
            "error_mg": arr(&p.error_mg),
        })).collect::<Vec<_>>(),
        "mean_mg": arr(&v.stats.mean_mg),
        "std_mg": arr(&v.stats.std_mg),
        "rotation_arcsec": v.rotation_arcsec,
        "aligned": v.aligned,
        "unaligned": { "mean_mg": arr(&v.unaligned.mean_mg), "std_mg": arr(&v.unaligned.std_mg) },
        "summary": "mean_mg and std_mg are after removing the frame rotation (rotation_arcsec); unaligned keeps the calibrated frame",
    })
}

fn print_table(v: &Verification) {
    println!(
        "{:>3} {:>10} {:>10} {:>10}   {:>10} {:>10} {:>10}   {:>10} {:>10} {:>10}",
        "#", "Ax_T", "Ay_T", "Az_T", "Ax_c", "Ay_c", "Az_c", "dAx mg", "dAy mg", "dAz mg"
    );
    for (j, p) in v.positions.iter().enumerate() {
        let cells: Vec<String> = p
            .row()
            .iter()
            .map(|x| format!("{:>10}", crate::report::format::fixed(*x, 6)))
            .collect();
        println!(
            "{:>3} {}   {}   {}",
            j + 1,
            cells[..3].join(" "),
            cells[3..6].join(" "),
            cells[6..].join(" ")
        );
    }
    println!(
        "rotation between the calibrated and the known frame: {:.3} arcsec (removed in the \
         table above and in the summary, for every model: a gravity-only calibration cannot \
         determine it)",
        v.rotation_arcsec
    );
    println!(
        "{:<34} {:>10} {:>10} {:>10}   {:>10} {:>10} {:>10}",
        "", "mean x mg", "mean y mg", "mean z mg", "std x mg", "std y mg", "std z mg"
    );
    for (label, s) in [
        ("rotation removed (summary)", &v.rotation_removed),
        ("as calibrated (frame not rotated)", &v.unaligned),
    ] {
        let cells: Vec<String> = s
            .mean_mg
            .iter()
            .chain(s.std_mg.iter())
            .map(|x| format!("{:>10}", crate::report::format::fixed(*x, 6)))
            .collect();
        println!(
            "{label:<34} {}   {}",
            cells[..3].join(" "),
            cells[3..].join(" ")
        );
    }
}
