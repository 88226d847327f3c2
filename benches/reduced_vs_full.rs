//! Reduced vs full thin-web gear body in the seed-004 system: a 20-step window at
//! 6000 rpm with the body Guyan-reduced, Craig-Bampton (20 modes) and unreduced
//! (sparse factor-once solver; its figure includes the factorisations, ~6 s).
//! `cargo run --release --example reduced_vs_full` prints the split into set-up
//! and per-step time, with the errors.
use criterion::{criterion_group, criterion_main, Criterion};
use gearflex::analysis::runup::run_modal;
use gearflex::analysis::sparse_runup::run_sparse;
use gearflex::system::builder::GearSystem;
use gearflex::system::full_body::full_system;
use gearflex::system::model::{ModelFile, SEED004_FE_THIN_TOML};
use std::hint::black_box;

fn model(method: &str) -> ModelFile {
    let text = SEED004_FE_THIN_TOML
        .replace("duration_s = 5.0", "duration_s = 0.0002")
        .replace("speed_start_rpm = 1000.0", "speed_start_rpm = 6000.0")
        .replace("speed_end_rpm = 10000.0", "speed_end_rpm = 6000.0")
        .replace("method = \"guyan\"", &format!("method = \"{method}\""));
    ModelFile::parse(&text, method).unwrap()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("thin_web_20_steps");
    g.sample_size(10);
    for m in ["guyan", "cb:20", "cb-eim:20"] {
        let md = model(m);
        let sys = GearSystem::build(&md).unwrap();
        let (cfg, _) = gearflex::job::run_config(&md).unwrap();
        g.bench_function(m, |b| {
            b.iter(|| black_box(run_modal(&sys, &cfg, None).unwrap().drive_force_n[0][20]))
        });
    }
    let md = model("guyan");
    let full = full_system(&md).unwrap();
    let (cfg, _) = gearflex::job::run_config(&md).unwrap();
    g.bench_function("full_incl_factorisation", |b| {
        b.iter(|| black_box(run_sparse(&full.system, &cfg).unwrap().0.drive_force_n[0][20]))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
