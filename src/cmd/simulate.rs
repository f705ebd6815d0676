//! `accelcal simulate`: static positions of a sensor with known coefficients (SPEC §7).

use crate::output::warn;
use accelcal::coefficients::{Coefficients, TABLE2};
use accelcal::io::{read_calibration, write_positions};
use accelcal::schedule::Schedule;
use accelcal::simulate::{STANDARD_NOISE_G, noise_rng, simulate_positions};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;

/// Options of `accelcal simulate`.
#[derive(clap::Args)]
pub struct Args {
    /// Orientation schedule: paper24 or random:M.
    #[arg(long, default_value = "paper24")]
    schedule: Schedule,
    /// The true coefficients: "paper" (Table 2) or a calibration file.
    #[arg(long, default_value = "paper")]
    truth: String,
    /// White noise per axis on each position mean, in g.
    #[arg(long, default_value_t = STANDARD_NOISE_G)]
    noise: f64,
    /// Seed of the noise (and of a random schedule).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The positions file to write (CSV: ax,ay,az,sx,sy,sz,ux,uy,uz).
    #[arg(long)]
    out: PathBuf,
    /// Replace OUT if it exists.
    #[arg(long)]
    force: bool,
    /// Print {"positions", "schedule", "noise_g", "seed", "out"} as JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// The true coefficients named by `--truth`.
pub fn load_truth(truth: &str) -> anyhow::Result<Coefficients> {
    Ok(if truth == "paper" {
        TABLE2
    } else {
        read_calibration(std::path::Path::new(truth))?.coefficients
    })
}

/// Runs `accelcal simulate`.
pub fn run(a: Args) -> anyhow::Result<()> {
    if !(a.noise >= 0.0) || !a.noise.is_finite() {
        return crate::output::usage(format!(
            "--noise must be a finite number ≥ 0, not {}",
            a.noise
        ));
    }
    let truth = load_truth(&a.truth)?;
    let mut schedule_rng = ChaCha8Rng::seed_from_u64(a.seed);
    schedule_rng.set_stream(1 << 33);
    let orientations = a.schedule.orientations(&mut schedule_rng);
    let positions = simulate_positions(&truth, &orientations, a.noise, &mut noise_rng(a.seed, 0));
    if a.noise == 0.0 {
        warn("noise 0: the file has no standard errors (sx, sy, sz)");
    }
    write_positions(&a.out, &positions, a.force)?;
    if a.json {
        let v = serde_json::json!({
            "positions": positions.len(),
            "schedule": a.schedule.to_string(),
            "noise_g": a.noise,
            "seed": a.seed,
            "out": a.out.display().to_string(),
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    }
    eprintln!(
        "accelcal: simulated {} positions ({}, noise {} g, seed {}) -> {}",
        positions.len(),
        a.schedule,
        a.noise,
        a.seed,
        a.out.display()
    );
    Ok(())
}
