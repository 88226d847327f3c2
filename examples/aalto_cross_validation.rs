//! Cross-experiment validation on the Aalto test bench (issue 20, item 10): the loop
//! identifies the published model on one experiment (default `impulse`), and the
//! model it returns is then run, unchanged, on every other experiment, whose data no
//! decision of the loop saw. Prints per experiment and channel the NRMSE [% of the
//! measured range] of the published and of the identified model, over each whole
//! record, and the sums. Same data handling as `aalto_identify` (speed drive: the
//! measured speed 1 imposed on J6, the motor torques on J0 and J21).
//!
//! Run: `cargo run --release --example aalto_cross_validation [fit_set]` (about 4
//! minutes with `impulse`); `--quick`: the first 3 s of each set, viscous damping as
//! the only kind. SKIPPED without the data bundle.

#[path = "common/args.rs"]
mod args;
#[path = "aalto/common.rs"]
mod common;

use gearflex::identify::effects::Effect;
use gearflex::identify::{identify, IdentifySettings, Problem};
use gearflex::signal::bundle::nrmse_percent;

const SETS: [&str; 4] = ["impulse", "sin", "step", "ice_2000"];

fn main() -> gearflex::error::Result<()> {
    let args = args::ExampleArgs::parse();
    let fit_set = args.nth(0).unwrap_or_else(|| "impulse".into());
    if !SETS.contains(&fit_set.as_str()) {
        return Err(gearflex::error::Error::param(
            "fit_set (first argument)",
            format!("`{fit_set}`: one of {SETS:?}"),
        ));
    }
    let Some((dir, published)) = common::open()? else {
        return Ok(());
    };
    let (t_max, kinds) = common::size(args.quick);
    let (inputs, outputs) = common::drive_channels("speed")?;
    let (data, spec, t_fit, _) = common::experiment(
        &dir, &published, &fit_set, "speed", inputs, outputs, kinds, t_max,
    )?;
    let r = identify(
        &spec,
        &data,
        &IdentifySettings {
            progress: gearflex::io::Reporter::terminal(),
        },
    )?;
    // the identified model: its calibrations and effects, in the order found
    let found: Vec<Effect> = r.found_effects()?;
    println!(
        "identified on `{fit_set}` ({t_fit:.1} s, {} simulations, {:.1} s):",
        r.simulations, r.wall_s
    );
    for e in &found {
        println!("  {} at {}: {:?}", e.kind.name(), e.location, e.parameters);
    }
    if found.is_empty() {
        println!("  nothing added");
    }
    println!("  stop: {}", r.stop_reason);
    if let Some(last) = r.rounds.last() {
        // the last round's best candidates and the tests they met
        for c in last.iter().take(3) {
            println!(
                "  candidate {} at {} {:?}: BIC gain {:.0} (effective {}), held-out {} (vs rescaled {}){}",
                c.effect.kind.name(),
                c.effect.location,
                c.effect.parameters,
                c.delta_bic,
                c.delta_bic_effective
                    .map_or("-".into(), |v| format!("{v:.1}")),
                c.holdout_improvement
                    .map_or("-".into(), |v| format!("{:+.1} %", -100.0 * v)),
                c.holdout_over_rescaled
                    .map_or("-".into(), |v| format!("{:+.1} %", -100.0 * v)),
                if c.at_bound.is_empty() {
                    String::new()
                } else {
                    format!(", at its bound: {:?}", c.at_bound)
                }
            );
        }
    }
    if let Some(st) = &r.step {
        println!("  step: {:e} s", st.step_s);
    }
    // the last round's best candidate, rejected by the acceptance tests: applied to
    // the other experiments too, as evidence on the tests themselves (does what they
    // refused generalise?)
    let rejected: Option<Effect> = r
        .rounds
        .last()
        .and_then(|round| round.first())
        .filter(|c| c.at_bound.is_empty())
        .map(|c| c.effect.clone());
    let mut with_rejected = found.clone();
    with_rejected.extend(rejected.clone());
    if let Some(e) = &rejected {
        println!(
            "  column `+rejected`: the identified model plus the rejected {} at {} {:?}",
            e.kind.name(),
            e.location,
            e.parameters
        );
    }
    println!(
        "{:<14} {:<12} {:>10} {:>11} {:>10}   (NRMSE, % of the measured range, whole record)",
        "set", "channel", "published", "identified", "+rejected"
    );
    let (mut sum_pub, mut sum_id, mut sum_rej) = (0.0, 0.0, 0.0);
    for set in SETS {
        let (d, s, _, _) = common::experiment(
            &dir, &published, set, "speed", inputs, outputs, kinds, t_max,
        )?;
        // the step and the servo of the speed input are chosen on this record's own
        // nominal model, as identify would; nothing is fitted here
        let pb = Problem::new(&s, &d)?;
        let nominal = pb.simulate(&[])?;
        let identified = pb.simulate(&found)?;
        let plus = pb.simulate(&with_rejected)?;
        let tag = if set == fit_set { " (fit)" } else { "" };
        for (c, ch) in pb.config.outputs.iter().enumerate() {
            let measured = d.column(ch)?;
            let (a, b, x) = (
                nrmse_percent(&nominal[c], measured),
                nrmse_percent(&identified[c], measured),
                nrmse_percent(&plus[c], measured),
            );
            if set != fit_set {
                sum_pub += a;
                sum_id += b;
                sum_rej += x;
            }
            println!(
                "{:<14} {ch:<12} {a:>10.2} {b:>11.2} {x:>10.2}",
                format!("{set}{tag}")
            );
        }
    }
    let pct = |x: f64| 100.0 * (x / sum_pub - 1.0);
    println!(
        "sum over the experiments not fitted: published {sum_pub:.1}, identified {sum_id:.1} ({:+.0} %), +rejected {sum_rej:.1} ({:+.0} %)",
        pct(sum_id),
        pct(sum_rej)
    );
    Ok(())
}
