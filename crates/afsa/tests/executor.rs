//! The solvers run under argmin's Executor exactly as `minimize` runs them.

use afsa::*;
use argmin::core::observers::{Observe, ObserverMode};
use argmin::core::{Error, Executor, KV, State};
use indicatif::ProgressBar;
use std::sync::{Arc, Mutex};

fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

fn configs() -> Vec<Algorithm> {
    vec![
        Algorithm::Safsa(SafsaConfig::new(vec![0.5], vec![0.25])),
        Algorithm::Oafsa(OafsaConfig::new(vec![0.5, 1.0, 0.25], vec![0.25])),
        Algorithm::Nafsa(NafsaConfig::new(vec![0.5]).with_contraction(0.8, 1.0)),
    ]
}

/// Records what observers are shown, to check that argmin calls them once per iteration.
struct Recorder(Arc<Mutex<Vec<(u64, f64, u64)>>>);

impl Observe<SwarmState> for Recorder {
    fn observe_iter(&mut self, state: &SwarmState, _kv: &KV) -> Result<(), Error> {
        let row = state.trace().last().map_or(0, |r| r.iteration);
        self.0
            .lock()
            .unwrap()
            .push((row, state.get_best_cost(), state.evaluations()));
        Ok(())
    }
}

#[test]
fn executor_run_equals_minimize_and_counts_evaluations() {
    let start = [0.7, -0.4, 1.1];
    let (lo, hi) = (vec![-2.0; 3], vec![2.0; 3]);
    let term = Termination {
        g_max: 25,
        ..Termination::default()
    };
    for algo in configs() {
        let mut rng = run_rng(11, 3);
        let via_minimize =
            minimize(&algo, sphere, &start, Some((&lo, &hi)), &term, &mut rng).unwrap();

        let rng2 = run_rng(11, 3);
        let bounds = Some(Bounds::new(lo.clone(), hi.clone()).unwrap());
        let seen = Arc::new(Mutex::new(Vec::new()));
        let obj = FnObjective(sphere);
        let configure = |s: SwarmState| s.termination(&term);
        let observe = Recorder(seen.clone());
        let (state, counts) = match &algo {
            Algorithm::Safsa(c) => {
                let r = Executor::new(obj, Safsa::new(c, &start, bounds, rng2).unwrap())
                    .configure(configure)
                    .add_observer(observe, ObserverMode::Always)
                    .run()
                    .unwrap();
                (r.state().clone(), r.problem().counts.clone())
            }
            Algorithm::Oafsa(c) => {
                let r = Executor::new(obj, Oafsa::new(c, &start, bounds, rng2).unwrap())
                    .configure(configure)
                    .add_observer(observe, ObserverMode::Always)
                    .run()
                    .unwrap();
                (r.state().clone(), r.problem().counts.clone())
            }
            Algorithm::Nafsa(c) => {
                let r = Executor::new(obj, Nafsa::new(c, &start, bounds, rng2).unwrap())
                    .configure(configure)
                    .add_observer(observe, ObserverMode::Always)
                    .run()
                    .unwrap();
                (r.state().clone(), r.problem().counts.clone())
            }
        };
        let direct = RunResult::from_state(state.clone(), via_minimize.final_visual.clone());
        assert_eq!(direct, via_minimize, "{}", algo.name());
        // argmin's own counter agrees with ours, and the trace's last row with both.
        assert_eq!(counts[COST_COUNT], via_minimize.evaluations);
        assert_eq!(
            state.get_func_counts()[COST_COUNT],
            via_minimize.evaluations
        );
        assert_eq!(
            via_minimize.trace.last().unwrap().evaluations,
            via_minimize.evaluations
        );
        // One observation per iteration, in order, each seeing that iteration's trace row.
        let seen = seen.lock().unwrap();
        assert_eq!(seen.len() as u64, via_minimize.iterations);
        for (k, (row, best, evals)) in seen.iter().enumerate() {
            let t = &via_minimize.trace[k + 1];
            assert_eq!(
                (*row, *best, *evals),
                (t.iteration, t.best_f, t.evaluations)
            );
        }
        // The bulletin never gets worse.
        assert!(
            via_minimize
                .trace
                .windows(2)
                .all(|w| w[1].best_f <= w[0].best_f)
        );
        assert_eq!(via_minimize.best_f, sphere(&via_minimize.best_x));
        assert!(via_minimize.best_x.iter().all(|v| (-2.0..=2.0).contains(v)));
    }
}

#[test]
fn minimize_uses_and_advances_the_callers_stream() {
    let algo = &configs()[2];
    let term = Termination::iterations(5);
    let mut rng = run_rng(5, 0);
    let first = minimize(algo, sphere, &[1.0, 1.0], None, &term, &mut rng).unwrap();
    let second = minimize(algo, sphere, &[1.0, 1.0], None, &term, &mut rng).unwrap();
    assert_ne!(
        first.best_x, second.best_x,
        "the second phase continues the stream"
    );
    let again = minimize(algo, sphere, &[1.0, 1.0], None, &term, &mut run_rng(5, 0)).unwrap();
    assert_eq!(first, again);
}

#[test]
fn progress_observer_runs_hidden() {
    let c = NafsaConfig::new(vec![1.0]);
    let solver = Nafsa::new(&c, &[1.0, 2.0], None, run_rng(1, 1)).unwrap();
    let progress = ProgressObserver::with_bar(ProgressBar::hidden());
    let bar = progress.bar().clone();
    let res = Executor::new(FnObjective(sphere), solver)
        .configure(|s| s.termination(&Termination::iterations(7)))
        .add_observer(progress, ObserverMode::Always)
        .run()
        .unwrap();
    assert_eq!(res.state().get_iter(), 7);
    assert_eq!((bar.position(), bar.length()), (7, Some(7)));
    assert!(bar.is_finished());
}

#[test]
fn termination_reasons_are_reported() {
    let nafsa = Algorithm::Nafsa(NafsaConfig::new(vec![1.0]).with_contraction(0.8, 1.0));
    let run = |t: &Termination, f: fn(&[f64]) -> f64| {
        minimize(&nafsa, f, &[0.5, 0.5], None, t, &mut run_rng(2, 0)).unwrap()
    };
    let r = run(&Termination::iterations(3), sphere);
    assert_eq!(
        (r.stopped_by, r.iterations, r.trace.len()),
        (Stop::MaxIterations, 3, 4)
    );
    let r = run(
        &Termination {
            g_max: 1000,
            target: 1e-3,
            ..Termination::default()
        },
        sphere,
    );
    assert_eq!(r.stopped_by, Stop::Target);
    assert!(r.best_f <= 1e-3 && r.trace[r.trace.len() - 2].best_f > 1e-3);
    // A flat objective never improves: stall after exactly `patience` iterations.
    let flat = Termination {
        g_max: 1000,
        patience: 4,
        ..Termination::default()
    };
    let r = run(&flat, |_| 1.0);
    assert_eq!((r.stopped_by, r.iterations), (Stop::Stall, 4));
    let budget = Termination {
        max_evaluations: Some(1000),
        ..Termination::iterations(1000)
    };
    let r = run(&budget, sphere);
    assert_eq!(r.stopped_by, Stop::MaxEvaluations);
    let before = r.trace[r.trace.len() - 2].evaluations;
    assert!(before < 1000 && r.evaluations >= 1000);
}
