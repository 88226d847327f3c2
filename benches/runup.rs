//! Per-step cost of the seed-004 run-up: modal Sherman-Morrison-Woodbury solver
//! (factor once) against the naive solver that refactorises every step.
use criterion::{criterion_group, criterion_main, Criterion};
use gearflex::analysis::runup::{run_modal, RunConfig};
use gearflex::analysis::runup_reference::run_reference;
use gearflex::integrate::newmark::Scheme;
use gearflex::system::builder::GearSystem;
use gearflex::system::model::{ModelFile, SEED004_TOML};
use std::hint::black_box;

fn window(steps: usize) -> RunConfig {
    RunConfig {
        speed_start_rpm: 5000.0,
        speed_end_rpm: 5000.0,
        duration_s: steps as f64 * 1e-5,
        dt_s: 1e-5,
        scheme: Scheme::average_acceleration(),
        modal_cutoff_hz: 0.0,
    }
}

fn bench(c: &mut Criterion) {
    let sys = GearSystem::build(&ModelFile::parse(SEED004_TOML, "seed004").unwrap()).unwrap();
    let mut g = c.benchmark_group("seed004_200_steps");
    g.sample_size(10);
    let cfg = window(200);
    g.bench_function("modal_smw", |b| {
        b.iter(|| black_box(run_modal(&sys, &cfg, None).unwrap().drive_force_n[0][200]))
    });
    g.bench_function("refactorise_every_step", |b| {
        b.iter(|| black_box(run_reference(&sys, &cfg, 200).unwrap()[0][200]))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
