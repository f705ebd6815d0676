//! Noise characterization on simulated static records with known white noise N, bias
//! instability B and rate random walk K: the estimates lie within their reported 2σ in at
//! least 90 % of 100 seeds, for three parameter sets of an accelerometer and of a gyroscope;
//! and the Allan deviation equals a naive implementation written from the definition.

use accelcal::noise::simulate::{AxisNoise, expected_avar, simulate_axis};
use accelcal::noise::{allan, basis_for, characterize_axis};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// A parameter set by its crossovers: white meets the floor at τ₁, the floor meets the
/// random walk at τ₂ (s); the estimator is the same for any time scale, so short records
/// with crossovers inside them test what long records of real sensors test.
struct Set {
    name: &'static str,
    rate: f64,
    offset: f64,
    n: f64,
    tau1: f64,
    tau2: f64,
}

impl Set {
    fn noise(&self) -> AxisNoise {
        let floor = self.n * self.n / self.tau1;
        AxisNoise {
            offset: self.offset,
            noise_density: self.n,
            bias_instability: (floor / accelcal::noise::fit::FLICKER_FLOOR).sqrt(),
            random_walk: (3.0 * floor / self.tau2).sqrt(),
        }
    }
}

const SAMPLES: usize = 1 << 16;
const SEEDS: u64 = 100;

/// Largest relative gap between the estimator's target and the design N, B, K.
const TARGET_GAP: [f64; 3] = [0.01, 0.03, 0.06];

const SETS: [Set; 6] = [
    Set {
        name: "accelerometer, all three",
        rate: 100.0,
        offset: 9.81,
        n: 2e-3,
        tau1: 0.3,
        tau2: 10.0,
    },
    Set {
        name: "accelerometer, long floor",
        rate: 100.0,
        offset: -3.2,
        n: 1.5e-3,
        tau1: 0.15,
        tau2: 12.0,
    },
    Set {
        name: "accelerometer, strong walk",
        rate: 200.0,
        offset: 0.4,
        n: 8e-4,
        tau1: 0.2,
        tau2: 3.0,
    },
    Set {
        name: "gyroscope, all three",
        rate: 100.0,
        offset: 0.01,
        n: 1e-4,
        tau1: 0.3,
        tau2: 10.0,
    },
    Set {
        name: "gyroscope, long floor",
        rate: 200.0,
        offset: -0.02,
        n: 3e-4,
        tau1: 0.1,
        tau2: 6.0,
    },
    Set {
        name: "gyroscope, strong walk",
        rate: 100.0,
        offset: 0.0,
        n: 5e-5,
        tau1: 0.5,
        tau2: 4.0,
    },
];

#[test]
fn estimates_lie_within_their_2_sigma_in_90_percent_of_seeds() {
    let basis = basis_for(SAMPLES).unwrap();
    for set in &SETS {
        let truth = set.noise();
        // The simulated bias instability is flat from 32 samples on but falls to 0.86 of its
        // floor at one sample, where the model keeps it flat: the estimator's target is the
        // model fitted to the simulation's exact expected curve. It must stay close to the
        // design (checked here), and the estimates must scatter about it as their σ says.
        let expected: Vec<f64> = basis
            .clusters
            .iter()
            .map(|&m| expected_avar(&truth, set.rate, SAMPLES, m))
            .collect();
        let target = accelcal::noise::fit::fit(&expected, &basis, set.rate).unwrap();
        let design = [
            truth.noise_density,
            truth.bias_instability,
            truth.random_walk,
        ];
        let aim = [
            target.noise_density().value.unwrap(),
            target.bias_instability().value.unwrap(),
            target.random_walk().value.unwrap(),
        ];
        for k in 0..3 {
            eprintln!("{}: target/design {:.4}", set.name, aim[k] / design[k]);
            assert!(
                (aim[k] / design[k] - 1.0).abs() < TARGET_GAP[k],
                "{}: {k}",
                set.name
            );
        }
        // [N, B, K]: (within 2σ, resolved, Σ z²)
        let results: Vec<[(bool, bool, f64); 3]> = (0..SEEDS)
            .into_par_iter()
            .map(|seed| {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                let y = simulate_axis(&truth, set.rate, SAMPLES, &mut rng);
                let got = characterize_axis(y.iter().copied(), set.rate, &basis).unwrap();
                let f = &got.fit;
                let check = |e: accelcal::noise::Estimate, t: f64| match (e.value, e.std) {
                    (Some(v), Some(s)) => ((v - t).abs() <= 2.0 * s, true, (v - t) / s),
                    _ => (false, false, 0.0),
                };
                [
                    check(f.noise_density(), aim[0]),
                    check(f.bias_instability(), aim[1]),
                    check(f.random_walk(), aim[2]),
                ]
            })
            .collect();
        for (k, name) in ["N", "B", "K"].iter().enumerate() {
            let inside = results.iter().filter(|r| r[k].0).count();
            let resolved = results.iter().filter(|r| r[k].1).count();
            let mean_z = results.iter().map(|r| r[k].2).sum::<f64>() / resolved.max(1) as f64;
            let rms_z = (results
                .iter()
                .map(|r| (r[k].2 - mean_z).powi(2))
                .sum::<f64>()
                / resolved.max(1) as f64)
                .sqrt();
            eprintln!(
                "{}: {name} within 2σ in {inside}/{SEEDS} seeds, resolved in {resolved}, error/σ \
                 {mean_z:+.2} ± {rms_z:.2}",
                set.name
            );
            assert!(
                inside >= 90,
                "{}: {name} within 2σ in only {inside} of {SEEDS}",
                set.name
            );
        }
    }
}

#[test]
fn the_simulated_records_have_the_design_allan_variance() {
    // The simulator itself, against its exact expected Allan variance (mean of 40 seeds).
    let set = &SETS[0];
    let truth = set.noise();
    let clusters = allan::octave_clusters(SAMPLES);
    let mean: Vec<f64> = (0..40u64)
        .into_par_iter()
        .map(|seed| {
            let y = simulate_axis(
                &truth,
                set.rate,
                SAMPLES,
                &mut ChaCha8Rng::seed_from_u64(1000 + seed),
            );
            allan::avar(&allan::centred_prefix_sums(y.iter().copied()), &clusters)
        })
        .reduce(
            || vec![0.0; clusters.len()],
            |a, b| a.iter().zip(&b).map(|(x, y)| x + y).collect(),
        )
        .iter()
        .map(|v| v / 40.0)
        .collect();
    for (i, &m) in clusters.iter().enumerate().take(8) {
        let expect = expected_avar(&truth, set.rate, SAMPLES, m);
        assert!(
            (mean[i] / expect - 1.0).abs() < 0.05,
            "m = {m}: {} vs {expect}",
            mean[i]
        );
    }
}

/// The overlapping Allan variance written from its definition: the mean over every start j
/// of the squared difference of two adjacent cluster means, each summed term by term.
fn naive_avar(y: &[f64], m: usize) -> f64 {
    let mean = |from: usize| y[from..from + m].iter().sum::<f64>() / m as f64;
    let starts = y.len() - 2 * m + 1;
    let total: f64 = (0..starts).map(|j| (mean(j + m) - mean(j)).powi(2)).sum();
    total / (2.0 * starts as f64)
}

#[test]
fn allan_variance_matches_the_definition_to_1e_9() {
    let set = &SETS[3];
    let truth = set.noise();
    for (seed, n) in [(1u64, 3000usize), (2, 4096), (3, 5001)] {
        let y = simulate_axis(&truth, set.rate, n, &mut ChaCha8Rng::seed_from_u64(seed));
        let clusters = allan::octave_clusters(n);
        let fast = allan::avar(&allan::centred_prefix_sums(y.iter().copied()), &clusters);
        for (i, &m) in clusters.iter().enumerate() {
            let slow = naive_avar(&y, m);
            let rel = (fast[i] / slow - 1.0).abs();
            assert!(
                rel < 1e-9,
                "n = {n}, m = {m}: {} vs {slow} ({rel:.1e})",
                fast[i]
            );
        }
        // Also at sizes that are not powers of two.
        let sums = allan::centred_prefix_sums(y.iter().copied());
        for m in [3, 7, 100, n / 2] {
            let rel = (allan::avar_from_sums(&sums, m).unwrap() / naive_avar(&y, m) - 1.0).abs();
            assert!(rel < 1e-9, "n = {n}, m = {m}: {rel:.1e}");
        }
    }
}

#[test]
fn a_record_too_short_for_the_random_walk_says_so_and_still_gives_n() {
    // 20 s at 100 Hz: τ reaches 1.3 s, far below the 10 s where the walk meets the floor.
    let set = &SETS[0];
    let truth = set.noise();
    let n = 2000;
    let basis = basis_for(n).unwrap();
    let y = simulate_axis(&truth, set.rate, n, &mut ChaCha8Rng::seed_from_u64(7));
    let got = characterize_axis(y.iter().copied(), set.rate, &basis).unwrap();
    let k = got.fit.random_walk();
    assert_eq!(k.value, None, "{k:?}");
    assert!(k.upper > truth.random_walk, "{k:?}");
    let white = got.fit.noise_density();
    let (v, s) = (white.value.unwrap(), white.std.unwrap());
    assert!(
        (v - truth.noise_density).abs() < 3.0 * s && s < 0.05 * v,
        "{white:?}"
    );
    assert!(basis_for(30).is_err());
}
