//! The live guide's stillness window (`accelcal record`): 20 s of a session fed sample by
//! sample at 1, 4, 16 and 32 kHz. With running sums the cost is linear in the rate (issue 21:
//! summed afresh per sample it grew with rate², 10 s for 20 s at 16 kHz).

use accelcal::coefficients::Coefficients;
use accelcal::live::{Guide, GuideOptions};
use accelcal::simulate::noise_rng;
use accelcal::simulate_log::{LogSpec, simulate_log};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("live stillness, 20 s");
    for khz in [1u32, 4, 16, 32] {
        let rate = f64::from(khz) * 1e3;
        // A 5 s initial rest and three poses joined by 1–2 s turns: 20 s in all.
        let spec = LogSpec {
            rate,
            static_s: vec![5.5, 3.5, 3.5, 3.5],
            move_s: (1.0, 1.5),
            noise_g: 2e-3,
            gyro_noise: None,
        };
        let sim = simulate_log(&Coefficients::ideal(16384.0), &spec, &mut noise_rng(21, 0));
        let t = sim.log.t.clone().expect("times");
        let n = t.iter().take_while(|&&x| x < 20.0).count();
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(
            BenchmarkId::from_parameter(format!("{khz} kHz")),
            &n,
            |b, &n| {
                b.iter(|| {
                    let mut guide = Guide::new(GuideOptions::default());
                    let mut events = 0;
                    for j in 0..n {
                        events += guide.push(t[j], sim.log.accel[j]).len();
                    }
                    black_box((events, guide.poses()))
                })
            },
        );
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
