//! Seed 002's simplified modelling of a parallel-shaft train, measured: the built-in
//! three-stage train with two idlers (5 meshes, 20 DOFs) against its simplified
//! model (one reserved pair, 8 DOFs) on a common load scenario, with cost and error
//! side by side. Writes `out/parallel_simplification/` (CSV and plots).
//!
//! Run: `cargo run --release --example parallel_simplification [train.toml]`;
//! `--quick` simulates 0.2 s (the load step at 0.15 s) instead of 1 s.

#[path = "common/args.rs"]
mod args;

use gearflex::train::compare::{compare, Scenario};
use gearflex::train::simplify::SimplifyOptions;
use gearflex::train::{Train, TrainSpec};

fn main() -> gearflex::error::Result<()> {
    let args = args::ExampleArgs::parse();
    let spec = match args.nth(0) {
        Some(p) => TrainSpec::load(std::path::Path::new(&p))?,
        None => TrainSpec::builtin(),
    };
    let train = Train::new(&spec)?;
    println!(
        "{}: {} shafts, {} meshes, overall ratio {:.4}, output torque {:.1} N m at rated load",
        spec.name,
        train.shafts.len(),
        train.meshes.len(),
        train.overall_ratio(),
        train.rated_output_torque_nm()
    );
    let mut scenario = Scenario::default();
    if args.quick {
        scenario.duration_s = 0.2;
        scenario.settle_s = 0.05;
        scenario.load_step = Some((0.15, 0.4));
    }
    let seed002 = SimplifyOptions::default();
    let with_supports = SimplifyOptions {
        support_energy: true,
        ..SimplifyOptions::default()
    };
    let cmp = compare(&train, &[seed002, with_supports.clone()], &scenario)?;
    print!("{}", cmp.table());
    for (i, v) in cmp.variants.iter().enumerate() {
        println!(
            "wall-time ratio complete / [{}]: {:.2} (same dt and window, one process)",
            i + 1,
            cmp.complete.wall_s / v.result.wall_s
        );
    }
    // every reserved pair, for the choice seed 002 makes (the middle one)
    println!("with support energy, by reserved pair: connecting-torque dynamic rms error, first-mode error");
    let all: Vec<SimplifyOptions> = train
        .meshes
        .iter()
        .map(|m| SimplifyOptions {
            reserved_mesh: Some(m.name.clone()),
            ..with_supports.clone()
        })
        .collect();
    let by_pair = compare(&train, &all, &scenario)?;
    for v in &by_pair.variants {
        println!(
            "  {:<6} {:>8.2}% {:>+8.2}%",
            v.reserved_mesh,
            100.0 * v.connecting_torque.dynamic_rms,
            100.0
                * (v.result.natural_frequencies_hz[1] / by_pair.complete.natural_frequencies_hz[1]
                    - 1.0)
        );
    }
    let dir = args.out_dir("parallel_simplification");
    for f in cmp.write(&dir)? {
        println!("wrote {}", f.display());
    }
    Ok(())
}
