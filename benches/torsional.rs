//! Issue 5's first performance target: seed 000's electromechanical model (DTC
//! induction motor, parallel and planetary stages, flywheel), 6 s simulated with the
//! DTC switching at 25 us: target < 10 s. (The 66-DOF target, one run per integrator,
//! is `cargo run --release --example torsional_timing`.)
//!
//! Run: `cargo bench --bench torsional` (about 2 minutes: 10 samples).
use criterion::{criterion_group, criterion_main, Criterion};
use gearflex::torsional::sim::{simulate, SimSettings};
use gearflex::torsional::TorsionalSpec;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let seed000 = TorsionalSpec::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/seed000_shearer.toml"),
    )
    .unwrap();
    let mut g = c.benchmark_group("issue5_targets");
    g.sample_size(10);
    g.bench_function("seed000_dtc_6s", |b| {
        b.iter(|| {
            black_box(
                simulate(&seed000, &SimSettings::dopri(6.0, 1e-4, 1e-8))
                    .unwrap()
                    .time_s
                    .len(),
            )
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
