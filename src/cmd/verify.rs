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
    let positions = match (&a.data, a.simulate) {
        (Some(path), false) => read_positions(path)?,
        (None, true) => {
            if !(a.noise >= 0.0) || !a.noise.is_finite() {
                return usage(format!(
                    "--noise must be a finite number ≥ 0, not {}",
                    a.noise
                ));
            }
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
    let v = verify(
        &cal.coefficients,
        &positions,
        cal.g_local,
        cal.model.is_gauge_fixed(),
    )?;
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
    })
}

fn print_table(v: &Verification) {
    println!(
        "{:>3} {:>10} {:>10} {:>10}   {:>10} {:>10} {:>10}   {:>10} {:>10} {:>10}",
        "#", "Ax_T", "Ay_T", "Az_T", "Ax_c", "Ay_c", "Az_c", "dAx mg", "dAy mg", "dAz mg"
    );
    for (j, p) in v.positions.iter().enumerate() {
        let cells: Vec<String> = p.row().iter().map(|x| format!("{x:>10.6}")).collect();
        println!(
            "{:>3} {}   {}   {}",
            j + 1,
            cells[..3].join(" "),
            cells[3..6].join(" "),
            cells[6..].join(" ")
        );
    }
    let s = &v.stats;
    println!(
        "mean (mg): {:>10.6} {:>10.6} {:>10.6}",
        s.mean_mg.x, s.mean_mg.y, s.mean_mg.z
    );
    println!(
        "std  (mg): {:>10.6} {:>10.6} {:>10.6}",
        s.std_mg.x, s.std_mg.y, s.std_mg.z
    );
    println!(
        "rotation between the calibrated and the known frame: {:.3} arcsec ({})",
        v.rotation_arcsec,
        if v.aligned {
            "removed above"
        } else {
            "not removed"
        }
    );
    if v.aligned {
        let u = &v.unaligned;
        println!(
            "without alignment: mean {:.6?} mg, std {:.6?} mg",
            u.mean_mg.as_slice(),
            u.std_mg.as_slice()
        );
    }
}
