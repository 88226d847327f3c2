//! The modal Sherman-Morrison-Woodbury run-up against the naive solver that
//! refactorises every step, and steady behaviour with a constant mesh stiffness.
use gearflex::analysis::runup::{run_modal, RunConfig};
use gearflex::analysis::runup_reference::run_reference;
use gearflex::integrate::newmark::Scheme;
use gearflex::system::builder::GearSystem;
use gearflex::system::model::{ModelFile, SEED004_TOML};

fn seed_with(tvms: &str, backlash: f64) -> ModelFile {
    let text = SEED004_TOML
        .replace(gearflex::system::model::SEED004_TVMS_LINE, tvms)
        .replace("backlash_m = 1.0e-4", &format!("backlash_m = {backlash:e}"));
    ModelFile::parse(&text, "test").unwrap()
}

fn cfg(duration: f64, scheme: Scheme) -> RunConfig {
    RunConfig {
        speed_start_rpm: 3000.0,
        speed_end_rpm: 3000.0,
        duration_s: duration,
        dt_s: 1e-5,
        scheme,
        modal_cutoff_hz: 0.0,
    }
}

#[test]
fn constant_stiffness_stays_at_static_equilibrium() {
    let m = seed_with(
        "tvms = { kind = \"constant\", stiffness_n_per_m = 4.0e8 }",
        1e-4,
    );
    let sys = GearSystem::build(&m).unwrap();
    let out = run_modal(&sys, &cfg(0.01, Scheme::average_acceleration()), None).unwrap();
    let fs = out.static_force_n[0];
    // static mesh force = T / r_b1
    let rb1 = sys.meshes[0].geometry.base_radii_m()[0];
    assert!(
        (fs - 250.0 / rb1).abs() < 1e-6 * fs,
        "static force {fs} vs {}",
        250.0 / rb1
    );
    for f in &out.drive_force_n[0] {
        assert!((f - fs).abs() < 1e-6 * fs, "force drifted: {f} vs {fs}");
    }
}

#[test]
fn modal_smw_equals_refactorising_solver() {
    let m = ModelFile::parse(SEED004_TOML, "seed").unwrap();
    let sys = GearSystem::build(&m).unwrap();
    for scheme in [
        Scheme::average_acceleration(),
        Scheme::hht(-0.1).unwrap(),
        Scheme::generalized_alpha(0.8).unwrap(),
    ] {
        let c = cfg(3e-3, scheme);
        let a = run_modal(&sys, &c, None).unwrap();
        let b = run_reference(&sys, &c, c.steps()).unwrap();
        let fs = a.static_force_n[0];
        let mut worst: f64 = 0.0;
        for (x, y) in a.drive_force_n[0].iter().zip(&b[0]) {
            worst = worst.max((x - y).abs() / fs);
        }
        assert!(
            worst < 1e-7,
            "{}: modal vs reference differ by {worst:e} of the static force",
            scheme.name
        );
    }
}
