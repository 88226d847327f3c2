//! Round-off ensembles of a run-up (`gearflex::study::ensemble`): a chaotic run-up is
//! told from a deterministic one, and the ensemble statistics are the textbook ones.

use gearflex::analysis::runup::run_modal;
use gearflex::study::ensemble::{analyse, ensemble, ratio_of_means, Ensemble, RunFigures};
use gearflex::system::builder::GearSystem;
use gearflex::system::model::{
    ModelFile, SEED004_FE_THIN_TOML, SEED004_FE_TVMS_LINE, SEED004_TVMS_LINE,
};

/// The thin-web model over 7800 -> 8100 rpm in 0.03 s: the window in which
/// `tests/sparse_runup.rs` measured the exponential growth of round-off.
fn window(text: &str) -> Ensemble {
    let text = text
        .replace("duration_s = 5.0", "duration_s = 0.03")
        .replace("speed_start_rpm = 1000.0", "speed_start_rpm = 7800.0")
        .replace("speed_end_rpm = 10000.0", "speed_end_rpm = 8100.0");
    let model = ModelFile::parse(&text, "window").unwrap();
    let sys = GearSystem::build(&model).unwrap();
    let (cfg, _) = gearflex::job::run_config(&model).unwrap();
    let idx = |n: &str| sys.probes.iter().position(|p| p.name == n).unwrap();
    let (ti, bi) = (idx("pinion_torque_Nm"), idx("B1_1_radial_force_N"));
    let m = &sys.meshes[0];
    let z1 = m.geometry.z1 as f64 * m.speed_ratio;
    let o = run_modal(&sys, &cfg, None).unwrap();
    let first = analyse(&o, &cfg, ti, bi, z1).figures;
    let e = ensemble(
        &sys,
        &cfg,
        first,
        4,
        (ti, bi, z1),
        ("test", &gearflex::io::Reporter::silent()),
    )
    .unwrap();
    assert_eq!(e.members.len(), 4);
    assert_eq!(e.members[0], first);
    e
}

/// With seed 004's damping the window is chaotic: members whose pinion
/// torque is 1e-9 apart end with different figures. With beta 5e-6 s (and the full table, where
/// `sparse_solver_matches_the_modal_solver` holds to 1e-7) every member gives the
/// same figures: the perturbation itself changes nothing measurable.
#[test]
fn a_chaotic_run_up_is_told_from_a_deterministic_one() {
    let chaotic = window(SEED004_FE_THIN_TOML);
    assert!(!chaotic.deterministic(), "{:?}", chaotic.members);
    // the figures of the chaotic members differ by far more than the 1e-9 input
    let (lo, hi) = chaotic.range(4);
    eprintln!("chaotic window: DF max {lo:.4} .. {hi:.4} over 4 members");
    assert!(hi / lo - 1.0 > 1e-4, "{lo} .. {hi}");
    let calm = window(
        &SEED004_FE_THIN_TOML
            .replace("rayleigh_beta_s = 1.5e-8", "rayleigh_beta_s = 5e-6")
            .replace(SEED004_FE_TVMS_LINE, SEED004_TVMS_LINE),
    );
    assert!(calm.deterministic(), "{:?}", calm.members);
}

/// Mean, sample standard deviation and the ratio of means with its first-order
/// standard error, against hand-worked numbers: a = {1, 3} (mean 2, sd sqrt 2),
/// b = {2, 6} (mean 4, sd 2 sqrt 2); R = 2, se = 2 sqrt((2/2)/4 + (8/2)/16) = sqrt 2.
#[test]
fn ensemble_statistics_are_the_textbook_ones() {
    let f = |x: f64| RunFigures { values: [x; 6] };
    let a = Ensemble {
        members: vec![f(1.0), f(3.0)],
    };
    let b = Ensemble {
        members: vec![f(2.0), f(6.0)],
    };
    let (m, sd) = a.mean_sd(0);
    assert!((m - 2.0).abs() < 1e-15 && (sd - 2f64.sqrt()).abs() < 1e-15);
    assert_eq!(b.range(3), (2.0, 6.0));
    let (r, se) = ratio_of_means(&a, &b, 5);
    assert!(
        (r - 2.0).abs() < 1e-15 && (se - 2f64.sqrt()).abs() < 1e-14,
        "{r} {se}"
    );
    assert!(!a.deterministic());
    assert!(Ensemble {
        members: vec![f(3.0), f(3.0)]
    }
    .deterministic());
}

/// The run job's twin check (`job::twin_check`, a `warning:` of `gearflex run`): on
/// the chaotic window a twin whose loads differ by 1e-9 ends far apart (measured 0.70
/// of the static force); on the same window at beta 5e-6 s with the full table, which
/// loses contact too, the twin is not flagged.
#[test]
fn the_run_job_flags_a_chaotic_run_up_and_not_a_deterministic_one() {
    let window = |text: &str| {
        text.replace("duration_s = 5.0", "duration_s = 0.03")
            .replace("speed_start_rpm = 1000.0", "speed_start_rpm = 7800.0")
            .replace("speed_end_rpm = 10000.0", "speed_end_rpm = 8100.0")
    };
    let dir = std::env::temp_dir().join(format!("gearflex_twin_{}", std::process::id()));
    let run = |text: &str, case: &str| {
        let model = ModelFile::parse(text, case).unwrap();
        gearflex::job::run_job(&model, &dir.join(case), &gearflex::io::Reporter::silent()).unwrap()
    };
    let chaotic = run(&window(SEED004_FE_THIN_TOML), "chaotic");
    assert!(chaotic.separated_fraction > 0.0);
    let ch = chaotic.chaos.expect("the chaotic window flagged");
    eprintln!("chaotic window: {ch:?}");
    assert!(ch.force_difference > 1e-3, "{ch:?}");
    assert_eq!(ch.df_max.0, chaotic.df_max);
    let calm = run(
        &window(
            &SEED004_FE_THIN_TOML
                .replace("rayleigh_beta_s = 1.5e-8", "rayleigh_beta_s = 5e-6")
                .replace(SEED004_FE_TVMS_LINE, SEED004_TVMS_LINE),
        ),
        "calm",
    );
    assert!(
        calm.separated_fraction > 0.0,
        "the twin is run only after contact loss"
    );
    assert!(calm.chaos.is_none(), "{:?}", calm.chaos);
    let _ = std::fs::remove_dir_all(&dir);
}
