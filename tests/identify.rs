//! The closed loop on synthetic data with undeclared effects (issue 8): the project's
//! high-fidelity path (Dormand-Prince at 1e-9, 4x finer output, a 1 kHz sensor filter,
//! 1 % noise) makes "measured" data of `models/identify_demo.toml` with one effect
//! switched on; identify (trapezoidal rule at the data step) must name the effect and
//! its location and recover its parameter within 20 %; on noise alone it must add
//! nothing.
use gearflex::identify::effects::{Effect, EffectKind};
use gearflex::identify::synthetic::{demo_inputs, synthesize, SyntheticSettings};
use gearflex::identify::{identify, IdentifySettings, Report};
use gearflex::torsional::TorsionalSpec;

const DT: f64 = 2e-4;
const N: usize = 10_001; // 2 s

fn nominal() -> TorsionalSpec {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/identify_demo.toml");
    TorsionalSpec::load(&path).unwrap()
}

fn run(effect: Option<Effect>) -> Report {
    let nominal = nominal();
    let mut truth = nominal.clone();
    if let Some(e) = &effect {
        e.apply(&mut truth).unwrap();
    }
    // motor torque 1 N m + a 1.3-71 Hz multisine whose peaks reverse the mesh
    // torque; load torque -0.5 - 0.3 sin(2 pi 2.3 t)
    let data = synthesize(
        &truth,
        &demo_inputs(&truth, N, DT).unwrap(),
        &SyntheticSettings {
            dt_s: DT,
            ..SyntheticSettings::default()
        },
    )
    .unwrap();
    let r = identify(&nominal, &data, &IdentifySettings::default()).unwrap();
    eprintln!(
        "truth {effect:?}\nfound {:#?}\nbefore {:?}\nafter {:?}\n{} simulations, {:.1} s",
        r.effects, r.nrmse_before, r.nrmse_after, r.simulations, r.wall_s
    );
    for (i, round) in r.rounds.iter().enumerate() {
        for s in round.iter().take(4) {
            eprintln!(
                "round {i}: {} at {} {:?}: dBIC {:.1}, hold-out {:?}",
                s.effect.kind.name(),
                s.effect.location,
                s.effect.parameters,
                s.delta_bic,
                s.holdout_improvement
            );
        }
    }
    r
}

fn check(kind: EffectKind, location: &str, parameters: Vec<f64>, key: &str, truth: f64) {
    let r = run(Some(Effect {
        kind,
        location: location.into(),
        parameters,
    }));
    assert_eq!(r.effects.len(), 1, "{:?}", r.effects);
    let e = &r.effects[0];
    assert_eq!(e.kind, kind, "{:?}", r.effects);
    assert_eq!(e.location, location, "{:?}", r.effects);
    let v = e.parameters[key];
    assert!(
        (v - truth).abs() < 0.2 * truth.abs(),
        "{key}: {v} vs {truth}"
    );
    // the fitted objective (all channels, scaled) improves; no channel gets worse
    // by more than a tenth of its error
    let total =
        |m: &std::collections::BTreeMap<String, f64>| m.values().map(|v| v * v).sum::<f64>();
    assert!(total(&r.nrmse_after) < total(&r.nrmse_before));
    for (ch, after) in &r.nrmse_after {
        assert!(
            *after <= 1.1 * r.nrmse_before[ch],
            "{ch} got worse: {after} vs {}",
            r.nrmse_before[ch]
        );
    }
}

#[test]
fn finds_a_torque_ripple_on_the_motor() {
    check(
        EffectKind::TorqueRipple,
        "motor",
        vec![0.24, 0.18, 37.0],
        "amplitude_nm",
        0.3,
    );
}

#[test]
fn finds_viscous_damping_at_the_hub() {
    check(
        EffectKind::ViscousDamping,
        "hub",
        vec![0.05],
        "c_nm_s_per_rad",
        0.05,
    );
}

#[test]
fn finds_coulomb_friction_at_the_flywheel() {
    check(
        EffectKind::CoulombFriction,
        "flywheel",
        vec![0.2],
        "torque_nm",
        0.2,
    );
}

#[test]
fn finds_backlash_in_the_mesh() {
    check(
        EffectKind::Backlash,
        "gears",
        vec![4e-5],
        "backlash_m",
        4e-5,
    );
}

#[test]
fn finds_a_soft_load_shaft() {
    // (a soft coupling is found as a soft shaft of the series output - hub - coupling:
    // the 0.02 kg m^2 hub between them leaves the data almost no way to tell which;
    // the report lists such alternatives)
    check(
        EffectKind::ShaftStiffness,
        "load_shaft",
        vec![0.7],
        "scale",
        0.7,
    );
}

#[test]
fn adds_nothing_to_noise_alone() {
    let r = run(None);
    assert!(r.effects.is_empty(), "{:?}", r.effects);
}
