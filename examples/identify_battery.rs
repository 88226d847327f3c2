//! The closed loop's self-test battery (issue 20, item 9; the torsional part): the
//! default catalogue (no `kinds`, as a user who does not know which effect is in the
//! data would run it) on synthetic records that each hold at most one undeclared
//! effect, at 5 kHz and at 1 kHz, with a test window no decision sees.
//!
//! Data: `models/identify_demo.toml` (and the same train spinning, motor and pinion at
//! 100 rad/s, the rest at 40 rad/s, the pinion given 20 teeth, for the run-out and the
//! tooth defect), made by the high-fidelity path (`identify::synthetic`: adaptive
//! Dormand-Prince at 1e-9 instead of identify's trapezoidal rule, 4x finer output, a
//! 1 kHz sensor filter, 1 % noise, seeded) on the demo inputs, 4 s, five channels. The
//! loop sees the first 3 s (`test_fraction = 0.25`); the last second is the test
//! window. Printed per case and rate: the effects found, whether kind and location
//! are the truth's, the error of the effect's main parameter, the test window's
//! NRMSE (sum over the channels, % of the measured range) of the nominal and of the
//! identified model, the simulations and the wall time; then the counts (found,
//! wrong, missed, false alarms on the null records).
//!
//! Not in this battery (issue 20 item 9 asks for them): data from a higher-fidelity
//! *model* than the identified one (the 6-DOF system with FE bodies, the contact
//! path, an unreduced FE body against the reduced one), and the bearing-stiffness
//! effect, which the catalogue does not place (a bearing is calibrated only when
//! declared, docs/identify.md).
//!
//! Run: `cargo run --release --example identify_battery` (about 15 minutes on 2
//! cores); `-- --quick`: the demo's null and ripple records, 2 s at 5 kHz.

#[path = "common/args.rs"]
mod args;
#[path = "common/machine.rs"]
mod machine;
use machine::*;

use gearflex::identify::effects::{Effect, EffectKind};
use gearflex::identify::synthetic::{demo_inputs, synthesize, SyntheticSettings};
use gearflex::identify::{identify, IdentifySettings};
use gearflex::torsional::TorsionalSpec;

/// One record: its name, the model identified (the truth without the effect), the
/// effect, and the name and true value of its main parameter.
struct Case {
    name: &'static str,
    nominal: TorsionalSpec,
    effect: Option<Effect>,
    key: &'static str,
    truth: f64,
}

fn main() -> gearflex::error::Result<()> {
    let quick = args::ExampleArgs::parse().quick;
    let demo = TorsionalSpec::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/identify_demo.toml"),
    )?;
    let mut spinning = demo.clone();
    for j in &mut spinning.inertias {
        j.initial_speed_rad_s = if j.name == "motor" || j.name == "pinion" {
            100.0
        } else {
            40.0
        };
    }
    spinning.meshes[0].driver_teeth = Some(20);
    let case =
        |name, nominal: &TorsionalSpec, kind, location: &str, p: Vec<f64>, key, truth| Case {
            name,
            nominal: nominal.clone(),
            effect: Some(Effect {
                kind,
                location: location.into(),
                parameters: p,
            }),
            key,
            truth,
        };
    let null = |name, nominal: &TorsionalSpec| Case {
        name,
        nominal: nominal.clone(),
        effect: None,
        key: "",
        truth: 0.0,
    };
    let mut cases = vec![
        null("none (demo)", &demo),
        case(
            "drive ripple 0.30 N m 37 Hz",
            &demo,
            EffectKind::TorqueRipple,
            "motor",
            vec![0.24, 0.18, 37.0],
            "amplitude_nm",
            0.3,
        ),
        case(
            "viscous damping 0.05 at hub",
            &demo,
            EffectKind::ViscousDamping,
            "hub",
            vec![0.05],
            "c_nm_s_per_rad",
            0.05,
        ),
        case(
            "Coulomb friction 0.2 N m",
            &demo,
            EffectKind::CoulombFriction,
            "flywheel",
            vec![0.2],
            "torque_nm",
            0.2,
        ),
        case(
            "backlash 40 um",
            &demo,
            EffectKind::Backlash,
            "gears",
            vec![4e-5],
            "backlash_m",
            4e-5,
        ),
        case(
            "soft load shaft x0.7",
            &demo,
            EffectKind::ShaftStiffness,
            "load_shaft",
            vec![0.7],
            "scale",
            0.7,
        ),
        case(
            "added mode 40 Hz at motor",
            &demo,
            EffectKind::ExtraMode,
            "motor",
            vec![0.005, 40.0],
            "frequency_hz",
            40.0,
        ),
        null("none (spinning)", &spinning),
        case(
            "pinion run-out 44.7 um",
            &spinning,
            EffectKind::Eccentricity,
            "pinion",
            vec![4e-5, 2e-5],
            "amplitude_m",
            20f64.sqrt() * 1e-5,
        ),
        case(
            "cracked pinion tooth -40 %",
            &spinning,
            EffectKind::ToothDefect,
            "pinion",
            vec![0.4, 1.0],
            "stiffness_loss",
            0.4,
        ),
    ];
    let rates: &[(f64, f64)] = if quick {
        cases.truncate(2);
        &[(5000.0, 2.0)]
    } else {
        &[(5000.0, 4.0), (1000.0, 4.0)]
    };
    println!(
        "{:<28} {:>5} {:>5} {:>9} {:>17} {:>5} {:>7}  found",
        "case", "rate", "match", "par. err", "test NRMSE [%]", "sims", "wall"
    );
    let (mut found_ok, mut wrong, mut missed, mut false_alarms, mut nulls) = (0, 0, 0, 0, 0);
    let (w_all, c_all) = (std::time::Instant::now(), cpu_s());
    for &(rate, duration) in rates {
        let dt = 1.0 / rate;
        let n = (duration * rate) as usize + 1;
        for c in &cases {
            let mut truth = c.nominal.clone();
            if let Some(e) = &c.effect {
                e.apply(&mut truth)?;
            }
            let data = synthesize(
                &truth,
                &demo_inputs(&truth, n, dt)?,
                &SyntheticSettings {
                    dt_s: dt,
                    ..SyntheticSettings::default()
                },
            )?;
            let mut model = c.nominal.clone();
            if let Some(id) = model.identify.as_mut() {
                id.test_fraction = 0.25;
            }
            let w0 = std::time::Instant::now();
            let r = identify(&model, &data, &IdentifySettings::default())?;
            let wall = w0.elapsed().as_secs_f64();
            let found: Vec<String> = r
                .effects
                .iter()
                .map(|f| {
                    let p: Vec<String> = f
                        .parameters
                        .iter()
                        .map(|(k, v)| format!("{k} {v:.3e}"))
                        .collect();
                    format!("{} at {} ({})", f.kind.name(), f.location, p.join(", "))
                })
                .collect();
            // the verdict: the first effect found against the truth
            let (verdict, err) = match (&c.effect, r.effects.first()) {
                (None, None) => {
                    nulls += 1;
                    ("null", String::from("-"))
                }
                (None, Some(_)) => {
                    nulls += 1;
                    false_alarms += 1;
                    ("FALSE", String::from("-"))
                }
                (Some(_), None) => {
                    missed += 1;
                    ("MISS", String::from("-"))
                }
                (Some(t), Some(f)) => {
                    let e = f
                        .parameters
                        .get(c.key)
                        .map(|v| format!("{:+.1} %", 100.0 * (v / c.truth - 1.0)))
                        .unwrap_or_else(|| "-".into());
                    if f.kind == t.kind && f.location == t.location {
                        found_ok += 1;
                        ("yes", e)
                    } else {
                        wrong += 1;
                        ("WRONG", e)
                    }
                }
            };
            let test = r.test_window.as_ref().map_or("-".to_string(), |w| {
                format!(
                    "{:.2} -> {:.2}",
                    w.nrmse_before.values().sum::<f64>(),
                    w.nrmse_after.values().sum::<f64>()
                )
            });
            println!(
                "{:<28} {:>5.0} {:>5} {:>9} {:>17} {:>5} {:>6.1}s  {}",
                c.name,
                rate,
                verdict,
                err,
                test,
                r.simulations,
                wall,
                if found.is_empty() {
                    "nothing".to_string()
                } else {
                    found.join("; ")
                }
            );
            if verdict != "yes" && verdict != "null" {
                // why: where the loop stopped and its best candidate with the tests it met
                println!("    stop: {}", r.stop_reason);
                if let Some(b) = r.rounds.last().and_then(|round| round.first()) {
                    println!(
                        "    best candidate {} at {} {:?}: BIC gain {:.0} (effective {}), held-out gain {} (over the rescaled control {}){}",
                        b.effect.kind.name(),
                        b.effect.location,
                        b.effect.parameters,
                        b.delta_bic,
                        b.delta_bic_effective.map_or("-".into(), |v| format!("{v:.1}")),
                        b.holdout_improvement.map_or("-".into(), |v| format!("{:+.1} %", 100.0 * v)),
                        b.holdout_over_rescaled.map_or("-".into(), |v| format!("{:+.1} %", 100.0 * v)),
                        if b.at_bound.is_empty() { String::new() } else { format!(", at its bound {:?}", b.at_bound) }
                    );
                }
            }
        }
    }
    let effects = found_ok + wrong + missed;
    println!(
        "found {found_ok} of {effects} effects at the right place ({wrong} at another kind or place, \
         {missed} missed); false alarms on null records: {false_alarms} of {nulls}"
    );
    println!(
        "wall {:.1} s, CPU {:.1} s; load average {}",
        w_all.elapsed().as_secs_f64(),
        cpu_s() - c_all,
        load()
    );
    Ok(())
}
