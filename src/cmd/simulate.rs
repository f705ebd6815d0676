//! `accelcal simulate`: static positions of a sensor with known coefficients (docs/reproduction.md,
//! The data).

use crate::output::{Outputs, usage, warn};
use accelcal::coefficients::{Coefficients, TABLE2};
use accelcal::io::positions_file::positions_csv;
use accelcal::io::read_calibration;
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
    /// The positions file to write (CSV: ax,ay,az,sx,sy,sz,ux,uy,uz; `-`: standard output).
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

/// Largest noise of a position mean, g: beyond it a "static position" means nothing.
pub const MAX_NOISE_G: f64 = 1.0;

/// Checks `--noise` (g per axis): a finite number in [0, 1].
pub fn check_noise(noise: f64) -> anyhow::Result<()> {
    if (0.0..=MAX_NOISE_G).contains(&noise) {
        return Ok(());
    }
    usage(format!(
        "--noise must be between 0 and {MAX_NOISE_G} g (per axis, on each position's mean),          not {noise}"
    ))
}

/// Runs `accelcal simulate`.
pub fn run(a: Args) -> anyhow::Result<()> {
    check_noise(a.noise)?;
    if a.json && a.out.as_os_str() == "-" {
        return usage("--out - prints the positions on standard output: drop --json");
    }
    let truth_file = (a.truth != "paper").then(|| std::path::Path::new(&a.truth));
    let mut outputs = Outputs::new(a.force, truth_file.as_slice());
    outputs.add(&a.out)?;
    let truth = load_truth(&a.truth)?;
    let mut schedule_rng = ChaCha8Rng::seed_from_u64(a.seed);
    schedule_rng.set_stream(1 << 33);
    let orientations = a.schedule.orientations(&mut schedule_rng);
    let positions = simulate_positions(&truth, &orientations, a.noise, &mut noise_rng(a.seed, 0));
    if a.noise == 0.0 {
        warn("noise 0: the file has no standard errors (sx, sy, sz)");
    }
    // The truth is validated and the noise bounded, so this cannot happen; but a positions
    // file with a non-finite number would be an answer no one can use.
    if positions.items.iter().any(|p| {
        !p.n.iter()
            .chain(p.se.iter().flatten())
            .all(|v| v.is_finite())
    }) {
        return Err(accelcal::Error::Computation(
            "the simulated readings are not finite numbers: nothing written".into(),
        )
        .into());
    }
    outputs.commit(&[positions_csv(&positions)])?;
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
