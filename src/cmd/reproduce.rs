//! `accelcal reproduce`: the paper's experiment on built-in defaults.

use crate::report::{experiment, write_report};
use std::path::PathBuf;
use std::time::Instant;

/// Options of `accelcal reproduce`.
#[derive(clap::Args)]
pub struct Args {
    /// Folder for report.md, results.json, timing.json and the figures.
    #[arg(long, default_value = "report")]
    out: PathBuf,
    /// Monte Carlo runs per setup and method.
    #[arg(long, default_value_t = 100)]
    runs: u64,
    /// Seed of every random stream.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Rate of Table 8's 24-hour static navigation test, Hz (the paper's 100 by default). At
    /// rest the inputs are constant and 10 Hz integrates them as well in a tenth of the time,
    /// but it draws another angle-random-walk realization, so the absolute errors change (for
    /// quick runs and tests; the differences between calibrations stay).
    #[arg(long, default_value_t = 100.0)]
    nav_rate: f64,
    /// Replace existing report files.
    #[arg(long)]
    force: bool,
    /// Also print results.json on stdout.
    #[arg(long)]
    json: bool,
}

/// Runs `accelcal reproduce`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let max = accelcal::pipeline::MAX_RUNS;
    if !(2..=max).contains(&a.runs) {
        return crate::output::usage(format!(
            "--runs must be between 2 (the report shows spreads over runs) and {max}, not {}",
            a.runs
        ));
    }
    if !(a.nav_rate.is_finite()
        && (sins::mechanization::MIN_NAV_RATE_HZ..=sins::mechanization::MAX_NAV_RATE_HZ)
            .contains(&a.nav_rate))
    {
        return crate::output::usage(format!(
            "--nav-rate must be between {} and {} Hz, not {}",
            sins::mechanization::MIN_NAV_RATE_HZ,
            sins::mechanization::MAX_NAV_RATE_HZ,
            a.nav_rate
        ));
    }
    // Refuse an existing report now, not after the experiment.
    let outputs = crate::report::planned_outputs(&a.out, a.force)?;
    let started = Instant::now();
    eprintln!(
        "accelcal: reproducing the paper: seed {}, {} runs per setup and method",
        a.seed, a.runs
    );
    let settings = experiment::Settings {
        runs: a.runs,
        seed: a.seed,
        noise_g: experiment::DEFAULT_NOISE_G,
        nav_rate_hz: a.nav_rate,
    };
    let mut e = experiment::run(&settings)?;
    e.timing
        .insert("total".into(), started.elapsed().as_secs_f64());
    write_report(&e, outputs)?;
    if a.json {
        let results = crate::report::results::results_json(&e);
        println!("{}", serde_json::to_string_pretty(&results)?);
    }
    eprintln!(
        "accelcal: report written to {}/report.md in {:.1} s",
        a.out.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}
