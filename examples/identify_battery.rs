//! The closed loop's self-test battery (issue 20, item 9): the default catalogue (no
//! `kinds`, as a user who does not know which effect is in the data would run it) on
//! synthetic records that each hold at most one undeclared effect, with a test
//! window no decision sees.
//!
//! Torsional part: `models/identify_demo.toml` (and the same train spinning, motor and
//! pinion at 100 rad/s, the rest at 40 rad/s, the pinion given 20 teeth, for the
//! run-out and the tooth defect), data made by the high-fidelity path
//! (`identify::synthetic`: adaptive Dormand-Prince at 1e-9 instead of identify's
//! trapezoidal rule, 4x finer output, a 1 kHz sensor filter, 1 % noise, seeded) on the
//! demo inputs, 4 s at 5 kHz and at 1 kHz, five channels.
//!
//! FE part: a thin-web FE gear body on four bearings between a motor and a load; the
//! data from the body reduced by Craig-Bampton with 40 fixed-interface modes, the
//! model identified with the body Guyan-reduced (a higher-fidelity body than the
//! model's), 0.08 s at 10 kHz, 0.3 % noise; a null record and a bearing at 0.6 of its
//! radial stiffness.
//!
//! The loop sees the first 75 % of each record (`test_fraction = 0.25`); the rest is
//! the test window. Printed per record: the effects found, whether kind and location
//! are the truth's, the error of the effect's main parameter, the test window's NRMSE
//! (sum over the channels, % of the measured range) of the nominal and of the
//! identified model, the simulations and the wall time, and for every record not found
//! right where the loop stopped; then the counts (found, wrong, missed, false alarms
//! on the null records). Not in it (issue 20 item 9 asks for them): data from the
//! contact path or from an unreduced FE body.
//!
//! Run: `cargo run --release --example identify_battery` (about 9 minutes on 2
//! cores); `-- --quick`: the demo's ripple record, 2 s at 5 kHz, and the FE null
//! record; a first argument `torsional` or `fe` runs that part alone.

#[path = "common/args.rs"]
mod args;
#[path = "common/machine.rs"]
mod machine;
use machine::*;

use gearflex::identify::effects::{Effect, EffectKind};
use gearflex::identify::synthetic::{demo_inputs, multisine, synthesize, SyntheticSettings};
use gearflex::identify::{identify, IdentifySettings};
use gearflex::signal::bundle::Bundle;
use gearflex::torsional::load::LoadSpec;
use gearflex::torsional::sim::{simulate, SimSettings};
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
    let args = args::ExampleArgs::parse();
    let quick = args.quick;
    // `torsional` or `fe`: that part alone
    let part = args.nth(0);
    if part
        .as_deref()
        .is_some_and(|p| p != "torsional" && p != "fe")
    {
        return Err(gearflex::error::Error::param(
            "part (first argument)",
            format!("`{}`: `torsional` or `fe`", part.unwrap_or_default()),
        ));
    }
    let (torsional, fe) = match part.as_deref() {
        Some("torsional") => (true, false),
        Some("fe") => (false, true),
        _ => (true, true),
    };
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
        // the ripple record (the demo's null is `tests/identify.rs`'s)
        cases = cases.split_off(1);
        cases.truncate(1);
        &[(5000.0, 2.0)]
    } else {
        &[(5000.0, 4.0), (1000.0, 4.0)]
    };
    println!(
        "{:<28} {:>5} {:>5} {:>9} {:>17} {:>5} {:>7}  found",
        "case", "rate", "match", "par. err", "test NRMSE [%]", "sims", "wall"
    );
    let mut tally = Tally::default();
    let (w_all, c_all) = (std::time::Instant::now(), cpu_s());
    for &(rate, duration) in rates.iter().filter(|_| torsional) {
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
            judge(
                &mut tally,
                c.name,
                &format!("{rate:.0}"),
                &c.nominal,
                &data,
                &c.effect,
                c.key,
                c.truth,
            )?;
        }
    }
    if fe {
        // the FE part: data from the body reduced by Craig-Bampton with 40
        // fixed-interface modes, identified on its Guyan reduction (10 kHz, 0.08 s)
        let (n, dt) = (801, 1e-4);
        let guyan = TorsionalSpec::parse(&fe_model("guyan", 3.0e8), "fe_battery.toml")?;
        let fe_cases: [(&str, f64, Option<Effect>); 2] = [
            ("none (FE, cb:40 data)", 3.0e8, None),
            (
                "bearing B2_1 at 0.6 (FE)",
                0.6 * 3.0e8,
                Some(Effect {
                    kind: EffectKind::BearingStiffness,
                    location: "B2_1".into(),
                    parameters: vec![0.6],
                }),
            ),
        ];
        // quick: the null record alone (the bearing's search takes about 30 s)
        for (name, b21, effect) in fe_cases.into_iter().take(if quick { 1 } else { 2 }) {
            let truth = TorsionalSpec::parse(&fe_model("cb:40", b21), "fe_battery_truth.toml")?;
            let data = fe_data(&truth, n, dt, 7)?;
            judge(
                &mut tally, name, "10000", &guyan, &data, &effect, "scale", 0.6,
            )?;
        }
    }
    let Tally {
        found_ok,
        wrong,
        missed,
        false_alarms,
        nulls,
    } = tally;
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

/// What the battery has counted so far.
#[derive(Default)]
struct Tally {
    found_ok: usize,
    wrong: usize,
    missed: usize,
    false_alarms: usize,
    nulls: usize,
}

/// Identify `model` on `data` (with a test window: `test_fraction = 0.25`), print the
/// row of one record (the first effect found against the truth `effect`, the error of
/// its parameter `key` against `truth`, the test window's NRMSE) and count it.
#[allow(clippy::too_many_arguments)]
fn judge(
    t: &mut Tally,
    name: &str,
    rate: &str,
    model: &TorsionalSpec,
    data: &Bundle,
    effect: &Option<Effect>,
    key: &str,
    truth: f64,
) -> gearflex::error::Result<()> {
    let mut model = model.clone();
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
    let (verdict, err) = match (&effect, r.effects.first()) {
        (None, None) => {
            t.nulls += 1;
            ("null", String::from("-"))
        }
        (None, Some(_)) => {
            t.nulls += 1;
            t.false_alarms += 1;
            ("FALSE", String::from("-"))
        }
        (Some(_), None) => {
            t.missed += 1;
            ("MISS", String::from("-"))
        }
        (Some(want), Some(f)) => {
            let e = f
                .parameters
                .get(key)
                .map(|v| format!("{:+.1} %", 100.0 * (v / truth - 1.0)))
                .unwrap_or_else(|| "-".into());
            if f.kind == want.kind && f.location == want.location {
                t.found_ok += 1;
                ("yes", e)
            } else {
                t.wrong += 1;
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
        "{:<28} {:>5} {:>5} {:>9} {:>17} {:>5} {:>6.1}s  {}",
        name,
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
    if verdict != "yes" {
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
    Ok(())
}
/// The FE part of the battery: a reduced thin-web FE gear body on four bearings
/// between a motor and a load (the model of `tests/structure_coupling.rs`'s bearing
/// calibration), with the body reduced by Craig-Bampton with `method` in the data
/// and by Guyan in the model identified.
fn fe_model(method: &str, b21_n_per_m: f64) -> String {
    format!(
        "name = \"FE gear on bearings\"\n\
         inertias = [{{ name = \"motor\", inertia_kg_m2 = 0.002 }}, {{ name = \"load\", inertia_kg_m2 = 0.05 }}]\n\
         shafts = [{{ name = \"input\", between = [\"motor\", \"B1_1.rz\"], stiffness_nm_per_rad = 2.0e5, damping_nm_s_per_rad = 20.0 }},\n\
                   {{ name = \"output\", between = [\"B2_2.rz\", \"load\"], stiffness_nm_per_rad = 1.0e6, damping_nm_s_per_rad = 200.0 }}]\n\
         [identify]\n\
         inputs = [{{ channel = \"torque:motor\", inertia = \"motor\" }}]\n\
         outputs = {FE_OUTPUTS:?}\n\
         [structure]\n\
         [structure.materials.steel]\n\
         youngs_modulus_pa = 200e9\npoisson_ratio = 0.3\ndensity_kg_m3 = 7800.0\n\
         [[structure.shafts]]\n\
         name = \"pinion_shaft\"\naxis_xy_m = [0.0, 0.0]\nz_start_m = -0.1\nmax_element_length_m = 0.05\n\
         segments = [{{ length_m = 0.2, outer_diameter_m = 0.036, inner_diameter_m = 0.0, material = \"steel\" }}]\n\
         nodes = {{ B1_1 = -0.1, O1 = 0.0, B1_2 = 0.1 }}\n\
         [[structure.discs]]\n\
         node = \"O1\"\nouter_radius_m = 0.0249375\ninner_radius_m = 0.018\nwidth_m = 0.025\nmaterial = \"steel\"\n\
         [[structure.fe_bodies]]\n\
         name = \"gear_body\"\nmesh = \"builtin:seed004-gear-thin\"\nmaterial = \"steel\"\n\
         origin_m = [0.1561875, 0.0, 0.0]\nmethod = \"{method}\"\n\
         masters = [{{ name = \"B2_1\", set = \"seat_1\", coupling = \"rbe2\" }},\n\
                    {{ name = \"B2_2\", set = \"seat_2\", coupling = \"rbe2\" }},\n\
                    {{ name = \"O2\", set = \"base_circle\", coupling = \"rbe3\", position_m = [0.0, 0.0, 0.0] }}]\n\
         [[structure.bearings]]\nname = \"B1_1\"\nshaft_node = \"B1_1\"\nradial_n_per_m = 2.0e8\naxial_n_per_m = 1.0e8\n\
         [[structure.bearings]]\nname = \"B1_2\"\nshaft_node = \"B1_2\"\nradial_n_per_m = 2.0e8\n\
         [[structure.bearings]]\nname = \"B2_1\"\nshaft_node = \"B2_1\"\nradial_n_per_m = {b21_n_per_m:e}\naxial_n_per_m = 1.0e8\n\
         [[structure.bearings]]\nname = \"B2_2\"\nshaft_node = \"B2_2\"\nradial_n_per_m = 3.0e8\n\
         [[structure.gear_pairs]]\n\
         name = \"mesh1\"\npinion_node = \"O1\"\ngear_node = \"O2\"\npinion_teeth = 19\ngear_teeth = 100\n\
         module_m = 2.625e-3\npressure_angle_deg = 20.0\nface_width_m = 0.025\npinion_rotation = \"ccw\"\n\
         backlash_m = 1.0e-4\ndamping_n_s_per_m = 400.0\n\
         tvms = {{ kind = \"constant\", stiffness_n_per_m = 4.0e8 }}\n\
         [structure.damping]\nrayleigh_alpha_per_s = 0.0\nrayleigh_beta_s = 5e-6\n"
    )
}

/// The FE model's measured outputs: the four bearings' radial forces and the motor speed.
const FE_OUTPUTS: [&str; 5] = [
    "force:B1_1",
    "force:B1_2",
    "force:B2_1",
    "force:B2_2",
    "speed:motor",
];

/// "Measured" data of the FE model `truth`: a 20 N m motor torque with 2.5 N m lines
/// over the structure's modes (470 Hz - 2.1 kHz), ramped in over 10 ms, simulated by the
/// trapezoidal rule at 2.5e-6 s, sampled at `dt_s`, 0.3 % noise on each output.
fn fe_data(
    truth: &TorsionalSpec,
    n: usize,
    dt_s: f64,
    seed: u64,
) -> gearflex::error::Result<Bundle> {
    use rand_distr::{Distribution, Normal};
    let mut truth = truth.clone();
    truth.identify = None;
    let lines: Vec<(f64, f64)> = [470.0, 530.0, 850.0, 1090.0, 1170.0, 1330.0, 2070.0]
        .iter()
        .map(|f| (2.5, *f))
        .collect();
    let torque: Vec<f64> = multisine(20.0, &lines, n, dt_s, 3)
        .iter()
        .enumerate()
        .map(|(k, v)| {
            let x = (k as f64 * dt_s / 0.01).min(1.0);
            v * x * x * (3.0 - 2.0 * x)
        })
        .collect();
    let time_s: Vec<f64> = (0..n).map(|k| k as f64 * dt_s).collect();
    truth.loads.push(LoadSpec::Table {
        inertia: "motor".into(),
        time_s: time_s.clone(),
        torque_nm: torque.clone(),
    });
    let sim = simulate(
        &truth,
        &SimSettings::for_model(&truth, time_s[n - 1], dt_s, Some(2.5e-6)),
    )?;
    let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(seed);
    let mut names = vec!["torque:motor".to_string()];
    let mut columns = vec![torque];
    for out in FE_OUTPUTS {
        let x = sim.column(out)?;
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        let sd = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / x.len() as f64).sqrt();
        let noise = Normal::new(0.0, 3e-3 * sd)
            .map_err(|e| gearflex::error::Error::param("noise", e.to_string()))?;
        columns.push((0..n).map(|k| x[k] + noise.sample(&mut rng)).collect());
        names.push(out.to_string());
    }
    Ok(Bundle {
        source: "synthetic FE".into(),
        time_s,
        names,
        columns,
    })
}
