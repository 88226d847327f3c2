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

/// Synthetic data of `truth` on the demo inputs: motor torque 1 N m + a 1.3-71 Hz
/// multisine whose peaks reverse the mesh torque; load torque -0.5 - 0.3 sin(2 pi
/// 2.3 t); 2 s at 5 kHz.
fn data_of(truth: &TorsionalSpec) -> gearflex::signal::bundle::Bundle {
    synthesize(
        truth,
        &demo_inputs(truth, N, DT).unwrap(),
        &SyntheticSettings {
            dt_s: DT,
            ..SyntheticSettings::default()
        },
    )
    .unwrap()
}

fn run(effect: Option<Effect>) -> Report {
    run_on(nominal(), effect)
}

fn run_on(nominal: TorsionalSpec, effect: Option<Effect>) -> Report {
    let mut truth = nominal.clone();
    if let Some(e) = &effect {
        e.apply(&mut truth).unwrap();
    }
    let data = data_of(&truth);
    let r = identify(&nominal, &data, &IdentifySettings::default()).unwrap();
    eprintln!(
        "truth {effect:?}\nfound {:#?}\nbefore {:?}\nafter {:?}\n{} simulations, {:.1} s",
        r.effects, r.nrmse_before, r.nrmse_after, r.simulations, r.wall_s
    );
    for l in &r.lines_before {
        eprintln!(
            "nominal residual line {} {:.2} Hz, prominence {:.1}: {}",
            l.channel, l.frequency_hz, l.prominence, l.label
        );
    }
    for (i, left) in r.not_screened.iter().enumerate() {
        eprintln!("round {i}: not screened {left:?}");
    }
    for (i, round) in r.rounds.iter().enumerate() {
        for s in round.iter().take(4) {
            eprintln!(
                "round {i}: {} at {} {:?}: dBIC {:.1} (effective {:?} with {:?} samples), hold-out {:?}, over rescaled {:?}",
                s.effect.kind.name(),
                s.effect.location,
                s.effect.parameters,
                s.delta_bic,
                s.delta_bic_effective,
                s.effective_samples,
                s.holdout_improvement,
                s.holdout_over_rescaled
            );
        }
    }
    r
}

fn check(kind: EffectKind, location: &str, parameters: Vec<f64>, key: &str, truth: f64) {
    check_on(nominal(), kind, location, parameters, key, truth)
}

fn check_on(
    nominal: TorsionalSpec,
    kind: EffectKind,
    location: &str,
    parameters: Vec<f64>,
    key: &str,
    truth: f64,
) {
    let r = run_on(
        nominal,
        Some(Effect {
            kind,
            location: location.into(),
            parameters,
        }),
    );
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
    // the default catalogue holds every kind (issue 20 item 2); on noise alone no
    // residual line stands out away from the orders, so no added mode (42 scan
    // simulations per inertia) is screened, and the report says so
    assert!(nominal().identify.unwrap().kinds.is_none());
    let left = r.not_screened.first().expect("a first round");
    assert!(
        left.iter()
            .any(|l| l.starts_with("extra_mode at motor: no residual line")),
        "{left:?}"
    );
}

/// Noise alone sampled at 1 kHz (4 s; a 1 kHz noise-only set once produced a
/// 5.23 N m ripple at 320 Hz on another model): the verified step is an eighth of the
/// data step and nothing is added.
#[test]
fn adds_nothing_to_noise_alone_at_1_khz() {
    let spec = nominal();
    let (n, dt) = (4001, 1e-3);
    let data = synthesize(
        &spec,
        &demo_inputs(&spec, n, dt).unwrap(),
        &SyntheticSettings {
            dt_s: dt,
            ..SyntheticSettings::default()
        },
    )
    .unwrap();
    let r = identify(&spec, &data, &IdentifySettings::default()).unwrap();
    let step = r.step.as_ref().unwrap();
    eprintln!("{}\n{}", step.summary(), r.stop_reason);
    // the demo's 482.8 Hz mode at dt = 1 ms: omega dt = 3.03, six substeps for
    // omega h <= 0.5, rounded up to eight
    assert!((step.step_s - dt / 8.0).abs() < 1e-12, "{step:?}");
    assert!(step.passed(), "{step:?}");
    assert!(r.effects.is_empty(), "{:?}", r.effects);
}

#[test]
#[ignore]
fn adds_nothing_to_noise_alone_with_every_kind() {
    // the null case with the opt-in kinds competing too (the demo mesh given 20
    // teeth so that tooth defects are candidates)
    let mut s = with_all_kinds();
    s.meshes[0].driver_teeth = Some(20);
    let r = run_on(s, None);
    assert!(r.effects.is_empty(), "{:?}", r.effects);
}

/// A chain driven by a seeded multisine on its first inertia, simulated by
/// Dormand-Prince at 1e-10 and sampled every 1e-4 s: (model, angles, speeds, applied).
fn damped_chain(
    text: &str,
    driven: &str,
) -> (TorsionalSpec, Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<Vec<f64>>) {
    use gearflex::torsional::load::LoadSpec;
    use gearflex::torsional::sim::{simulate, SimSettings};
    let mut s = TorsionalSpec::parse(text, "chain.toml").unwrap();
    let dt = 1e-4;
    let n = 20_001;
    // zero mean: a stationary run (the mean-power balance needs the stored energy to
    // return, not to grow with an accelerating train)
    let drive = gearflex::identify::synthetic::multisine(
        0.0,
        &[(3.0, 2.1), (2.0, 7.3), (1.0, 19.7), (0.7, 41.0)],
        n,
        dt,
        3,
    );
    let time_s: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
    s.loads.push(LoadSpec::Table {
        inertia: driven.into(),
        time_s,
        torque_nm: drive.clone(),
    });
    let r = simulate(&s, &SimSettings::dopri(2.0, dt, 1e-10)).unwrap();
    let angles = s
        .inertias
        .iter()
        .map(|j| r.column(&format!("angle:{}", j.name)).unwrap().to_vec())
        .collect();
    let speeds = s
        .inertias
        .iter()
        .map(|j| r.column(&format!("speed:{}", j.name)).unwrap().to_vec())
        .collect();
    let applied = s
        .inertias
        .iter()
        .map(|j| {
            if j.name == driven {
                drive.clone()
            } else {
                vec![0.0; n]
            }
        })
        .collect();
    (s, angles, speeds, applied)
}

#[test]
fn equation_error_fit_recovers_known_dampings() {
    // dampings 0.8 and 0.3 N m s/rad in the shafts, 0.5 to ground at the middle
    // inertia, 0.2 at the last; the fit (bounded least squares, clarabel) sees only
    // the sampled angles, speeds and the applied torque
    let (s, th, w, f) = damped_chain(
        r#"
name = "chain"
inertias = [
  { name = "a", inertia_kg_m2 = 0.01 },
  { name = "b", inertia_kg_m2 = 0.02, damping_nm_s_per_rad = 0.5 },
  { name = "c", inertia_kg_m2 = 0.05, damping_nm_s_per_rad = 0.2 },
]
shafts = [
  { name = "s1", between = ["a", "b"], stiffness_nm_per_rad = 400.0, damping_nm_s_per_rad = 0.8 },
  { name = "s2", between = ["b", "c"], stiffness_nm_per_rad = 900.0, damping_nm_s_per_rad = 0.3 },
]
"#,
        "a",
    );
    let fit = gearflex::identify::equation_error::fit_dampings(&s, 1e-4, &th, &w, &f).unwrap();
    let expect = [("s1", 0.8), ("s2", 0.3), ("a", 0.0), ("b", 0.5), ("c", 0.2)];
    for (name, c) in expect {
        let got = fit
            .iter()
            .find(|d| d.element == name)
            .unwrap()
            .c_nm_s_per_rad;
        eprintln!("{name}: {got} (true {c})");
        assert!((got - c).abs() < 0.01 * c.max(0.5), "{name}: {got} vs {c}");
    }
}

#[test]
fn mean_power_damping_recovers_a_reducers_damper() {
    // the "reducer" between a and c is the damped shaft s1 with a light, stiffly
    // coupled b: power in at a minus power out at c, averaged, is c1 (w_a - w_c)^2
    let (_, th, w, _) = damped_chain(
        r#"
name = "reducer"
inertias = [
  { name = "a", inertia_kg_m2 = 0.01 },
  { name = "b", inertia_kg_m2 = 1.0e-4 },
  { name = "c", inertia_kg_m2 = 0.05, damping_nm_s_per_rad = 0.4 },
]
shafts = [
  { name = "s1", between = ["a", "b"], stiffness_nm_per_rad = 400.0, damping_nm_s_per_rad = 0.8 },
  { name = "s2", between = ["b", "c"], stiffness_nm_per_rad = 1.0e6 },
]
"#,
        "a",
    );
    // the end torques: s1's at the input end, s2's at the output end (from the states)
    let n = w[0].len();
    let t1: Vec<f64> = (0..n)
        .map(|k| 400.0 * (th[0][k] - th[1][k]) + 0.8 * (w[0][k] - w[1][k]))
        .collect();
    let t2: Vec<f64> = (0..n).map(|k| 1.0e6 * (th[1][k] - th[2][k])).collect();
    let c =
        gearflex::torsional::equivalent_damping::mean_power_damping(&t1, &w[0], &t2, &w[2], 1.0)
            .unwrap();
    let eq7 = gearflex::torsional::equivalent_damping::energy_equivalent_damping(
        &t1,
        &w[0],
        &t2,
        &w[2],
        Some(1.0),
    )
    .unwrap();
    eprintln!("mean-power form {c}, seed 000 Eq. 7 (rms form) {eq7}; true 0.8");
    assert!((c - 0.8).abs() < 0.03 * 0.8, "{c}");
}

/// The demo model with the six core kinds (the default catalogue until 2026-12-24)
/// and `extra` competing, every listed kind screened everywhere.
fn with_kinds(extra: &[EffectKind]) -> TorsionalSpec {
    let mut s = nominal();
    s.identify.as_mut().unwrap().kinds =
        Some(EffectKind::CORE.iter().chain(extra).copied().collect());
    s
}

fn with_all_kinds() -> TorsionalSpec {
    with_kinds(&[
        EffectKind::Eccentricity,
        EffectKind::ToothDefect,
        EffectKind::ExtraMode,
    ])
}

/// The demo train spinning (motor and pinion at 100 rad/s, the rest at 40 rad/s at the
/// start) with the default kinds, run-out and tooth defects competing (the added mode,
/// 42 scan simulations per inertia and round, is left to its own tests).
fn spinning() -> TorsionalSpec {
    let mut s = with_kinds(&[EffectKind::Eccentricity, EffectKind::ToothDefect]);
    for j in &mut s.inertias {
        j.initial_speed_rad_s = if j.name == "motor" || j.name == "pinion" {
            100.0
        } else {
            40.0
        };
    }
    s
}

/// The spinning train with the default catalogue (no `kinds`): every kind, the
/// costly ones screened where the residual points at them (issue 20 item 2: a user
/// does not know in advance which effect is in the data).
fn spinning_default() -> TorsionalSpec {
    let mut s = spinning();
    s.identify.as_mut().unwrap().kinds = None;
    s
}

#[test]
fn the_default_catalogue_finds_a_run_out_and_a_cracked_tooth_unasked() {
    check_on(
        spinning_default(),
        EffectKind::Eccentricity,
        "pinion",
        vec![4e-5, 2e-5],
        "amplitude_m",
        20f64.sqrt() * 1e-5,
    );
    let mut s = spinning_default();
    s.meshes[0].driver_teeth = Some(20);
    check_on(
        s,
        EffectKind::ToothDefect,
        "pinion",
        vec![0.4, 1.0],
        "stiffness_loss",
        0.4,
    );
}

#[test]
fn finds_a_run_out_of_the_pinion() {
    // a 45 um run-out of the pinion is a 16 Hz (falling with the speed) transmission
    // error. (From rest, at 1-10 rad/s, the train takes such a run-out up as
    // rigid-body motion and the data show nothing of it.)
    let s = spinning();
    check_on(
        s,
        EffectKind::Eccentricity,
        "pinion",
        vec![4e-5, 2e-5],
        "amplitude_m",
        20f64.sqrt() * 1e-5,
    );
}

#[test]
fn finds_a_cracked_pinion_tooth() {
    // a pinion of 20 teeth whose tooth entering contact 1.0 rad after the start loses
    // 40 % of the mesh stiffness while it is in contact (one pitch, 3 ms at 100 rad/s):
    // a once-per-revolution kick to the mesh mode
    let mut s = spinning();
    s.meshes[0].driver_teeth = Some(20);
    check_on(
        s,
        EffectKind::ToothDefect,
        "pinion",
        vec![0.4, 1.0],
        "stiffness_loss",
        0.4,
    );
}

#[test]
#[ignore] // ~110 s (the mode's scan); run with --ignored
fn finds_an_extra_mode_on_the_motor() {
    // a 0.005 kg m^2 inertia on a 40 Hz spring at the motor (a flexible rotor or
    // coupling hub) makes a coupled mode at 42.1 Hz between the model's 28 and 118 Hz
    // (numpy eigenvalues of the 7-inertia chain); the default kinds compete
    check_on(
        with_kinds(&[EffectKind::ExtraMode]),
        EffectKind::ExtraMode,
        "motor",
        vec![0.005, 40.0],
        "frequency_hz",
        40.0,
    );
}

/// The motor's added mode with the default catalogue (no `kinds`): the residual's
/// strongest lines sit at the shifted natural frequencies, so the added mode is
/// screened, and it beats every other kind.
#[test]
#[ignore] // the mode's scan; run with --ignored
fn the_default_catalogue_finds_an_extra_mode_unasked() {
    check_on(
        nominal(),
        EffectKind::ExtraMode,
        "motor",
        vec![0.005, 40.0],
        "frequency_hz",
        40.0,
    );
}

#[test]
#[ignore]
fn finds_an_extra_mode_on_the_flywheel() {
    check_on(
        with_all_kinds(),
        EffectKind::ExtraMode,
        "flywheel",
        vec![0.03, 60.0],
        "frequency_hz",
        60.0,
    );
}

#[test]
fn a_measured_speed_input_replaces_the_motor_torque() {
    // data made as everywhere here (the motor torque drives the truth, a 0.7 x load
    // shaft); identified with the measured, noisy motor speed imposed on the motor by
    // a servo instead of its torque, against the four other channels: the load shaft
    // is found all the same
    let mut truth = nominal();
    let soft = Effect {
        kind: EffectKind::ShaftStiffness,
        location: "load_shaft".into(),
        parameters: vec![0.7],
    };
    soft.apply(&mut truth).unwrap();
    let data = data_of(&truth);
    let mut model = nominal();
    let id = model.identify.as_mut().unwrap();
    id.inputs[0].channel = "speed:motor".into();
    id.outputs.retain(|o| o != "speed:motor");
    // the first effect is the claim: left to go on (max_effects 3), the loop adds two
    // ripples of under 0.01 N m (1 % of the drive; 0.0026 N m at 115 Hz, 0.0098 N m
    // at 12.5 Hz) that make up for the 1 kHz sensor filter's lag in the imposed speed
    // (6.6 deg at the 118 Hz motor-pinion mode): an imposed speed brings its sensor's
    // dynamics into the model
    id.max_effects = 1;
    let r = identify(&model, &data, &IdentifySettings::default()).unwrap();
    eprintln!(
        "found {:#?}\nbefore {:?}\nafter {:?}",
        r.effects, r.nrmse_before, r.nrmse_after
    );
    assert_eq!(r.effects.len(), 1, "{:?}", r.effects);
    let e = &r.effects[0];
    assert_eq!(
        (e.kind, e.location.as_str()),
        (EffectKind::ShaftStiffness, "load_shaft")
    );
    assert!((e.parameters["scale"] - 0.7).abs() < 0.2 * 0.7, "{e:?}");
    // a speed input cannot drive synthetic data (they are made with torques)
    let err = synthesize(
        &model,
        &demo_inputs(&model, 100, DT).unwrap(),
        &SyntheticSettings::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("speed:motor"), "{err}");
}

#[test]
fn energy_balance_estimates_a_missing_viscous_loss() {
    // seed 000's energy balance as the start of a viscous-damping candidate: with
    // 0.1 N m s/rad more at the load than the model has (0.3), the balance of the
    // measured load-shaft torque, load torque and load speed gives the missing 0.1;
    // where a torque on the inertia is not measured (the hub's output shaft) or a
    // mesh acts (the pinion) there is no estimate
    let mut truth = nominal();
    Effect {
        kind: EffectKind::ViscousDamping,
        location: "load".into(),
        parameters: vec![0.1],
    }
    .apply(&mut truth)
    .unwrap();
    let data = data_of(&truth);
    let pb = gearflex::identify::Problem::new(&nominal(), &data).unwrap();
    let c = pb.energy_damping_estimate("load").unwrap();
    eprintln!("energy-balance estimate at the load {c} (0.1)");
    assert!((c - 0.1).abs() < 0.1 * 0.1, "{c}");
    assert_eq!(pb.energy_damping_estimate("hub"), None);
    assert_eq!(pb.energy_damping_estimate("pinion"), None);
    // declared, the load's damping is calibrated from that start: within 2 %
    let mut model = nominal();
    let id = model.identify.as_mut().unwrap();
    id.calibrate = vec![gearflex::identify::ParameterSpec {
        kind: EffectKind::ViscousDamping,
        location: "load".into(),
    }];
    id.max_effects = 0;
    let r = identify(&model, &data, &IdentifySettings::default()).unwrap();
    let c = r.calibrated[0].parameters["c_nm_s_per_rad"];
    eprintln!("calibrated {c}; estimates {:?}", r.damping_estimates);
    assert!((c - 0.1).abs() < 0.02 * 0.1, "{c}");
    assert!(r.damping_estimates.contains_key("load"));
}

/// The demo data with the load shaft at 0.7 of its stiffness (the truth of the
/// calibration cases).
fn soft_load_shaft_data() -> gearflex::signal::bundle::Bundle {
    let mut truth = nominal();
    Effect {
        kind: EffectKind::ShaftStiffness,
        location: "load_shaft".into(),
        parameters: vec![0.7],
    }
    .apply(&mut truth)
    .unwrap();
    data_of(&truth)
}

#[test]
fn declared_equivalent_parameters_are_calibrated_first() {
    // the model file declares the load shaft's stiffness as a parameter to calibrate:
    // it is fitted before any search (0.7 in the data), and then nothing is missing
    let mut s = nominal();
    s.identify.as_mut().unwrap().calibrate = vec![gearflex::identify::ParameterSpec {
        kind: EffectKind::ShaftStiffness,
        location: "load_shaft".into(),
    }];
    let data = soft_load_shaft_data();
    let r = identify(&s, &data, &IdentifySettings::default()).unwrap();
    assert_eq!(r.calibrated.len(), 1);
    let v = r.calibrated[0].parameters["scale"];
    assert!((v - 0.7).abs() < 0.01 * 0.7, "{v}");
    assert!(r.effects.is_empty(), "{:?}", r.effects);
    // a ripple cannot be declared (it needs a frequency)
    s.identify.as_mut().unwrap().calibrate[0].kind = EffectKind::TorqueRipple;
    let e = identify(&s, &data, &IdentifySettings::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("frequency"), "{e}");
}

/// Data too short to split into a training and a held-out window are refused by name
/// (10 rows used to be accepted).
#[test]
fn short_data_are_refused() {
    let data = gearflex::signal::bundle::Bundle {
        source: "ten_rows.csv".into(),
        time_s: (0..10).map(|k| k as f64 * DT).collect(),
        names: vec!["torque:motor".into(), "speed:motor".into()],
        columns: vec![vec![1.0; 10], (0..10).map(|k| k as f64).collect()],
    };
    let e = gearflex::identify::Problem::new(&nominal(), &data)
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("ten_rows.csv") && e.contains("10 samples") && e.contains("200"),
        "{e}"
    );
}

/// The step-halving check and the sensor model against the high-fidelity path
/// (Dormand-Prince at 1e-9, 4x finer output, a 1 kHz first-order sensor filter, 1 %
/// noise): at the data step without a sensor model the check fails and the nominal
/// model's residual stays above the noise; at the verified step with the sensors'
/// filter declared the check passes and the residual is the noise (1 % of each
/// channel's sd, the noise floor the check estimates from the data).
#[test]
fn the_verified_step_and_the_sensor_filter_match_the_high_fidelity_path() {
    use gearflex::identify::Problem;
    use gearflex::model::identify::StepPolicy;
    let spec = nominal();
    let data = data_of(&spec);
    let rms = |pb: &Problem| {
        let sim = pb.simulate(&[]).unwrap();
        let r = pb.residuals(&sim, &pb.train);
        (r.iter().map(|v| v * v).sum::<f64>() / r.len() as f64).sqrt()
    };
    let mut at_data_step = spec.clone();
    let id = at_data_step.identify.as_mut().unwrap();
    id.step = StepPolicy::Data;
    id.sensor_filter_hz = None;
    let plain = Problem::new(&at_data_step, &data).unwrap();
    let check = plain.step.clone().unwrap();
    eprintln!("data step: {}", check.summary());
    assert!(!check.passed(), "{check:?}");
    let r_plain = rms(&plain);
    // the demo model as committed: the default step policy and its declared sensors
    let id = spec.identify.as_ref().unwrap();
    assert_eq!(id.step, StepPolicy::Verified, "the default");
    assert_eq!(id.sensor_filter_hz, Some(1000.0));
    let pb = Problem::new(&spec, &data).unwrap();
    let check = pb.step.clone().unwrap();
    eprintln!("verified: {}", check.summary());
    assert!(check.passed(), "{check:?}");
    for (c, s) in &check.noise_floor {
        assert!((s / 0.01 - 1.0).abs() < 0.25, "noise floor of {c}: {s}");
    }
    let r = rms(&pb);
    eprintln!("residual rms / sd: {r_plain:.4} at the data step without a sensor model, {r:.4} verified with it");
    // the misfit beyond the noise, sqrt(rms^2 - 0.01^2): measured 0.0095 at the data
    // step without a sensor model and 0.0041 verified with it (the filter then runs at
    // the integration step, the data's at a quarter of the data step)
    let beyond = |x: f64| (x * x - 1e-4).max(0.0).sqrt();
    assert!(r < 0.011, "{r}");
    assert!(beyond(r_plain) > 2.0 * beyond(r), "{r_plain} vs {r}");
}

/// A measured input is mapped to an inertia by `inputs`, so its channel need not name a
/// model element (a dynamometer's `torque:dyno` on the load inertia; a dummy element
/// used to be needed); a data column that is neither an input nor a model element is
/// still refused by name.
#[test]
fn an_input_channel_need_not_name_a_model_element() {
    use gearflex::identify::Problem;
    let mut spec = nominal();
    spec.identify.as_mut().unwrap().inputs[1].channel = "torque:dyno".into();
    let mut data = data_of(&spec);
    assert!(
        data.names.iter().any(|n| n == "torque:dyno"),
        "{:?}",
        data.names
    );
    Problem::new(&spec, &data).unwrap();
    data.names.push("torque:nothing".into());
    data.columns.push(data.columns[0].clone());
    let e = Problem::new(&spec, &data).err().unwrap().to_string();
    assert!(
        e.contains("torque:nothing") && e.contains("no element"),
        "{e}"
    );
}

/// Settings of the step check refused by name: a step given in the file that fails
/// the step-halving check (the data step 2e-4 s on the demo data, measured at 1.76 x
/// the tolerance) with the measured error, a step above the data step, a tolerance or
/// a sensor bandwidth that is not positive. A step that passes (1e-4 s) is kept.
#[test]
fn identify_step_settings_are_checked_by_name() {
    use gearflex::identify::Problem;
    let spec = nominal();
    let data = data_of(&spec);
    let with = |f: &dyn Fn(&mut gearflex::identify::IdentifySpec)| {
        let mut s = spec.clone();
        f(s.identify.as_mut().unwrap());
        Problem::new(&s, &data)
    };
    let e = with(&|c| c.step_s = Some(DT)).err().unwrap().to_string();
    assert!(
        e.contains("identify.step_s") && e.contains("fails the step-halving check"),
        "{e}"
    );
    let e = with(&|c| c.step_s = Some(2.0 * DT))
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("identify.step_s") && e.contains("at most the data"),
        "{e}"
    );
    let e = with(&|c| c.halving_tolerance = -1.0)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("identify.halving_tolerance"), "{e}");
    let e = with(&|c| c.sensor_filter_hz = Some(0.0))
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("identify.sensor_filter_hz"), "{e}");
    let pb = with(&|c| c.step_s = Some(0.5 * DT)).unwrap();
    let step = pb.step.unwrap();
    assert_eq!(step.source, gearflex::identify::step::StepSource::User);
    assert!(
        step.passed() && (step.step_s - 0.5 * DT).abs() < 1e-15,
        "{step:?}"
    );
}

/// Issue 20 item 3: a test window within one record that no decision sees
/// (`identify.test_fraction = 0.25`: the loop fits on the first 70 % of the first
/// 1.5 s, decides on the rest of it, and only reports on the last 0.5 s). The demo data
/// with the load shaft at 0.7 of its stiffness, the scale declared for calibration.
/// Proof that no decision sees the window: with every measured output in it replaced
/// by nonsense (three times the value plus an offset of ten sds), the calibrated
/// scale, the effects, the step, the held-out errors and the number of simulations are
/// the same to the last bit; only the test window's errors change. And what the
/// window is for: on the clean data the calibrated model predicts it, unseen, better
/// than the nominal one on every channel (by half or more in total). A fraction
/// outside [0, 0.5) is refused by name.
#[test]
fn the_test_window_is_seen_by_no_decision() {
    let mut spec = nominal();
    let id = spec.identify.as_mut().unwrap();
    id.calibrate = vec![gearflex::identify::ParameterSpec {
        kind: EffectKind::ShaftStiffness,
        location: "load_shaft".into(),
    }];
    id.test_fraction = 0.25;
    let outputs = id.outputs.clone();
    let data = soft_load_shaft_data();
    let seen = N - N / 4;
    let mut spoiled = data.clone();
    for (name, col) in spoiled.names.iter().zip(spoiled.columns.iter_mut()) {
        if outputs.contains(name) {
            let m = col.iter().sum::<f64>() / col.len() as f64;
            let sd = (col.iter().map(|v| (v - m).powi(2)).sum::<f64>() / col.len() as f64).sqrt();
            for v in &mut col[seen..] {
                *v = 3.0 * *v + 10.0 * sd;
            }
        }
    }
    let r = identify(&spec, &data, &IdentifySettings::default()).unwrap();
    let r2 = identify(&spec, &spoiled, &IdentifySettings::default()).unwrap();
    let w = r.test_window.as_ref().unwrap();
    eprintln!(
        "calibrated {:?}, effects {:?}\ntest window {:.3}-{:.3} s: before {:?}\nafter {:?}\n{} simulations, {:.1} s",
        r.calibrated[0].parameters, r.effects, w.from_s, w.to_s, w.nrmse_before, w.nrmse_after,
        r.simulations, r.wall_s
    );
    assert!((w.from_s - seen as f64 * DT).abs() < 1e-9, "{}", w.from_s);
    let v = r.calibrated[0].parameters["scale"];
    assert!((v - 0.7).abs() < 0.01 * 0.7, "{v}");
    assert_eq!(r.calibrated[0].parameters, r2.calibrated[0].parameters);
    let key = |r: &Report| {
        r.effects
            .iter()
            .map(|e| format!("{:?} {} {:?}", e.kind, e.location, e.parameters))
            .collect::<Vec<_>>()
    };
    assert_eq!(key(&r), key(&r2));
    assert_eq!(r.nrmse_holdout_after, r2.nrmse_holdout_after);
    assert_eq!(r.nrmse_holdout_before, r2.nrmse_holdout_before);
    assert_eq!(r.simulations, r2.simulations);
    let (s1, s2) = (r.step.as_ref().unwrap(), r2.step.as_ref().unwrap());
    assert_eq!(
        (s1.step_s, &s1.halving_error),
        (s2.step_s, &s2.halving_error)
    );
    let w2 = r2.test_window.as_ref().unwrap();
    assert_eq!(w.nrmse_before.len(), outputs.len());
    let total =
        |m: &std::collections::BTreeMap<String, f64>| m.values().map(|v| v * v).sum::<f64>();
    for ch in &outputs {
        assert!(w.nrmse_after[ch] < w.nrmse_before[ch], "{ch}: {w:?}");
        assert!(
            w2.nrmse_after[ch] > 10.0 * w.nrmse_after[ch],
            "{ch}: {w2:?}"
        );
    }
    assert!(
        total(&w.nrmse_after) < 0.5 * total(&w.nrmse_before),
        "{w:?}"
    );
    for bad in [-0.1, 0.5] {
        spec.identify.as_mut().unwrap().test_fraction = bad;
        let e = gearflex::identify::Problem::new(&spec, &data)
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("identify.test_fraction"), "{e}");
    }
}
