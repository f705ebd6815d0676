//! Median best f over 30 seeds after a fixed evaluation budget, for SAFSA, OAFSA, NAFSA and
//! argmin's ParticleSwarm and NelderMead on the same budget.
//!
//! `cargo run --release -p afsa --example benchmark_table` prints a Markdown table.
//!
//! Setup (the same for every method): budget B = 2000·D evaluations; the best value among the
//! first B evaluations counts. Each seed draws one start point uniformly in the box (from its
//! own stream, 2^32 + seed), shared by all methods. Swarm parameters: N = 50, Visual₀ = ¼ of
//! the box width per dimension, Step₀ = Visual₀/2 (as in the four-phase scheme), δ = 0.618,
//! try_number = 5; OAFSA's G_max = B/(3N) (its attenuation horizon); NAFSA with Table 1's CF ∈
//! [1e-6, 0.999999] and, as "NAFSA†", with a gentler CF ∈ [0.97, 1]. No target or stall rule: every
//! method spends the budget. PSO: 40 particles, argmin's default weights. Nelder–Mead: the
//! initial simplex is the start plus 5 % of the box width along each axis, on f(clamp(x)).

use afsa::*;
use argmin::core::{CostFunction, Error, Executor};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::ParticleSwarm;
use rand_chacha::ChaCha8Rng;
use std::cell::Cell;
use std::f64::consts::PI;
use std::time::Instant;

const SEEDS: u64 = 30;
const SEED: u64 = 20150101;
const FISH: usize = 50;

struct Problem {
    name: &'static str,
    f: fn(&[f64]) -> f64,
    lo: f64,
    hi: f64,
}

fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2)
        .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
        .sum()
}

fn rastrigin(x: &[f64]) -> f64 {
    x.iter()
        .map(|v| v * v - 10.0 * (2.0 * PI * v).cos() + 10.0)
        .sum()
}

fn ackley(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let s2 = x.iter().map(|v| v * v).sum::<f64>() / n;
    let sc = x.iter().map(|v| (2.0 * PI * v).cos()).sum::<f64>() / n;
    -20.0 * (-0.2 * s2.sqrt()).exp() - sc.exp() + 20.0 + std::f64::consts::E
}

/// Counts evaluations and keeps the best value among the first `limit`, so every method is
/// judged on exactly the same budget whatever its own stopping rule overshoots by.
struct Budget {
    f: fn(&[f64]) -> f64,
    lo: f64,
    hi: f64,
    limit: u64,
    used: Cell<u64>,
    best: Cell<f64>,
}

impl Budget {
    fn new(p: &Problem, limit: u64) -> Self {
        Budget {
            f: p.f,
            lo: p.lo,
            hi: p.hi,
            limit,
            used: Cell::new(0),
            best: Cell::new(f64::INFINITY),
        }
    }

    fn eval(&self, x: &[f64]) -> f64 {
        let v = (self.f)(x);
        let used = self.used.get() + 1;
        self.used.set(used);
        if used <= self.limit && v < self.best.get() {
            self.best.set(v);
        }
        v
    }
}

impl CostFunction for &Budget {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
        // Nelder–Mead knows no box: it sees f on the clamped point.
        let clamped: Vec<f64> = x.iter().map(|v| v.clamp(self.lo, self.hi)).collect();
        Ok(self.eval(&clamped))
    }
}

#[derive(Clone, Copy)]
enum Method {
    Safsa,
    Oafsa,
    Nafsa,
    NafsaSlow,
    Pso,
    NelderMead,
}

const METHODS: [(Method, &str); 6] = [
    (Method::Safsa, "SAFSA"),
    (Method::Oafsa, "OAFSA"),
    (Method::Nafsa, "NAFSA"),
    (Method::NafsaSlow, "NAFSA†"),
    (Method::Pso, "PSO"),
    (Method::NelderMead, "NM"),
];

fn run_method(method: Method, p: &Problem, d: usize, start: &[f64], rng: &mut ChaCha8Rng) -> f64 {
    let limit = 2000 * d as u64;
    let budget = Budget::new(p, limit);
    let (lo, hi) = (vec![p.lo; d], vec![p.hi; d]);
    let visual = vec![0.25 * (p.hi - p.lo)];
    let step = vec![0.125 * (p.hi - p.lo)];
    let spend = Termination {
        max_evaluations: Some(limit),
        ..Termination::iterations(u64::MAX / 2)
    };
    let swarm = |algo: Algorithm, t: &Termination, rng: &mut ChaCha8Rng| {
        minimize(&algo, |x| budget.eval(x), start, Some((&lo, &hi)), t, rng).map(|_| ())
    };
    let outcome = match method {
        Method::Safsa => swarm(
            Algorithm::Safsa(SafsaConfig::new(visual, step)),
            &spend,
            rng,
        ),
        Method::Oafsa => {
            let t = Termination {
                g_max: limit / (3 * FISH as u64),
                ..spend
            };
            swarm(Algorithm::Oafsa(OafsaConfig::new(visual, step)), &t, rng)
        }
        Method::Nafsa => swarm(Algorithm::Nafsa(NafsaConfig::new(visual)), &spend, rng),
        Method::NafsaSlow => {
            let c = NafsaConfig::new(visual).with_contraction(0.97, 1.0);
            swarm(Algorithm::Nafsa(c), &spend, rng)
        }
        Method::Pso => {
            let particles = 40;
            let solver = ParticleSwarm::new((lo.clone(), hi.clone()), particles)
                .with_rng_generator(rng.clone());
            Executor::new(&budget, solver)
                .configure(|s| s.max_iters(limit / particles as u64))
                .run()
                .map(|_| ())
                .map_err(AfsaError::from_argmin)
        }
        Method::NelderMead => {
            let mut simplex = vec![start.to_vec()];
            for k in 0..d {
                let mut v = start.to_vec();
                v[k] += if v[k] + 0.05 * (p.hi - p.lo) <= p.hi {
                    1.0
                } else {
                    -1.0
                } * 0.05
                    * (p.hi - p.lo);
                simplex.push(v);
            }
            Executor::new(&budget, NelderMead::new(simplex))
                .configure(|s| s.max_iters(limit))
                .run()
                .map(|_| ())
                .map_err(AfsaError::from_argmin)
        }
    };
    if let Err(e) = outcome {
        eprintln!("{} failed: {e}", p.name);
        return f64::NAN;
    }
    budget.best.get()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    0.5 * (v[(n - 1) / 2] + v[n / 2])
}

fn main() {
    let problems = [
        Problem {
            name: "sphere",
            f: sphere,
            lo: -5.12,
            hi: 5.12,
        },
        Problem {
            name: "Rosenbrock",
            f: rosenbrock,
            lo: -2.048,
            hi: 2.048,
        },
        Problem {
            name: "Rastrigin",
            f: rastrigin,
            lo: -5.12,
            hi: 5.12,
        },
        Problem {
            name: "Ackley",
            f: ackley,
            lo: -32.768,
            hi: 32.768,
        },
    ];
    let t0 = Instant::now();
    print!("| function | box | D | budget |");
    for (_, name) in METHODS {
        print!(" {name} |");
    }
    println!();
    println!("|---|---|---|---|{}", "---|".repeat(METHODS.len()));
    for p in &problems {
        for d in [2usize, 10, 30] {
            let per_seed: Vec<Vec<f64>> = run_many(SEEDS, SEED, |run, rng| {
                let mut start_rng = run_rng(SEED, (1 << 32) + run);
                let start: Vec<f64> = (0..d)
                    .map(|_| p.lo + (p.hi - p.lo) * rand::Rng::random::<f64>(&mut start_rng))
                    .collect();
                // Each method gets the run's stream from its beginning.
                METHODS
                    .iter()
                    .map(|&(m, _)| run_method(m, p, d, &start, &mut rng.clone()))
                    .collect()
            });
            print!(
                "| {} | [{}, {}]^D | {} | {} |",
                p.name,
                p.lo,
                p.hi,
                d,
                2000 * d
            );
            for k in 0..METHODS.len() {
                print!(" {:.2e} |", median(per_seed.iter().map(|r| r[k]).collect()));
            }
            println!();
        }
    }
    eprintln!("({SEEDS} seeds, {:.1} s)", t0.elapsed().as_secs_f64());
}
