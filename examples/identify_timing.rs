//! The closed loop's speed and findings, with the step chosen from the model and
//! verified by step halving (`step = "verified"`, the default) against the data step
//! (`step = "data"`, what identify did before), side by side in one run.
//!
//! Data: `models/identify_demo.toml` with one undeclared effect (or none), made by the
//! high-fidelity path (`identify::synthetic`: Dormand-Prince at 1e-9, 4x finer output,
//! a 1 kHz sensor filter, 1 % noise) on the demo inputs, 4 s at 5 kHz and at 1 kHz,
//! five channels. Prints per case and policy: the effects found, the step, the
//! simulations, wall and CPU time, and the load average; then the wall-time ratio.
//!
//! Run: `cargo run --release --example identify_timing` (about 4 minutes on 2 cores);
//! `-- --quick` runs 1 s at 5 kHz of the no-effect and the ripple cases only.

#[path = "common/args.rs"]
mod args;
#[path = "common/machine.rs"]
mod machine;
use machine::*;

use gearflex::identify::effects::{Effect, EffectKind};
use gearflex::identify::synthetic::{demo_inputs, synthesize, SyntheticSettings};
use gearflex::identify::{identify, IdentifySettings};
use gearflex::model::identify::StepPolicy;
use gearflex::torsional::TorsionalSpec;

fn main() -> gearflex::error::Result<()> {
    let quick = args::ExampleArgs::parse().quick;
    let nominal = TorsionalSpec::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/identify_demo.toml"),
    )?;
    let effect = |kind, location: &str, parameters: Vec<f64>| Effect {
        kind,
        location: location.into(),
        parameters,
    };
    let mut cases: Vec<(&str, Option<Effect>)> = vec![
        ("none", None),
        (
            "ripple motor 0.30 N m 37 Hz",
            Some(effect(
                EffectKind::TorqueRipple,
                "motor",
                vec![0.24, 0.18, 37.0],
            )),
        ),
        (
            "backlash gears 40 um",
            Some(effect(EffectKind::Backlash, "gears", vec![4e-5])),
        ),
        (
            "viscous hub 0.05 N m s/rad",
            Some(effect(EffectKind::ViscousDamping, "hub", vec![0.05])),
        ),
    ];
    if quick {
        cases.truncate(2);
    }
    let rates: &[(f64, f64)] = if quick {
        &[(5000.0, 1.0)]
    } else {
        &[(5000.0, 4.0), (1000.0, 4.0)]
    };
    println!(
        "{:<28} {:>6} {:>9} {:>10} {:>6} {:>8} {:>8}  found",
        "case", "rate", "policy", "step [s]", "sims", "wall [s]", "CPU [s]"
    );
    let mut walls = [0.0f64; 2];
    for &(rate, duration) in rates {
        let dt = 1.0 / rate;
        let n = (duration * rate) as usize + 1;
        for (name, e) in &cases {
            let mut truth = nominal.clone();
            if let Some(e) = e {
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
            for (k, policy) in [StepPolicy::Data, StepPolicy::Verified]
                .into_iter()
                .enumerate()
            {
                let mut model = nominal.clone();
                if let Some(id) = model.identify.as_mut() {
                    id.step = policy;
                }
                let (w0, c0) = (std::time::Instant::now(), cpu_s());
                let r = identify(&model, &data, &IdentifySettings::default())?;
                let (wall, cpu) = (w0.elapsed().as_secs_f64(), cpu_s() - c0);
                walls[k] += wall;
                let found: Vec<String> = r
                    .effects
                    .iter()
                    .map(|f| {
                        let p: Vec<String> =
                            f.parameters.values().map(|v| format!("{v:.3e}")).collect();
                        format!("{} at {} [{}]", f.kind.name(), f.location, p.join(", "))
                    })
                    .collect();
                println!(
                    "{:<28} {:>6.0} {:>9} {:>10.3e} {:>6} {:>8.1} {:>8.1}  {}",
                    name,
                    rate,
                    format!("{policy:?}").to_lowercase(),
                    r.step.as_ref().map_or(dt, |s| s.step_s),
                    r.simulations,
                    wall,
                    cpu,
                    if found.is_empty() {
                        "nothing".to_string()
                    } else {
                        found.join("; ")
                    }
                );
            }
        }
    }
    println!(
        "total wall: data step {:.1} s, verified step {:.1} s (ratio {:.2}); load average {}",
        walls[0],
        walls[1],
        walls[1] / walls[0].max(1e-9),
        load()
    );
    Ok(())
}
