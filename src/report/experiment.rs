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
    /// Rate of Table 8's static navigation test (Hz; the paper's 100 by default).
    pub nav_rate_hz: f64,
}

/// How a set of estimates is compared with the truth.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Frame {
    /// Against Table 2 directly (the swarm's frame when it starts at the truth).
    Table2,
    /// Both mapped into gauge12 by the RQ decomposition.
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
    /// Short key of results.json (paper_noise_free, paper_noisy, honest).
    pub key: &'static str,
    /// Its name for people (a heading of the report).
    pub title: &'static str,
    /// One line for people.
    pub description: String,
    /// The methods' runs.
    pub methods: Vec<MethodRuns>,
}

/// A σ trace for Figure 5: the scale-factor phase run for all of Table 1's G_max iterations
/// (stall rule off), and where the default stall rule would have stopped it.
#[derive(Clone, Debug)]
pub struct Trace {
    /// Method name.
    pub method: &'static str,
    /// (iteration, best σ so far, mean σ of the swarm, evaluations so far).
    pub rows: Vec<(u64, f64, f64, u64)>,
    /// Iterations at which the swarm was re-initialized.
    pub reinit: Vec<u64>,
    /// The last iteration under the default stopping rules (stall after 10 iterations).
    pub stops_at: u64,
}

impl Trace {
    /// The last iteration at or before `stops_at` that improved the best σ: where the curve
    /// levels off in a default run.
    pub fn levels_off_at(&self) -> u64 {
        self.rows
            .windows(2)
            .rev()
            .filter(|w| w[1].0 <= self.stops_at && w[1].1 < w[0].1)
            .map(|w| w[1].0)
            .next()
            .unwrap_or(0)
    }

    /// Best σ at iteration `i`.
    pub fn best_at(&self, i: u64) -> f64 {
        self.rows
            .iter()
            .find(|r| r.0 == i)
            .map_or(f64::NAN, |r| r.1)
    }
}

/// A verified calibration (Tables 5–7).
#[derive(Clone, Debug)]
pub struct Verified {
    /// Method name.
    pub method: String,
    /// The coefficients verified.
    pub coefficients: Coefficients,
    /// Whether they are gauge-fixed (gauge12: a frame rotated from the body by Q).
    pub gauge_fixed: bool,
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
    /// (north, east) error (m) at the same minutes, for the difference from perfect.
    pub north_east_m: Vec<(f64, f64)>,
    /// For a gauge-fixed calibration, the uncorrected error (t in h, nmi) every minute.
    pub uncorrected_series: Option<Vec<(f64, f64)>>,
}

/// What inertial error theory says about Table 8's static test, from its settings: the
/// gyro drift split about Earth's polar axis, and the periods of the error modes.
#[derive(Clone, Debug)]
pub struct NavigationTheory {
    /// Duration of the test (h).
    pub hours: f64,
    /// Rate of the test (Hz).
    pub rate_hz: f64,
    /// Latitude (°N).
    pub latitude_deg: f64,
    /// Longitude (°E).
    pub longitude_deg: f64,
    /// Gyro bias on the body x, y, z axes (°/h).
    pub gyro_bias_body_deg_h: [f64; 3],
    /// Gyro angle random walk (°/√h).
    pub gyro_arw_deg_sqrt_h: f64,
    /// Heading of the body x axis (° from north; the unit is level).
    pub heading_deg: f64,
    /// Gyro bias along north, east, down (°/h) for this heading.
    pub gyro_bias_ned_deg_h: [f64; 3],
    /// The drift component along Earth's polar axis (°/h).
    pub polar_drift_deg_h: f64,
    /// The drift component perpendicular to the polar axis (°/h).
    pub perpendicular_drift_deg_h: f64,
    /// Secular error of the polar drift after the test (a·cos L·ε_p·t, nmi).
    pub polar_secular_nmi: f64,
    /// The same for 0.01 °/h entirely about the polar axis (nmi).
    pub polar_secular_per_0_01_nmi: f64,
    /// Schuler period (min).
    pub schuler_period_min: f64,
    /// Period of the Earth-rate mode, the sidereal day (h).
    pub earth_period_h: f64,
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
    /// Error theory for those settings.
    pub navigation_theory: NavigationTheory,
    /// Wall time of each part (s).
    pub timing: BTreeMap<String, f64>,
}

/// A bar for one phase of the experiment, counting `unit`. indicatif draws on stderr and hides
/// the bar by itself when stderr is not a terminal; a finished phase leaves one line.
fn progress(phase: &str, total: u64, unit: &str) -> ProgressBar {
    let bar = ProgressBar::new(total);
    let template =
        format!("{{prefix:<34}} [{{bar:30}}] {{pos}}/{{len}} {unit} {{msg}} ({{elapsed}})");
    if let Ok(style) = indicatif::ProgressStyle::with_template(&template) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix(phase.to_string());
    bar
}

/// Ends a phase's bar, leaving its line with the phase's time.
fn finish(bar: &ProgressBar, started: Instant) {
    bar.finish_with_message(format!("done in {:.1} s", started.elapsed().as_secs_f64()));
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
    title: &'static str,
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
            bar.set_message(format!("{title}: {method}"));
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
        title,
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
    let table3_started = Instant::now();
    let bar = progress("Table 3: Monte Carlo runs", 7 * settings.runs, "runs");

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
            "Paper setup, noise-free data",
            "Every category starts at the Table 2 presets, which are the truth; the data are \
             noise-free and the same in every run, so only the optimizer's random stream changes"
                .into(),
            Frame::Table2,
            &[("nafsa", &nf_n), ("oafsa", &nf_o)],
            &bar,
        ),
        run_setup(
            settings,
            "paper_noisy",
            "Paper setup with noise (Figures 1–4, Tables 5–8)",
            format!(
                "Every category starts at the truth; each run draws fresh white noise of {} g \
                 per axis on each position mean",
                settings.noise_g
            ),
            Frame::Table2,
            &[("nafsa", &pn_n), ("oafsa", &pn_o)],
            &bar,
        ),
        run_setup(
            settings,
            "honest",
            "Data-derived start",
            format!(
                "Each method starts from what the data alone suggest (scale factors and biases \
                 from each axis's extreme readings, misalignments and quadratic terms zero); \
                 fresh noise of {} g every run; compared in gauge12, where the coefficients are \
                 identifiable",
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
    finish(&bar, table3_started);
    for s in &setups {
        for m in &s.methods {
            timing.insert(format!("{}/{}", s.key, m.method), m.seconds);
        }
    }

    let started = Instant::now();
    let bar = progress("CRLB, Figure 5, Tables 5–7", 3, "parts");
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
    bar.inc(1);
    let figure5 = figure5_traces(settings)?;
    bar.inc(1);
    let (verified, paper_pair) = verification(settings, &setups)?;
    bar.inc(1);
    finish(&bar, started);
    timing.insert(
        "crlb_figure5_verification".into(),
        started.elapsed().as_secs_f64(),
    );
    let started = Instant::now();
    let nav_config = sins::StaticTestConfig {
        seed: settings.seed,
        rate_hz: settings.nav_rate_hz,
        ..sins::StaticTestConfig::default()
    };
    let bar = progress(
        "Table 8: 24-hour navigation",
        verified.len() as u64 + 1,
        "calibrations",
    );
    let navigated = navigation(&verified, &nav_config, &bar)?;
    finish(&bar, started);
    timing.insert("table8_navigation".into(), started.elapsed().as_secs_f64());
    let navigation_theory = navigation_theory(&nav_config);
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
        navigation_theory,
        timing,
    })
}

/// The error theory of the static test for `config`'s place, heading and gyro biases.
fn navigation_theory(config: &sins::StaticTestConfig) -> NavigationTheory {
    use sins::earth::{EARTH_RATE_RAD_S, SEMI_MAJOR_AXIS_M};
    use sins::static_test::RAD_S_PER_DEG_H;
    let lat = config.position.latitude_rad();
    // Level unit: the body axes are the NED axes turned by the heading about down.
    let c_bn = config.attitude.matrix();
    let heading_deg = c_bn[(1, 0)].atan2(c_bn[(0, 0)]).to_degrees();
    let bias_body = config.gyro.bias_rad_s.raw() / RAD_S_PER_DEG_H;
    let ned = c_bn * bias_body;
    // Earth's axis in NED is (cos L, 0, −sin L).
    let axis = nalgebra::Vector3::new(lat.cos(), 0.0, -lat.sin());
    let polar = ned.dot(&axis);
    let perpendicular = (ned - axis * polar).norm();
    let seconds = config.hours * 3600.0;
    let secular = |eps_deg_h: f64| {
        SEMI_MAJOR_AXIS_M * lat.cos() * eps_deg_h * RAD_S_PER_DEG_H * seconds / 1852.0
    };
    let g = sins::earth::normal_gravity(lat, config.position.height_m());
    NavigationTheory {
        hours: config.hours,
        rate_hz: config.rate_hz,
        latitude_deg: lat.to_degrees(),
        longitude_deg: config.position.longitude_rad().to_degrees(),
        gyro_bias_body_deg_h: [bias_body.x, bias_body.y, bias_body.z],
        gyro_arw_deg_sqrt_h: config.gyro.arw_rad_sqrt_s
            / sins::static_test::RAD_SQRT_S_PER_DEG_SQRT_H,
        heading_deg: if heading_deg.abs() < 1e-12 {
            0.0
        } else {
            heading_deg
        },
        gyro_bias_ned_deg_h: [ned.x, ned.y, ned.z],
        polar_drift_deg_h: polar,
        perpendicular_drift_deg_h: perpendicular,
        polar_secular_nmi: secular(polar).abs(),
        polar_secular_per_0_01_nmi: secular(0.01),
        schuler_period_min: 2.0 * std::f64::consts::PI * (SEMI_MAJOR_AXIS_M / g).sqrt() / 60.0,
        earth_period_h: 2.0 * std::f64::consts::PI / EARTH_RATE_RAD_S / 3600.0,
    }
}

/// Table 8: every verified calibration, and ideal accelerometers as the reference, in the
/// same static test (in parallel: each is seconds of integration).
fn navigation(
    verified: &[Verified],
    config: &sins::StaticTestConfig,
    bar: &ProgressBar,
) -> anyhow::Result<Vec<Navigated>> {
    use rayon::prelude::*;
    let mut jobs: Vec<(String, Coefficients, Coefficients, bool)> = vec![(
        "perfect".into(),
        Coefficients::ideal(1.0),
        Coefficients::ideal(1.0),
        false,
    )];
    for v in verified {
        jobs.push((v.method.clone(), TABLE2, v.coefficients, v.gauge_fixed));
    }
    jobs.par_iter()
        .map(|(method, truth, identified, gauge_fixed)| {
            let out = accelcal::navigation::navigate_coefficients(
                truth,
                identified,
                *gauge_fixed,
                G_LOCAL,
                config,
                nalgebra::Vector3::zeros(),
            )?;
            bar.inc(1);
            let r = &out.result;
            let per_minute = |r: &sins::StaticTestResult| -> Vec<(f64, f64)> {
                r.times_s
                    .iter()
                    .zip(&r.error_nmi)
                    .step_by(60)
                    .map(|(t, e)| (t / 3600.0, *e))
                    .collect()
            };
            Ok(Navigated {
                method: method.clone(),
                final_error_nmi: r.final_error_nmi,
                max_error: (r.max_error_nmi, r.max_error_time_s),
                uncorrected_final_nmi: out.uncorrected.as_ref().map(|u| u.final_error_nmi),
                series: per_minute(r),
                north_east_m: r
                    .north_error_m
                    .iter()
                    .zip(&r.east_error_m)
                    .step_by(60)
                    .map(|(n, e)| (*n, *e))
                    .collect(),
                uncorrected_series: out.uncorrected.as_ref().map(per_minute),
            })
        })
        .collect()
}

/// The scale-factor phase of round 0 of each swarm on run 0 of the paper setup, noisy: run for
/// Table 1's 60 iterations as the paper draws it, and once more with the default stall rule to
/// know where a normal run stops (the same stream, so the first is a continuation of the second).
fn figure5_traces(settings: &Settings) -> anyhow::Result<Vec<Trace>> {
    let readings = noisy_data(settings, 0).readings();
    SwarmKind::ALL
        .iter()
        .map(|&swarm| {
            let scale_phase =
                |patience| -> anyhow::Result<accelcal::strategy::four_phase::PhaseRecord> {
                    let cfg = FourPhaseConfig {
                        swarm,
                        max_rounds: 1,
                        patience,
                        ..FourPhaseConfig::default()
                    };
                    let mut rng = afsa::run_rng(settings.seed, 0);
                    let run = four_phase(&readings, &TABLE2, &cfg, &mut rng)?;
                    Ok(run.phases[0].clone())
                };
            let stops_at = scale_phase(FourPhaseConfig::default().patience)?
                .trace
                .last()
                .map_or(0, |t| t.iteration);
            let phase = &scale_phase(u64::MAX)?;
            Ok(Trace {
                stops_at,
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
    for (method, coefficients, gauge_fixed) in [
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
        // As calibrated, the paper's procedure; the statistics with the frame rotation
        // removed are in the verification too, and the report shows both for every method.
        out.push(Verified {
            method: method.to_string(),
            coefficients,
            gauge_fixed,
            verification: verify(&coefficients, &fresh, G_LOCAL, false)?,
        });
    }
    let noise_free = simulate_positions(&TABLE2, &paper24(), 0.0, &mut noise_rng(0, 0));
    let pair = verify(&TABLE3, &noise_free, G_LOCAL, false)?;
    Ok((out, pair))
}

/// The standard noise, for defaults.
pub const DEFAULT_NOISE_G: f64 = STANDARD_NOISE_G;
