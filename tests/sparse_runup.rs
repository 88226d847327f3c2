//! The sparse factor-once solver against the modal solver on the same system.

use gearflex::analysis::runup::run_modal;
use gearflex::analysis::sparse_runup::{run_sparse, SparseGearSystem};
use gearflex::system::builder::GearSystem;
use gearflex::system::model::{ModelFile, SEED004_FE_THIN_TOML};

#[test]
fn sparse_solver_matches_the_modal_solver() {
    let text = SEED004_FE_THIN_TOML
        .replace("duration_s = 5.0", "duration_s = 0.03")
        .replace("speed_start_rpm = 1000.0", "speed_start_rpm = 7800.0")
        .replace("speed_end_rpm = 10000.0", "speed_end_rpm = 8100.0");
    let model = ModelFile::parse(&text, "short").unwrap();
    let sys = GearSystem::build(&model).unwrap();
    let (cfg, _) = gearflex::job::run_config(&model).unwrap();
    let modal = run_modal(&sys, &cfg, None).unwrap();
    let sp = SparseGearSystem::from_dense(&sys);
    let (sparse, _) = run_sparse(&sp, &cfg).unwrap();
    let fs = modal.static_force_n[0];
    let mut worst = 0.0f64;
    for (a, b) in modal.drive_force_n[0].iter().zip(&sparse.drive_force_n[0]) {
        worst = worst.max((a - b).abs() / fs);
    }
    assert!(
        worst < 1e-7,
        "mesh force differs by {worst:.2e} of the static force"
    );
    for p in 0..modal.probes.len() {
        let scale = modal.probes[p].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let e = modal.probes[p]
            .iter()
            .zip(&sparse.probes[p])
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(e < 1e-7 * scale, "probe {p}: {e:.2e} of {scale:.2e}");
    }
    // the window passes through contact loss, so the active-set logic is exercised
    assert!(modal.separated_steps > 0, "no contact loss in the window");
    assert_eq!(modal.separated_steps, sparse.separated_steps);
}
