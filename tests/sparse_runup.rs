//! The sparse factor-once solver against the modal solver on the same system.

use gearflex::analysis::runup::run_modal;
use gearflex::analysis::sparse_runup::{run_sparse, SparseGearSystem};
use gearflex::system::builder::GearSystem;
use gearflex::system::model::{
    ModelFile, SEED004_FE_THIN_TOML, SEED004_FE_TVMS_LINE, SEED004_TVMS_LINE,
};

/// Over 7800 -> 8100 rpm in 0.03 s with Rayleigh beta 5e-6 s and the full pair table
/// (the built-in thin-web model as it was until 2026-12-24; the window loses contact,
/// so the active-set logic is exercised) the two solvers give the same run to 1e-7.
/// With the built-in model's own damping they cannot: see the next test.
#[test]
fn sparse_solver_matches_the_modal_solver() {
    assert!(SEED004_FE_THIN_TOML.contains("rayleigh_beta_s = 1.5e-8"));
    let text = SEED004_FE_THIN_TOML
        .replace("rayleigh_beta_s = 1.5e-8", "rayleigh_beta_s = 5e-6")
        .replace(SEED004_FE_TVMS_LINE, SEED004_TVMS_LINE)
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

/// The built-in thin-web model with its own (seed 004's) damping, Rayleigh beta
/// 1.5e-8 s, over the same window: the run-up is chaotic. The two solvers differ by
/// round-off at first (their factorisations are different), and that difference
/// grows exponentially while contact is lost and regained: measured 1.9e-13 of the
/// static force over the first 300 steps, 2.4e-8 by step 1800, 0.74 by step 3000
/// (about one e-fold per 1.3 ms). So a run in this regime is one sample of its
/// statistics, not a number reproducible to its digits (docs/runup.md: the
/// ensemble). With beta 5e-6 s the same difference stays at 1.2e-13 (above).
#[test]
fn with_the_papers_damping_round_off_grows_exponentially() {
    let text = SEED004_FE_THIN_TOML
        .replace("duration_s = 5.0", "duration_s = 0.03")
        .replace("speed_start_rpm = 1000.0", "speed_start_rpm = 7800.0")
        .replace("speed_end_rpm = 10000.0", "speed_end_rpm = 8100.0");
    let model = ModelFile::parse(&text, "short").unwrap();
    let sys = GearSystem::build(&model).unwrap();
    let (cfg, _) = gearflex::job::run_config(&model).unwrap();
    let modal = run_modal(&sys, &cfg, None).unwrap();
    let (sparse, _) = run_sparse(&SparseGearSystem::from_dense(&sys), &cfg).unwrap();
    let fs = modal.static_force_n[0];
    let worst = |until: usize| {
        modal.drive_force_n[0][..until]
            .iter()
            .zip(&sparse.drive_force_n[0])
            .map(|(a, b)| (a - b).abs() / fs)
            .fold(0.0f64, f64::max)
    };
    let (early, middle, end) = (worst(300), worst(1800), worst(3001));
    eprintln!("difference of the mesh force / static force: {early:.2e} (300 steps), {middle:.2e} (1800), {end:.2e} (3000)");
    assert!(
        early < 1e-11,
        "{early:.2e}: the solvers differ by more than round-off"
    );
    assert!(
        middle > 100.0 * early,
        "no growth: {early:.2e} -> {middle:.2e}"
    );
    assert!(end > 1e-4, "no divergence: {end:.2e}");
    assert!(modal.separated_steps > 100, "{}", modal.separated_steps);
}
