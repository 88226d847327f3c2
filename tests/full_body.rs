//! The unreduced solid body inside the system: statics, and the reduced
//! models' natural frequencies as Rayleigh-Ritz upper bounds of the full ones.

use gearflex::analysis::sparse_runup::run_sparse;
use gearflex::system::builder::GearSystem;
use gearflex::system::full_body::full_system;
use gearflex::system::model::{ModelFile, SEED004_FE_THIN_TOML};

fn short(method: &str) -> ModelFile {
    let text = SEED004_FE_THIN_TOML
        .replace("duration_s = 5.0", "duration_s = 0.0002")
        .replace("method = \"guyan\"", &format!("method = \"{method}\""));
    ModelFile::parse(&text, method).unwrap()
}

#[test]
fn full_body_system_statics_and_frequency_bounds() {
    let full = full_system(&short("guyan")).unwrap();
    // 60 pinion DOFs + the body
    assert_eq!(full.other_dofs, 60);
    assert!(full.body_dofs > 20_000);
    let (cfg, _) = gearflex::job::run_config(&short("guyan")).unwrap();
    let (out, _) = run_sparse(&full.system, &cfg).unwrap();
    let rb1 = 0.5 * 2.625e-3 * 19.0 * 20f64.to_radians().cos();
    let f = out.static_force_n[0];
    assert!(
        ((f - 250.0 / rb1) / (250.0 / rb1)).abs() < 1e-6,
        "static mesh force {f}"
    );
    let ff = full.system.natural_frequencies_hz(10).unwrap();
    let g = GearSystem::build(&short("guyan"))
        .unwrap()
        .natural_frequencies_hz()
        .unwrap();
    let cb = GearSystem::build(&short("cb:20"))
        .unwrap()
        .natural_frequencies_hz()
        .unwrap();
    for k in 0..10 {
        assert!(
            cb[k] >= ff[k] * (1.0 - 1e-9),
            "mode {k}: CB20 {} below full {}",
            cb[k],
            ff[k]
        );
        assert!(
            (cb[k] - ff[k]) / ff[k] < 5e-3,
            "mode {k}: CB20 {} vs full {}",
            cb[k],
            ff[k]
        );
    }
    // Guyan is an upper bound mode by mode, and misses the full model's 843 Hz pair
    for k in 0..4 {
        assert!(g[k] >= ff[k] * (1.0 - 1e-9));
    }
    assert!(ff.iter().any(|f| (f - 842.9).abs() < 1.0), "{ff:?}");
    assert!(!g.iter().any(|f| (f - 842.9).abs() < 5.0), "{:?}", &g[..8]);
}
