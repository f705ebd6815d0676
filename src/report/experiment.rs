//! The paper's simulation experiment (§6) and verification (§7.1), computed: every number
//! the report prints comes from here.

use accelcal::coefficients::{COUNT, Coefficients, Model, TABLE2, TABLE3};
use accelcal::gauge::{Information, crlb, to_gauge12};
use accelcal::model::forward;
use accelcal::positions::Positions;
use accelcal::residual::jacobian;
use accelcal::schedule::paper24;
use accelcal::simulate::{STANDARD_NOISE_G, noise_rng, simulate_positions};
use accelcal::solve::{data_start, lm, turntable};
use accelcal::strategy::four_phase::{FourPhaseConfig, FourPhaseRun, SwarmKind, four_phase};
use accelcal::strategy::joint::{JointConfig, joint};
use accelcal::strategy::monte_carlo::{Spread, count_reasons, repeat};
use accelcal::verify::{Verification, verify};
use indicatif::ProgressBar;
use std::collections::BTreeMap;
use std::time::Instant;

/// Local gravity of the paper's Tables 5–6 (m/s²).
pub const G_LOCAL: f64 = 9.80655;

/// What the experiment is run with.
#[derive(Clone, Debug)]
pub struct Settings {
    /// Monte Carlo runs per setup and method.
    pub runs: u64,
    /// The seed of every stream.
    pub seed: u64,
    /// White noise per axis on each position mean (g).
    pub noise_g: f64,
}

/// How a set of estimates is compared with the truth.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Frame {
    /// Against Table 2 directly (the swarm's frame when it starts at the truth).
    Table2,
    /// Both mapped into gauge12 by the RQ decomposition (SPEC §4).
    Gauge12,
}

impl Frame {
    /// The coefficients compared in this frame: all 15 against Table 2, gauge12's free ones.
    pub fn compared(self) -> Vec<usize> {
        match self {
            Frame::Table2 => (0..COUNT).collect(),
            Frame::Gauge12 => Model::Gauge12.free().to_vec(),
        }
    }

    /// Name printed in tables.
    pub fn name(self) -> &'static str {
        match self {
            Frame::Table2 => "table2",
            Frame::Gauge12 => "gauge12",
        }
    }
}

/// The Monte Carlo runs of one method in one setup.
#[derive(Clone, Debug)]
pub struct MethodRuns {
    /// Method name (nafsa, oafsa, safsa, lm, nafsa-joint, turntable).
    pub method: String,
    /// The frame the estimates are compared in.
    pub frame: Frame,
    /// The truth in that frame.
    pub truth: Coefficients,
    /// Each run's estimate, in that frame.
    pub estimates: Vec<Coefficients>,
    /// The coefficients compared (canonical indices).
    pub compared: Vec<usize>,
    /// Objective evaluations per run.
    pub evaluations: Vec<u64>,
    /// Termination reason → runs.
    pub stopped_by: BTreeMap<String, usize>,
    /// Wall time of all runs (s).
    pub seconds: f64,
}

impl MethodRuns {
    /// Mean and spread over runs.
    pub fn spread(&self) -> Spread {
        Spread::of(&self.estimates)
    }

    /// |mean − truth| / |truth| per coefficient (Table 3's relative error).
    pub fn relative_error(&self) -> [f64; COUNT] {
        let mean = self.spread().mean;
        std::array::from_fn(|k| ((mean.0[k] - self.truth.0[k]) / self.truth.0[k]).abs())
    }

    /// Mean objective evaluations per run.
    pub fn evaluations_per_run(&self) -> f64 {
        self.evaluations.iter().sum::<u64>() as f64 / self.evaluations.len().max(1) as f64
    }

    /// RMS over runs of (estimate − truth) per coefficient.
    pub fn rms_error(&self) -> [f64; COUNT] {
        let n = self.estimates.len() as f64;
        std::array::from_fn(|k| {
            (self
                .estimates
                .iter()
                .map(|e| (e.0[k] - self.truth.0[k]).powi(2))
                .sum::<f64>()
                / n)
                .sqrt()
        })
    }
}

/// One setup of Table 3: a start, a kind of data, and the methods run on it.
#[derive(Clone, Debug)]
pub struct Setup {
    /// Short key (paper_noise_free, paper_noisy, honest).
    pub key: &'static str,
    /// One line for people.
    pub description: String,
    /// The methods' runs.
    pub methods: Vec<MethodRuns>,
}

/// A σ trace for Figure 5.
#[derive(Clone, Debug)]
pub struct Trace {
    /// Method name.
    pub method: &'static str,
    /// (iteration, best σ, mean σ of the swarm, evaluations so far).
    pub rows: Vec<(u64, f64, f64, u64)>,
    /// Iterations at which the swarm was re-initialized.
    pub reinit: Vec<u64>,
}

/// A verified calibration (Tables 5–7).
#[derive(Clone, Debug)]
pub struct Verified {
    /// Method name.
    pub method: String,
    /// The coefficients verified.
    pub coefficients: Coefficients,
    /// The verification on fresh data.
    pub verification: Verification,
}

/// One row of Table 8: a calibration in the 24-hour static navigation test.
#[derive(Clone, Debug)]
pub struct Navigated {
    /// Method name (perfect = ideal accelerometers, the reference).
    pub method: String,
    /// Position error at the end (nmi).
    pub final_error_nmi: f64,
    /// Largest position error and when (nmi, s).
    pub max_error: (f64, f64),
    /// For a gauge-fixed calibration: the final error without rotating back by Q (nmi).
    pub uncorrected_final_nmi: Option<f64>,
    /// (t in h, error in nmi) every minute, for Figure 10.
    pub series: Vec<(f64, f64)>,
}

/// Everything the report shows.
#[derive(Clone, Debug)]
pub struct Experiment {
    /// The settings it was run with.
    pub settings: Settings,
    /// Table 3's setups.
    pub setups: Vec<Setup>,
    /// The gauge12 truth.
    pub gauge_truth: Coefficients,
    /// Angle of the rotation between Table 2's frame and gauge12 (arcsec).
    pub gauge_rotation_arcsec: f64,
    /// CRLB (1σ) of gauge12 at the truth for the experiment's noise.
    pub crlb_gauge12: [Option<f64>; COUNT],
    /// CRLB (1σ) of paper15 at the truth (huge for the unobservable rotations).
    pub crlb_paper15: [Option<f64>; COUNT],
    /// Singular-value ratio of paper15's scaled Jacobian at the truth.
    pub paper15_ratio: f64,
    /// Figure 5's traces (scale-factor phase of the paper setup, noisy, run 0).
    pub figure5: Vec<Trace>,
    /// Tables 5–7: verifications of each method's calibration on fresh data.
    pub verified: Vec<Verified>,
    /// The paper's own pair (Table 2 truth, Table 3 estimate) verified noise-free.
    pub paper_pair: Verification,
    /// Table 8: the static navigation test with each calibration (same gyros and seed).
    pub navigated: Vec<Navigated>,
    /// The navigation test's settings in words.
    pub navigation_settings: String,
    /// Wall time of each part (s).
    pub timing: BTreeMap<String, f64>,
}

fn progress(total: u64) -> ProgressBar {
    // indicatif hides the bar by itself when stderr is not a terminal.
    let bar = ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg:>28} [{bar:30}] {pos}/{len} runs ({elapsed})",
        )
        .expect("a valid template")
        .progress_chars("=> "),
    );
    bar
}

/// Data of Monte Carlo run `run`: fresh noise for every run (MCS mode `noise`).
fn noisy_data(settings: &Settings, run: u64) -> Positions {
    simulate_positions(
        &TABLE2,
        &paper24(),
        settings.noise_g,
        &mut noise_rng(settings.seed, run),
    )
}

fn gauge(c: &Coefficients) -> Coefficients {
    to_gauge12(c).map_or(*c, |g| g.coefficients)
}

/// One run of a method: its estimate, objective evaluations and why it stopped.
type Estimate = (Coefficients, u64, String);

/// A method's Monte Carlo run `run` with that run's optimizer stream.
type RunFn<'a> = &'a (dyn Fn(u64, &mut rand_chacha::ChaCha8Rng) -> Estimate + Sync);

/// Runs every method of a setup, compared with the truth in `frame`.
fn run_setup(
    settings: &Settings,
    key: &'static str,
    description: String,
    frame: Frame,
    methods: &[(&'static str, RunFn)],
    bar: &ProgressBar,
) -> Setup {
    let truth = match frame {
        Frame::Table2 => TABLE2,
        Frame::Gauge12 => gauge(&TABLE2),
    };
    let methods = methods
        .iter()
        .map(|&(method, job)| {
            let started = Instant::now();
            bar.set_message(format!("{key}/{method}"));
            let results = repeat(settings.runs, settings.seed, |run, rng| {
                let out = job(run, rng);
                bar.inc(1);
                out
            });
            MethodRuns {
                method: method.to_string(),
                frame,
                truth,
                estimates: results
                    .iter()
                    .map(|(c, _, _)| match frame {
                        Frame::Table2 => *c,
                        Frame::Gauge12 => gauge(c),
                    })
                    .collect(),
                compared: frame.compared(),
                evaluations: results.iter().map(|r| r.1).collect(),
                stopped_by: count_reasons(results.iter().map(|r| r.2.as_str())),
                seconds: started.elapsed().as_secs_f64(),
            }
        })
        .collect();
    Setup {
        key,
        description,
        methods,
    }
}

fn swarm_job(run: &FourPhaseRun) -> Estimate {
    (
        run.coefficients,
        run.evaluations,
        run.stopped_by.name().to_string(),
    )
}

/// Runs the whole experiment.
pub fn run(settings: &Settings) -> anyhow::Result<Experiment> {
    let mut timing = BTreeMap::new();
    let config = |swarm| FourPhaseConfig {
        swarm,
        ..FourPhaseConfig::default()
    };
    let noise_free = simulate_positions(&TABLE2, &paper24(), 0.0, &mut noise_rng(settings.seed, 0));
    let noise_free_readings = noise_free.readings();
    let zero = Coefficients([0.0; COUNT]);
    let total_jobs = 7 * settings.runs;
    let bar = progress(total_jobs);

    let paper_noise_free = |swarm| {
        let cfg = config(swarm);
        let readings = &noise_free_readings;
        move |_: u64, rng: &mut rand_chacha::ChaCha8Rng| {
            swarm_job(&four_phase(readings, &TABLE2, &cfg, rng).expect("valid swarm settings"))
        }
    };
    let paper_noisy = |swarm| {
        let cfg = config(swarm);
        move |run: u64, rng: &mut rand_chacha::ChaCha8Rng| {
            let data = noisy_data(settings, run);
            swarm_job(
                &four_phase(&data.readings(), &TABLE2, &cfg, rng).expect("valid swarm settings"),
            )
        }
    };
    let (nf_n, nf_o) = (
        paper_noise_free(SwarmKind::Nafsa),
        paper_noise_free(SwarmKind::Oafsa),
    );
    let (pn_n, pn_o) = (paper_noisy(SwarmKind::Nafsa), paper_noisy(SwarmKind::Oafsa));
    let honest_nafsa = |run: u64, rng: &mut rand_chacha::ChaCha8Rng| {
        let readings = noisy_data(settings, run).readings();
        let start = data_start(&readings, &zero).expect("paper24 spans every axis");
        swarm_job(
            &four_phase(&readings, &start, &config(SwarmKind::Nafsa), rng)
                .expect("valid swarm settings"),
        )
    };
    let honest_lm = |run: u64, _: &mut rand_chacha::ChaCha8Rng| {
        let fit = lm::fit(&noisy_data(settings, run), Model::Gauge12, &zero)
            .expect("paper24 determines gauge12");
        (
            fit.coefficients,
            fit.evaluations as u64,
            "converged".to_string(),
        )
    };
    let joint_config = JointConfig::default();
    let honest_joint = |run: u64, rng: &mut rand_chacha::ChaCha8Rng| {
        let r = joint(
            &noisy_data(settings, run).readings(),
            &zero,
            &joint_config,
            rng,
        )
        .expect("paper24 determines gauge12");
        (
            r.coefficients,
            r.evaluations,
            r.stopped_by.name().to_string(),
        )
    };
    let setups = vec![
        run_setup(
            settings,
            "paper_noise_free",
            "paper setup: start = Table 2 presets = truth, noise-free data, MCS mode seeds".into(),
            Frame::Table2,
            &[("nafsa", &nf_n), ("oafsa", &nf_o)],
            &bar,
        ),
        run_setup(
            settings,
            "paper_noisy",
            format!(
                "paper setup: start = truth, {} g noise, MCS mode noise (fresh noise every run)",
                settings.noise_g
            ),
            Frame::Table2,
            &[("nafsa", &pn_n), ("oafsa", &pn_o)],
            &bar,
        ),
        run_setup(
            settings,
            "honest",
            format!(
                "honest setup: start at the data-derived guess (SPEC §5.4), {} g noise, MCS mode \
                 noise; compared in gauge12",
                settings.noise_g
            ),
            Frame::Gauge12,
            &[
                ("nafsa", &honest_nafsa),
                ("lm", &honest_lm),
                ("nafsa-joint", &honest_joint),
            ],
            &bar,
        ),
    ];
    bar.finish_and_clear();
    for s in &setups {
        for m in &s.methods {
            timing.insert(format!("{}/{}", s.key, m.method), m.seconds);
        }
    }

    let started = Instant::now();
    let (all, g12) = (Frame::Table2.compared(), Frame::Gauge12.compared());
    let gauged = to_gauge12(&TABLE2).expect("Table 2 is regular");
    let truth_readings: Vec<_> = paper24()
        .iter()
        .map(|a| forward(&gauged.coefficients, a))
        .collect();
    let info = Information::new(
        &jacobian(&gauged.coefficients, &truth_readings, &g12)?,
        &g12,
    );
    let crlb_gauge12 = crlb(&info, settings.noise_g);
    let all_readings: Vec<_> = paper24().iter().map(|a| forward(&TABLE2, a)).collect();
    let info15 = Information::new(&jacobian(&TABLE2, &all_readings, &all)?, &all);
    let crlb_paper15 = crlb(&info15, settings.noise_g);

    let figure5 = figure5_traces(settings)?;
    let (verified, paper_pair) = verification(settings, &setups)?;
    timing.insert(
        "crlb_figure5_verification".into(),
        started.elapsed().as_secs_f64(),
    );
    let started = Instant::now();
    let nav_config = sins::StaticTestConfig {
        seed: settings.seed,
        ..sins::StaticTestConfig::default()
    };
    let navigated = navigation(&verified, &nav_config)?;
    timing.insert("table8_navigation".into(), started.elapsed().as_secs_f64());
    let navigation_settings = format!(
        "{} h at {} Hz, level at {:.2}° N {:.2}° E, gyro bias 0.01 °/h per axis and ARW 0.001 °/√h (seed {}), true initial attitude",
        nav_config.hours,
        nav_config.rate_hz,
        nav_config.position.latitude_rad().to_degrees(),
        nav_config.position.longitude_rad().to_degrees(),
        nav_config.seed
    );
    Ok(Experiment {
        settings: settings.clone(),
        setups,
        gauge_truth: gauged.coefficients,
        gauge_rotation_arcsec: gauged.angle().to_degrees() * 3600.0,
        crlb_gauge12,
        crlb_paper15,
        paper15_ratio: info15.ratio,
        figure5,
        verified,
        paper_pair,
        navigated,
        navigation_settings,
        timing,
    })
}

/// Table 8: every verified calibration, and ideal accelerometers as the reference, in the
/// same static test (in parallel: each is seconds of integration).
fn navigation(
    verified: &[Verified],
    config: &sins::StaticTestConfig,
) -> anyhow::Result<Vec<Navigated>> {
    use rayon::prelude::*;
    let mut jobs: Vec<(String, Coefficients, Coefficients, bool)> = vec![(
        "perfect".into(),
        Coefficients::ideal(1.0),
        Coefficients::ideal(1.0),
        false,
    )];
    for v in verified {
        jobs.push((
            v.method.clone(),
            TABLE2,
            v.coefficients,
            v.verification.aligned,
        ));
    }
    jobs.par_iter()
        .map(|(method, truth, identified, gauge_fixed)| {
            let out = crate::navigation::navigate_coefficients(
                truth,
                identified,
                *gauge_fixed,
                G_LOCAL,
                config,
                nalgebra::Vector3::zeros(),
            )?;
            let r = &out.result;
            Ok(Navigated {
                method: method.clone(),
                final_error_nmi: r.final_error_nmi,
                max_error: (r.max_error_nmi, r.max_error_time_s),
                uncorrected_final_nmi: out.uncorrected.as_ref().map(|u| u.final_error_nmi),
                series: r
                    .times_s
                    .iter()
                    .zip(&r.error_nmi)
                    .step_by(60)
                    .map(|(t, e)| (t / 3600.0, *e))
                    .collect(),
            })
        })
        .collect()
}

/// The scale-factor phase of round 0 of each swarm on run 0 of the paper setup, noisy.
fn figure5_traces(settings: &Settings) -> anyhow::Result<Vec<Trace>> {
    let readings = noisy_data(settings, 0).readings();
    SwarmKind::ALL
        .iter()
        .map(|&swarm| {
            let cfg = FourPhaseConfig {
                swarm,
                max_rounds: 1,
                ..FourPhaseConfig::default()
            };
            let mut rng = afsa::run_rng(settings.seed, 0);
            let run = four_phase(&readings, &TABLE2, &cfg, &mut rng)?;
            let phase = &run.phases[0];
            Ok(Trace {
                method: swarm.name(),
                rows: phase
                    .trace
                    .iter()
                    .map(|t| (t.iteration, t.best_f, t.mean_f, t.evaluations))
                    .collect(),
                reinit: phase
                    .trace
                    .iter()
                    .filter(|t| t.reinit)
                    .map(|t| t.iteration)
                    .collect(),
            })
        })
        .collect()
}

/// Tables 5–7: the conventional (turntable) and LM calibrations of run 0's data, and the MCS
/// means of OAFSA and NAFSA (paper setup, noisy), verified on fresh 24-position data.
fn verification(
    settings: &Settings,
    setups: &[Setup],
) -> anyhow::Result<(Vec<Verified>, Verification)> {
    let calibration_data = noisy_data(settings, 0);
    let fresh = simulate_positions(
        &TABLE2,
        &paper24(),
        settings.noise_g,
        &mut noise_rng(settings.seed, 1 << 20),
    );
    let zero = Coefficients([0.0; COUNT]);
    let mean_of = |method: &str| {
        setups
            .iter()
            .find(|s| s.key == "paper_noisy")
            .and_then(|s| s.methods.iter().find(|m| m.method == method))
            .map(|m| m.spread().mean)
            .expect("the paper setup ran this method")
    };
    let mut out = Vec::new();
    for (method, coefficients, align) in [
        (
            "conventional",
            turntable::fit(&calibration_data, Model::Paper15)?.coefficients,
            false,
        ),
        ("oafsa", mean_of("oafsa"), false),
        ("nafsa", mean_of("nafsa"), false),
        (
            "lm",
            lm::fit(&calibration_data, Model::Gauge12, &zero)?.coefficients,
            true,
        ),
    ] {
        out.push(Verified {
            method: method.to_string(),
            coefficients,
            verification: verify(&coefficients, &fresh, G_LOCAL, align)?,
        });
    }
    let noise_free = simulate_positions(&TABLE2, &paper24(), 0.0, &mut noise_rng(0, 0));
    let pair = verify(&TABLE3, &noise_free, G_LOCAL, false)?;
    Ok((out, pair))
}

/// The standard noise, for defaults.
pub const DEFAULT_NOISE_G: f64 = STANDARD_NOISE_G;
