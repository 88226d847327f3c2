//! Side-by-side timing of the seed-004 run-up (500 000 steps) with the modal
//! Sherman-Morrison-Woodbury solver, and of the naive solver that refactorises the
//! effective matrix every step over a 2000-step window; prints the per-step ratio and
//! the accuracy of truncated modal bases against the full one.
//!
//! `cargo run --release --example runup_timing`; `-- --quick`: a 0.05 s run-up
//! (5000 steps), a 200-step naive window and 0.02 s of truncation check.
#[path = "common/args.rs"]
mod args;

use gearflex::analysis::runup::{run_modal, RunConfig};
use gearflex::analysis::runup_reference::run_reference;
use gearflex::job::run_config;
use gearflex::system::builder::GearSystem;
use gearflex::system::model::{ModelFile, SEED004_TOML};
use std::time::Instant;

fn main() -> gearflex::error::Result<()> {
    let quick = args::ExampleArgs::parse().quick;
    let model = ModelFile::parse(SEED004_TOML, "seed004")?;
    let sys = GearSystem::build(&model)?;
    let (mut cfg, _) = run_config(&model)?;
    if quick {
        cfg.duration_s = 0.05;
    }
    let t = Instant::now();
    let out = run_modal(&sys, &cfg, None)?;
    let full = t.elapsed().as_secs_f64();
    let steps = cfg.steps();
    println!(
        "modal SMW, all {} modes: {steps} steps in {full:.3} s ({:.0} steps/s, {:.3} us/step)",
        out.modes_used,
        steps as f64 / full,
        1e6 * full / steps as f64
    );

    // naive: refactorise every step, over a window; also the modal solver on the same window
    let nwin = if quick { 200 } else { 2000 };
    let win = RunConfig {
        duration_s: nwin as f64 * cfg.dt_s,
        speed_start_rpm: 5000.0,
        speed_end_rpm: 5000.0,
        ..cfg.clone()
    };
    let t = Instant::now();
    let naive = run_reference(&sys, &win, nwin)?;
    let tn = t.elapsed().as_secs_f64() / nwin as f64;
    let t = Instant::now();
    let modal = run_modal(&sys, &win, None)?;
    let tm = t.elapsed().as_secs_f64() / nwin as f64;
    let fs = modal.static_force_n[0];
    let dev = modal.drive_force_n[0]
        .iter()
        .zip(&naive[0])
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
        / fs;
    println!("window of {nwin} steps at 5000 rpm: naive {:.1} us/step, modal SMW {:.3} us/step, ratio {:.0}x, max |dF|/F_static = {dev:.2e}", 1e6 * tn, 1e6 * tm, tn / tm);

    // truncation: accuracy of the mesh force against the full basis, 0.2 s at 5000 rpm
    let acc = RunConfig {
        duration_s: if quick { 0.02 } else { 0.2 },
        ..win.clone()
    };
    let reff = run_modal(&sys, &acc, None)?;
    for cut in [50_000.0, 20_000.0, 10_000.0] {
        let c = RunConfig {
            modal_cutoff_hz: cut,
            ..acc.clone()
        };
        let t = Instant::now();
        let o = run_modal(&sys, &c, None)?;
        let el = t.elapsed().as_secs_f64();
        let e = o.drive_force_n[0]
            .iter()
            .zip(&reff.drive_force_n[0])
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / fs;
        println!("cut-off {cut:>7.0} Hz: {} modes, {:.3} us/step, max |dF|/F_static vs all modes = {e:.2e}", o.modes_used, 1e6 * el / c.steps() as f64);
    }
    Ok(())
}
